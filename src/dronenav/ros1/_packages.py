"""ROS packages on ``ROS_PACKAGE_PATH``, found as rospack finds them (a folder with a
``package.xml`` is a package named by its ``<name>``; ``CATKIN_IGNORE`` hides a folder), and
their executables as roslaunch and rosrun find them (an executable file of that name anywhere
in the package's folder). Needs no ROS install."""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path


def ros_packages(package_path: str | None = None) -> dict[str, Path]:
    """Package name -> folder, for the folders of ``package_path`` (default
    ``$ROS_PACKAGE_PATH``); the first of a name wins, as in rospack."""
    found: dict[str, Path] = {}
    text = os.environ.get("ROS_PACKAGE_PATH", "") if package_path is None else package_path
    for entry in text.split(os.pathsep):
        if not entry or not Path(entry).is_dir():
            continue
        for folder, dirs, files in os.walk(entry, followlinks=True):
            if "CATKIN_IGNORE" in files:
                dirs[:] = []
                continue
            if "package.xml" in files:
                dirs[:] = []  # a package holds no packages
                try:
                    name = (ET.parse(Path(folder) / "package.xml").findtext("name") or "").strip()
                except ET.ParseError:
                    continue
                if name and name not in found:
                    found[name] = Path(folder)
            dirs.sort()
    return found


def find_executable(package_dir: Path, name: str) -> Path | None:
    """The executable file called ``name`` in ``package_dir`` (searched through), or None."""
    for folder, dirs, files in os.walk(package_dir, followlinks=True):
        dirs.sort()
        if name in files:
            path = Path(folder) / name
            if os.access(path, os.X_OK) and path.is_file():
                return path
    return None
