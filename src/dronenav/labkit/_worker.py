"""The process that runs a user's planner for ``dronenav lab test``: ``python -m
dronenav.labkit._worker SPEC``.

The planner is untrusted code: it may raise, print, loop for ever or end the process. It runs
here, apart from the judge, which can then abandon it at a time limit. The protocol is JSON,
one object a line: this process says ``{"ready": true}``, then ``{"loaded": ...}`` or
``{"load_error": ...}``; then for each request read from stdin (a case's inputs) it answers
with the call's outcome (see :func:`dronenav.labkit.judge.run_from_reply`), after a
``{"printed": TEXT}`` for each write the planner made during the call (kept by the judge when
this process dies before it answers). Requests and
replies use copies of the original stdin and stdout: the planner reads an empty stdin, and its
own output (``print``, or C code writing to file descriptor 1) goes to stderr, or into the
reply's ``output`` while a case runs.
"""

from __future__ import annotations

import contextlib
import inspect
import io
import json
import os
import sys
import threading
import time
import traceback
import tracemalloc
from collections.abc import Callable
from pathlib import Path
from types import TracebackType
from typing import Any, TextIO

import numpy as np

from dronenav.labkit.judge import path_shape
from dronenav.labkit.spec import LabSpecError, lab_spec, load_lab_class
from dronenav.planning.planners.spec import SpecKind
from dronenav.planning.sandbox import user_traceback

#: Characters of the planner's printed output kept for a case's report (the last ones).
OUTPUT_TAIL = 2000


class _Tail(io.TextIOBase):
    """A text stream keeping only its last OUTPUT_TAIL characters (bounded memory), each write
    also handed to ``passed_on`` (to the judge, which keeps it when this process dies)."""

    def __init__(self, passed_on: Callable[[str], None]) -> None:
        self.text = ""
        self._passed_on = passed_on

    def writable(self) -> bool:
        return True

    def write(self, s: str) -> int:
        self.text = (self.text + s)[-OUTPUT_TAIL:]
        if s:
            self._passed_on(s)
        return len(s)


def _where(exc: BaseException, planner_file: Path | None) -> str:
    """``file:line`` of the innermost frame in the planner's file (else the innermost frame
    outside this module), relative to the working folder when it lies under it."""
    if isinstance(exc, SyntaxError) and exc.filename:
        filename, line = exc.filename, exc.lineno
    else:
        frames = [f for f in traceback.extract_tb(exc.__traceback__) if f.filename != __file__]
        if planner_file is not None:
            frames = [f for f in frames if Path(f.filename).resolve() == planner_file] or frames
        if not frames:
            return ""
        filename, line = frames[-1].filename, frames[-1].lineno
    path = Path(filename)
    with contextlib.suppress(ValueError):
        path = path.resolve().relative_to(Path.cwd())
    return f"{path}:{line}"


def _first_own_frame(exc: BaseException, planner_file: Path | None) -> TracebackType | None:
    """The traceback from its first frame in the planner's file on (None if it has none)."""
    tb = exc.__traceback__
    while planner_file is not None and tb is not None:
        if Path(tb.tb_frame.f_code.co_filename).resolve() == planner_file:
            return tb
        tb = tb.tb_next
    return None


def _error(exc: BaseException, planner_file: Path | None) -> dict[str, Any]:
    if isinstance(exc, LabSpecError):  # dronenav's own word on the spec: its message is all
        summary, text = f"{type(exc).__name__}: {exc}", ""
    else:  # the planner's failure, told as a failing plan is told when flying it
        summary, text = user_traceback(exc)
        if isinstance(exc, SyntaxError):  # the frames are the importer's: file and line say it
            text = "".join(traceback.format_exception_only(type(exc), exc))
        elif (first := _first_own_frame(exc, planner_file)) is not None:
            text = "".join(traceback.format_exception(type(exc), exc, first))
    return {
        "type": type(exc).__name__,
        "message": str(exc),
        "summary": summary,
        "traceback": text,
        "where": "" if isinstance(exc, LabSpecError) else _where(exc, planner_file),
        "assertion": isinstance(exc, AssertionError),
    }


def _run_case(
    planner_class: type,
    request: dict[str, Any],
    planner_file: Path | None,
    say: Callable[[dict[str, Any]], None],
) -> dict:
    map_data = np.array(request["map"], dtype=np.float64)
    drone, goal = request["drone"], request["goal"]
    measure = bool(request.get("measure"))
    output = _Tail(lambda text: say({"printed": text}))
    reply: dict[str, Any] = {}
    with contextlib.redirect_stdout(output), contextlib.redirect_stderr(output):
        try:
            planner = planner_class(safe_distance=request["safe_distance"])
            if measure:
                tracemalloc.start()
            begin = time.perf_counter()
            try:
                value = planner.plan(map_data, drone, goal)
            finally:
                reply["seconds"] = time.perf_counter() - begin
                if measure:
                    reply["peak_bytes"] = tracemalloc.get_traced_memory()[1]
                    tracemalloc.stop()
            cells, problem = path_shape(value)
            reply.update(returned=True, cells=cells, shape_problem=problem)
        except KeyboardInterrupt:
            raise
        except BaseException as exc:  # the planner's own failure, SystemExit included
            reply["error"] = _error(exc, planner_file)
    reply["output"] = output.text
    return reply


def _end_with_parent(period_s: float = 0.5) -> None:
    """End this process as soon as the process that started it is gone, even while the
    planner's code spins (a pure-Python loop still lets this thread run)."""
    parent = os.getppid()

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(period_s)
        os._exit(1)

    threading.Thread(target=watch, name="end-with-parent", daemon=True).start()


def main(argv: list[str]) -> int:
    """Load the planner named by ``argv[0]`` and answer requests until stdin ends."""
    _end_with_parent()
    replies: TextIO = os.fdopen(os.dup(1), "w", encoding="utf-8")
    requests: TextIO = os.fdopen(os.dup(0), "r", encoding="utf-8")
    os.dup2(2, 1)  # from here on, anything written to stdout goes to stderr
    # and a planner that reads its input (input(), sys.stdin) reads nothing, not the requests
    with open(os.devnull, "rb") as nothing:
        os.dup2(nothing.fileno(), 0)

    saying = threading.Lock()  # the planner's own threads may print too

    def say(message: dict[str, Any]) -> None:
        with saying:
            replies.write(json.dumps(message) + "\n")
            replies.flush()

    say({"ready": True})
    planner_file: Path | None = None
    try:
        spec = lab_spec(argv[0])
        if spec.kind is SpecKind.FILE:
            planner_file = spec.path.resolve()
        planner_class = load_lab_class(spec)
        with contextlib.suppress(TypeError, OSError):
            planner_file = Path(inspect.getfile(planner_class)).resolve()
    except KeyboardInterrupt:
        raise
    except BaseException as exc:
        say({"load_error": _error(exc, planner_file)})
        return 0
    say({"loaded": {"class": planner_class.__qualname__}})
    for line in requests:
        say(_run_case(planner_class, json.loads(line), planner_file, say))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
