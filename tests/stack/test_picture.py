"""The picture of a mission, checked pixel by pixel against real flights."""

from __future__ import annotations

import itertools

import numpy as np
import numpy.typing as npt
import pytest

from dronenav.maps import grid_to_array, load_map, world_to_cell
from dronenav.maps.render import PlotFrame, plot_frame
from dronenav.msgs import OccupancyGrid
from dronenav.planning import PlanOptions, build_cost_grid
from dronenav.planning.render import (
    COLLISION_RGB,
    GOAL_RGB,
    PATH_RGB,
    REFUSED_RGB,
    TRACK_EARLY_RGB,
    TRACK_LATE_RGB,
    map_image,
)
from dronenav.stack import (
    FlightPicture,
    MissionConfig,
    MissionError,
    MissionProgress,
    MissionReport,
    flight_frames,
    flight_image,
    planner_words,
    run_mission,
)
from dronenav.stack.mission import PROGRESS_PERIOD_S
from dronenav.stack.picture import MAX_FRAMES, frame_times

SIZE = 640


def pixels(report: MissionReport, grid: OccupancyGrid) -> tuple[npt.NDArray[np.uint8], PlotFrame]:
    return np.asarray(flight_image(grid, report, FlightPicture(SIZE))), plot_frame(grid, SIZE)


def at(image: npt.NDArray[np.uint8], frame: PlotFrame, x: float, y: float) -> tuple[int, ...]:
    col, row = frame.to_pixel(x, y)
    return tuple(int(v) for v in image[int(row), int(col)])


def is_track(rgb: npt.NDArray[np.uint8]) -> npt.NDArray[np.bool_]:
    """Pixels of the track's colour ramp (between its early and late colours, channel by
    channel, with a little slack for rounding)."""
    lo = np.minimum(TRACK_EARLY_RGB, TRACK_LATE_RGB) - 2
    hi = np.maximum(TRACK_EARLY_RGB, TRACK_LATE_RGB) + 2
    return np.all((rgb >= lo) & (rgb <= hi), axis=-1)


def near(
    image: npt.NDArray[np.uint8], frame: PlotFrame, x: float, y: float, radius_px: int
) -> npt.NDArray[np.uint8]:
    col, row = (int(v) for v in frame.to_pixel(x, y))
    return image[row - radius_px : row + radius_px + 1, col - radius_px : col + radius_px + 1]


@pytest.fixture(scope="module")
def gap() -> OccupancyGrid:
    return load_map("gap")


@pytest.fixture(scope="module")
def through_the_gap() -> MissionReport:
    return run_mission(MissionConfig("gap", [(0.0, 7.0, 5.0)], safe_distance=1))


def test_the_goal_pixel_is_the_goal_colour(
    gap: OccupancyGrid, through_the_gap: MissionReport
) -> None:
    image, frame = pixels(through_the_gap, gap)
    assert at(image, frame, 0.0, 7.0) == GOAL_RGB


def test_the_track_passes_through_the_gap_and_not_through_the_walls(
    gap: OccupancyGrid, through_the_gap: MissionReport
) -> None:
    image, frame = pixels(through_the_gap, gap)
    # gap's walls are on the row of cells y = 4 .. 5 m; the gap between them is x = -2 .. 2 m
    row = int(frame.to_pixel(0.0, 4.5)[1])
    gap_cols = slice(*(int(frame.to_pixel(x, 4.5)[0]) for x in (-1.0, 1.0)))
    assert is_track(image[row, gap_cols]).any()
    wall_cols = slice(*(int(frame.to_pixel(x, 4.5)[0]) for x in (-9.0, -3.0)))
    assert not is_track(image[row, wall_cols]).any()
    # it starts light (early) and ends dark (late): coloured by time
    start = near(image, frame, 0.0, 1.0, 2)
    end = near(image, frame, 0.0, 6.0, 2)
    assert is_track(start).any() and is_track(end).any()
    assert start[is_track(start)][:, 0].mean() == pytest.approx(TRACK_EARLY_RGB[0], abs=15)
    assert end[is_track(end)][:, 2].mean() < start[is_track(start)][:, 2].mean() - 50


def test_the_map_and_the_safe_distance_are_drawn_in_the_planning_colours(
    gap: OccupancyGrid, through_the_gap: MissionReport
) -> None:
    image, frame = pixels(through_the_gap, gap)
    cells = map_image(build_cost_grid(grid_to_array(gap), PlanOptions(safe_distance=1)))
    # cell centres: the long wall's row (y 4 .. 5 m), the zone on either side, free further off
    expected = {(-7.5, 4.5): (0, 0, 0), (-7.5, -5.5): (255, 255, 255)}
    for x, y in [(-7.5, 4.5), (-7.5, 3.5), (-7.5, 5.5), (-7.5, -5.5)]:
        i, j = world_to_cell(gap, x, y)
        assert at(image, frame, x, y) == tuple(int(v) for v in cells[j, i])
        assert at(image, frame, x, y) == expected.get((x, y), at(image, frame, x, y))
    for y in (3.5, 5.5):  # the zone: grey, neither free nor obstacle
        assert at(image, frame, -7.5, y) not in ((0, 0, 0), (255, 255, 255))


