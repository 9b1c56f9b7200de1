"""Loading Debian's rospy, with one line saying what to install when it is missing or broken."""

from __future__ import annotations

import importlib
import logging
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dronenav.graph import TransportError
from dronenav.ros1.setup_venv import install_hint

#: A logging configuration that changes nothing: rospy's own (Debian's python_logging.conf)
#: would replace the handlers of the root logger of the whole process.
_QUIET_LOGGING = Path(__file__).with_name("logging.yaml")


@dataclass(frozen=True)
class RosModules:
    """The ROS 1 modules the transport uses."""

    rospy: Any
    genpy: Any
    genpy_dynamic: Any
    genmsg: Any
    roslib_message: Any
    rosservice: Any
    rosgraph_msgs: Any


def load() -> RosModules:
    """Import rospy and friends; :class:`TransportError` with the install line when they are
    missing or broken. rospy's import makes its logger class the default one; the process's
    default is put back."""
    logger_class = logging.getLoggerClass()
    try:
        modules = RosModules(
            rospy=importlib.import_module("rospy"),
            genpy=importlib.import_module("genpy"),
            genpy_dynamic=importlib.import_module("genpy.dynamic"),
            genmsg=importlib.import_module("genmsg"),
            roslib_message=importlib.import_module("roslib.message"),
            rosservice=importlib.import_module("rosservice"),
            rosgraph_msgs=importlib.import_module("rosgraph_msgs.msg"),
        )
    except ImportError as exc:
        missing = exc.name or str(exc)
        raise TransportError(
            f"the ros1 transport needs Debian's ROS 1 ({missing} cannot be imported): "
            f"{install_hint()}"
        ) from None
    except Exception as exc:  # a broken install fails in any way
        raise TransportError(
            f"the ros1 transport cannot load rospy ({type(exc).__name__}: {exc}): {install_hint()}"
        ) from None
    finally:
        logging.setLoggerClass(logger_class)
    return modules


def init_node(ros: RosModules, name: str, anonymous: bool) -> None:
    """rospy's one node of this process: no signal handlers (the process keeps its own), no
    rospy /rosout publisher (dronenav's nodes publish their own log), no rospy clock (the
    transport keeps its own), and Python logging left as the process set it up."""
    saved = {k: os.environ.get(k) for k in ("ROS_PYTHON_LOG_CONFIG_FILE", "ROS_LOG_FILENAME")}
    if not saved["ROS_PYTHON_LOG_CONFIG_FILE"]:
        os.environ["ROS_PYTHON_LOG_CONFIG_FILE"] = str(_QUIET_LOGGING)
    try:
        ros.rospy.init_node(
            name,
            argv=[],
            anonymous=anonymous,
            disable_signals=True,
            disable_rosout=True,
            disable_rostime=True,
        )
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
