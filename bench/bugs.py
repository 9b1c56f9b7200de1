"""The Bug navigators against A* on the packaged maps: path length, time, collisions.

Run: python bench/bugs.py [--markdown]
Flies one goal per packaged map (behind an obstacle from the start at (0, 0)) with
``dronenav mission``'s ``run_mission``: once with the planner (A*, safe distance 1), once with
each Bug navigator (``--navigator bug0|bug1|bug2|tangent``, the range sensor's 72 beams of
10 m, no map). Prints, per flight, the outcome, the metres flown (3-D, the climb to 5 m
included), the simulated seconds, the collisions, the hit and leave points and the wall-clock
seconds.
"""

from __future__ import annotations

import argparse
import logging
import time
from dataclasses import dataclass

from dronenav.planning.bugs import BUG_ALGORITHMS
from dronenav.stack import MissionConfig, run_mission

#: One goal per packaged map, each behind an obstacle as seen from the start (0, 0), metres.
GOALS: dict[str, tuple[float, float, float]] = {
    "bug_trap": (0.0, 10.0, 5.0),
    "small0": (4.0, 2.0, 5.0),
    "gap": (0.0, 7.0, 5.0),
    "medium0": (8.0, 8.0, 5.0),
    "medium1": (-4.0, 6.0, 5.0),
    "medium2": (0.0, -8.0, 5.0),
    "large0": (20.0, 20.0, 5.0),
}

#: The navigators compared: the planner first.
NAVIGATORS = ("planner", *BUG_ALGORITHMS)


@dataclass(frozen=True)
class Flight:
    map_file: str
    navigator: str
    outcome: str
    flown_m: float
    sim_time_s: float
    collisions: int
    hits: int
    leaves: int
    wall_s: float


def fly(map_file: str, navigator: str) -> Flight:
    """One goal of :data:`GOALS` flown by ``navigator``."""
    began = time.perf_counter()
    report = run_mission(
        # the planner's flight is the lab's A* (a Bug navigator ignores the planner)
        MissionConfig(
            map_file, [GOALS[map_file]], navigator=navigator, planner="astar", timeout_s=600.0
        )
    )
    (goal,) = report.goals
    account = goal.navigator or {}
    outcome = "reached" if goal.reached else account.get("outcome") or "not reached"
    return Flight(
        map_file,
        navigator,
        outcome,
        goal.flown_m,
        goal.sim_time_s,
        report.collisions,
        len(account.get("hit_points", [])),
        len(account.get("leave_points", [])),
        time.perf_counter() - began,
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", nargs="*", default=list(GOALS))
    args = parser.parse_args()
    logging.basicConfig(level=logging.CRITICAL)
    print(
        "| map (goal) | navigator | outcome | flown m | sim s | collisions | hits/leaves | wall s |"
    )
    print("|---|---|---|---:|---:|---:|---|---:|")
    for map_file in args.maps:
        x, y, _ = GOALS[map_file]
        for navigator in NAVIGATORS:
            f = fly(map_file, navigator)
            name = "A* (planner)" if navigator == "planner" else navigator
            points = "" if navigator == "planner" else f"{f.hits}/{f.leaves}"
            print(
                f"| {map_file} ({x:g}, {y:g}) | {name} | {f.outcome} | {f.flown_m:.1f} | "
                f"{f.sim_time_s:.1f} | {f.collisions} | {points} | {f.wall_s:.1f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