def test_the_plan_is_drawn(gap: OccupancyGrid, through_the_gap: MissionReport) -> None:
    report = run_mission(MissionConfig("gap", [(0.0, 7.0, 5.0)], safe_distance=2))
    image, frame = pixels(report, gap)
    assert len(report.goals[0].paths) == 1
    # around the short wall's free end at x = 7.5 m: the plan runs there, the straight way not
    corner = near(image, frame, 7.5, 4.0, 3)
    assert np.all(corner == PATH_RGB, axis=-1).any() or is_track(corner).any()
    assert not np.all(near(image, frame, 0.0, 4.0, 3) == PATH_RGB, axis=-1).any()


def test_a_forced_collision_is_marked_where_it_happened(gap: OccupancyGrid) -> None:
    # A drone 2.3 m wide flown along y = 7 m brushes the walls' zone: collisions are real.
    report = run_mission(
        MissionConfig(
            "gap", [(0.0, 7.0, 5.0)], safe_distance=2, params={"/quadrotor_sim/radius": 2.3}
        )
    )
    assert report.collisions >= 1 and len(report.collision_points) == report.collisions
    image, frame = pixels(report, gap)
    for _, x, y, _ in report.collision_points:
        assert np.all(near(image, frame, x, y, 1) == COLLISION_RGB, axis=-1).any()
    clean, _ = pixels(run_mission(MissionConfig("gap", [(0.0, 7.0, 5.0)])), gap)
    plot = clean[frame.top : frame.top + frame.height, frame.left : frame.left + frame.width]
    assert not np.all(plot == COLLISION_RGB, axis=-1).any()


def test_a_refused_request_is_marked() -> None:
    grid = load_map("medium0")
    report = run_mission(MissionConfig("medium0", [(-2.0, -1.0, 15.0)], timeout_s=5))
    assert report.refused_requests >= 1 and report.refused_points
    image, frame = pixels(report, grid)
    _, x, y, _ = report.refused_points[0]
    assert np.all(near(image, frame, x, y, 2) == REFUSED_RGB, axis=-1).any()


def test_frames_animate_the_flight(gap: OccupancyGrid, through_the_gap: MissionReport) -> None:
    frames = flight_frames(gap, through_the_gap, 12, 200)
    assert len(frames) == 12
    assert len({f.size for f in frames}) == 1 and max(frames[0].size) < 500
    assert all(f.mode == "P" for f in frames)
    first, last = (np.asarray(f.convert("RGB")) for f in (frames[0], frames[-1]))
    assert is_track(last).sum() > is_track(first).sum()  # the track grows
    times = frame_times(through_the_gap, 12)
    assert times[-1] == pytest.approx(through_the_gap.sim_time_s)
    assert times == sorted(times)


@pytest.mark.parametrize("frames", [0, MAX_FRAMES + 1])
def test_frame_counts_are_bounded(
    gap: OccupancyGrid, through_the_gap: MissionReport, frames: int
) -> None:
    with pytest.raises(MissionError, match=r"frames must be 1\.\.300"):
        flight_frames(gap, through_the_gap, frames)


def test_picture_sizes_are_bounded() -> None:
    with pytest.raises(MissionError, match=r"picture size must be 16\.\.4000 pixels"):
        FlightPicture(10_000)


def test_the_report_keeps_what_the_picture_needs(through_the_gap: MissionReport) -> None:
    report = through_the_gap
    times = [s[0] for s in report.track]
    assert times == sorted(times) and len(times) > 20
    assert all(b - a >= 0.099 for a, b in itertools.pairwise(times))
    assert report.track[0][1:3] == pytest.approx((0.0, 0.0), abs=0.05)
    goal = report.goals[0]
    assert goal.paths and goal.paths[-1].points == goal.path
    assert goal.sent_s <= goal.paths[0].sim_time_s <= goal.sent_s + goal.sim_time_s
    doc = report.to_dict()
    assert len(doc["track"][0]) == 4 and doc["collision_points"] == []
    assert doc["goals"][0]["paths"][0]["points"] == goal.path


def test_progress_is_told_for_every_goal_with_the_planner_state() -> None:
    told: list[MissionProgress] = []
    report = run_mission(MissionConfig("small0", [(-4.0, 0.0, 5.0), (-2.0, 2.0, 5.0)]), told.append)
    assert report.success
    assert {p.goal for p in told} == {1, 2} and all(p.goals == 2 for p in told)
    times = [p.sim_time_s for p in told]
    assert times == sorted(times)
    for a, b in itertools.pairwise(told):
        if a.goal == b.goal:  # within a goal: a report every period, no more often
            assert b.sim_time_s - a.sim_time_s >= PROGRESS_PERIOD_S - 1e-9
    assert told[0].planner == "goal sent" and told[0].goal_time_s == 0.0
    assert any(p.planner.startswith("following waypoint 1 of ") for p in told)


@pytest.mark.parametrize(
    ("status", "words"),
    [
        (None, "goal sent"),
        ({"state": "following", "waypoint": 0, "waypoints": 4}, "following waypoint 1 of 4"),
        ({"state": "waiting", "reason": "waiting for the map"}, "waiting for the map"),
        ({"state": "planning", "reason": ""}, "planning"),
        ({"state": "reached"}, "reached"),
    ],
)
def test_planner_words_say_what_the_page_says(status: dict[str, object] | None, words: str) -> None:
    assert planner_words(status) == words
