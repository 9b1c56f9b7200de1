"""Solve every MovingAI scenario with grid_path and report correctness and time per map.

Each path is checked move by move (in bounds, free cells, king moves, no corner cutting) and its
octile length compared with the stored optimum, within the benchmark's tolerance
``max(1e-4, 6e-6 * stored)`` (the stored lengths are printed to 6 significant digits).

    python bench/movingai_run.py                       # all maps in ../shared/benchmarks/movingai
    python bench/movingai_run.py --maps arena,den312d  # some maps
    python bench/movingai_run.py --every 10 --md out.md
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

from dronenav.maps import Scenario, read_movingai_map, read_movingai_scenarios
from dronenav.planning.grid_path import grid_path, grid_search

DEFAULT_ROOT = Path(__file__).resolve().parents[1].parent / "shared" / "benchmarks" / "movingai"
SQRT2 = math.sqrt(2.0)


def path_problem(path: list[tuple[int, int]], blocked: np.ndarray, s: Scenario) -> str:
    """Empty when ``path`` is a legal no-corner-cutting move sequence for ``s``, else why not."""
    a = np.asarray(path, dtype=np.int64)
    if tuple(a[0]) != s.start or tuple(a[-1]) != s.goal:
        return "wrong endpoints"
    rows, cols = blocked.shape
    if (a < 0).any() or (a[:, 0] >= rows).any() or (a[:, 1] >= cols).any():
        return "leaves the map"
    if blocked[a[:, 0], a[:, 1]].any():
        return "enters a blocked cell"
    d = np.abs(np.diff(a, axis=0))
    if (d.max(axis=1) != 1).any():
        return "a step is not a king move"
    diag = np.flatnonzero(d.min(axis=1) == 1)
    p, q = a[diag], a[diag + 1]
    if (blocked[p[:, 0], q[:, 1]] | blocked[q[:, 0], p[:, 1]]).any():
        return "cuts a corner"
    return ""


def path_length(path: list[tuple[int, int]]) -> float:
    """Octile length in cells: 1 per straight step, sqrt(2) per diagonal step."""
    d = np.abs(np.diff(np.asarray(path, dtype=np.int64), axis=0))
    diagonal = int(np.count_nonzero(d.min(axis=1) == 1))
    return (len(d) - diagonal) + SQRT2 * diagonal


def tolerance(stored: float) -> float:
    """The benchmark's length tolerance (cells) for a stored optimum."""
    return max(1e-4, 6e-6 * stored)


def run_map(blocked: np.ndarray, scens: list[Scenario]) -> dict[str, float]:
    """Solves ``scens``; returns counts, the largest length error, and time per query (ms)."""
    times, expanded, worst, failures = [], 0, 0.0, []
    for s in scens:
        t0 = time.perf_counter()
        found = grid_search(blocked, s.start, s.goal)
        times.append(time.perf_counter() - t0)
        expanded += found.expanded
        path = found.path
        if path is None:
            failures.append(f"{s}: no path")
            continue
        problem = path_problem(path, blocked, s)
        err = abs(path_length(path) - s.optimal)
        worst = max(worst, err)
        if problem or err > tolerance(s.optimal):
            failures.append(f"{s}: {problem or f'length off by {err:.3g}'}")
    for f in failures[:5]:
        print("  FAIL", f, file=sys.stderr)
    t = np.array(times) * 1e3
    return {
        "n": len(scens),
        "failures": len(failures),
        "max_err": worst,
        "total_ms": float(t.sum()),
        "mean_ms": float(t.mean()),
        "median_ms": float(np.median(t)),
        "max_ms": float(t.max()),
        "mean_expanded": expanded / len(scens),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", type=Path, default=DEFAULT_ROOT, help="the movingai folder")
    ap.add_argument("--maps", help="comma-separated map names (default: all)")
    ap.add_argument("--every", type=int, default=1, help="use every N-th scenario")
    ap.add_argument("--md", type=Path, help="also write the table (markdown) here")
    args = ap.parse_args(argv)
    names = (
        args.maps.split(",")
        if args.maps
        else sorted(p.name[: -len(".map")] for p in (args.root / "maps").glob("*.map"))
    )
    grid_path(np.zeros((2, 2), bool), (0, 0), (1, 1))  # load the compiled kernel first
    lines = [
        "| map | size (W x H) | scenarios | failures | max length error | total s "
        "| mean ms | median ms | max ms | mean expanded |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    bad = 0
    for name in names:
        blocked = read_movingai_map(args.root / "maps" / f"{name}.map")
        scens = read_movingai_scenarios(args.root / "scen" / f"{name}.map.scen")[:: args.every]
        r = run_map(blocked, scens)
        bad += int(r["failures"])
        h, w = blocked.shape
        lines.append(
            f"| {name} | {w} x {h} | {r['n']} | {r['failures']} | {r['max_err']:.2g} "
            f"| {r['total_ms'] / 1e3:.2f} | {r['mean_ms']:.3f} | {r['median_ms']:.3f} "
            f"| {r['max_ms']:.2f} | {r['mean_expanded']:.0f} |"
        )
        print(lines[-1], flush=True)
    if args.md:
        args.md.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
