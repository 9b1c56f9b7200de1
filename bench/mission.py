"""Headless missions: simulated time, wall time and clearance of the lab's checkpoints.

Run: python bench/mission.py [--repeat 3] [--lab ../shared/reference/lab7-maps]
Flies each checkpoint mission ``--repeat`` times through ``run_mission`` (fly.launch on a
simulated clock) and prints, per mission, the simulated seconds, the best and median wall-clock
seconds, the real-time factor (simulated / wall), the smallest clearance in metres, and the
collision and cage-violation counts. The first run of a process also loads the compiled
planner kernels; it is included in the median, not in the best.
"""

from __future__ import annotations

import argparse
import logging
import statistics
from pathlib import Path

from dronenav.stack import MissionConfig, run_mission

Goals = list[tuple[float, float, float]]


def missions(lab: Path | None) -> list[tuple[str, MissionConfig]]:
    """The checkpoints: the project's maps, and the lab's when its folder is there."""
    small: Goals = [(-4.0, 0.0, 5.0), (-2.0, 2.0, 5.0), (4.0, -2.0, 5.0)]
    out = [
        ("medium0 (-2, -1, 5)", MissionConfig("medium0", [(-2.0, -1.0, 5.0)])),
        ("small0 three goals", MissionConfig("small0", small)),
        ("gap, safe distance 1", MissionConfig("gap", [(0.0, 7.0, 5.0)], safe_distance=1)),
        ("gap, safe distance 2", MissionConfig("gap", [(0.0, 7.0, 5.0)], safe_distance=2)),
        (
            "large0 corner to corner",
            MissionConfig("large0", [(-20.0, -20.0, 5.0), (20.0, 20.0, 5.0)], timeout_s=300.0),
        ),
    ]
    if lab is not None and lab.is_dir():
        out += [
            ("lab map_medium0", MissionConfig(str(lab / "map_medium0.yaml"), [(-2.0, -1.0, 5.0)])),
            ("lab map_small0", MissionConfig(str(lab / "map_small0.yaml"), small)),
            (
                "lab map_large0",
                MissionConfig(
                    str(lab / "map_large0.yaml"),
                    [(-20.0, 20.0, 5.0), (20.0, -20.0, 5.0)],
                    timeout_s=300.0,
                ),
            ),
        ]
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument(
        "--lab",
        type=Path,
        default=Path(__file__).resolve().parents[1].parent / "shared" / "reference" / "lab7-maps",
    )
    args = parser.parse_args()
    logging.disable(logging.WARNING)
    print(
        "| mission | sim s | wall s best / median | x real time | min clearance m | "
        "collisions | cage |"
    )
    print("|---|---|---|---|---|---|---|")
    for label, config in missions(args.lab):
        walls, report = [], None
        for _ in range(args.repeat):
            report = run_mission(config)
            walls.append(report.wall_time_s)
        assert report is not None
        clearance = min(g.min_clearance_m for g in report.goals)
        reached = "" if report.success else " (FAILED)"
        print(
            f"| {label}{reached} | {report.sim_time_s:.1f} | {min(walls):.3f} / "
            f"{statistics.median(walls):.3f} | {report.sim_time_s / min(walls):.0f} | "
            f"{clearance:.2f} | {report.collisions} | {report.cage_violations} |"
        )


if __name__ == "__main__":
    main()
