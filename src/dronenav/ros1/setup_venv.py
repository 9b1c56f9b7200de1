"""Expose Debian's ROS 1 (rospy and its message packages) to this virtual environment.

``python -m dronenav.ros1.setup_venv`` links each of ROS's Python packages from Debian's
``/usr/lib/python3/dist-packages`` into one folder of this environment's site-packages and adds
that folder to ``sys.path`` through a ``.pth`` file. Only ROS's own packages are linked, never
the whole of Debian's folder (which would put Debian's numpy and friends before this
environment's). The PyPI packages rospy imports (the ``ros1`` extra of dronenav) are installed
with pip when missing. Running it again refreshes the links; ``--remove`` undoes it.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import re
import subprocess
import sys
import sysconfig
from pathlib import Path

__all__ = ["DEBIAN_PACKAGES", "ROS_MODULES", "main", "ros_modules", "setup_venv"]

DEBIAN_DIST = Path("/usr/lib/python3/dist-packages")

#: The Debian packages the ros1 transport needs: roscore and the command-line tools, rospy, and
#: the message packages of the types dronenav speaks.
DEBIAN_PACKAGES = (
    "ros-core",
    "python3-std-msgs",
    "python3-geometry-msgs",
    "python3-nav-msgs",
    "python3-rosgraph-msgs",
    "python3-std-srvs",
    "python3-sensor-msgs",
)

#: ROS's Python packages in Debian's dist-packages (besides every ``*_msgs`` and ``*_srvs``).
ROS_MODULES = (
    "catkin",
    "catkin_pkg",
    "genmsg",
    "genpy",
    "message_filters",
    "rosbag",
    "rosclean",
    "roscpp",
    "rosgraph",
    "roslaunch",
    "roslib",
    "roslz4",
    "rosmaster",
    "rosmsg",
    "rosnode",
    "rosparam",
    "rospkg",
    "rospy",
    "rosservice",
    "rostopic",
    "roswtf",
)

_MESSAGE_PACKAGE = re.compile(r"^[a-z][a-z0-9_]*_(msgs|srvs)$")
_LINKS = "_dronenav_ros1"  # the folder of links inside site-packages
_PTH = "dronenav-ros1.pth"


def install_hint() -> str:
    """What to run to get ROS 1 for the ros1 transport, as one line."""
    return (
        f"apt-get install {' '.join(DEBIAN_PACKAGES)}; then python -m dronenav.ros1.setup_venv "
        "(exposes Debian's rospy to this Python)"
    )


def ros_modules(dist: Path = DEBIAN_DIST) -> list[Path]:
    """ROS's Python packages (and the ``roslz4`` extension) found in ``dist``, sorted."""
    if not dist.is_dir():
        return []
    found = []
    for entry in sorted(dist.iterdir()):
        name = entry.name.split(".")[0]
        if entry.name.endswith((".egg-info", ".dist-info")) or entry.name.startswith("__"):
            continue
        if name in ROS_MODULES or _MESSAGE_PACKAGE.match(name) or name == "_roslz4":
            found.append(entry)
    return found


def _extra_requirements() -> list[str]:
    """The requirements of dronenav's ``ros1`` extra, from its installed metadata."""
    marker = re.compile(r"""extra\s*==\s*["']ros1["']""")
    requires = importlib.metadata.requires("dronenav") or []
    return [r.split(";")[0].strip() for r in requires if marker.search(r)]


def _missing(requirements: list[str]) -> list[str]:
    missing = []
    for requirement in requirements:
        name = re.split(r"[<>=!~ \[]", requirement, maxsplit=1)[0]
        try:
            importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            missing.append(requirement)
    return missing


def setup_venv(*, remove: bool = False, install: bool = True) -> str:
    """Link ROS's packages into this environment (or remove the links); what was done, as one
    line. Raises SystemExit with one line when there is no Debian ROS or no venv."""
    if sys.prefix == sys.base_prefix:
        raise SystemExit(
            "dronenav.ros1.setup_venv works on a virtual environment: activate one first "
            "(python -m venv .venv && . .venv/bin/activate)"
        )
    site = Path(sysconfig.get_paths()["purelib"])
    links, pth = site / _LINKS, site / _PTH
    for old in links.iterdir() if links.is_dir() else []:
        old.unlink()
    if remove:
        pth.unlink(missing_ok=True)
        if links.is_dir():
            links.rmdir()
        return f"removed the links to Debian's ROS 1 from {site}"
    modules = ros_modules()
    if not any(m.name == "rospy" for m in modules):
        raise SystemExit(f"no rospy in {DEBIAN_DIST}: {install_hint().split('; then')[0]}")
    links.mkdir(exist_ok=True)
    for module in modules:
        (links / module.name).symlink_to(module)
    pth.write_text(f"{_LINKS}\n")
    done = f"linked {len(modules)} ROS 1 packages from {DEBIAN_DIST} into {links}"
    missing = _missing(_extra_requirements()) if install else []
    if missing:
        subprocess.run([sys.executable, "-m", "pip", "install", "-q", *missing], check=True)
        done += f"; installed {', '.join(missing)}"
    # the .pth file is read when Python starts: ask a fresh interpreter
    check = subprocess.run(
        [sys.executable, "-c", "import rospy, genpy, rosgraph.masterapi"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    if check.returncode != 0:
        last = (check.stderr.strip().splitlines() or ["no output"])[-1]
        raise SystemExit(f"rospy is still not importable from {sys.executable}: {last}")
    return done


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m dronenav.ros1.setup_venv",
        description="Expose Debian's ROS 1 (rospy, roscore's Python packages, the message "
        "packages) to this virtual environment, and pip-install what rospy imports from PyPI.",
        epilog=f"Debian packages it expects: {' '.join(DEBIAN_PACKAGES)}",
    )
    parser.add_argument("--remove", action="store_true", help="undo: remove the links")
    parser.add_argument(
        "--no-install", action="store_true", help="link only; do not pip-install the extra"
    )
    args = parser.parse_args(argv)
    try:
        print(setup_venv(remove=args.remove, install=not args.no_install))
    except subprocess.CalledProcessError as exc:
        print(f"pip failed ({exc.returncode}) installing what rospy needs", file=sys.stderr)
        return 2
    except SystemExit as exc:
        print(exc, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
