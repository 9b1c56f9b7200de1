"""A planner that is the user's code, run in a process of its own: :class:`PlannerWorker`.

Why a process and not a thread: a thread cannot be stopped. A plan stuck in a pure-Python loop
would keep its thread running, and taking the GIL from the stack's own threads, until the
program ends; a crash in an extension, ``os._exit`` or a memory blow-up would take the whole
stack down. A worker process is killed when its plan is abandoned (and started again for the
next one), and whatever it does, the caller only ever waits as long as it chooses to
(:meth:`PlannerWorker.collect` with a timeout of 0 never blocks).

The worker loads the planner once, and again when the file that defines its class has changed
since (its modification time or size): editing the file takes effect on the next plan, and the
answer says so (:attr:`WorkerAnswer.reloaded`).

Only bytes cross the pipe: JSON headers and raw numpy buffers. The caller never unpickles
anything the user's code made, and checks the path it gets back itself
(:mod:`~dronenav.planning.path_check`), so a planner that misbehaves cannot make the caller fly
a path that is not one.
"""

from __future__ import annotations

import inspect
import json
import os
import signal
import subprocess
import sys
import threading
import time
import traceback
import zlib
from collections.abc import Mapping
from dataclasses import dataclass
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any

import numpy as np

from dronenav.planning.api import plan_result
from dronenav.planning.errors import InvalidPathError, PlanningError
from dronenav.planning.lab_shape import (
    LabShapePlanner,
    cells_from_lab,
    check_lab_path,
    lab_path_array,
    lab_position,
    run_lab_planner,
)
from dronenav.planning.path_check import as_path_array, check_path
from dronenav.planning.planners.base import Planner, SearchProblem
from dronenav.planning.planners.registry import planner_class
from dronenav.planning.planners.spec import SpecKind, parse_planner_spec
from dronenav.planning.result import PlanResult, SearchOutcome

#: Frames from these folders are dronenav's or Python's own, not the user's: left out of the
#: traceback a failing planner is reported with.
_INTERNAL = (str(Path(__file__).resolve().parents[1]), str(Path(inspect.__file__).parent))


class PlannerFailure(PlanningError):
    """The user's planner raised (or could not be loaded). ``str()`` is one line ending with
    the user's file and line; :attr:`traceback` is their traceback (their frames only)."""

    def __init__(self, message: str, traceback_text: str = "") -> None:
        super().__init__(message)
        self.traceback = traceback_text


class PlannerTimeout(PlanningError):
    """A plan took longer than it was given and was abandoned."""


@dataclass(frozen=True)
class WorkerAnswer:
    """What came back for one job.

    Attributes:
        job: the number :meth:`PlannerWorker.submit` returned.
        result: the checked plan, or None when ``error`` says why there is none.
        error: :class:`PlannerFailure`, :class:`~dronenav.planning.errors.InvalidPathError`
            or :class:`~dronenav.planning.errors.NoPathError` (carrying a result with no cells).
        reloaded: the file's name when the planner was loaded afresh for this job.
        seconds: wall time the worker spent on the job (loading included).
    """

    job: int
    result: PlanResult | None
    error: PlanningError | None
    reloaded: str | None = None
    seconds: float = 0.0


def user_traceback(exc: BaseException) -> tuple[str, str]:
    """``(one line, traceback)`` of ``exc`` with dronenav's and Python's own frames left out:
    the line is ``ZeroDivisionError: division by zero (my_astar.py, line 12, in plan)``."""
    report = traceback.TracebackException.from_exception(exc)
    mine = [f for f in report.stack if not f.filename.startswith(_INTERNAL)]
    report.stack = traceback.StackSummary.from_list(mine)
    text = "".join(report.format()).rstrip()
    where = ""
    if isinstance(exc, SyntaxError) and exc.filename:
        where = f" ({Path(exc.filename).name}, line {exc.lineno})"
    elif mine:
        last = mine[-1]
        where = f" ({Path(last.filename).name}, line {last.lineno}, in {last.name})"
    message = str(exc) if not isinstance(exc, SyntaxError) else (exc.msg or str(exc))
    return f"{type(exc).__name__}: {message}{where}", text


# --- the worker process ---------------------------------------------------------------------


def _source_stamp(path: Path | None) -> tuple[int, int] | None:
    if path is None:
        return None
    try:
        info = path.stat()
    except OSError:
        return None
    return info.st_mtime_ns, info.st_size


