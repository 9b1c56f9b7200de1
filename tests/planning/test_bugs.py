"""The Bug algorithms on their own: a point drone flown over the packaged maps' obstacles with
the simulated range sensor, each decision fed back as the next position (no graph, no PID)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from dronenav.maps import load_map
from dronenav.planning.bugs import BUG_ALGORITHMS, BugNavigator, BugParams, BugStep
from dronenav.sim.range_sensor import beam_angles, cast_ranges
from dronenav.sim.world import ObstacleField

#: The drone's speed toward each setpoint, m/s, and the time between scans, s.
SPEED, DT = 1.0, 0.1


@dataclass
class Flight:
    last: BugStep
    navigator: BugNavigator
    length_m: float
    collisions: int
    steps: int


def world_of(name: str) -> ObstacleField:
    grid = load_map(name)
    origin = grid.info.origin
    return ObstacleField.from_occupancy(
        grid.data,
        grid.info.width,
        grid.info.height,
        grid.info.resolution,
        origin.position.x,
        origin.position.y,
        origin.orientation.yaw(),
    )


def fly(
    world: ObstacleField,
    algorithm: str,
    goal: tuple[float, float],
    start: tuple[float, float] = (0.0, 0.0),
    beams: int = 72,
    max_steps: int = 20000,
) -> Flight:
    """Fly ``algorithm`` from ``start`` to ``goal`` until it says it is done."""
    first, _, increment = beam_angles(beams, 2 * math.pi)
    angles = first + increment * np.arange(beams)
    navigator = BugNavigator(BugParams(algorithm=algorithm), start, goal)
    x, y = start
    length, collisions = 0.0, 0
    for k in range(max_steps):
        decision = navigator.step((x, y), angles, cast_ranges(world, x, y, angles, 10.0))
        if decision.setpoint is None:
            return Flight(decision, navigator, length, collisions, k)
        dx, dy = decision.setpoint[0] - x, decision.setpoint[1] - y
        distance = math.hypot(dx, dy)
        move = min(SPEED * DT, distance)
        if distance > 0:
            x, y = x + dx / distance * move, y + dy / distance * move
            length += move
        collisions += world.collides(x, y, 0.2)
    raise AssertionError(f"{algorithm} did not finish within {max_steps} steps")


def rounded(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    return [(round(x, 1), round(y, 1)) for x, y in points]


def test_bug1_circumnavigates_the_trap_and_leaves_from_its_closest_point() -> None:
    flight = fly(world_of("bug_trap"), "bug1", (0.0, 10.0))
    assert flight.last.outcome == "reached" and flight.collisions == 0
    # It hits the inside of the cup's bottom (y = 6 m) one follow distance short of it, goes
    # all the way round (inside and outside) and leaves from the outside of the bottom.
    assert rounded(flight.navigator.hit_points) == [(0.0, 5.1)]
    assert rounded(flight.navigator.leave_points) == [(0.6, 8.0)]
    # the whole boundary (~80 m at the follow distance), back to the closest point, the rest
    assert 110 < flight.length_m < 140


def test_bug2_leaves_the_trap_on_the_m_line() -> None:
    flight = fly(world_of("bug_trap"), "bug2", (0.0, 10.0))
    assert flight.last.outcome == "reached" and flight.collisions == 0
    assert rounded(flight.navigator.hit_points) == [(0.0, 5.1)]
    (leave,) = flight.navigator.leave_points
    assert abs(leave[0]) <= 0.3 and leave[1] == pytest.approx(8.0, abs=0.1)  # x = 0: the m-line
    assert flight.length_m < 60  # half the boundary, not all of it


def test_tangent_bug_leaves_as_soon_as_the_goal_is_nearer_than_the_boundary_was() -> None:
    flight = fly(world_of("bug_trap"), "tangent", (0.0, 10.0))
    assert flight.last.outcome == "reached" and flight.collisions == 0
    assert rounded(flight.navigator.hit_points) == [(0.0, 5.1)]
    assert rounded(flight.navigator.leave_points) == [(-9.8, 7.7)]
    assert flight.length_m < 50


def test_bug0_is_caught_looping_in_the_trap() -> None:
    flight = fly(world_of("bug_trap"), "bug0", (0.0, 10.0))
    assert flight.last.outcome == "no progress"
    assert "loops" in flight.last.reason and flight.collisions == 0
    hits = flight.navigator.hit_points
    assert math.dist(hits[-1], hits[-2]) > 0 and any(
        math.dist(hits[-1], h) <= 0.6 for h in hits[:-1]
    )


def test_bug0_reaches_a_goal_past_a_wall() -> None:
    flight = fly(world_of("medium0"), "bug0", (8.0, 8.0))
    assert flight.last.outcome == "reached" and flight.collisions == 0
    assert rounded(flight.navigator.hit_points)[0] == (3.8, 3.8)


def boxed_goal_world() -> ObstacleField:
    """An open 20 x 20 m world with a closed box (x, y in 4..9 m) round the goal (6.5, 6.5)."""
    blocked = np.zeros((20, 20), dtype=np.bool_)
    blocked[14:19, 14] = blocked[14:19, 18] = True
    blocked[14, 14:19] = blocked[18, 14:19] = True
    return ObstacleField(blocked, 1.0, -10.0, -10.0)


@pytest.mark.parametrize("algorithm", ["bug1", "bug2"])
def test_a_goal_inside_a_closed_box_is_proved_unreachable(algorithm: str) -> None:
    flight = fly(boxed_goal_world(), algorithm, (6.5, 6.5))
    assert flight.last.outcome == "unreachable", flight.last
    assert flight.collisions == 0
    assert len(flight.navigator.hit_points) == 1  # one circumnavigation, in finite time
    assert flight.steps < 2000


def test_every_algorithm_finishes_on_a_boxed_goal() -> None:
    for algorithm in BUG_ALGORITHMS:
        flight = fly(boxed_goal_world(), algorithm, (6.5, 6.5))
        assert flight.last.outcome in ("unreachable", "no progress"), algorithm
        # once done it stays done
        again = flight.navigator.step((0.0, 0.0), [0.0], [1.0])
        assert again.setpoint is None and again.outcome == flight.last.outcome


def test_the_same_flight_twice_gives_the_same_points() -> None:
    world = world_of("medium2")
    a, b = (fly(world, "bug1", (0.0, -8.0)) for _ in range(2))
    assert a.navigator.hit_points == b.navigator.hit_points
    assert a.navigator.leave_points == b.navigator.leave_points


@pytest.mark.parametrize(
    ("field", "value"),
    [("algorithm", "bug3"), ("follow_distance", 0.0), ("step", math.nan), ("max_travel", -1)],
)
def test_bad_parameters_are_named(field: str, value: object) -> None:
    with pytest.raises(ValueError, match=field):
        BugParams(**{field: value})  # type: ignore[arg-type]
