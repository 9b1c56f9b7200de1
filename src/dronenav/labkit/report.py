"""The outcome of ``dronenav lab test`` as a table (text) or as JSON."""

from __future__ import annotations

import json
from typing import Any

from dronenav.labkit.cases import Group
from dronenav.labkit.judge import grown_map
from dronenav.labkit.picture import LEGEND, draw_lab_map
from dronenav.labkit.runner import CaseResult, LabReport

#: Lines of a failing case's printed output shown under it.
OUTPUT_LINES = 15


def _time(seconds: float | None) -> str:
    if seconds is None:
        return "-"
    if seconds < 1:
        return f"{seconds * 1000:.1f} ms"
    return f"{seconds:.2f} s"


def picture(result: CaseResult) -> str:
    """The case's map with the expected and the returned path (empty for a map that cannot
    be drawn, such as the validation cases' bad maps)."""
    case = result.case
    if case.map_data.ndim != 2:
        return ""
    drone = case.drone if _is_cell(case.drone) else None
    goal = case.goal if _is_cell(case.goal) else None
    return draw_lab_map(
        case.map_data,
        grown_map(case),
        drone,
        goal,
        result.verdict.expected,
        result.run.cells,
        result.verdict.focus,
    )


def _is_cell(value: object) -> bool:
    return (
        isinstance(value, list)
        and len(value) == 2
        and all(isinstance(v, int) and not isinstance(v, bool) for v in value)
    )


class TableRows:
    """The table's lines, one case at a time (a group's heading before its first case), so
    that a command can print each row as its case finishes."""

    def __init__(self, names: list[str]) -> None:
        self.width = max((len(n) for n in names), default=4)
        self.group: Group | None = None

    def lines(self, result: CaseResult) -> list[str]:
        """The lines ``result`` adds to the table."""
        lines = []
        if result.case.group is not self.group:
            self.group = result.case.group
            lines += ["", f"{self.group.value}:"]
        mark = "pass" if result.verdict.passed else "FAIL"
        lines.append(
            f"  {mark}  {result.case.name:<{self.width}}  {_time(result.run.seconds):>9}  "
            f"{result.verdict.detail}"
        )
        return lines

    def not_run(self, report: LabReport) -> list[str]:
        """The lines of the cases ``report`` left out, after those that ran."""
        lines = []
        for case in report.not_run:
            if case.group is not self.group:
                self.group = case.group
                lines += ["", f"{self.group.value}:"]
            lines.append(f"  ----  {case.name:<{self.width}}  {'':>9}  not run ({report.stopped})")
        return lines


def report_head(spec: str) -> str:
    """The report's first line."""
    return f"dronenav lab test {spec}"


def report_text(report: LabReport) -> str:
    """The table of cases (result, name, time, detail) by group, then each failure with its
    map, paths, traceback and printed output, then the counts."""
    rows = TableRows([r.case.name for r in report.results] + [c.name for c in report.not_run])
    lines = [report_head(report.spec)]
    for result in report.results:
        lines += rows.lines(result)
    lines += rows.not_run(report)
    return "\n".join([*lines, report_tail(report)])


def report_tail(report: LabReport) -> str:
    """What follows the table: each failure with its map, paths, traceback and output, then
    the counts (or, for a planner that did not load, why)."""
    if report.load_error is not None:
        error = report.load_error
        lines = ["", f"could not load the planner: {error.line()}"]
        if error.traceback:
            lines += ["", error.traceback.rstrip()]
        lines += ["", "FAILED: the planner did not load, no case ran"]
        return "\n".join(lines)
    lines = []
    failures = [r for r in report.results if not r.verdict.passed]
    shown: dict[tuple[str, str, str], str] = {}  # an error already shown in full -> its case
    for result in failures:
        failure = result.run.error
        if failure is not None:
            key = (failure.type, failure.message, failure.where)
            if key in shown:
                lines += ["", f"--- {result.case.name}: the same {failure.type} as {shown[key]}"]
                continue
            shown[key] = result.case.name
        lines += ["", *_failure(result)]
    passed = len(report.results) - len(failures)
    if report.not_run:
        first = report.not_run[0].name
        lines += [
            "",
            f"stopped: {report.stopped}; {len(report.not_run)} case(s) did not run",
            "hint: a planner that hangs waits out --timeout in each case: fix the loop, then "
            f"try a few cases first, e.g. dronenav lab test {report.spec} -k {first} --timeout 2",
        ]
    lines.append("")
    summary = f"{passed} passed, {len(failures)} failed"
    if report.not_run:
        summary += f", {len(report.not_run)} not run"
    summary += f" of {len(report.results) + len(report.not_run)} cases"
    ok = not failures and not report.not_run
    lines.append(f"{'PASSED' if ok else 'FAILED'}: {summary} in {report.seconds:.1f} s")
    return "\n".join(lines)


def _failure(result: CaseResult) -> list[str]:
    case, run, verdict = result.case, result.run, result.verdict
    lines = [
        f"--- {case.name} ({case.group.value}): {case.about}",
        f"    plan(map_data, {case.drone!r}, {case.goal!r}) with safe_distance={case.safe_distance}"
        f", expecting {case.kind.value}",
        f"    {verdict.detail}",
    ]
    drawn = picture(result)
    if drawn and (verdict.expected is not None or run.cells is not None):
        lines += ["", drawn, LEGEND]
    if run.error is not None and run.error.traceback:
        lines += ["", run.error.traceback.rstrip()]
    if run.output.strip():
        tail = run.output.rstrip().splitlines()[-OUTPUT_LINES:]
        lines += ["", "what the planner printed (last lines):", *(f"  {t}" for t in tail)]
    return lines


def _case_json(result: CaseResult) -> dict[str, Any]:
    case, run, verdict = result.case, result.run, result.verdict
    error = run.error
    return {
        "name": case.name,
        "group": case.group.name.lower(),
        "about": case.about,
        "expects": case.kind.name.lower(),
        "safe_distance": case.safe_distance,
        "drone": case.drone,
        "goal": case.goal,
        "passed": verdict.passed,
        "detail": verdict.detail,
        "seconds": run.seconds,
        "peak_bytes": run.peak_bytes,
        "timed_out_s": run.timed_out_s,
        "expected": verdict.expected,
        "returned": run.cells,
        "error": None
        if error is None
        else {
            "type": error.type,
            "message": error.message,
            "where": error.where,
            "traceback": error.traceback,
        },
        "picture": picture(result) if not verdict.passed else None,
        "output": run.output,
    }


def report_json(report: LabReport) -> str:
    """The report as one JSON object: ``passed``, counts, ``load_error`` and ``cases``."""
    error = report.load_error
    document = {
        "planner": report.spec,
        "passed": report.passed,
        "cases_run": len(report.results),
        "cases_failed": report.failed_count,
        "seconds": report.seconds,
        "load_error": None
        if error is None
        else {
            "type": error.type,
            "message": error.message,
            "where": error.where,
            "traceback": error.traceback,
        },
        "cases": [_case_json(r) for r in report.results],
        "cases_not_run": [case.name for case in report.not_run],
        "stopped": report.stopped,
    }
    return json.dumps(document, indent=2)
