"""Draw the pictures of the walkthrough's headless missions into docs/, with `dronenav mission`.

    python docs/make_mission_pictures.py [--out docs]

Runs each `dronenav mission ... --png` (and one `--gif`) that docs/lab-walkthrough.md shows and
writes mission_*.png and mission_small0.gif. No browser needed: the missions fly in simulated
time and the pictures are drawn with Pillow.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from dronenav.cli import main

#: (picture name, the command's words after `dronenav mission`), in the walkthrough's order.
MISSIONS = [
    ("mission_bug_trap", ["--map", "bug_trap", "--goal", "0", "10", "5"]),
    ("mission_medium0", ["--map", "medium0", "--goal", "-2", "-1", "5"]),
    (
        "mission_small0",
        ["--map", "small0", "--goal", "-4", "0", "5", "--goal", "-2", "2", "5"]
        + ["--goal", "4", "-2", "5"],
    ),
    ("mission_gap_sd1", ["--map", "gap", "--goal", "0", "7", "--safe-distance", "1"]),
    ("mission_gap_sd2", ["--map", "gap", "--goal", "0", "7", "--safe-distance", "2"]),
]
#: The one mission also animated.
ANIMATED = "mission_small0"


def make(out: Path) -> None:
    for name, words in MISSIONS:
        pictures = ["--png", str(out / f"{name}.png")]
        if name == ANIMATED:
            pictures += ["--gif", str(out / f"{name}.gif"), "--frames", "40"]
        status = main(["mission", *words, *pictures, "--force"])
        if status != 0:
            raise SystemExit(f"dronenav mission {' '.join(words)}: exit status {status}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent)
    make(parser.parse_args().out)
