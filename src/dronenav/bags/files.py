"""Recording files: ROS 1 bags (``.bag``, through ``rosbags``) and MCAP (``.mcap``, through
``mcap``, with ``ros1msg`` schemas and ``ros1`` messages, as Foxglove reads them).

Both hold, per topic, the type name, its MD5 sum, its full definition and whether it was
latched, and per message its receipt time (nanoseconds since the epoch) and its bytes in the
ROS 1 wire format (:mod:`dronenav.msgs.wire`). Nothing here parses the formats by hand.
"""

from __future__ import annotations

import builtins
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

from dronenav.errors import DronenavError
from dronenav.msgs import Message

#: The file endings this module writes and reads, and the format each one is.
FORMATS = {".bag": "ROS 1 bag", ".mcap": "MCAP"}
#: How to install the bags extra: from the package index, or into a clone's editable install.
_INSTALL = 'pip install "dronenav[bags]", or pip install -e ".[bags]" in a clone'


class RecordingError(DronenavError):
    """A recording that cannot be written or read: one line naming the file and what is wrong."""


@dataclass(frozen=True)
class Channel:
    """One recorded topic: its type (``geometry_msgs/Vector3``), MD5 sum, full definition,
    whether its publisher latched, and the node that recorded it."""

    topic: str
    type: str
    md5sum: str
    definition: str
    latched: bool
    callerid: str = ""

    @classmethod
    def of(
        cls, topic: str, msg_type: builtins.type[Message], latched: bool, callerid: str
    ) -> Channel:
        return cls(
            topic, msg_type._type, msg_type.md5sum(), msg_type.full_definition(), latched, callerid
        )


@dataclass(frozen=True)
class Entry:
    """One recorded message: its channel, receipt time (ns since the epoch) and wire bytes."""

    channel: Channel
    stamp_ns: int
    data: bytes


def recording_format(path: Path) -> str:
    """``.bag`` or ``.mcap`` for ``path``; :class:`RecordingError` for any other ending."""
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        known = ", ".join(f"{s} ({f})" for s, f in FORMATS.items())
        raise RecordingError(f"{path}: a recording is {known}, not {suffix or 'no ending'}")
    return suffix


def _missing(exc: ImportError) -> RecordingError:
    return RecordingError(f"recordings need the {exc.name} package: {_INSTALL}")


def _rosbag1() -> Any:
    """rosbags' ROS 1 bag module (the formats' libraries are an extra, loaded when used)."""
    try:
        from rosbags import rosbag1
    except ImportError as exc:
        raise _missing(exc) from None
    return rosbag1


def _mcap() -> tuple[Any, Any]:
    """mcap's reader and writer modules."""
    try:
        from mcap import reader, writer
    except ImportError as exc:
        raise _missing(exc) from None
    return reader, writer


def _ros_type(rosbags_type: str) -> str:
    """``geometry_msgs/msg/Vector3`` (rosbags' spelling) as ROS 1 spells it."""
    return rosbags_type.replace("/msg/", "/")


def _rosbags_type(ros_type: str) -> str:
    package, _, name = ros_type.partition("/")
    return f"{package}/msg/{name}"


