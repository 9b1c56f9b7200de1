"""The transport registry: names, typed options, and transports other distributions declare."""

from __future__ import annotations

import logging
import textwrap
from dataclasses import dataclass
from pathlib import Path

import pytest

from dronenav.graph import (
    ENTRY_POINT_GROUP,
    ClockMode,
    LocalGraph,
    TransportError,
    TransportFactory,
    TransportOptionError,
    TransportRegistry,
    UnknownTransportError,
    get_transport_factory,
    open_transport,
    transport_names,
)


def test_local_is_registered_and_opens_a_local_graph() -> None:
    assert "local" in transport_names()
    with open_transport("local") as graph:
        assert isinstance(graph, LocalGraph)
        assert graph.clock.mode is ClockMode.SIM
        assert graph.now() == 0.0
    with open_transport("local", clock="wall", speed=4, start_time=100.0) as graph:
        assert isinstance(graph, LocalGraph)
        assert (graph.clock.mode, graph.clock.speed) == (ClockMode.WALL, 4.0)
        assert 100.0 <= graph.now() < 200.0
    assert get_transport_factory("local").option_names() == [
        "clock",
        "service_timeout",
        "speed",
        "start_time",
    ]


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (
            {"clock": "moon"},
            r"transport local: parameter clock must be one of sim, wall, got 'moon'",
        ),
        ({"speed": "fast"}, r"transport local: parameter speed must be a finite number"),
        ({"speed": 0}, r"transport local: speed must be a positive finite factor, got 0"),
        (
            {"clok": "sim"},
            r"transport local has no option clok; options: clock, service_timeout, speed, start_time",
        ),
    ],
)
def test_bad_options_name_transport_option_and_value(
    options: dict[str, object], message: str
) -> None:
    with pytest.raises(TransportOptionError, match=message):
        open_transport("local", **options)


def test_unknown_transport_lists_the_registered_ones() -> None:
    with pytest.raises(
        UnknownTransportError, match=r"unknown transport 'carrier_pigeon'.*local"
    ) as info:
        open_transport("carrier_pigeon")
    # an install older than the checkout lacks the entry points declared since: say so
    assert "dronenav.transports entry points" in str(info.value)
    assert "pip install again" in str(info.value)


@dataclass(frozen=True)
class _EchoOptions:
    label: str = "echo"


def _open_echo(options: _EchoOptions) -> LocalGraph:
    graph = LocalGraph()
    graph.set_param("/label", options.label)
    return graph


ECHO = TransportFactory(options=_EchoOptions, open=_open_echo, summary="a graph with a label")


def test_a_registry_takes_factories_and_refuses_clashes() -> None:
    registry = TransportRegistry()
    registry.register("echo", ECHO)
    assert registry.names() == ["echo"]
    assert registry.open("echo", label="hi").get_param("/label") == "hi"
    with pytest.raises(TransportError, match="echo is already registered"):
        registry.register("echo", ECHO)
    with pytest.raises(TransportError, match="invalid transport name 'Not Ok'"):
        registry.register("Not Ok", ECHO)
    with pytest.raises(TransportError, match="must be a TransportFactory, got function"):
        registry.register("bare", _open_echo)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="dataclass"):
        TransportFactory(options=dict, open=_open_echo, summary="")


def _install_distribution(root: Path, entry_points: str) -> None:
    """A distribution ``demo-transports`` on ``root``: metadata, entry points and a module."""
    info = root / "demo_transports-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: demo-transports\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text(f"[{ENTRY_POINT_GROUP}]\n{entry_points}")
    (root / "demo_transports.py").write_text(
        textwrap.dedent(
            """
            from tests.graph.test_registry import ECHO

            DEMO = ECHO
            NOT_A_FACTORY = 42
            """
        )
    )


def test_entry_points_add_transports_and_a_broken_one_is_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    _install_distribution(
        tmp_path,
        "demo = demo_transports:DEMO\n"
        "missing = no_such_module_anywhere:FACTORY\n"
        "wrong = demo_transports:NOT_A_FACTORY\n"
        "local = demo_transports:DEMO\n",
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    with caplog.at_level(logging.WARNING, logger="dronenav.graph"):
        names = transport_names()
    assert "demo" in names and "local" in names
    assert "missing" not in names and "wrong" not in names
    lines = [r.getMessage() for r in caplog.records]
    missing = [line for line in lines if "missing = no_such_module_anywhere:FACTORY" in line]
    assert len(missing) == 1 and "\n" not in missing[0], lines
    assert "demo-transports 1.0" in missing[0] and "ModuleNotFoundError" in missing[0]
    wrong = [line for line in lines if "wrong = demo_transports:NOT_A_FACTORY" in line]
    assert len(wrong) == 1 and "must be a TransportFactory, got int" in wrong[0], lines
    shadow = [line for line in lines if "local = demo_transports:DEMO" in line]
    assert len(shadow) == 1 and "already registered" in shadow[0], lines
    # The built-in keeps its name; the discovered transport opens with its own options.
    assert isinstance(open_transport("local"), LocalGraph)
    assert open_transport("demo", label="plug-in").get_param("/label") == "plug-in"
    with pytest.raises(TransportError, match=r"missing = no_such_module_anywhere:FACTORY"):
        open_transport("missing")
    registry = TransportRegistry.discover()
    assert len(registry.problems()) == 2, registry.problems()
