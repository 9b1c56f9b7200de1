"""Running the lab's cases against a user's planner class, each call with a time limit.

The class runs in a child process (:mod:`dronenav.labkit._worker`), one for the whole run as
long as it behaves: a call that outlives its time limit, or a process that ends mid-case, costs
that case only. The child is killed and a fresh one loads the class again for the next case.
"""

from __future__ import annotations

import contextlib
import json
import queue
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, replace
from typing import Any

from dronenav.labkit._worker import OUTPUT_TAIL
from dronenav.labkit.cases import LabCase
from dronenav.labkit.judge import PlannerError, Run, Verdict, judge, run_from_reply
from dronenav.labkit.spec import lab_spec

#: Seconds each case's ``plan`` call may take, unless told otherwise.
DEFAULT_TIMEOUT_S = 10.0
#: Seconds the long-path case may take, unless told otherwise.
DEFAULT_LONG_TIMEOUT_S = 60.0
#: Seconds a fresh child process may take to start Python and dronenav, before the user's
#: file is imported (that import has the per-case limit).
START_TIMEOUT_S = 60.0
#: Cases in a row the planner may time out in before the rest are not run: a planner that
#: hangs would otherwise cost every case its whole time limit.
TIMEOUTS_IN_A_ROW = 3


@dataclass(frozen=True)
class Limits:
    """Time limits of a run, in seconds (each > 0).

    Attributes:
        case_s: for each ``plan`` call, and for importing the planner's file.
        long_s: for the long-path case's call.
    """

    case_s: float = DEFAULT_TIMEOUT_S
    long_s: float = DEFAULT_LONG_TIMEOUT_S

    def __post_init__(self) -> None:
        for name, value in (("a case's", self.case_s), ("the long path's", self.long_s)):
            if not value > 0:
                raise ValueError(f"{name} time limit must be > 0 seconds, got {value!r}")

    def of(self, case: LabCase) -> float:
        """The limit of ``case``'s call."""
        return self.long_s if case.long else self.case_s


@dataclass(frozen=True)
class CaseResult:
    """One case, what the planner did with it, and the verdict."""

    case: LabCase
    run: Run
    verdict: Verdict


@dataclass(frozen=True)
class LabReport:
    """The outcome of ``dronenav lab test``.

    Attributes:
        spec: the planner as named (``my_astar.py:AStarPlanner``).
        results: one per case run, in order.
        load_error: why the planner could not be loaded (then no case ran), else None.
        seconds: wall time of the whole run, in seconds.
        not_run: the cases left out once the run stopped early, in order.
        stopped: why the run stopped early (``the planner timed out in 3 cases in a row``),
            else None.
    """

    spec: str
    results: list[CaseResult] = field(default_factory=list)
    load_error: PlannerError | None = None
    seconds: float = 0.0
    not_run: tuple[LabCase, ...] = ()
    stopped: str | None = None

    @property
    def passed(self) -> bool:
        """Whether the planner loaded, every case ran and passed."""
        ran_all = self.load_error is None and not self.not_run
        return ran_all and all(r.verdict.passed for r in self.results)

    @property
    def failed_count(self) -> int:
        return sum(1 for r in self.results if not r.verdict.passed)


_ENDED = object()  # the child's stdout closed


class _Child:
    """One child process running the planner, and the thread reading its replies."""

    def __init__(self, spec: str) -> None:
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "dronenav.labkit._worker", spec],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            encoding="utf-8",
        )
        self.replies: queue.Queue[object] = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        assert self.proc.stdout is not None
        with self.proc.stdout:
            for line in self.proc.stdout:
                try:
                    self.replies.put(json.loads(line))
                except ValueError:  # not the worker's words: treat the child as gone
                    self.proc.kill()
                    break
        self.replies.put(_ENDED)

    def next_reply(self, timeout_s: float) -> dict[str, Any] | str:
        """The next reply; else ``"timeout"`` when none came within ``timeout_s`` (the child
        is then killed) or ``"ended"`` when the child ended (see :meth:`ended`)."""
        try:
            reply = self.replies.get(timeout=timeout_s)
        except queue.Empty:
            self.kill()
            return "timeout"
        if reply is _ENDED:
            return "ended"
        assert isinstance(reply, dict)
        return reply

    def ended(self) -> str:
        """How the child ended: ``exit status 3`` or ``killed by signal 9``."""
        self.close()
        code = self.proc.wait()
        return f"killed by signal {-code}" if code < 0 else f"exit status {code}"

    def send(self, request: dict[str, Any]) -> bool:
        """Send one case; False if the child no longer reads."""
        assert self.proc.stdin is not None
        try:
            self.proc.stdin.write(json.dumps(request) + "\n")
            self.proc.stdin.flush()
        except (BrokenPipeError, OSError):
            return False
        return True

    def kill(self) -> None:
        self.proc.kill()
        self.close()

    def close(self) -> None:
        if self.proc.stdin is not None:
            # the child may be gone already: then there is nothing left to tell it
            with contextlib.suppress(BrokenPipeError, OSError):
                self.proc.stdin.close()
        try:
            self.proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


