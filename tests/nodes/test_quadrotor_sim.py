"""quadrotor_sim: pose rate, start, flying the velocity command, collisions."""

from __future__ import annotations

import math
import re
from dataclasses import MISSING, fields
from pathlib import Path

import pytest

from dronenav.graph import LocalGraph
from dronenav.msgs import Bool, OccupancyGrid, PoseStamped, Twist, Vector3
from dronenav.nodes.quadrotor_sim import QuadrotorSim, QuadrotorSimParams
from dronenav.sim.quadrotor import QuadrotorParams
from tests.nodes.helpers import Probe, grid_from_rows


def velocity(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> Twist:
    return Twist(linear=Vector3(x=x, y=y, z=z))


def test_publishes_the_pose_at_100_hz_from_the_ground_at_the_origin() -> None:
    graph = LocalGraph()
    probe = Probe(graph)
    poses = probe.record("/uav/sensors/gps", PoseStamped)
    QuadrotorSim(graph)
    graph.spin(2.0)
    assert 199 <= len(poses) <= 200  # 100 Hz (the last tick may fall a rounding past 2 s)
    first = poses[0]
    assert first.header.frame_id == "map"
    assert (first.pose.position.x, first.pose.position.y, first.pose.position.z) == (0, 0, 0)
    assert first.pose.orientation.w == pytest.approx(1.0)
    stamps = [p.header.stamp.to_sec() for p in poses]
    assert stamps[1] - stamps[0] == pytest.approx(0.01)


def test_starts_hovering_where_asked_and_flies_the_velocity_command() -> None:
    graph = LocalGraph()
    graph.set_param("/quadrotor_sim", {"start_x": 1.0, "start_y": -2.0, "start_z": 3.0})
    probe = Probe(graph)
    poses = probe.record("/uav/sensors/gps", PoseStamped)
    QuadrotorSim(graph)
    graph.spin(1.0)
    assert poses[-1].pose.position.z == pytest.approx(3.0, abs=1e-6)
    for _ in range(300):  # a command stream at 100 Hz for 3 s
        probe.send("/uav/input/velocity", velocity(x=1.0))
        graph.spin(0.01)
    p = poses[-1].pose
    assert p.position.x == pytest.approx(1.0 + 2.6, abs=0.3)
    assert p.position.y == pytest.approx(-2.0, abs=1e-6)
    roll, pitch, _ = p.orientation.to_euler()
    assert pitch > 0.0 and roll == pytest.approx(0.0, abs=1e-9)  # leaning into +x


def test_without_commands_it_stops() -> None:
    graph = LocalGraph()
    graph.set_param("/quadrotor_sim/start_z", 2.0)
    probe = Probe(graph)
    poses = probe.record("/uav/sensors/gps", PoseStamped)
    QuadrotorSim(graph)
    probe.send("/uav/input/velocity", velocity(x=2.0))  # then silence: the link drops
    graph.spin(5.0)
    assert poses[-1].pose.position.x == pytest.approx(poses[-2].pose.position.x, abs=1e-4)
    assert poses[-1].pose.position.x < 2.0


def test_reports_entering_and_leaving_an_obstacle() -> None:
    graph = LocalGraph()
    graph.set_param("/quadrotor_sim/start_z", 2.0)
    graph.set_param("/quadrotor_sim/start_x", 0.5)
    graph.set_param("/quadrotor_sim/start_y", 0.5)
    probe = Probe(graph)
    hits = probe.record("/uav/sensors/collision", Bool)
    sim = QuadrotorSim(graph)
    probe.send("/map", grid_from_rows(["....", "....", "..#.", "...."]))
    graph.spin(0.5)
    assert hits == []
    for _ in range(400):  # fly diagonally through the obstacle cell (2, 1) and beyond
        probe.send("/uav/input/velocity", velocity(x=1.0, y=0.5))
        graph.spin(0.01)
    assert [h.data for h in hits] == [True, False]
    assert sim.collisions == 1
    assert "collided with an obstacle" in probe.log_text("/quadrotor_sim")


def test_a_hard_landing_is_a_collision_a_soft_one_is_not() -> None:
    for speed, expected in ((0.5, []), (3.0, [True])):
        graph = LocalGraph()
        graph.set_param("/quadrotor_sim/start_z", 1.0)
        probe = Probe(graph)
        hits = probe.record("/uav/sensors/collision", Bool)
        QuadrotorSim(graph)
        for _ in range(400):
            probe.send("/uav/input/velocity", velocity(z=-speed))
            graph.spin(0.01)
        assert [h.data for h in hits] == expected, speed


def test_a_bad_velocity_command_is_ignored_and_logged() -> None:
    graph = LocalGraph()
    graph.set_param("/quadrotor_sim/start_z", 2.0)
    probe = Probe(graph)
    poses = probe.record("/uav/sensors/gps", PoseStamped)
    QuadrotorSim(graph)
    probe.send("/uav/input/velocity", velocity(x=math.nan))
    graph.spin(1.0)
    assert "not finite" in probe.log_text("/quadrotor_sim")
    assert poses[-1].pose.position.z == pytest.approx(2.0, abs=1e-6)
    probe.send("/map", OccupancyGrid())
    graph.spin(0.1)
    assert "ignoring the map" in probe.log_text("/quadrotor_sim")


def test_same_commands_same_flight() -> None:
    def fly() -> list[tuple[float, float, float]]:
        graph = LocalGraph()
        probe = Probe(graph)
        poses = probe.record("/uav/sensors/gps", PoseStamped)
        QuadrotorSim(graph)
        for i in range(300):
            probe.send("/uav/input/velocity", velocity(x=math.sin(i / 30), z=1.0))
            graph.spin(0.01)
        return [(p.pose.position.x, p.pose.position.y, p.pose.position.z) for p in poses]

    assert fly() == fly()


NODES_DOC = Path(__file__).resolve().parents[2] / "docs" / "nodes.md"


def _defaults(cls: type) -> dict[str, object]:
    out = {f.name: f.default for f in fields(cls)}
    assert MISSING not in out.values(), f"{cls.__name__} has a field without a default"
    return out


def test_each_physics_parameter_defaults_to_the_simulators_constant() -> None:
    node, physics = _defaults(QuadrotorSimParams), _defaults(QuadrotorParams)
    for name, value in physics.items():
        if name == "step":
            assert node["physics_rate"] == 1.0 / value  # the step, as a rate
        else:
            assert node[name] == value, name
    assert QuadrotorSimParams().physics == QuadrotorParams()


def test_the_documented_defaults_are_the_nodes() -> None:
    section = NODES_DOC.read_text().split("## quadrotor_sim", 1)[1].split("\n## ", 1)[0]
    documented: dict[str, float] = {}
    for names, values in re.findall(r"^\| (`~[^|]+) \| ([^|]+) \|", section, re.MULTILINE):
        keys = re.findall(r"`~(\w+)`", names)
        numbers = [float(v) for v in values.split(",")]
        assert len(keys) == len(numbers), names
        documented.update(zip(keys, numbers, strict=True))
    assert documented == _defaults(QuadrotorSimParams)
