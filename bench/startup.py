"""How long the commands take to answer, each in fresh processes as a user starts them.

Run: python bench/startup.py [--runs 10] [--install] [--against CHECKOUT]
[--only help,map-info,mission,fly]

Prints, in seconds, the median (and min, max) of ``--runs`` fresh processes for the following,
with the median CPU time (user + system) of each process (on a busy machine the wall time
grows, the CPU time much less):

* ``dronenav --help`` and ``dronenav map info medium0``: start to exit;
* ``dronenav mission --map medium0 --goal -2 -1 5``, first after a fresh install (every cache
  a run leaves behind deleted first: numba's, when the planners still use it) and later ones;
* ``dronenav fly --no-browser``: start until its page answers over HTTP (the CPU time is the
  process's until then, read from ``/proc`` where there is one), then from a goal published on
  the rosbridge endpoint (what the page's click sends) until the planned ``/uav/path``
  arrives; first after a fresh install, and later ones.

With ``--install`` the commands are those of a fresh venv in a temporary folder, with this
checkout's wheel (``python -m build``) installed by pip, as a user gets them: compiled
bytecode, the C cores built at install time. Without it, those of this interpreter's
environment. With ``--against CHECKOUT`` (another checkout of the project, say one of main),
both checkouts' wheels are installed in fresh venvs and every figure is measured on both,
one process of each in turn, so that both see the same load; the lines of the other checkout
are marked ``[against]``. The children run with bytecode writing on (PYTHONDONTWRITEBYTECODE
unset), as on a user's machine. No port of the defaults (8080, 9090) is taken.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import platform
import resource
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MISSION = ["mission", "--map", "medium0", "--goal", "-2", "-1", "5"]
GOAL = {"x": -2.0, "y": -1.0, "z": 5.0}


def child_env() -> dict[str, str]:
    """The environment of the measured commands: this one, with bytecode caching on."""
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def children_cpu() -> float:
    """CPU seconds (user + system) of the children that ended so far."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def timed(command: list[str], cpu: list[float], before: Callable[[], None] | None = None) -> float:
    """Seconds from starting ``command`` to its exit (which must be 0); its CPU seconds are
    appended to ``cpu`` (the same work on a busy machine takes longer, not more CPU)."""
    if before is not None:
        before()
    used = children_cpu()
    began = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, env=child_env(), timeout=300)
    took = time.perf_counter() - began
    cpu.append(children_cpu() - used)
    if done.returncode != 0:
        sys.exit(f"{' '.join(command)} failed ({done.returncode}):\n{done.stderr}")
    return took


def package_dir(python: str) -> Path:
    """The installed ``dronenav`` package folder of ``python``'s environment."""
    out = subprocess.run(
        [python, "-c", "import dronenav, os; print(os.path.dirname(dronenav.__file__))"],
        capture_output=True,
        text=True,
        check=True,
        env=child_env(),
    )
    return Path(out.stdout.strip())


def forget_run_caches(package: Path) -> Callable[[], None]:
    """What makes the next run a first one after a fresh install: numba's on-disk caches of the
    package's kernels (files ``*.nbi``/``*.nbc`` in ``__pycache__``) deleted. pip compiles the
    bytecode at install time, so that stays."""

    def forget() -> None:
        for pattern in ("*.nbi", "*.nbc"):
            for path in package.rglob(pattern):
                path.unlink()
        cache = os.environ.get("NUMBA_CACHE_DIR")
        if cache:
            shutil.rmtree(cache, ignore_errors=True)

    return forget


