"""The Bug algorithms on their own: a point drone flown over the packaged maps' obstacles with
the simulated range sensor, each decision fed back as the next position (no graph, no PID).
A failed flight prints its map and track as text."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from dronenav.maps import load_map
from dronenav.planning.bugs import (
    BUG_ALGORITHMS,
    BugNavigator,
    BugParams,
    BugStep,
    fence_ranges,
    reach_distance,
    tangent_endpoints,
    turning_side,
)
from dronenav.sim.range_sensor import beam_angles, cast_ranges
from dronenav.sim.world import ObstacleField

#: The drone's speed toward each setpoint, m/s, and the time between scans, s.
SPEED, DT = 1.0, 0.1


@dataclass(repr=False)
class Flight:
    last: BugStep
    navigator: BugNavigator
    length_m: float
    collisions: int
    steps: int
    world: ObstacleField
    track: list[tuple[float, float]]

    def __repr__(self) -> str:
        return (
            f"{self.navigator.params.algorithm}: {self.last.outcome} {self.last.reason} after "
            f"{self.length_m:.1f} m, {self.collisions} collisions; hits "
            f"{rounded(self.navigator.hit_points)}, leaves {rounded(self.navigator.leave_points)}"
            f"\n{picture(self.world, self.track, self.navigator)}"
        )


def picture(world: ObstacleField, track: list[tuple[float, float]], nav: BugNavigator) -> str:
    """The world as text, two characters a metre: # obstacle, . the track, H hit points,
    L leave points, S the start, G the goal (north up)."""
    rows, cols = world.shape
    scale = 2 / world.resolution  # characters per cell
    h, w = int(rows * world.resolution * 2), int(cols * world.resolution * 2)
    canvas = [
        ["#" if world.blocked[int(r / scale), int(c / scale)] else " " for c in range(w)]
        for r in range(h)
    ]

    def put(x: float, y: float, mark: str) -> None:
        c, r = int((x - world.origin_x) * 2), int((y - world.origin_y) * 2)
        if 0 <= r < h and 0 <= c < w:
            canvas[r][c] = mark

    for x, y in track:
        put(x, y, ".")
    for marks, points in (("H", nav.hit_points), ("L", nav.leave_points)):
        for x, y in points:
            put(x, y, marks)
    put(*nav.start, "S")
    put(*nav.goal, "G")
    return "\n".join("".join(row) for row in reversed(canvas))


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
    """Fly ``algorithm`` from ``start`` to ``goal`` until it says it is done, the world's
    edges seen as a wall (as bug_navigator sees state_safety's cage)."""
    first, _, increment = beam_angles(beams, 2 * math.pi)
    angles = first + increment * np.arange(beams)
    navigator = BugNavigator(BugParams(algorithm=algorithm), start, goal)
    rows, cols = world.shape
    bounds = (
        world.origin_x,
        world.origin_x + cols * world.resolution,
        world.origin_y,
        world.origin_y + rows * world.resolution,
    )
    x, y = start
    length, collisions = 0.0, 0
    track: list[tuple[float, float]] = []
    for k in range(max_steps):
        ranges = np.minimum(
            cast_ranges(world, x, y, angles, 10.0), fence_ranges((x, y), angles, bounds, 10.0)
        )
        decision = navigator.step((x, y), angles, ranges)
        track.append((x, y))
        if decision.setpoint is None:
            return Flight(decision, navigator, length, collisions, k, world, track)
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


def test_tangent_bug_follows_the_cup_until_free_space_nearer_the_goal_shows() -> None:
    flight = fly(world_of("bug_trap"), "tangent", (0.0, 10.0))
    assert flight.last.outcome == "reached" and flight.collisions == 0, flight
    # Inside the cup every endpoint (the sides' ends) lies farther from the goal than the
    # start: no motion to goal, boundary following at once. It leaves past the cup's corner,
    # where the scan shows free space nearer the goal than any of the cup seen so far.
    assert rounded(flight.navigator.hit_points) == [(0.0, 0.0)], flight
    ((lx, ly),) = flight.navigator.leave_points
    assert abs(lx) > 9 and ly > 6, flight  # beside the cup's bottom, outside it
    assert flight.length_m < 50, flight


#: The bench's goals (bench/bugs.py) on the maps where the scan-only navigators must find them.
BENCH_GOALS = {
    "bug_trap": (0.0, 10.0),
    "small0": (4.0, 2.0),
    "gap": (0.0, 7.0),
    "medium0": (8.0, 8.0),
    "medium1": (-4.0, 6.0),
    "medium2": (0.0, -8.0),
    "large0": (20.0, 20.0),
}


@pytest.mark.parametrize("name", list(BENCH_GOALS))
def test_tangent_bug_reaches_every_bench_goal(name: str) -> None:
    flight = fly(world_of(name), "tangent", BENCH_GOALS[name])
    assert flight.last.outcome == "reached" and flight.collisions == 0, flight


def test_tangent_bug_rounds_small0s_bend_and_medium1s_inner_wall_without_looping() -> None:
    # the two goals a simplified Tangent Bug lost, meeting a hit point again
    small = fly(world_of("small0"), "tangent", (4.0, 2.0))
    assert small.last.outcome == "reached" and small.length_m < 12, small
    medium = fly(world_of("medium1"), "tangent", (-4.0, 6.0))
    assert medium.last.outcome == "reached" and medium.length_m < 20, medium
    # round the inner wall's right end (x = 3 m), never along its underside to the left
    assert all(x > -1.0 for x, y in medium.track if y < 3.0), medium


def test_tangent_bug_does_not_head_for_an_endpoint_farther_from_the_goal() -> None:
    # Below medium1's inner wall, the way down past the small block scores a lower heuristic
    # than the wall's far end, but leads away: it follows the wall instead.
    flight = fly(world_of("medium1"), "tangent", (-6.25, 5.75), start=(-6.25, 0.75))
    assert flight.last.outcome == "reached" and flight.collisions == 0, flight
    assert min(y for _, y in flight.track) > -1.5, flight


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


def test_tangent_bug_says_unreachable_when_its_loop_round_the_box_closes() -> None:
    flight = fly(boxed_goal_world(), "tangent", (6.5, 6.5))
    assert flight.last.outcome == "unreachable", flight
    assert "back to where it began following" in flight.last.reason
    assert flight.collisions == 0 and flight.steps < 2000, flight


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


# --- the pure pieces on small worlds ----------------------------------------------------------


def wall_world() -> ObstacleField:
    """An open 20 x 20 m world with one wall, x in -3..5 m, y in 2..3 m."""
    blocked = np.zeros((20, 20), dtype=np.bool_)
    blocked[12, 7:15] = True
    return ObstacleField(blocked, 1.0, -10.0, -10.0)


def scan_at(world: ObstacleField, x: float, y: float) -> tuple[np.ndarray, np.ndarray]:
    first, _, increment = beam_angles(72, 2 * math.pi)
    angles = first + increment * np.arange(72)
    return angles, cast_ranges(world, x, y, angles, 10.0)


def test_a_walls_two_ends_are_the_endpoints_of_the_tangent_graph() -> None:
    world = wall_world()
    angles, ranges = scan_at(world, 0.0, 0.0)
    ends = tangent_endpoints((0.0, 0.0), angles, ranges, (0.0, 6.0), 1.0)
    text = picture(world, [], BugNavigator(BugParams(), (0.0, 0.0), (0.0, 6.0)))
    assert len(ends) == 2, (ends, text)
    left, right = sorted(ends, key=lambda e: e.edge[0])
    # the edges are on the wall's face (y = 2) near its ends; the aims 1 m past them
    assert left.edge[1] == pytest.approx(2.0, abs=0.05) and -3.01 < left.edge[0] < -2.4, text
    assert right.edge[1] == pytest.approx(2.0, abs=0.05) and 4.0 < right.edge[0] < 5.01, text
    assert left.aim[0] < left.edge[0] and right.aim[0] > right.edge[0], text
    # passing the left end keeps the wall on the right (its open side counter-clockwise)
    assert (left.side, right.side) == (1.0, -1.0), text
    assert left.heuristic < right.heuristic  # the left end is nearer the way to (0, 6)


def test_the_turning_side_is_the_shorter_way_round_the_blocking_obstacle() -> None:
    world = wall_world()
    # from x = 0 the wall's left end (x = -3) is the nearer: a left turn; from x = 2 the
    # right end (x = 5): a right turn
    for x, goal, side in ((0.0, (0.0, 6.0), 1.0), (2.0, (2.0, 6.0), -1.0)):
        angles, ranges = scan_at(world, x, 1.0)
        got = turning_side((x, 1.0), angles, ranges, goal, 1.0)
        assert got == side, (x, picture(world, [], BugNavigator(BugParams(), (x, 1.0), goal)))
    # the middle of the wall: a tie, and a left turn
    angles, ranges = scan_at(world, 1.0, 1.0)
    assert turning_side((1.0, 1.0), angles, ranges, (1.0, 6.0), 1.0) == 1.0
    # nothing in sight, or an obstacle that closes all round: left
    assert turning_side((0.0, 0.0), angles, np.full(72, np.inf), (0.0, 6.0), 1.0) == 1.0
    assert turning_side((0.0, 0.0), angles, np.full(72, 3.0), (0.0, 6.0), 1.0) == 1.0


def test_bug2_turns_toward_the_nearer_end_and_bug1_always_left() -> None:
    world = wall_world()
    bug2 = fly(world, "bug2", (3.5, 6.0), start=(3.5, 0.0))
    bug1 = fly(world, "bug1", (3.5, 6.0), start=(3.5, 0.0))
    assert bug2.last.outcome == "reached" and bug1.last.outcome == "reached", (bug2, bug1)
    # from x = 3.5 the wall's right end (x = 5) is the nearer: Bug 2 rounds it
    assert min(x for x, _ in bug2.track) > 2.5, bug2
    # Bug 1 turns left, round the far end, and goes round the whole wall
    assert min(x for x, _ in bug1.track) < -3 and bug1.length_m > 2 * bug2.length_m, bug1


def test_reach_distance_keeps_clear_of_a_wall_seen_at_a_grazing_angle() -> None:
    world = wall_world()
    # beside the wall's right end, looking along its underside: the readings on it are metres
    # apart (a beam's stretch, shortened by the clearance, ends 0.1 m under the wall), but the
    # free points within reach keep about a clearance from it (less what slips between two
    # beams 5 degrees apart)
    x, y = 5.5, 1.2
    angles, ranges = scan_at(world, x, y)
    reach, point = reach_distance((x, y), angles, ranges, (-2.0, 2.5), 1.0, 10.0)
    assert world.clearance(*point) >= 0.75, (point, reach)
    assert reach == pytest.approx(math.dist(point, (-2.0, 2.5)))
    # with nothing in sight the point 9 m toward the goal (range 10 less the clearance)
    far, at = reach_distance((0.0, 0.0), angles, np.full(72, np.inf), (0.0, 20.0), 1.0, 10.0)
    assert far == pytest.approx(11.0, abs=0.3) and at[1] == pytest.approx(9.0, abs=0.3)
    # at the goal: 0, there
    assert reach_distance((1.0, 1.0), angles, ranges, (1.0, 1.0), 1.0, 10.0) == (0.0, (1.0, 1.0))
