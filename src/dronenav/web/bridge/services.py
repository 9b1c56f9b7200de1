"""A client's service operations: ``call_service`` (a graph service, called for the client),
``advertise_service`` and ``unadvertise_service`` (the client provides a service to the graph)
and ``service_response`` (the client's answer to a call of its service).

A service the client provides is a graph service whose handler, on a graph thread, sends the
client a ``call_service`` and waits for the ``service_response`` the event loop hands over.
"""

from __future__ import annotations

import concurrent.futures
import itertools
import json
import logging
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from dronenav.errors import DronenavError
from dronenav.graph import Handle, ServiceError, resolve
from dronenav.msgs import Message, get_service_type
from dronenav.web.bridge.codec import message_json
from dronenav.web.bridge.protocol import graph_name, request_fields, text_field

if TYPE_CHECKING:
    from dronenav.web.bridge.connection import Connection

_log = logging.getLogger(__package__)


@dataclass(eq=False)
class PendingCall:
    """A call of a client's service, waiting for the client's ``service_response``."""

    service: str
    future: concurrent.futures.Future[Any] = field(default_factory=concurrent.futures.Future)


class ClientServices:
    """The services one client provides, the calls of them it has yet to answer, and the
    service operations."""

    def __init__(self, conn: Connection) -> None:
        self.conn = conn
        self.services: dict[str, Handle] = {}
        self.pending: dict[str, PendingCall] = {}
        self._call_ids = itertools.count(1)

    # --- calling the graph's services -------------------------------------------------------

    async def call_service(self, msg: dict[str, Any]) -> None:
        service = text_field(msg, "service")
        name = resolve(service, "/")  # a bad name fails here, answered as a status error
        # A slow service holds up none of this client's topic operations; a client with
        # max_calls calls under way waits here, and its further operations with it.
        await self.conn.calls.acquire()
        self.conn.spawn(self._answer_call(msg, service, name))

    async def _answer_call(self, msg: dict[str, Any], service: str, name: str) -> None:
        try:
            await self._call(msg, service, name)
        finally:
            self.conn.calls.release()

    async def _call(self, msg: dict[str, Any], service: str, name: str) -> None:
        args = msg.get("args")
        graph = self.conn.serving.graph

        def work() -> str:
            types = graph.service_types()
            if name not in types:
                raise ServiceError(f"no service {name}; services: {', '.join(types) or 'none'}")
            srv = get_service_type(types[name])
            request = srv.request.from_dict(request_fields(srv.request, args))
            return message_json(graph.call_service(name, srv, request))

        out = f'{{"op": "service_response", "service": {json.dumps(service)}'
        if msg.get("id") is not None:
            out += f', "id": {json.dumps(msg["id"])}'
        try:
            values = await self.conn.graph(work)
        except Exception as exc:  # every call is answered, a failure with its reason
            if not isinstance(exc, DronenavError | ValueError | TypeError):
                _log.exception("call_service %s failed", service)
            self.conn.status("error", f"call_service {service}: {exc}", msg.get("id"))
            self.conn.reply(out + f', "values": {json.dumps(str(exc))}, "result": false}}')
            return
        self.conn.reply(out + f', "values": {values}, "result": true}}')

    # --- services the client provides -------------------------------------------------------

    async def advertise_service(self, msg: dict[str, Any]) -> None:
        service = graph_name(msg, "service")
        srv = get_service_type(text_field(msg, "type"))
        conn = self.conn
        if service not in self.services:
            conn.check_room(f"advertise_service {service}")
        graph = conn.serving.graph
        timeout = conn.serving.service_timeout

        def handler(request: Message) -> Message:
            # Runs on whichever graph thread calls the service, never on the loop: it waits for
            # the client's service_response, which the loop resolves as soon as it arrives.
            if conn.closed:
                raise ServiceError(f"the client that provides {service} disconnected")
            cid = f"service_request:{service}:{next(self._call_ids)}"
            pending = self.pending[cid] = PendingCall(service)
            text = (
                f'{{"op": "call_service", "id": {json.dumps(cid)}, "service": {json.dumps(service)}, '
                f'"args": {message_json(request)}}}'
            )
            conn.loop.call_soon_threadsafe(conn.reply, text)
            try:
                values = pending.future.result(timeout=timeout)
            except concurrent.futures.TimeoutError:
                raise ServiceError(
                    f"the client that provides {service} did not answer within {timeout:g} s"
                ) from None
            finally:
                self.pending.pop(cid, None)
            return srv.response.from_dict(values)

        def work() -> None:
            old = self.services.pop(service, None)
            if old is not None:
                old.close()
            # the handler waits on the network: it must hold up none of the graph's callbacks
            self.services[service] = graph.advertise_service(
                conn.serving.node, service, srv, handler, concurrent=True
            )

        await conn.graph(work)

    async def unadvertise_service(self, msg: dict[str, Any]) -> None:
        service = graph_name(msg, "service")
        handle = self.services.pop(service, None)
        if handle is None:
            self.conn.status(
                "warning",
                f"unadvertise_service: this client does not provide {service}",
                msg.get("id"),
            )
            return
        await self.conn.graph(handle.close)

    def service_response(self, msg: dict[str, Any]) -> None:
        """The client answers a call of its service (on the loop, as soon as it arrives)."""
        cid = msg.get("id")
        pending = self.pending.get(str(cid)) if cid is not None else None
        if pending is None:
            self.conn.status("warning", f"service_response for no pending call (id {cid!r})", cid)
            return
        if pending.future.done():
            return
        values = msg.get("values")
        if msg.get("result", True) is False:
            pending.future.set_exception(
                ServiceError(f"{pending.service} failed in the client: {values}")
            )
        else:
            pending.future.set_result(values if values is not None else {})

    def fail_pending(self) -> None:
        """The client is gone: every call still waiting for it fails."""
        for call in list(self.pending.values()):
            if not call.future.done():
                call.future.set_exception(
                    ServiceError(f"the client that provides {call.service} disconnected")
                )
        self.pending.clear()

    def release(self) -> None:
        """Withdraw every service the client provides (a graph thread)."""
        for srv in self.services.values():
            srv.close()
        self.services.clear()


__all__ = ["ClientServices", "PendingCall"]