def _source_file(spec: str, cls: type[Planner]) -> Path | None:
    """The file whose edits reload the planner: the spec's file, else the class's source."""
    parsed = parse_planner_spec(spec)
    if parsed.kind is SpecKind.FILE:
        return parsed.path
    origin = getattr(cls, "lab_class", None) or cls.__dict__.get("planner_origin") or cls
    try:
        source = inspect.getsourcefile(origin)
    except TypeError:
        return None
    return Path(source) if source else None


class _Loaded:
    """The worker's planner class, loaded again whenever its file changes."""

    def __init__(self, spec: str) -> None:
        self.spec = spec
        self.cls: type[Planner] | None = None
        self.path: Path | None = None
        self.stamp: tuple[int, int] | None = None

    def current(self) -> tuple[type[Planner], str | None]:
        """The class to plan with, and the file's name when it was (re)loaded just now."""
        if self.cls is not None and _source_stamp(self.path) == self.stamp:
            return self.cls, None
        again = self.cls is not None or self.path is not None
        parsed = parse_planner_spec(self.spec)
        path = self.path or (parsed.path if parsed.kind is SpecKind.FILE else None)
        stamp = _source_stamp(path)  # read before loading: an edit while loading reloads again
        cls = planner_class(self.spec, reload=again)
        self.path = path or _source_file(self.spec, cls)
        self.stamp = stamp if path is not None else _source_stamp(self.path)
        self.cls = cls
        return cls, (self.path.name if again and self.path is not None else None)


def _outcome_cells(
    cls: type[Planner], parameters: Mapping[str, Any], problem: SearchProblem
) -> tuple[np.ndarray | None, bool, int]:
    """Run the planner; ``(cells or None, lab, expanded)``: ``[x, y]`` rows for a lab-shape
    class (checked by the caller in the lab's terms), ``(i, j)`` rows otherwise."""
    if issubclass(cls, LabShapePlanner):
        if problem.start == problem.goal:
            return np.array([lab_position(problem.start)], dtype=np.int64), True, 0
        return lab_path_array(run_lab_planner(cls.lab_class, parameters, problem)), True, 0
    planner = cls()
    planner.configure(**parameters)
    outcome = planner.create_plan(problem)
    if not isinstance(outcome, SearchOutcome):
        raise InvalidPathError(
            f"create_plan returned {type(outcome).__name__}, not a SearchOutcome"
        )
    cells = as_path_array(outcome.cells) if len(outcome.cells) else None
    return cells, False, int(outcome.expanded)


def _serve(jobs: Connection, answers: Connection, spec: str) -> None:
    """The worker's loop: load the planner, then answer plan jobs until told to stop (or
    until either pipe closes: the caller has gone, and no one is left to tell)."""
    loaded = _Loaded(spec)
    # Load now, so that the first job does not wait for it, and say how it went (job 0).
    report: dict[str, Any] = {"job": 0, "ok": True}
    try:
        cls, _ = loaded.current()
        report["shape"] = (
            "the lab's shape" if issubclass(cls, LabShapePlanner) else "a dronenav Planner"
        )
    except BaseException as exc:  # reported now, and with each job, which loads it again
        loaded = _Loaded(spec)
        line, text = user_traceback(exc)
        report.update(ok=False, error=line, traceback=text)
    if not _reply(answers, json.dumps(report).encode()):
        return
    classes: np.ndarray | None = None
    occupancy: np.ndarray | None = None
    while True:
        try:
            header = json.loads(jobs.recv_bytes())
        except (EOFError, OSError):
            return
        if header.get("op") != "plan":
            return
        shape = tuple(header["shape"])
        if header["send_map"]:
            classes = np.frombuffer(jobs.recv_bytes(), dtype=np.uint8).reshape(shape).copy()
            occupancy = None
            if header["has_occupancy"]:
                raw = jobs.recv_bytes()
                occupancy = np.frombuffer(raw, dtype=np.int16).reshape(shape).copy()
        assert classes is not None
        problem = SearchProblem(
            classes=classes,
            start=(int(header["start"][0]), int(header["start"][1])),
            goal=(int(header["goal"][0]), int(header["goal"][1])),
            corner_cutting=bool(header["corner_cutting"]),
            start_in_zone=bool(header["start_in_zone"]),
            goal_in_zone=bool(header["goal_in_zone"]),
            safe_distance=int(header["safe_distance"]),
            occupancy=None if occupancy is None else occupancy.copy(),
        )
        began = time.perf_counter()
        reply: dict[str, Any] = {"job": header["job"], "reloaded": None}
        payload = b""
        try:
            cls, reloaded = loaded.current()
            reply["reloaded"] = reloaded
            cells, lab, expanded = _outcome_cells(cls, header["parameters"], problem)
            reply.update(ok=True, lab=lab, expanded=expanded, found=cells is not None)
            if cells is not None:
                payload = np.ascontiguousarray(cells, dtype=np.int64).tobytes()
                reply["count"] = len(cells)
        except InvalidPathError as exc:
            reply.update(ok=False, kind="invalid", error=str(exc), traceback="")
        except BaseException as exc:  # the user's code: whatever it raises is reported
            line, text = user_traceback(exc)
            reply.update(ok=False, kind="raised", error=line, traceback=text)
        reply["seconds"] = time.perf_counter() - began
        if not _reply(answers, json.dumps(reply).encode(), payload):
            return


