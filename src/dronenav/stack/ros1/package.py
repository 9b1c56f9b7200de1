"""dronenav as a ROS 1 package, for the real ``roslaunch`` and ``rosrun``.

``python -m dronenav.stack.ros1.package [DIR]`` writes the package ``dronenav`` into
``DIR/dronenav`` (default: this environment's ``share/dronenav/ros``): a format-2
``package.xml``, dronenav's launch files (``fly.launch``, ...) and one executable per node type
(``map_server``, ``path_planner``, ``state_safety``, ``position_controller``,
``quadrotor_sim``, ``mission_observer``, ``rosbridge_websocket``), each running this
environment's Python on :mod:`dronenav.stack.ros1.node`. It prints the shell line that puts
``DIR`` on ``ROS_PACKAGE_PATH``, so one command does both::

    eval "$(python -m dronenav.stack.ros1.package)"
    roslaunch dronenav fly.launch map_file:=gap.yaml safe_distance:=2

ROS finds the package without catkin: ``rospack`` reads ``package.xml`` on
``ROS_PACKAGE_PATH``, ``roslaunch`` and ``rosrun`` look for the executables in its folder.
Running it again rewrites the package (after an upgrade, or from another environment).
"""

from __future__ import annotations

import argparse
import os
import shlex
import shutil
import stat
import sys
from collections.abc import Sequence
from pathlib import Path
from xml.sax.saxutils import escape

from dronenav import __version__
from dronenav.launch import files_dir
from dronenav.nodes import NODE_TYPES
from dronenav.stack.ros1.node import BRIDGE_TYPE

__all__ = ["PACKAGE", "default_dir", "executables", "main", "write_package"]

PACKAGE = "dronenav"

_MANIFEST = """<?xml version="1.0"?>
<package format="2">
  <name>{name}</name>
  <version>{version}</version>
  <description>dronenav's nodes (map_server, path_planner, state_safety, position_controller,
    quadrotor_sim, mission_observer) and its rosbridge endpoint as ROS 1 executables, and its
    launch files. Written by python -m dronenav.stack.ros1.package for the Python at
    {python}.</description>
  <maintainer email="dronenav@example.invalid">dronenav</maintainer>
  <license>MIT</license>
  <exec_depend>rospy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
</package>
"""

_EXECUTABLE = '''#!{python}
"""dronenav's {type} as a ROS node (python -m dronenav.stack.ros1.package wrote this)."""
import sys

from dronenav.stack.ros1.node import main

sys.exit(main(type_name="{type}"))
'''


def default_dir() -> Path:
    """Where the package goes unless told: ``share/dronenav/ros`` of this environment."""
    return Path(sys.prefix) / "share" / "dronenav" / "ros"


def executables() -> list[str]:
    """The package's executables: one per node type, and the rosbridge endpoint."""
    return [*sorted(NODE_TYPES), BRIDGE_TYPE]


def write_package(folder: Path, python: str = sys.executable) -> Path:
    """Write the package into ``folder/dronenav`` (replacing one there); its path."""
    root = folder / PACKAGE
    if root.exists():
        shutil.rmtree(root)
    root.mkdir(parents=True)
    manifest = _MANIFEST.format(name=PACKAGE, version=__version__, python=escape(python))
    (root / "package.xml").write_text(manifest)
    for launch_file in sorted(files_dir().iterdir()):
        if launch_file.is_file():  # at the root, as $(find dronenav)/fly.launch names them
            shutil.copyfile(launch_file, root / launch_file.name)
    nodes = root / "nodes"
    nodes.mkdir()
    for type_name in executables():
        script = nodes / type_name
        script.write_text(_EXECUTABLE.format(python=python, type=type_name))
        script.chmod(script.stat().st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)
    return root


def export_line(folder: Path, current: str | None) -> str:
    """The shell line putting ``folder`` first on ``ROS_PACKAGE_PATH`` (``current``)."""
    parts = [p for p in (current or "").split(os.pathsep) if p and Path(p) != folder]
    return "export ROS_PACKAGE_PATH=" + shlex.quote(os.pathsep.join([str(folder), *parts]))


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m dronenav.stack.ros1.package",
        description="Write dronenav as a ROS 1 package for roslaunch and rosrun, and print "
        'the line that puts it on ROS_PACKAGE_PATH: eval "$(python -m '
        'dronenav.stack.ros1.package)"',
    )
    parser.add_argument(
        "folder",
        nargs="?",
        type=Path,
        default=None,
        help=f"where the package folder dronenav/ goes (default {default_dir()})",
    )
    args = parser.parse_args(argv)
    folder = (args.folder or default_dir()).expanduser().resolve()
    try:
        root = write_package(folder)
    except OSError as exc:
        print(f"dronenav ROS package: error: cannot write {folder}: {exc}", file=sys.stderr)
        return 2
    print(f"dronenav ROS package: wrote {root}", file=sys.stderr)
    print(export_line(folder, os.environ.get("ROS_PACKAGE_PATH")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
