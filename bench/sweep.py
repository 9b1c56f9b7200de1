"""A sweep of random missions: no collision and no cage violation, whatever the goals.

Run: python bench/sweep.py [--missions 10000] [--seed 1] [--workers 2] [--random-maps 40]
     [--minutes M] [--only N [N ...]] [--verbose] [--progress N]

Draws ``--missions`` missions from ``--seed`` (the same seed draws the same missions): a map
(a packaged one, or one of ``--random-maps`` random maps of 8 to 20 cells a side written to a
temporary folder), one to three random goals (x and y over the map and a margin beyond it, so
some lie outside the virtual cage or off the map; z from 0.5 to 11 m, so some lie above the
cage), a safe distance of 0 to 3 cells, a planner among the installed ones, and now and then a
virtual cage smaller than the map. Each mission is flown by
:func:`~dronenav.stack.run_mission` (fly.launch on the simulated clock), in a pool of
``--workers`` processes. Every goal ends reached, refused (off the map, outside the cage, not
usable), unreachable (the planner found no path) or timed out. The sweep prints those counts,
the collisions and cage violations over all missions, the closest approach to an obstacle
(against the drone's radius, the simulator's contact rule, and the planner's
``min_clearance``), the largest tracking error (the drone's distance from the path it was
flying, against the one the planner allows for) and the wall time, and exits 1 if any
mission collided or left the cage (naming it, so that it can be flown again). ``--minutes``
stops drawing new missions after that many wall-clock minutes and says how many were flown.
``--only`` flies just the missions of those indices (drawn as in the whole sweep of
``--missions``, so ``--seed 2 --only 8905`` flies the sweep's mission 8905 alone); with
``--verbose`` each one's goals, outcomes, paths and closest approach are printed.
``--progress N`` prints the running figures every N missions (stderr).
"""

from __future__ import annotations

import argparse
import logging
import math
import multiprocessing
import random
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from PIL import Image

from dronenav.maps import load_map, packaged_maps, resolve_map
from dronenav.nodes.path_planner import MIN_CLEARANCE
from dronenav.nodes.position_controller import TURN_TRACKING_ERROR
from dronenav.planning.planners.registry import planner_names
from dronenav.sim.quadrotor import DRONE_RADIUS
from dronenav.stack import MissionConfig, MissionReport, run_mission

#: Simulated seconds a goal may take: the maps are at most 50 m across.
GOAL_TIMEOUT_S = 60.0

#: Goal heights are drawn from this range, metres; the default cage is 10 m high.
Z_RANGE = (0.5, 11.0)

#: How far beyond the map's edges goals are drawn, as a fraction of its size.
MARGIN = 0.1

#: The drone starts at (0, 0): random maps keep this many cells around it free.
START_CLEARANCE = 2


@dataclass(frozen=True)
class MapBox:
    """A map's name or path and its bounds in metres (x0, y0, x1, y1)."""

    name: str
    bounds: tuple[float, float, float, float]
    random: bool


@dataclass(frozen=True)
class Mission:
    """One drawn mission: its index in the sweep and what run_mission flies."""

    index: int
    config: MissionConfig
    random_map: bool


@dataclass
class Tally:
    """What the sweep counted."""

    missions: int = 0
    random_map_missions: int = 0
    goals: int = 0
    outcomes: Counter[str] = field(default_factory=Counter)
    collisions: int = 0
    cage_violations: int = 0
    sim_time_s: float = 0.0
    closest_m: float = math.inf
    closest_mission: int = -1
    near_legs: int = 0
    tracking_m: float = 0.0
    tracking_mission: int = -1
    bad: list[str] = field(default_factory=list)


