"""roslaunch XML files for dronenav: XML -> :class:`LaunchPlan` -> nodes started on a transport.

The package reads and resolves launch files and starts what they describe; it knows no node
classes (the caller passes them as ``node_types``) and nothing of the rosbridge endpoint, the
page or signals: :mod:`dronenav.stack` assembles a running system from a plan.

>>> from dronenav.graph import LocalGraph
>>> from dronenav.launch import launch
>>> from dronenav.nodes import get_node_type
>>> launched = launch(
...     "fly.launch", {"map_file": "gap.yaml"}, LocalGraph(), node_types=get_node_type
... )  # doctest: +SKIP
>>> launched.close()  # doctest: +SKIP
"""

from dronenav.launch.errors import LaunchError
from dronenav.launch.launcher import (
    Launched,
    NodeTypes,
    RunningNode,
    close_each,
    close_nodes,
    files_dir,
    find_launch_file,
    launch,
    load_launch,
    node_type_lookup,
    packaged_launch_files,
    packages,
    start_plan,
)
from dronenav.launch.plan import LaunchPlan, NodeSpec
from dronenav.launch.substitution import SubstitutionContext, substitute
from dronenav.launch.values import convert_value

__all__ = [
    "LaunchError",
    "LaunchPlan",
    "Launched",
    "NodeSpec",
    "NodeTypes",
    "RunningNode",
    "SubstitutionContext",
    "close_each",
    "close_nodes",
    "convert_value",
    "files_dir",
    "find_launch_file",
    "launch",
    "load_launch",
    "node_type_lookup",
    "packaged_launch_files",
    "packages",
    "start_plan",
    "substitute",
]
