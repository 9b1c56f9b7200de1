"""service_timeout reaches the graph and the bridge from the stack's options and the commands."""

from __future__ import annotations

import pytest

from dronenav.cli import build_parser
from dronenav.cli.fly import options_from_args
from dronenav.cli.run import run_options
from dronenav.errors import DronenavError
from dronenav.stack import RunOptions, Stack, StackOptions, fly_plan


def test_the_stack_gives_its_service_timeout_to_the_graph_and_the_bridge() -> None:
    options = StackOptions(bridge_port=0, service_timeout=0.25)
    with Stack(fly_plan("small0", 1, "astar"), options).start() as stack:
        assert stack.graph.service_timeout == 0.25
        assert stack.bridge is not None
        assert stack.bridge.options.service_timeout == 0.25


@pytest.mark.parametrize("seconds", [0.0, -1.0, float("nan"), float("inf"), 1e9])
def test_a_service_timeout_out_of_range_is_refused_with_its_range(seconds: float) -> None:
    with pytest.raises(DronenavError, match=r"--service-timeout must lie in \[0\.1, 3600\] s"):
        StackOptions(service_timeout=seconds)
    with pytest.raises(DronenavError, match=r"--service-timeout must lie in \[0\.1, 3600\] s"):
        RunOptions(service_timeout=seconds)


def test_the_commands_take_service_timeout() -> None:
    parser = build_parser()
    fly = options_from_args(parser.parse_args(["fly", "--service-timeout", "2.5"]))
    assert fly.service_timeout == 2.5
    launch = run_options(parser.parse_args(["launch", "fly.launch", "--service-timeout", "7"]))
    assert launch.service_timeout == 7.0
    assert launch.stack_options().service_timeout == 7.0
    default = run_options(parser.parse_args(["launch", "fly.launch"]))
    assert default.stack_options().service_timeout == 5.0
