"""The lab's assignment against a user's own planner: ``dronenav lab test`` and ``lab init``.

* :func:`lab_cases` builds the cases: the lab's four published ones, a cul-de-sac to back out
  of, a path of over 10 000 cells, the lab's input validation and seeded random maps.
* :func:`run_cases` runs them against a class in the lab's shape, named by its file
  (``my_astar.py:AStarPlanner``), in a child process with a time limit per call, and
  :func:`judge` decides each answer under the lab's rules.
* :func:`report_text` and :func:`report_json` present the outcome (:class:`TableRows`,
  :func:`report_head` and :func:`report_tail` the text in parts, to print it as it comes);
  :func:`lab_spec` reads the planner's name; :func:`write_starter`
  writes a starting point (a skeleton class and a unittest file).
"""

from dronenav.labkit.cases import (
    DEFAULT_RANDOM_CASES,
    Group,
    Kind,
    LabCase,
    lab_cases,
    select,
)
from dronenav.labkit.judge import LENGTH_TOLERANCE, PlannerError, Run, Verdict, judge
from dronenav.labkit.report import TableRows, report_head, report_json, report_tail, report_text
from dronenav.labkit.runner import (
    DEFAULT_LONG_TIMEOUT_S,
    DEFAULT_TIMEOUT_S,
    CaseResult,
    LabReport,
    Limits,
    run_cases,
)
from dronenav.labkit.spec import DEFAULT_CLASS, LabSpecError, lab_spec
from dronenav.labkit.starter import StarterExistsError, write_starter

__all__ = [
    "DEFAULT_CLASS",
    "DEFAULT_LONG_TIMEOUT_S",
    "DEFAULT_RANDOM_CASES",
    "DEFAULT_TIMEOUT_S",
    "LENGTH_TOLERANCE",
    "CaseResult",
    "Group",
    "Kind",
    "LabCase",
    "LabReport",
    "LabSpecError",
    "Limits",
    "PlannerError",
    "Run",
    "StarterExistsError",
    "TableRows",
    "Verdict",
    "judge",
    "lab_cases",
    "lab_spec",
    "report_head",
    "report_json",
    "report_tail",
    "report_text",
    "run_cases",
    "select",
    "write_starter",
]
