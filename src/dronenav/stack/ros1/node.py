"""One dronenav node as a process of its own on a ROS 1 graph, as ``rosrun``/``roslaunch``
start a ROS node: ``python -m dronenav.stack.ros1.node TYPE [ARGS] [_param:=value]
[from:=to] [__name:=NAME] [__ns:=NS]``.

The process's one rospy node carries the dronenav node's own name (``/path_planner``), so
``rosnode list``, ``rosnode info`` and ``rosnode kill`` see the lab's nodes. The words are
rospy's: ``__master:=URI``, ``__ip:=ADDR`` and ``__hostname:=NAME`` set the master and the
address this node gives to others (``ROS_MASTER_URI``, ``ROS_IP``, ``ROS_HOSTNAME``); roslaunch's
``__log:=FILE`` is accepted and unused (the node logs to stderr and /rosout). The namespace is
``__ns`` or ``ROS_NAMESPACE`` (which roslaunch sets).

``TYPE`` is a node type of :mod:`dronenav.nodes`, or ``rosbridge_websocket``: dronenav's
rosbridge endpoint (and, with ``~page``, the browser view's HTTP server) as a ROS node.

SIGINT or SIGTERM (roslaunch's way to stop a node) and ``rosnode kill`` close the node; the
exit status is 0 then, 2 when the node cannot start (one line on stderr saying why).
"""

from __future__ import annotations

import json
import logging
import os
import signal
import sys
import threading
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from dronenav.errors import DronenavError
from dronenav.graph import Transport, open_transport
from dronenav.graph.names import join, normalize
from dronenav.launch import RunningNode
from dronenav.launch.rosrun import default_node_name, rosrun_plan
from dronenav.nodes import get_node_type
from dronenav.planning import DEFAULT_PLANNER
from dronenav.stack.options import HOST
from dronenav.stack.running import configure_logging
from dronenav.web.access import TOKEN_ENV, Access
from dronenav.web.bridge import DEFAULT_PORT as DEFAULT_BRIDGE_PORT
from dronenav.web.bridge import RosbridgeServer
from dronenav.web.server import WebConfig, WebServer

__all__ = ["BRIDGE_TYPE", "READY_ENV", "RosbridgeNode", "main", "node_class", "run_node"]

_log = logging.getLogger("dronenav.stack.ros1")

#: The node type of dronenav's rosbridge endpoint (the real rosbridge_server's node name).
BRIDGE_TYPE = "rosbridge_websocket"
#: A file the process writes one JSON line to once its node is up (``dronenav launch --ros1``
#: waits for it): ``{"node": "/path_planner", "pid": ...}``, with ``"bridge"`` and ``"page"``
#: URLs for the rosbridge endpoint.
READY_ENV = "DRONENAV_ROS1_READY_FILE"
#: rospy's own special words, which name no node, parameter or remap.
_ROSPY_WORDS = {"__master": "ROS_MASTER_URI", "__ip": "ROS_IP", "__hostname": "ROS_HOSTNAME"}
_IGNORED_WORDS = ("__log",)


class RosbridgeNode:
    """dronenav's rosbridge endpoint on ``transport`` as a node built like the lab's nodes,
    with the real rosbridge_websocket's private parameters ``~port`` (9090; 0: any free one)
    and ``~address`` (127.0.0.1), and dronenav's: ``~page`` (also serve the browser view),
    ``~http_port`` (0: any free one), ``~maps_dir``, ``~planners``, ``~safe_distance``,
    ``~planner``, ``~map_file`` (what the page shows and offers), ``~allow_hosts`` and
    ``~allow_origins``. The token, a secret, comes from ``$DRONENAV_TOKEN``, never from the
    parameter server."""

    DEFAULT_NAME = BRIDGE_TYPE

    def __init__(
        self,
        transport: Transport,
        *,
        name: str | None = None,
        namespace: str = "/",
        remaps: Mapping[str, str] | None = None,
        args: Sequence[str] = (),
    ) -> None:
        self.name = join(namespace, name or BRIDGE_TYPE)
        if args or remaps:
            raise DronenavError(f"{self.name}: takes no args and no remaps")
        self._transport = transport

        def param(key: str, default: Any) -> Any:
            try:
                return transport.get_param(join(self.name, key))
            except KeyError:
                return default

        host = str(param("address", HOST))
        access = Access.serving(
            host,
            token=os.environ.get(TOKEN_ENV) or None,
            allow_hosts=tuple(param("allow_hosts", ())),
            allow_origins=tuple(param("allow_origins", ())),
        )
        self.bridge = RosbridgeServer(
            transport,
            host,
            int(param("port", DEFAULT_BRIDGE_PORT)),
            node_name=self.name,
            rosapi_name=join(namespace, "rosapi"),
            access=access,
        )
        self.web: WebServer | None = None
        self.bridge.start()
        try:
            if param("page", False) is True:
                self.web = WebServer(
                    WebConfig(
                        bridge_port=self.bridge.port,
                        maps_dir=Path(str(param("maps_dir", "~/dronenav-maps"))).expanduser(),
                        host=host,
                        port=int(param("http_port", 0)),
                        planners=tuple(str(p) for p in param("planners", (DEFAULT_PLANNER,))),
                        safe_distance=int(param("safe_distance", 1)),
                        planner=str(param("planner", DEFAULT_PLANNER)),
                        map_file=str(param("map_file", "")),
                        access=access,
                    )
                )
                # as the stack does: the bridge knows the page's origin before anyone asks
                self.bridge.access = access.with_page_port(self.web.bind())
                self.web.start()
        except BaseException:
            self.close()
            raise
        self.access = access

    def ready_info(self) -> dict[str, str]:
        info = {"bridge": self.access.with_token(self.bridge.url)}
        if self.web is not None:
            info["page"] = self.access.with_token(self.web.url)
        return info

    def close(self) -> None:
        web, self.web = self.web, None
        if web is not None:
            web.stop()
        self.bridge.stop()