def _request(case: LabCase, measure: bool) -> dict[str, Any]:
    return {
        "map": case.map_data.tolist(),
        "drone": case.drone,
        "goal": case.goal,
        "safe_distance": case.safe_distance,
        "measure": measure,
    }


def _failure_word(run: Run) -> str:
    if run.timed_out_s is not None:
        return f"timed out after {run.timed_out_s:g} s"
    return f"ended the process ({run.ended})"


def _start(spec: str, limits: Limits) -> tuple[_Child | None, PlannerError | None]:
    """A child with the planner loaded, or the reason it could not load."""
    child = _Child(spec)
    ready = child.next_reply(START_TIMEOUT_S)
    if isinstance(ready, str):
        how = (
            f"did not start within {START_TIMEOUT_S:g} s"
            if ready == "timeout"
            else f"ended ({child.ended()})"
        )
        return None, PlannerError("StartError", f"the planner's process {how}", "", "", "", False)
    loaded = child.next_reply(limits.case_s)
    if isinstance(loaded, str):
        message = (
            f"importing the planner timed out after {limits.case_s:g} s"
            if loaded == "timeout"
            else f"the planner's process ended while importing it ({child.ended()})"
        )
        return None, PlannerError("LoadError", message, "", "", "", False)
    if "load_error" in loaded:
        child.close()
        return None, PlannerError(**loaded["load_error"])
    return child, None


def run_cases(
    spec: str,
    cases: Iterable[LabCase],
    limits: Limits | None = None,
    on_result: Callable[[CaseResult], None] | None = None,
) -> LabReport:
    """Run ``cases`` against the planner class of ``spec`` and judge each answer; each
    result is also handed to ``on_result`` as soon as it is known. Once the planner has timed
    out in :data:`TIMEOUTS_IN_A_ROW` cases in a row, the rest are not run (``not_run``).

    Raises:
        LabSpecError: ``spec`` names no file or module (:func:`~dronenav.labkit.spec.lab_spec`).
    """
    target = lab_spec(spec).text
    limits = limits or Limits()
    begin = time.perf_counter()
    results: list[CaseResult] = []
    child: _Child | None = None
    pending = iter(cases)
    timeouts = 0  # cases in a row the planner timed out in
    try:
        for case in pending:
            if child is None:
                child, load_error = _start(target, limits)
                if load_error is not None:
                    return LabReport(spec, results, load_error, time.perf_counter() - begin)
            assert child is not None
            run = _run_one(child, case, limits.of(case), measure=False)
            if run.timed_out_s is not None or run.ended:
                child = None  # killed or gone: the next case starts a fresh one
            elif case.measure and run.returned:
                # tracemalloc slows a pure-Python search several times over: the time is
                # that of a plain call, the peak memory that of a second, traced one.
                traced = _run_one(child, case, limits.of(case), measure=True)
                if traced.timed_out_s is not None or traced.ended:
                    child = None
                    why = _failure_word(traced)
                    run = replace(
                        run, memory_note=f"peak memory not measured: the traced call {why}"
                    )
                else:
                    run = replace(run, peak_bytes=traced.peak_bytes)
            result = CaseResult(case, run, judge(case, run))
            results.append(result)
            if on_result is not None:
                on_result(result)
            timeouts = timeouts + 1 if run.timed_out_s is not None else 0
            if timeouts == TIMEOUTS_IN_A_ROW:
                rest = tuple(pending)
                if rest:
                    why = f"the planner timed out in {TIMEOUTS_IN_A_ROW} cases in a row"
                    seconds = time.perf_counter() - begin
                    return LabReport(spec, results, None, seconds, rest, why)
    finally:
        if child is not None:
            child.close()
    return LabReport(spec, results, None, time.perf_counter() - begin)


def _run_one(child: _Child, case: LabCase, limit_s: float, measure: bool) -> Run:
    if not child.send(_request(case, measure)):
        return Run(ended=child.ended())
    deadline = time.monotonic() + limit_s
    printed = ""  # what the planner printed so far, kept for a call that never answers
    while True:
        reply = child.next_reply(max(0.0, deadline - time.monotonic()))
        if isinstance(reply, dict) and "printed" in reply:
            printed = (printed + str(reply["printed"]))[-OUTPUT_TAIL:]
            continue
        break
    if reply == "timeout":
        return Run(timed_out_s=limit_s, output=printed)
    if isinstance(reply, str):
        return Run(ended=child.ended(), output=printed)
    return run_from_reply(reply)
