"""Fuzzing every node's subscribed topics: messages of each topic's type with extreme values
(NaN, infinities, 1e308, subnormals, empty and mismatched arrays); a node may log and ignore
them, but no callback or timer of it may raise, and it keeps running."""

from __future__ import annotations

from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from dronenav.graph import LocalGraph
from dronenav.msgs import LoadMapRequest, Message, get_message_class
from dronenav.msgs.srvs import get_service_type
from dronenav.nodes import NODE_TYPES
from dronenav.nodes.sim_control import SimControl
from tests.fuzz.strategies import NASTY_TEXT, messages
from tests.nodes.helpers import Probe

#: What each node needs to start (the rest take their defaults).
ARGS: dict[str, tuple[str, ...]] = {"map_server": ("small0",)}
#: Every node type of the stack: the launchable ones and the clock's own.
NODES = sorted([*NODE_TYPES, "sim_control"])


def _start(graph: LocalGraph, type_name: str) -> Any:
    if type_name == "sim_control":
        return SimControl(graph, graph.clock)
    return NODE_TYPES[type_name](graph, args=ARGS.get(type_name, ()))


def _raised(probe: Probe, node: str) -> list[str]:
    return [e.msg for e in probe.logs if e.name == node and " raised: " in e.msg]


def _subscriptions(graph: LocalGraph, node: str) -> dict[str, type[Message]]:
    types = {info.name: info.type for info in graph.topic_infos()}
    subscribed = graph.node_info(node).subscriptions
    return {topic: get_message_class(types[topic]) for topic in subscribed if types.get(topic)}


@pytest.mark.parametrize("type_name", [n for n in NODES if n != "map_server"])
def test_node_survives_its_topics(type_name: str) -> None:
    graph = LocalGraph()
    probe = Probe(graph, "fuzzer")
    node = _start(graph, type_name)
    topics = _subscriptions(graph, node.name)
    assert topics, f"{type_name} subscribes to nothing"
    graph.spin(0.05)

    @given(
        st.lists(
            st.sampled_from(sorted(topics)).flatmap(
                lambda topic: st.tuples(st.just(topic), messages(topics[topic]))
            ),
            min_size=1,
            max_size=4,
        )
    )
    def burst(sent: list[tuple[str, Message]]) -> None:
        for topic, msg in sent:
            probe.send(topic, msg)
        graph.spin(0.03)
        raised = _raised(probe, node.name)
        assert not raised, raised[0][:500]

    burst()
    assert node.name in graph.node_names()


@pytest.mark.parametrize("type_name", ["map_server", "path_planner", "sim_control", "state_safety"])
def test_node_answers_its_services(type_name: str) -> None:
    graph = LocalGraph()
    probe = Probe(graph, "fuzzer")
    node = _start(graph, type_name)
    services = {
        info.name: get_service_type(info.type)
        for info in graph.service_infos()
        if info.provider == node.name
        and not info.name.endswith(("/get_loggers", "/set_logger_level"))
    }
    assert services, f"{type_name} serves nothing"

    def requests(name: str) -> st.SearchStrategy[Message]:
        if name == "/change_map":  # paths: missing, folders, devices, long, nasty
            urls = NASTY_TEXT | st.sampled_from(
                ["/", "/dev/zero", "/proc/self/environ", "small0", "~"]
            )
            return urls.map(lambda url: LoadMapRequest(map_url=url))
        return messages(services[name].request)

    @given(st.sampled_from(sorted(services)).flatmap(lambda n: st.tuples(st.just(n), requests(n))))
    def call(named: tuple[str, Message]) -> None:
        name, request = named
        response = graph.call_service(name, services[name], request)
        assert isinstance(response, services[name].response)
        graph.spin(0.02)
        assert not _raised(probe, node.name)

    call()
