"""What the ros1 transport says without ROS, and the venv setup that exposes Debian's rospy."""

from __future__ import annotations

import sys

import pytest

from dronenav.graph import TransportError, TransportOptionError, open_transport
from dronenav.ros1 import setup_venv
from tests.ros1.roscore import require_ros1, ros1_missing


def test_missing_rospy_is_one_line_saying_what_to_install(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "rospy", None)  # import rospy raises ImportError
    with pytest.raises(TransportError) as caught:
        open_transport("ros1")
    text = str(caught.value)
    assert "\n" not in text, f"one line: {text!r}"
    assert "rospy cannot be imported" in text
    assert "apt-get install ros-core python3-std-msgs" in text
    assert "python -m dronenav.ros1.setup_venv" in text
    assert caught.value.__cause__ is None and caught.value.__suppress_context__


def test_the_ros1_tests_name_the_one_step_still_missing() -> None:
    # ROS installed but not yet exposed to the venv: the step is setup_venv, not apt-get
    installed = ros1_missing("/usr/bin/roscore", rospy_found=False)
    assert installed is not None and "apt-get" not in installed
    assert installed.endswith("python -m dronenav.ros1.setup_venv")
    absent = ros1_missing(None, rospy_found=False)
    assert absent is not None and "apt-get install ros-core" in absent
    assert "python -m dronenav.ros1.setup_venv" in absent
    assert ros1_missing("/usr/bin/roscore", rospy_found=True) is None


def test_options_are_validated_once() -> None:
    for bad in ({"timeout": 0}, {"connect_timeout": -1.0}, {"master_uri": "localhost:11311"}):
        with pytest.raises(TransportOptionError, match="transport ros1"):
            open_transport("ros1", **bad)
    with pytest.raises(TransportOptionError, match="no option port"):
        open_transport("ros1", port=11311)


def test_no_master_is_one_line(monkeypatch: pytest.MonkeyPatch) -> None:
    require_ros1()
    from tests.support import free_port

    uri = f"http://127.0.0.1:{free_port()}"
    with pytest.raises(TransportError) as caught:
        open_transport("ros1", master_uri=uri, timeout=2.0)
    assert str(caught.value).startswith(f"no ROS master answers at {uri} (start one with roscore")
    assert "rospy" not in sys.modules or not sys.modules["rospy"].core.is_initialized()


def test_ros_modules_are_ros_only() -> None:
    require_ros1()
    names = {p.name.split(".")[0] for p in setup_venv.ros_modules()}
    assert {"rospy", "genpy", "rosgraph", "std_msgs", "nav_msgs", "std_srvs"} <= names
    assert not names & {"numpy", "yaml", "setuptools", "pkg_resources", "six"}, names


def test_setup_venv_refuses_outside_a_venv(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sys, "base_prefix", sys.prefix)
    with pytest.raises(SystemExit, match="virtual environment"):
        setup_venv.setup_venv()
