"""The ROS master's XML-RPC API (the calls rosgraph.masterapi makes), with a timeout on each."""

from __future__ import annotations

import http.client
import xmlrpc.client
from typing import Any

from dronenav.graph import GraphError


class MasterError(GraphError):
    """The master answered a call with a failure code (an unset parameter, an unknown service)."""


class _TimeoutTransport(xmlrpc.client.Transport):
    def __init__(self, timeout: float) -> None:
        super().__init__()
        self._timeout = timeout

    def make_connection(self, host: Any) -> http.client.HTTPConnection:
        connection = super().make_connection(host)
        connection.timeout = self._timeout
        return connection


class Master:
    """Calls on the master at ``uri`` as ``caller_id``; each waits at most ``timeout`` s."""

    def __init__(self, uri: str, caller_id: str, timeout: float) -> None:
        self.uri, self.caller_id, self.timeout = uri, caller_id, timeout

    def call(self, method: str, *args: Any) -> Any:
        """The value of a master call; :class:`MasterError` when the master refuses it,
        :class:`GraphError` (one line) when it cannot be reached."""
        proxy = xmlrpc.client.ServerProxy(self.uri, transport=_TimeoutTransport(self.timeout))
        try:
            code, status, value = getattr(proxy, method)(self.caller_id, *args)
        except (OSError, http.client.HTTPException) as exc:
            raise GraphError(
                f"the ROS master at {self.uri} did not answer {method}: {exc}"
            ) from None
        except xmlrpc.client.Fault as exc:
            raise GraphError(
                f"the ROS master at {self.uri} failed {method}: {exc.faultString}"
            ) from None
        finally:
            proxy("close")()
        if code != 1:
            raise MasterError(str(status))
        return value

    def system_state(
        self,
    ) -> tuple[dict[str, list[str]], dict[str, list[str]], dict[str, list[str]]]:
        """Topic -> publisher nodes, topic -> subscriber nodes, service -> provider nodes."""
        pubs, subs, srvs = self.call("getSystemState")
        return (
            {t: list(n) for t, n in pubs},
            {t: list(n) for t, n in subs},
            {s: list(n) for s, n in srvs},
        )

    def topic_types(self) -> dict[str, str]:
        return {t: ty for t, ty in self.call("getTopicTypes")}
