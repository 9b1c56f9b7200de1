"""Time grid_path against the peer planners with the shared peerbench harness, in one run.

Runs ``../shared/tools/peerbench/peerbench.py`` (next to the project) with our two peers, the
no-corner-cutting ``ours`` and the corner-cutting ``ours-cut``, beside its built-in ones, and
writes the markdown table and the raw JSON next to this script.

    python bench/peerbench_run.py                                # the full run (~6 min)
    python bench/peerbench_run.py --grids random1024 --budget 1  # quick
    python bench/peerbench_run.py --peers pyastar2d              # only that built-in peer

Any other option is passed on to peerbench.py unchanged.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
PEERBENCH = HERE.parents[0].parent / "shared" / "tools" / "peerbench" / "peerbench.py"
# grid_path, through the adapter that hands the harness each call's search counts.
PEER = HERE / "grid_path_peer.py"
PEERS = [
    "--peer",
    f"ours={PEER}:grid_path",
    "--peer",
    f"ours-cut={PEER}:grid_path+cut",
]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--harness", type=Path, default=PEERBENCH, help="path of peerbench.py")
    ap.add_argument("--out", type=Path, default=HERE / "peerbench", help="output file stem")
    args, rest = ap.parse_known_args(argv)
    if not args.harness.is_file():
        print(f"peerbench harness not found at {args.harness}", file=sys.stderr)
        return 2
    cmd = [
        sys.executable,
        str(args.harness),
        *PEERS,
        "--json",
        str(args.out.with_suffix(".json")),
        "--md",
        str(args.out.with_suffix(".md")),
        *rest,
    ]
    print(" ".join(cmd), file=sys.stderr, flush=True)
    return subprocess.call(cmd)


if __name__ == "__main__":
    sys.exit(main())