def process_cpu(pid: int) -> float | None:
    """CPU seconds (user + system, every thread) a running process has used so far, from
    ``/proc/PID/stat``; None where there is no such file."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = stat.rsplit(")", 1)[1].split()  # after the command's name, which may hold spaces
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def wait_for_page(url: str, process: subprocess.Popen[str], deadline: float) -> None:
    while time.perf_counter() < deadline:
        if process.poll() is not None:
            sys.exit(f"dronenav fly exited ({process.returncode}) before its page answered")
        try:
            with urllib.request.urlopen(url, timeout=1) as reply:
                if reply.status == 200:
                    return
        except OSError:
            time.sleep(0.005)
    sys.exit(f"{url} did not answer in time")


def first_goal(bridge_port: int, deadline: float) -> float:
    """Seconds from publishing a goal on the rosbridge endpoint to the planned path's arrival,
    as the page does it (JSON operations over the WebSocket)."""
    import websockets.sync.client

    with websockets.sync.client.connect(
        f"ws://127.0.0.1:{bridge_port}", max_size=None, proxy=None, open_timeout=10
    ) as conn:
        conn.send(json.dumps({"op": "subscribe", "topic": "/uav/path", "type": "nav_msgs/Path"}))
        conn.send(
            json.dumps(
                {"op": "advertise", "topic": "/uav/input/goal", "type": "geometry_msgs/Vector3"}
            )
        )
        # a round trip, so that both operations are in place before the clock starts
        conn.send(json.dumps({"op": "call_service", "id": "ping", "service": "/rosapi/topics"}))
        while json.loads(conn.recv(timeout=10)).get("id") != "ping":
            pass
        began = time.perf_counter()
        conn.send(json.dumps({"op": "publish", "topic": "/uav/input/goal", "msg": GOAL}))
        while True:
            left = deadline - time.perf_counter()
            if left <= 0:
                sys.exit("no /uav/path came after the goal")
            msg = json.loads(conn.recv(timeout=left))
            if msg.get("topic") == "/uav/path" and msg.get("msg", {}).get("poses"):
                return time.perf_counter() - began


def fly_once(dronenav: str, before: Callable[[], None]) -> tuple[float, float | None, float]:
    """(start until the page answers, the CPU seconds until then or None, goal until its path)
    of one fresh ``dronenav fly``."""
    before()
    bridge, http = free_port(), free_port()
    command = [dronenav, "fly", "--no-browser", "--port", str(bridge), "--http-port", str(http)]
    began = time.perf_counter()
    process = subprocess.Popen(
        command,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        text=True,
        env=child_env(),
    )
    try:
        wait_for_page(f"http://127.0.0.1:{http}/", process, began + 60)
        page = time.perf_counter() - began
        cpu = process_cpu(process.pid)
        goal = first_goal(bridge, time.perf_counter() + 60)
    finally:
        process.terminate()
        try:
            process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
    return page, cpu, goal


def summary(
    name: str, values: list[float], target: float | None, cpu: list[float] | None = None
) -> str:
    med = statistics.median(values)
    mark = "" if target is None else (" ok" if med < target else " OVER") + f" (< {target:g} s)"
    used = f"  cpu {statistics.median(cpu):6.3f}" if cpu else ""
    return (
        f"{name:<58} median {med:6.3f} s  min {min(values):6.3f}  max {max(values):6.3f}"
        f"{used}{mark}"
    )


@dataclass(frozen=True)
class Install:
    """The commands measured: a ``bin`` folder, and how its lines are marked."""

    bin_dir: Path
    label: str = ""

    @property
    def dronenav(self) -> str:
        return str(self.bin_dir / "dronenav")

    @property
    def python(self) -> str:
        return str(self.bin_dir / "python")

    def name(self, figure: str) -> str:
        return f"{figure} [{self.label}]" if self.label else figure


@contextlib.contextmanager
def fresh_install(checkout: Path = ROOT) -> Iterator[Path]:
    """The ``bin`` folder of a fresh venv with ``checkout``'s wheel installed."""
    with tempfile.TemporaryDirectory(prefix="dronenav-startup-") as tmp:
        dist = Path(tmp) / "dist"
        subprocess.run(
            # the wheel from the sdist, as pip builds it: no build/ folder of the checkout
            [sys.executable, "-m", "build", "-o", str(dist), str(checkout)],
            check=True,
            capture_output=True,
        )
        venv = Path(tmp) / "venv"
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        wheel = next(dist.glob("*.whl"))
        subprocess.run(
            [str(venv / "bin" / "python"), "-m", "pip", "install", "-q", str(wheel)],
            check=True,
            capture_output=True,
        )
        yield venv / "bin"