def node_class(type_name: str) -> type[Any]:
    """The class a node type names: :func:`dronenav.nodes.get_node_type`'s, or
    :class:`RosbridgeNode` for ``rosbridge_websocket``."""
    if type_name == BRIDGE_TYPE:
        return RosbridgeNode
    return get_node_type(type_name)


def _split_rospy_words(words: Sequence[str]) -> tuple[list[str], dict[str, str]]:
    """The words for :func:`rosrun_plan`, and rospy's own ones (``__master`` ...) by key."""
    rest, special = [], {}
    for word in words:
        key, sep, value = word.partition(":=")
        if sep and (key in _ROSPY_WORDS or key in _IGNORED_WORDS):
            special[key] = value
        else:
            rest.append(word)
    return rest, special


def run_node(type_name: str, words: Sequence[str], stop: threading.Event | None = None) -> str:
    """Run node ``type_name`` with rospy's command-line ``words`` until SIGINT, SIGTERM,
    ``stop`` or ``rosnode kill``; what stopped it. :class:`DronenavError` when it cannot
    start."""
    stop = stop if stop is not None else threading.Event()
    words, special = _split_rospy_words(words)
    for key, env in _ROSPY_WORDS.items():
        if key in special:
            os.environ[env] = special[key]
    cls = node_class(type_name)
    plan = rosrun_plan("dronenav", type_name, words, default_name=default_node_name(cls, type_name))
    spec = plan.nodes[0]
    given_ns = any(w.startswith("__ns:=") for w in words)
    namespace = spec.namespace if given_ns else normalize(os.environ.get("ROS_NAMESPACE") or "/")
    if namespace != "/":
        os.environ["ROS_NAMESPACE"] = namespace  # where rospy puts its node
    transport = open_transport("ros1", node_name=spec.name)
    try:
        for name, value in plan.params.items():  # _param:=value, private to the node
            transport.set_param(join(namespace, name.lstrip("/")), value)
        node: RunningNode = cls(
            transport,
            name=spec.name,
            namespace=namespace,
            remaps=dict(spec.remaps),
            args=spec.args,
        )
        try:
            _say_ready(node)
            reason = _wait(stop, transport)
        finally:
            node.close()
    finally:
        transport.close()
    return reason


def _say_ready(node: RunningNode) -> None:
    path = os.environ.get(READY_ENV)
    if not path:
        return
    info: dict[str, Any] = {"node": node.name, "pid": os.getpid()}
    if isinstance(node, RosbridgeNode):
        info |= node.ready_info()
    Path(path).write_text(json.dumps(info) + "\n")


def _wait(stop: threading.Event, transport: Transport) -> str:
    reasons: list[str] = []

    def on_signal(signum: int, frame: object) -> None:
        reasons.append(signal.Signals(signum).name)
        stop.set()

    saved = {}
    if threading.current_thread() is threading.main_thread():
        saved = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        while not stop.wait(0.1):
            if getattr(transport, "shutdown_requested", False):  # the ros1 transport's
                return "rosnode kill"
    finally:
        for sig, old in saved.items():
            signal.signal(sig, old if sig != signal.SIGINT else signal.SIG_IGN)
    return reasons[0] if reasons else "stop"


def main(argv: Sequence[str] | None = None, type_name: str | None = None) -> int:
    """``python -m dronenav.stack.ros1.node TYPE ...``, or a package executable's
    ``main(type_name=TYPE)`` (its whole command line is then the node's words)."""
    words = list(sys.argv[1:] if argv is None else argv)
    if type_name is None:
        if not words or words[0].startswith("-"):
            print(
                "usage: python -m dronenav.stack.ros1.node TYPE [ARGS] [_param:=value] "
                "[from:=to] [__name:=NAME] [__ns:=NS]",
                file=sys.stderr,
            )
            return 2
        type_name, words = words[0], words[1:]
    configure_logging()
    # rospy's own start-up and connection lines are its debugging, not the node's log
    for name in ("rospy", "rosout", "xmlrpc", "rosgraph"):
        logging.getLogger(name).setLevel(logging.WARNING)
    try:
        reason = run_node(type_name, words)
    except DronenavError as exc:
        print(f"dronenav {type_name}: error: {exc}", file=sys.stderr, flush=True)
        return 2
    except KeyboardInterrupt:
        return 130
    _log.info("%s: stopped (%s)", type_name, reason)
    return 0


if __name__ == "__main__":
    sys.exit(main())