def _reply(answers: Connection, *chunks: bytes) -> bool:
    """Send ``chunks`` (the empty ones left out) to the caller; False when its end of the
    pipe is closed."""
    try:
        for chunk in chunks:
            if chunk:
                answers.send_bytes(chunk)
    except OSError:  # BrokenPipeError and its kin: the caller closed its end, or went away
        return False
    return True


def main(argv: list[str]) -> int:
    """``python -m dronenav.planning.sandbox JOBS_FD ANSWERS_FD SPEC``: the worker process.

    What the user's code prints goes to stderr: the pipes carry nothing else than the protocol.
    The caller alone ends the worker (a stop, a kill, its pipes closed, or its own exit): a
    Ctrl-C in the terminal reaches the whole process group, and the caller handles it.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    jobs = Connection(int(argv[0]), writable=False)
    answers = Connection(int(argv[1]), readable=False)
    sys.stdout = sys.stderr
    threading.Thread(target=_exit_with_parent, args=(os.getppid(),), daemon=True).start()
    _serve(jobs, answers, argv[2])
    return 0


def _exit_with_parent(parent: int, period_s: float = 0.5) -> None:
    """End this process once its parent has gone (it is then adopted: another parent id),
    even while the user's code spins in a loop that never reads the pipe again."""
    while os.getppid() == parent:
        time.sleep(period_s)
    os._exit(1)


# --- the caller's side ----------------------------------------------------------------------


