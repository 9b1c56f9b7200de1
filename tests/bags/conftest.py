"""Recordings of one short mission, as a ROS 1 bag and as MCAP, for the module's tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from dronenav.stack import MissionConfig, run_mission

#: One short leg on small0: about 4 s simulated, every topic of the stack.
GOALS = [(-4.0, 0.0, 5.0)]


def record_mission(path: Path) -> Path:
    report = run_mission(MissionConfig(map_file="small0", goals=GOALS, record=path))
    assert report.success, report
    return path


@pytest.fixture(scope="session")
def flight_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return record_mission(tmp_path_factory.mktemp("bag") / "flight.bag")


@pytest.fixture(scope="session")
def flight_mcap(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return record_mission(tmp_path_factory.mktemp("mcap") / "flight.mcap")