def tracking_error(report: MissionReport) -> float:
    """The drone's largest distance (x, y, metres) from the path it was flying, over the whole
    mission: each track sample against the last path published before it for that goal (none
    before the first plan, nor after a goal's outcome)."""
    worst = 0.0
    track = np.asarray(report.track, dtype=np.float64).reshape(-1, 4)
    for goal in report.goals:
        ends = goal.sent_s + goal.sim_time_s
        for n, path in enumerate(goal.paths):
            until = goal.paths[n + 1].sim_time_s if n + 1 < len(goal.paths) else ends
            leg = track[(track[:, 0] >= path.sim_time_s) & (track[:, 0] <= until), 1:3]
            points = np.asarray(path.points, dtype=np.float64).reshape(-1, 2)
            if len(leg) == 0 or len(points) == 0:
                continue
            worst = max(worst, float(polyline_distance(leg, points).max()))
    return worst


def polyline_distance(
    samples: np.ndarray[tuple[int, int], np.dtype[np.float64]],
    points: np.ndarray[tuple[int, int], np.dtype[np.float64]],
) -> np.ndarray[tuple[int], np.dtype[np.float64]]:
    """Each sample's distance to the polyline through ``points`` (metres)."""
    if len(points) == 1:
        return np.asarray(np.hypot(*(samples - points[0]).T))
    a, b = points[:-1][None, :, :], points[1:][None, :, :]
    d = b - a
    length2 = np.maximum(np.sum(d * d, axis=-1), 1e-12)
    t = np.clip(np.sum((samples[:, None, :] - a) * d, axis=-1) / length2, 0.0, 1.0)
    gap = samples[:, None, :] - (a + t[..., None] * d)
    return np.asarray(np.hypot(gap[..., 0], gap[..., 1]).min(axis=1))