class RecordingWriter:
    """Writes a recording, one channel per topic; safe to use from several threads.

    :meth:`close` finishes the file (a bag's index, an MCAP's summary); until then the file
    is not complete (``rosbag reindex`` repairs a bag cut short).
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.format = recording_format(self.path)
        self._lock = threading.Lock()
        self._ids: dict[str, Any] = {}
        self._closed = False
        self.count = 0
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            if self.format == ".bag":
                rosbag1 = _rosbag1()
                self.path.unlink(missing_ok=True)  # rosbags refuses to overwrite
                self._bag = rosbag1.Writer(self.path)
                self._bag.open()
            else:
                _, writer = _mcap()
                self._stream: BinaryIO = self.path.open("wb")
                self._mcap = writer.Writer(self._stream)
                self._mcap.start(profile="ros1", library="dronenav")
                self._schemas: dict[str, int] = {}
        except OSError as exc:
            raise RecordingError(f"{self.path}: cannot write: {exc.strerror or exc}") from None

    def add_channel(self, channel: Channel) -> None:
        """Start recording ``channel.topic`` (once per topic)."""
        with self._lock:
            if self._closed or channel.topic in self._ids:
                return
            if self.format == ".bag":
                self._ids[channel.topic] = self._bag.add_connection(
                    channel.topic,
                    _rosbags_type(channel.type),
                    msgdef=channel.definition,
                    md5sum=channel.md5sum,
                    callerid=channel.callerid or None,
                    latching=int(channel.latched),
                )
                return
            schema = self._schemas.get(channel.type)
            if schema is None:
                schema = self._mcap.register_schema(
                    channel.type, "ros1msg", channel.definition.encode()
                )
                self._schemas[channel.type] = schema
            metadata = {"md5sum": channel.md5sum, "latching": str(int(channel.latched))}
            if channel.callerid:
                metadata["callerid"] = channel.callerid
            self._ids[channel.topic] = self._mcap.register_channel(
                channel.topic, "ros1", schema, metadata
            )

    def write(self, topic: str, stamp_ns: int, data: bytes) -> None:
        """Record ``data`` on ``topic`` (added before) received at ``stamp_ns``."""
        with self._lock:
            if self._closed:
                return
            ident = self._ids[topic]
            if self.format == ".bag":
                self._bag.write(ident, stamp_ns, data)
            else:
                self._mcap.add_message(ident, stamp_ns, data, stamp_ns, self.count)
            self.count += 1

    def close(self) -> None:
        """Finish the file (idempotent)."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            if self.format == ".bag":
                self._bag.close()
            else:
                self._mcap.finish()
                self._stream.close()


def _hint(path: Path) -> str:
    return " (rosbag reindex repairs a bag cut short)" if path.suffix.lower() == ".bag" else ""


def read_recording(path: str | Path) -> list[Entry]:
    """Every message of the recording at ``path``, in time order.

    Raises:
        RecordingError: a missing file, another ending, a file that is not a bag or MCAP, or
            one cut short or damaged: one line naming the file and what is wrong.
    """
    path = Path(path)
    suffix = recording_format(path)
    if not path.is_file():
        raise RecordingError(f"{path}: no such recording")
    try:
        entries = list(_read_bag(path) if suffix == ".bag" else _read_mcap(path))
    except RecordingError:
        raise
    except Exception as exc:  # the libraries raise many kinds for a damaged file
        detail = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise RecordingError(
            f"{path}: not a readable {FORMATS[suffix]}: {detail}{_hint(path)}"
        ) from None
    entries.sort(key=lambda e: e.stamp_ns)
    return entries


def _read_bag(path: Path) -> Iterator[Entry]:
    rosbag1 = _rosbag1()
    with rosbag1.Reader(path) as reader:
        channels = {}
        for conn in reader.connections:
            channels[conn.id] = Channel(
                topic=conn.topic,
                type=_ros_type(conn.msgtype),
                md5sum=conn.digest,
                definition=conn.msgdef.data,
                latched=bool(conn.ext.latching),
                callerid=conn.ext.callerid or "",
            )
        for conn, stamp, data in reader.messages():
            yield Entry(channels[conn.id], stamp, bytes(data))


def _read_mcap(path: Path) -> Iterator[Entry]:
    reader_mod, _ = _mcap()
    with path.open("rb") as stream:
        reader = reader_mod.make_reader(stream)
        channels: dict[int, Channel] = {}
        for schema, channel, message in reader.iter_messages():
            known = channels.get(channel.id)
            if known is None:
                if channel.message_encoding != "ros1" or schema is None:
                    raise RecordingError(
                        f"{path}: topic {channel.topic} is {channel.message_encoding!r} "
                        "messages; dronenav plays ROS 1 (ros1) ones"
                    )
                meta = channel.metadata
                known = Channel(
                    topic=channel.topic,
                    type=schema.name,
                    md5sum=meta.get("md5sum", ""),
                    definition=schema.data.decode(),
                    latched=meta.get("latching", "0") == "1",
                    callerid=meta.get("callerid", ""),
                )
                channels[channel.id] = known
            yield Entry(known, message.log_time, bytes(message.data))
