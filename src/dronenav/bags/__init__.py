"""Recording a graph and playing recordings back: ROS 1 bags and MCAP.

* :class:`Recorder`: a node that subscribes to every topic of a :class:`~dronenav.graph.Transport`
  (found through its introspection, as ``rosbag record -a`` finds them) and writes each message,
  in the ROS 1 wire format, to a ``.bag`` (which Debian's ``rosbag info`` and ``rosbag play``
  read) or an ``.mcap`` (for Foxglove).
* :class:`Player`: a node that publishes a recording's messages on their topics at their
  recorded times (``speed`` times faster on a sped-up clock), latched where they were.
* :func:`read_recording`, :class:`RecordingWriter`: the files themselves.

The formats' libraries (``rosbags``, ``mcap``) are the ``bags`` extra; without them, recording
or playing is one line saying what to install.
"""

from dronenav.bags.files import (
    FORMATS,
    Channel,
    Entry,
    RecordingError,
    RecordingWriter,
    read_recording,
    recording_format,
)
from dronenav.bags.player import Player, Recording, load_recording
from dronenav.bags.recorder import Recorder

__all__ = [
    "FORMATS",
    "Channel",
    "Entry",
    "Player",
    "Recorder",
    "Recording",
    "RecordingError",
    "RecordingWriter",
    "load_recording",
    "read_recording",
    "recording_format",
]