def timed_in_turn(
    installs: list[Install], runs: int, words: list[str], first: bool = False
) -> list[tuple[list[float], list[float]]]:
    """(seconds, CPU seconds) of ``runs`` processes ``dronenav WORDS`` of each install, one of
    each in turn; with ``first``, each a first run after the install."""
    forgets = [forget_run_caches(package_dir(i.python)) if first else None for i in installs]
    results: list[tuple[list[float], list[float]]] = [([], []) for _ in installs]
    for _ in range(runs):
        for install, forget, (times, cpu) in zip(installs, forgets, results, strict=True):
            times.append(timed([install.dronenav, *words], cpu, before=forget))
    return results


def flown_in_turn(
    installs: list[Install], runs: int, first: bool
) -> list[list[tuple[float, float | None, float]]]:
    """:func:`fly_once` ``runs`` times for each install, one of each in turn."""
    forgets = [forget_run_caches(package_dir(i.python)) if first else None for i in installs]
    results: list[list[tuple[float, float | None, float]]] = [[] for _ in installs]
    for _ in range(runs):
        for install, forget, found in zip(installs, forgets, results, strict=True):
            found.append(fly_once(install.dronenav, forget or (lambda: None)))
    return results


def measure(installs: list[Install], runs: int, only: set[str]) -> Iterator[str]:
    """The figures' lines, each as soon as it is measured (on every install, in turn)."""
    figures = [
        ("help", "dronenav --help", ["--help"], False, 0.1),
        ("map-info", "dronenav map info medium0", ["map", "info", "medium0"], False, 0.3),
        ("mission", "mission, first after install", MISSION, True, 1.5),
        ("mission", "mission, later runs", MISSION, False, 0.6),
    ]
    for key, figure, words, first, target in figures:
        if key in only:
            results = timed_in_turn(installs, runs, words, first)
            for install, (times, cpu) in zip(installs, results, strict=True):
                yield summary(install.name(figure), times, target, cpu)
    if "fly" in only:
        for when, first in (("first after install", True), ("later", False)):
            flights = flown_in_turn(installs, runs, first)
            for install, found in zip(installs, flights, strict=True):
                pages = [page for page, _, _ in found]
                used = [cpu for _, cpu, _ in found if cpu is not None]
                goals = [goal for _, _, goal in found]
                yield summary(install.name(f"fly {when}: until the page answers"), pages, 1.5, used)
                yield summary(install.name(f"fly {when}: goal until its path"), goals, 0.2)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=10, help="fresh processes per figure")
    parser.add_argument(
        "--install", action="store_true", help="measure a fresh venv with this checkout's wheel"
    )
    parser.add_argument(
        "--against",
        type=Path,
        metavar="CHECKOUT",
        help="another checkout (of main, say), installed fresh and measured in turn with this "
        "one's fresh install (implies --install)",
    )
    parser.add_argument(
        "--only",
        default="help,map-info,mission,fly",
        help="comma-separated figures: help, map-info, mission, fly",
    )
    args = parser.parse_args()
    only = set(args.only.split(","))
    print(
        f"{platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}, "
        f"load average {' '.join(f'{v:.1f}' for v in os.getloadavg())}, {args.runs} runs each"
    )
    with contextlib.ExitStack() as stack:
        if args.against is not None:
            installs = [
                Install(stack.enter_context(fresh_install()), "this"),
                Install(stack.enter_context(fresh_install(args.against.resolve())), "against"),
            ]
            print(
                f"commands of fresh venvs with the wheels of this checkout [this] and of "
                f"{args.against} [against], one process of each in turn",
                flush=True,
            )
        elif args.install:
            installs = [Install(stack.enter_context(fresh_install()))]
            print("commands of a fresh venv with this checkout's wheel", flush=True)
        else:
            installs = [Install(Path(sys.executable).parent)]
            print(f"commands of {installs[0].bin_dir}", flush=True)
        for line in measure(installs, args.runs, only):
            print(line, flush=True)


if __name__ == "__main__":
    main()