class PlannerWorker:
    """The planner ``spec`` (a file, module or entry point) in a process of its own.

    One job at a time: :meth:`submit` a :class:`SearchProblem`, then :meth:`collect` its
    answer (waiting at most ``timeout`` seconds); :meth:`abandon` kills a job that takes too
    long and starts a new process. A process starts at once (loading the planner) so that the
    next job does not wait for Python to start; a job's time counts from its submission, so a
    job sent to a process still starting waits for that too. A worker whose caller has gone
    ends itself, even in the middle of a plan.

    Args:
        spec: the planner, as :func:`~dronenav.planning.planners.spec.parse_planner_spec`
            takes it; a file's path is made absolute here.
        parameters: keyword arguments for the planner's ``configure`` (or a lab-shape class's
            constructor).
    """

    def __init__(self, spec: str, parameters: Mapping[str, Any] | None = None) -> None:
        parsed = parse_planner_spec(spec).absolute()
        self.spec = parsed.text
        self.label = parse_planner_spec(spec).label
        self.parameters = dict(parameters or {})
        self._process: subprocess.Popen[bytes] | None = None
        self._conn: Connection | None = None
        self._send: Connection | None = None
        self._sent_map: tuple[Any, ...] | None = None
        self._job = 0
        self._busy: tuple[int, SearchProblem, float] | None = None
        self._load_reports: list[dict[str, Any]] = []
        self._awaiting_load = False
        self.start()

    def start(self) -> None:
        """Start the worker process unless it runs.

        It is ``python -m dronenav.planning.sandbox``, a fresh interpreter (nothing of this
        process is inherited but ``sys.path``), talking over two pipes of its own.
        """
        if self._process is not None and self._process.poll() is None:
            return
        self._close_pipe()
        jobs_read, jobs_write = os.pipe()
        answers_read, answers_write = os.pipe()
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
        command = [sys.executable, "-m", "dronenav.planning.sandbox"]
        try:
            self._process = subprocess.Popen(
                [*command, str(jobs_read), str(answers_write), self.spec],
                pass_fds=(jobs_read, answers_write),
                stdin=subprocess.DEVNULL,
                env=env,
            )
        finally:
            os.close(jobs_read)
            os.close(answers_write)
        self._send = Connection(jobs_write, readable=False)
        self._conn = Connection(answers_read, writable=False)
        self._sent_map = None
        self._awaiting_load = True

    @property
    def busy(self) -> bool:
        """Whether a job was submitted and not yet collected or abandoned."""
        return self._busy is not None

    @property
    def busy_seconds(self) -> float:
        """Wall seconds since the current job was submitted (0 when idle)."""
        return 0.0 if self._busy is None else time.monotonic() - self._busy[2]

    def submit(self, problem: SearchProblem) -> int:
        """Send ``problem`` to the worker; returns the job's number. The map is sent only when
        it differs from the last one sent."""
        if self._busy is not None:
            raise RuntimeError("the planner worker is busy; collect or abandon its job first")
        self.start()
        assert self._send is not None
        occupancy = problem.occupancy
        occ16 = None if occupancy is None else np.ascontiguousarray(occupancy, dtype=np.int16)
        classes = np.ascontiguousarray(problem.classes, dtype=np.uint8)
        key = (
            classes.shape,
            zlib.crc32(classes.data),
            None if occ16 is None else zlib.crc32(occ16.data),
        )
        self._job += 1
        header = {
            "op": "plan",
            "job": self._job,
            "shape": list(classes.shape),
            "start": list(problem.start),
            "goal": list(problem.goal),
            "corner_cutting": problem.corner_cutting,
            "start_in_zone": problem.start_in_zone,
            "goal_in_zone": problem.goal_in_zone,
            "safe_distance": problem.safe_distance,
            "parameters": self.parameters,
            "send_map": key != self._sent_map,
            "has_occupancy": occ16 is not None,
        }
        try:
            self._send.send_bytes(json.dumps(header).encode())
            if header["send_map"]:
                self._send.send_bytes(classes.tobytes())
                if occ16 is not None:
                    self._send.send_bytes(occ16.tobytes())
        except (OSError, EOFError):
            pass  # the process died: collect() reports it
        else:
            self._sent_map = key
        self._busy = (self._job, problem, time.monotonic())
        return self._job

    def collect(self, timeout: float = 0.0) -> WorkerAnswer | None:
        """The current job's answer if it is there within ``timeout`` seconds, else None."""
        if self._busy is None or self._conn is None:
            return None
        job, problem, _ = self._busy
        deadline = time.monotonic() + max(timeout, 0.0)
        try:
            while True:
                if not self._conn.poll(max(deadline - time.monotonic(), 0.0)):
                    return None
                reply = json.loads(self._conn.recv_bytes())
                if reply.get("job") != 0:
                    break
                self._load_reports.append(reply)
                self._awaiting_load = False
            payload = self._conn.recv_bytes() if reply.get("ok") and reply.get("count") else b""
        except (EOFError, OSError, ValueError):
            return self._died(job)
        self._busy = None
        return self._answer(job, problem, reply, payload)

    def load_report(self) -> str | PlannerFailure | None:
        """How loading the planner went in a worker process that started since the last call:
        what it is (``"the lab's shape"``) or the :class:`PlannerFailure`; None when there is
        no news. Never waits."""
        # Only a process that has not said it yet is asked (a caller may ask at every tick).
        if self._awaiting_load and self._busy is None and self._conn is not None:
            try:
                while self._conn.poll(0):
                    self._load_reports.append(json.loads(self._conn.recv_bytes()))
                    self._awaiting_load = False
            except (EOFError, OSError, ValueError):
                self._awaiting_load = False  # a process that died says so on the next job
        if not self._load_reports:
            return None
        report = self._load_reports.pop(0)
        if report.get("ok"):
            return str(report.get("shape", ""))
        return PlannerFailure(f"{self.label} raised {report['error']}", report["traceback"])

    def _died(self, job: int) -> WorkerAnswer:
        code = None
        if self._process is not None:
            try:
                code = self._process.wait(1.0)
            except subprocess.TimeoutExpired:
                self._process.kill()
                code = self._process.wait()
        self._busy = None
        self._process = None
        self._close_pipe()
        reason = f"exit code {code}" if code is not None else "no exit code"
        error = PlannerFailure(f"{self.label}'s process ended while planning ({reason})")
        return WorkerAnswer(job, None, error)

    def _answer(
        self, job: int, problem: SearchProblem, reply: dict[str, Any], payload: bytes
    ) -> WorkerAnswer:
        reloaded, seconds = reply.get("reloaded"), float(reply.get("seconds", 0.0))
        if not reply.get("ok"):
            if reply.get("kind") == "invalid":
                error: PlanningError = InvalidPathError(f"{self.label}: {reply['error']}")
            else:
                error = PlannerFailure(f"{self.label} raised {reply['error']}", reply["traceback"])
            return WorkerAnswer(job, None, error, reloaded, seconds)
        try:
            outcome = self._outcome(problem, reply, payload)
            result = plan_result(problem, outcome, self.label, elapsed_s=seconds)
        except PlanningError as exc:
            return WorkerAnswer(job, None, exc, reloaded, seconds)
        return WorkerAnswer(job, result, None, reloaded, seconds)

    def _outcome(
        self, problem: SearchProblem, reply: dict[str, Any], payload: bytes
    ) -> SearchOutcome:
        expanded = int(reply.get("expanded", 0))
        if not reply.get("found"):
            return SearchOutcome(cells=np.empty((0, 2), dtype=np.int64), expanded=expanded)
        cells = np.frombuffer(payload, dtype=np.int64).reshape(-1, 2).copy()
        try:
            if reply.get("lab"):
                check_lab_path(
                    problem.classes, cells, lab_position(problem.start), lab_position(problem.goal)
                )
                cells = cells_from_lab(cells)
            else:
                check_path(problem.classes, cells, problem.start, problem.goal)
        except InvalidPathError as exc:
            raise InvalidPathError(f"{self.label} returned a path that is not one: {exc}") from None
        return SearchOutcome(cells=cells, expanded=expanded)

    def abandon(self) -> None:
        """Kill the worker with its job, and start a new one at once (loading the planner
        meanwhile, so that the next job does not wait for it)."""
        self._busy = None
        if self._process is not None:
            self._process.kill()
            self._process.wait()
        self._process = None
        self._close_pipe()
        self.start()

    def plan(self, problem: SearchProblem, timeout: float) -> WorkerAnswer:
        """Submit ``problem`` and wait for its answer at most ``timeout`` seconds; a job that
        takes longer is abandoned and answered with :class:`PlannerTimeout`."""
        self.submit(problem)
        return self.plan_answer(timeout)

    def plan_answer(self, timeout: float) -> WorkerAnswer:
        """The submitted job's answer, waiting for it at most ``timeout`` seconds from its
        submission; then it is abandoned (:meth:`give_up`)."""
        answer = self.collect(max(timeout - self.busy_seconds, 0.0))
        return answer if answer is not None else self.give_up(timeout)

    def give_up(self, timeout: float) -> WorkerAnswer:
        """Abandon the current job (:meth:`abandon`), answered with :class:`PlannerTimeout`."""
        job = self._busy[0] if self._busy is not None else self._job
        self.abandon()
        error = PlannerTimeout(
            f"{self.label} took longer than planner_timeout = {timeout:g} s; the plan was abandoned"
        )
        return WorkerAnswer(job, None, error)

    @property
    def pid(self) -> int | None:
        """The worker process's id, while it runs."""
        return None if self._process is None else self._process.pid

    def _close_pipe(self) -> None:
        for conn in (self._conn, self._send):
            if conn is not None:
                conn.close()
        self._conn = self._send = None

    def __enter__(self) -> PlannerWorker:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Stop the worker (politely when idle, else by killing it)."""
        if self._process is not None and self._busy is None and self._send is not None:
            try:
                self._send.send_bytes(json.dumps({"op": "stop"}).encode())
                self._process.wait(2.0)
            except (OSError, EOFError, subprocess.TimeoutExpired):
                pass
        if self._process is not None and self._process.poll() is None:
            self._process.kill()
            self._process.wait()
        self._process = None
        self._busy = None
        self._close_pipe()


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
