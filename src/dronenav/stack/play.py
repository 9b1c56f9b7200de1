"""The stack ``dronenav play`` runs: a recording played into the embedded graph, with the
rosbridge endpoint and the page, so the page shows the recorded flight.

No node of ``fly.launch`` runs: the :class:`~dronenav.bags.Player` publishes the recorded
``/map``, ``/uav/sensors/gps``, ``/uav/path``, ... at their recorded times, on the wall clock
at ``speed`` (the page's Pause and Speed act on it through sim_control).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from dronenav.bags import Player, Recording, load_recording
from dronenav.errors import DronenavError
from dronenav.graph import ClockMode
from dronenav.launch import LaunchPlan
from dronenav.stack.assembly import Stack
from dronenav.stack.fly import default_maps_dir
from dronenav.stack.options import HOST, PageOptions, StackOptions


@dataclass(frozen=True)
class PlayOptions:
    """What ``dronenav play`` starts.

    Attributes:
        recording: the ``.bag`` or ``.mcap`` file.
        speed: the clock's speed factor (2.0: twice as fast as recorded).
        loop: start over at the end.
        bridge_port: the rosbridge WebSocket port; None: 9090, or a free one when taken.
        http_port: the page's port; None: 8080, or a free one when taken; 0: any.
        host: the address the bridge and the page listen on.
    """

    recording: Path
    speed: float = 1.0
    loop: bool = False
    bridge_port: int | None = None
    http_port: int | None = None
    host: str = HOST
    maps_dir: Path = field(default_factory=default_maps_dir)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.speed) and 0.01 <= self.speed <= 100):
            raise DronenavError(f"--speed must be a factor in 0.01 .. 100, got {self.speed}")


#: A launch plan with no node: the player is the stack's only source of messages.
_NO_NODES = LaunchPlan(file=None, args={}, params={}, nodes=())


def play_stack(
    options: PlayOptions,
    recording: Recording | None = None,
    *,
    on_end: Callable[[], None] | None = None,
) -> Stack:
    """The (not yet started) stack of ``dronenav play``; the recording is read and checked
    here (unless given), so a bad one is a one-line error before anything starts. ``on_end``
    is called each time the player has published the last message."""
    if recording is None:
        recording = load_recording(options.recording)
    played = recording
    stack_options = StackOptions(
        clock=ClockMode.WALL,
        speed=options.speed,
        sim_control=True,
        bridge=True,
        bridge_port=options.bridge_port,
        page=PageOptions(maps_dir=options.maps_dir, http_port=options.http_port),
        host=options.host,
    )
    return Stack(
        _NO_NODES,
        stack_options,
        extra_nodes=[lambda t: Player(t, played, loop=options.loop, on_end=on_end)],
    )