def write_random_map(folder: Path, index: int, rng: random.Random) -> Path:
    """A random map of rectangles, 8 to 20 cells a side, (0, 0) free; its YAML path."""
    width, height = rng.randint(8, 20), rng.randint(8, 20)
    resolution = rng.choice((0.5, 1.0))
    cells = np.zeros((height, width), dtype=bool)  # row 0 = top, as in the image
    for _ in range(rng.randint(0, 6)):
        w, h = rng.randint(1, max(1, width // 2)), rng.randint(1, max(1, height // 2))
        x, y = rng.randint(0, width - w), rng.randint(0, height - h)
        cells[y : y + h, x : x + w] = True
    # The origin puts (0, 0) at the centre cell, which stays free with a margin.
    cx, cy = width // 2, height // 2
    c = START_CLEARANCE
    cells[max(0, height - 1 - cy - c) : height - cy + c, max(0, cx - c) : cx + c + 1] = False
    pixels = np.where(cells, 0, 254).astype(np.uint8)
    stem = folder / f"random{index}"
    Image.fromarray(pixels).save(stem.with_suffix(".pgm"))
    origin = (-(cx + 0.5) * resolution, -(cy + 0.5) * resolution)
    stem.with_suffix(".yaml").write_text(
        f"image: random{index}.pgm\nmode: trinary\nresolution: {resolution}\n"
        f"origin: [{origin[0]}, {origin[1]}, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    return stem.with_suffix(".yaml")


def map_box(name: str, random_map: bool) -> MapBox:
    """``name``'s bounds, read from the map itself."""
    info = load_map(resolve_map(name)).info
    x0, y0 = info.origin.position.x, info.origin.position.y
    x1, y1 = x0 + info.width * info.resolution, y0 + info.height * info.resolution
    return MapBox(name, (x0, y0, x1, y1), random_map)


def draw_missions(count: int, seed: int, boxes: list[MapBox]) -> Iterator[Mission]:
    """``count`` missions drawn from ``seed``: half over packaged maps, half over random ones."""
    rng = random.Random(seed)
    packaged = [b for b in boxes if not b.random] or boxes
    randoms = [b for b in boxes if b.random] or boxes
    planners = planner_names()
    for index in range(count):
        box = rng.choice(randoms if rng.random() < 0.5 else packaged)
        x0, y0, x1, y1 = box.bounds
        mx, my = (x1 - x0) * MARGIN, (y1 - y0) * MARGIN
        goals = [
            (
                round(rng.uniform(x0 - mx, x1 + mx), 2),
                round(rng.uniform(y0 - my, y1 + my), 2),
                round(rng.uniform(*Z_RANGE), 2),
            )
            for _ in range(rng.randint(1, 3))
        ]
        params: dict[str, float] = {}
        if rng.random() < 0.2:  # a cage smaller than the map
            params["/state_safety/virtual_cage/x"] = round(rng.uniform(1.0, max(x1, -x0)), 2)
            params["/state_safety/virtual_cage/y"] = round(rng.uniform(1.0, max(y1, -y0)), 2)
            params["/state_safety/virtual_cage/z"] = round(rng.uniform(2.0, 10.0), 2)
        config = MissionConfig(
            box.name,
            goals,
            safe_distance=rng.randint(0, 3),
            planner=rng.choice(planners),
            timeout_s=GOAL_TIMEOUT_S,
            params=params,
        )
        yield Mission(index, config, box.random)


def outcome(reached: bool, reason: str) -> str:
    """reached, refused, unreachable or timed out, from a goal's report."""
    if reached:
        return "reached"
    if reason.startswith("not reached within"):
        return "timed out"
    if "refused by state_safety" in reason or "off the map" in reason or "not usable" in reason:
        return "refused"
    return "unreachable"


def fly(mission: Mission) -> tuple[Mission, MissionReport]:
    """Fly one mission (in a pool's worker)."""
    return mission, run_mission(mission.config)


def _quiet() -> None:
    # A sweep's refused and unreachable goals are expected: their log lines would be noise.
    logging.disable(logging.ERROR)


def add(tally: Tally, mission: Mission, report: MissionReport) -> None:
    """Count one mission's report."""
    tally.missions += 1
    tally.random_map_missions += mission.random_map
    tally.goals += len(report.goals)
    tally.sim_time_s += report.sim_time_s
    for goal in report.goals:
        tally.outcomes[outcome(goal.reached, goal.reason)] += 1
    tally.collisions += report.collisions
    tally.cage_violations += report.cage_violations
    for goal in report.goals:
        if goal.min_clearance_m < tally.closest_m:
            tally.closest_m, tally.closest_mission = goal.min_clearance_m, mission.index
        tally.near_legs += goal.min_clearance_m < MIN_CLEARANCE
    tracking = tracking_error(report)
    if tracking > tally.tracking_m:
        tally.tracking_m, tally.tracking_mission = tracking, mission.index
    if report.collisions or report.cage_violations:
        c = mission.config
        tally.bad.append(
            f"mission {mission.index}: {report.collisions} collisions, "
            f"{report.cage_violations} cage violations: map {c.map_file}, goals {list(c.goals)},"
            f" safe distance {c.safe_distance}, planner {c.planner}, params {dict(c.params)}"
        )


def describe(mission: Mission, report: MissionReport) -> str:
    """One mission's goals, outcomes, paths and closest approach, as lines of text."""
    c = mission.config
    lines = [
        f"mission {mission.index}: map {c.map_file}, safe distance {c.safe_distance}, "
        f"planner {c.planner}, params {dict(c.params)}"
    ]
    for goal in report.goals:
        path = ", ".join(f"({x:.2f}, {y:.2f})" for x, y in goal.path)
        lines += [
            f"  goal {goal.goal}: {outcome(goal.reached, goal.reason)}"
            f"{': ' + goal.reason if goal.reason else ''}",
            f"    closest approach {goal.min_clearance_m:.3f} m, flown {goal.flown_m:.1f} m,"
            f" {goal.plans} plan(s); path {path}",
        ]
    lines.append(f"  largest tracking error {tracking_error(report):.3f} m")
    lines += [
        f"  collision at t={t:.2f} s ({x:.2f}, {y:.2f}, {z:.2f})"
        for t, x, y, z in report.collision_points
    ]
    return "\n".join(lines)


def sweep(
    count: int,
    seed: int,
    workers: int,
    random_maps: int,
    minutes: float | None,
    only: frozenset[int] | None = None,
    verbose: bool = False,
    progress: int = 0,
) -> tuple[Tally, float]:
    """Fly the sweep (or only the missions whose indices are in ``only``); the tally and the
    wall-clock seconds it took. ``verbose``: print each mission's :func:`describe`;
    ``progress``: every that many missions, print the running figures (on stderr, as a failing
    mission is, at once: a run stopped early still tells what it flew)."""
    began = time.perf_counter()
    tally = Tally()
    with tempfile.TemporaryDirectory(prefix="dronenav-sweep-") as tmp:
        rng = random.Random(seed)
        boxes = [map_box(name, False) for name in packaged_maps()]
        boxes += [
            map_box(str(write_random_map(Path(tmp), i, rng)), True) for i in range(random_maps)
        ]
        missions = draw_missions(count, seed, boxes)
        deadline = None if minutes is None else began + minutes * 60.0

        def until_deadline() -> Iterator[Mission]:
            for mission in missions:
                if only is not None and mission.index not in only:
                    continue
                if deadline is not None and time.perf_counter() > deadline:
                    return
                yield mission

        def record(mission: Mission, report: MissionReport) -> None:
            bad = len(tally.bad)
            add(tally, mission, report)
            if verbose:
                print(describe(mission, report), flush=True)
            for line in tally.bad[bad:]:
                print(line, file=sys.stderr, flush=True)
            if progress and tally.missions % progress == 0:
                wall_s = time.perf_counter() - began
                print(
                    f"after {wall_s:.0f} s: " + summary(tally, wall_s, count, failures=False),
                    file=sys.stderr,
                    flush=True,
                )

        if workers == 1:
            _quiet()
            for mission in until_deadline():
                record(*fly(mission))
        else:
            context = multiprocessing.get_context("fork")
            with context.Pool(workers, initializer=_quiet) as pool:
                for flown in pool.imap_unordered(fly, until_deadline(), chunksize=4):
                    record(*flown)
    return tally, time.perf_counter() - began


def summary(tally: Tally, wall_s: float, asked: int, failures: bool = True) -> str:
    """The sweep's figures as lines of text (then the failing missions, with ``failures``)."""
    o = tally.outcomes
    lines = [
        f"missions: {tally.missions} of {asked} ({tally.random_map_missions} on random maps)",
        f"goals: {tally.goals}: reached {o['reached']}, refused {o['refused']}, "
        f"unreachable {o['unreachable']}, timed out {o['timed out']}",
        f"collisions: {tally.collisions}",
        f"cage violations: {tally.cage_violations}",
        f"closest approach: {tally.closest_m:.3f} m (mission {tally.closest_mission}; the drone's"
        f" radius {DRONE_RADIUS:g} m); {tally.near_legs} legs nearer than min_clearance"
        f" {MIN_CLEARANCE:g} m",
        f"largest tracking error: {tally.tracking_m:.3f} m (mission {tally.tracking_mission};"
        f" allowed for: {TURN_TRACKING_ERROR:g} m)",
        f"simulated time: {tally.sim_time_s:.0f} s",
        f"wall time: {wall_s:.1f} s ({tally.missions / max(wall_s, 1e-9):.1f} missions/s)",
    ]
    return "\n".join(lines + (tally.bad if failures else []))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--missions", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--random-maps", type=int, default=40)
    parser.add_argument("--minutes", type=float, default=None)
    parser.add_argument("--only", type=int, nargs="+", default=None, metavar="N")
    parser.add_argument("--verbose", action="store_true")
    parser.add_argument("--progress", type=int, default=0, metavar="N")
    args = parser.parse_args()
    if args.missions < 1 or args.workers < 1 or args.random_maps < 0:
        parser.error("--missions and --workers must be >= 1, --random-maps >= 0")
    only = None if args.only is None else frozenset(args.only)
    if only is not None and not all(0 <= n < args.missions for n in only):
        parser.error(f"--only takes mission indices from 0 to {args.missions - 1}")
    tally, wall_s = sweep(
        args.missions,
        args.seed,
        args.workers,
        args.random_maps,
        args.minutes,
        only,
        args.verbose,
        max(args.progress, 0),
    )
    asked = args.missions if only is None else len(only)
    print(summary(tally, wall_s, asked))
    return 1 if tally.collisions or tally.cage_violations else 0


if __name__ == "__main__":
    sys.exit(main())
