"""ROS 1 for dronenav: the ``ros1`` transport over Debian's rospy (see docs/ros1.md).

Importing this package imports no ROS module: rospy is loaded when a ``ros1`` transport is
opened, and a missing or broken ROS install is then one line saying what to install.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from dronenav.graph import TransportFactory
from dronenav.ros1._packages import find_executable, ros_packages
from dronenav.ros1._roscore import (
    DEFAULT_MASTER_URI,
    Roscore,
    master_answers,
    node_registered,
    roscore_port_for,
    roscore_started_line,
    set_master_params,
)

if TYPE_CHECKING:
    from dronenav.ros1.transport import Ros1Transport

__all__ = [
    "DEFAULT_MASTER_URI",
    "ROS1_TRANSPORT",
    "Ros1Options",
    "Roscore",
    "find_executable",
    "master_answers",
    "node_registered",
    "ros_packages",
    "roscore_port_for",
    "roscore_started_line",
    "set_master_params",
]


@dataclass(frozen=True)
class Ros1Options:
    """Options of the ``ros1`` transport."""

    master_uri: str = ""
    """The ROS master's XML-RPC URI (default: ``ROS_MASTER_URI``, else http://localhost:11311).
    rospy reads it from ``ROS_MASTER_URI``, so the transport sets that for this process."""
    node_name: str = ""
    """The base name of this process's one rospy node, which hosts every dronenav node of the
    transport (default: ``dronenav`` with rospy's anonymous suffix, unique per process)."""
    use_sim_time: bool | None = None
    """Read time from /clock (true) or the wall clock (false); default: as the master's
    ``/use_sim_time`` parameter says."""
    timeout: float = 10.0
    """Seconds to wait for the master, and for each service call."""
    connect_timeout: float = 2.0
    """Seconds ``advertise``/``subscribe`` wait for the connections the master announces, so
    that the first message published reaches every subscriber already known."""

    def __post_init__(self) -> None:
        for name in ("timeout", "connect_timeout"):
            value = getattr(self, name)
            if not (value > 0 and math.isfinite(value)):
                raise ValueError(f"{name} must be positive seconds, got {value!r}")
        if self.master_uri and not self.master_uri.startswith(("http://", "https://")):
            raise ValueError(f"master_uri must be an http:// URI, got {self.master_uri!r}")
        if "/" in self.node_name or " " in self.node_name:
            raise ValueError(f"node_name must be a ROS base name, got {self.node_name!r}")


def _open(options: Ros1Options) -> Ros1Transport:
    from dronenav.ros1.transport import Ros1Transport

    return Ros1Transport(options)


ROS1_TRANSPORT = TransportFactory(
    options=Ros1Options,
    open=_open,
    summary="a real ROS 1 graph through Debian's rospy: this process's one rospy node hosts its nodes",
)
