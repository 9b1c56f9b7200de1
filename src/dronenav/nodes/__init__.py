"""The lab's nodes, one module each, looked up by type name (the launch file's ``type=``).

Every node class is built as ``Cls(transport, *, name=..., namespace="/", remaps=None,
args=())`` and reads its private parameters once when it starts.
"""

from __future__ import annotations

from dronenav.errors import DronenavError
from dronenav.nodes.bug_navigator import BugNavigatorNode
from dronenav.nodes.map_server import MapServer
from dronenav.nodes.mission_observer import MissionObserver
from dronenav.nodes.path_planner import PathPlanner
from dronenav.nodes.position_controller import PositionController
from dronenav.nodes.quadrotor_sim import QuadrotorSim
from dronenav.nodes.range_sensor import RangeSensor
from dronenav.nodes.slam_mapping import SlamMapping
from dronenav.nodes.state_safety import StateSafety

#: Node type name (the module name) -> node class.
NODE_TYPES: dict[str, type] = {
    "bug_navigator": BugNavigatorNode,
    "map_server": MapServer,
    "mission_observer": MissionObserver,
    "path_planner": PathPlanner,
    "position_controller": PositionController,
    "quadrotor_sim": QuadrotorSim,
    "range_sensor": RangeSensor,
    "slam_mapping": SlamMapping,
    "state_safety": StateSafety,
}


class UnknownNodeTypeError(DronenavError, LookupError):
    """A node type that is not registered; the message lists the known ones."""


def get_node_type(type_name: str) -> type:
    """The class registered as ``type_name`` (``"path_planner"``, or ``"path_planner.py"`` as
    a launch file's ``type=`` may write it)."""
    key = type_name[:-3] if type_name.endswith(".py") else type_name
    try:
        return NODE_TYPES[key]
    except (KeyError, TypeError):
        known = ", ".join(sorted(NODE_TYPES))
        raise UnknownNodeTypeError(
            f"unknown node type {type_name!r} in package dronenav; known types: {known}"
        ) from None


__all__ = [
    "NODE_TYPES",
    "BugNavigatorNode",
    "MapServer",
    "MissionObserver",
    "PathPlanner",
    "PositionController",
    "QuadrotorSim",
    "RangeSensor",
    "SlamMapping",
    "StateSafety",
    "UnknownNodeTypeError",
    "get_node_type",
]
