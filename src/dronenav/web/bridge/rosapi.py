"""The ``/rosapi`` node: graph introspection as services, the way ROS 1 rosapi answers them.

rosbridge clients (roslibpy, roslibjs, Foxglove) list topics, nodes, services and parameters by
calling ``/rosapi/*`` services, so they are real services on the graph (``dronenav service list``
shows them too). As in rosapi, asking about something unknown answers empty (``type: ""``,
no publishers) rather than failing, parameter values travel as JSON text, and a missing
parameter reads as ``null`` unless a default is given.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from dronenav.graph import Node, Transport, resolve
from dronenav.inputs import quote
from dronenav.msgs import Message, MessageError, Time, get_message_class, get_service_type
from dronenav.msgs import rosapi_srvs as api

# Field types rosapi shows an example value for; every other type's example is "{}".
_ATOMIC = {
    "bool",
    "byte",
    "char",
    "int8",
    "uint8",
    "int16",
    "uint16",
    "int32",
    "uint32",
    "int64",
    "uint64",
    "float32",
    "float64",
    "string",
}


def typedefs(cls: type[Message]) -> list[api.TypeDef]:
    """rosapi TypeDefs for ``cls`` and every type nested in it, ``cls`` first (depth first)."""
    out: list[api.TypeDef] = []
    seen: set[str] = set()

    def visit(msg_cls: type[Message]) -> None:
        if msg_cls._type in seen:
            return
        seen.add(msg_cls._type)
        default = msg_cls()
        names, types, lengths, examples = [], [], [], []
        nested: list[type[Message]] = []
        for spec in msg_cls._spec.fields:
            names.append(spec.name)
            types.append(spec.type)
            if spec.is_array:
                lengths.append(spec.array_length or 0)
                examples.append("[]")
            else:
                lengths.append(-1)
                examples.append(str(getattr(default, spec.name)) if spec.type in _ATOMIC else "{}")
            if not spec.is_builtin:
                nested.append(get_message_class(spec.type))
        spec_consts = msg_cls._spec.constants
        out.append(
            api.TypeDef(
                type=msg_cls._type,
                fieldnames=names,
                fieldtypes=types,
                fieldarraylen=np.array(lengths, np.int32),
                examples=examples,
                constnames=[c.name for c in spec_consts],
                constvalues=[str(c.value) for c in spec_consts],
            )
        )
        for sub in nested:
            visit(sub)

    visit(cls)
    return out


def _global(name: str) -> str:
    """A client's graph name made global (rosbridge resolves relative names against ``/``)."""
    return resolve(name.strip() or "/", "/")


class RosapiNode:
    """The ``/rosapi`` services, answered from any :class:`~dronenav.graph.Transport`'s
    introspection."""

    def __init__(self, graph: Transport, name: str = "rosapi") -> None:
        self.graph = graph
        self.node = Node(name, graph)
        handlers: list[tuple[str, Any, Any]] = [
            ("topics", api.Topics, self._topics),
            ("topics_for_type", api.TopicsForType, self._topics_for_type),
            ("topic_type", api.TopicType, self._topic_type),
            ("topics_and_raw_types", api.TopicsAndRawTypes, self._topics_and_raw_types),
            ("publishers", api.Publishers, self._publishers),
            ("subscribers", api.Subscribers, self._subscribers),
            ("message_details", api.MessageDetails, self._message_details),
            ("nodes", api.Nodes, self._nodes),
            ("node_details", api.NodeDetails, self._node_details),
            ("services", api.Services, self._services),
            ("services_for_type", api.ServicesForType, self._services_for_type),
            ("service_type", api.ServiceType, self._service_type),
            ("service_node", api.ServiceNode, self._service_node),
            ("service_request_details", api.ServiceRequestDetails, self._request_details),
            ("service_response_details", api.ServiceResponseDetails, self._response_details),
            ("get_param", api.GetParam, self._get_param),
            ("set_param", api.SetParam, self._set_param),
            ("has_param", api.HasParam, self._has_param),
            ("delete_param", api.DeleteParam, self._delete_param),
            ("get_param_names", api.GetParamNames, self._get_param_names),
            ("search_param", api.SearchParam, self._search_param),
            ("get_time", api.GetTime, self._get_time),
        ]
        for service_name, srv_type, handler in handlers:
            self.node.create_service(f"~{service_name}", srv_type, handler)

    def close(self) -> None:
        self.node.close()

    # --- topics -----------------------------------------------------------------------------

    def _topics(self, req: api.TopicsRequest) -> api.TopicsResponse:
        infos = self.graph.topic_infos()
        return api.TopicsResponse(topics=[t.name for t in infos], types=[t.type for t in infos])

    def _topics_for_type(self, req: api.TopicsForTypeRequest) -> api.TopicsForTypeResponse:
        return api.TopicsForTypeResponse(
            topics=[t.name for t in self.graph.topic_infos() if t.type == req.type]
        )

    def _topic_info(self, name: str) -> Any:
        wanted = _global(name)
        return next((t for t in self.graph.topic_infos() if t.name == wanted), None)

    def _topic_type(self, req: api.TopicTypeRequest) -> api.TopicTypeResponse:
        info = self._topic_info(req.topic)
        return api.TopicTypeResponse(type=info.type if info else "")

    def _topics_and_raw_types(
        self, req: api.TopicsAndRawTypesRequest
    ) -> api.TopicsAndRawTypesResponse:
        infos = [t for t in self.graph.topic_infos() if t.type]
        return api.TopicsAndRawTypesResponse(
            topics=[t.name for t in infos],
            types=[t.type for t in infos],
            typedefs_full_text=[get_message_class(t.type).full_definition() for t in infos],
        )

    def _publishers(self, req: api.PublishersRequest) -> api.PublishersResponse:
        info = self._topic_info(req.topic)
        return api.PublishersResponse(publishers=list(info.publishers) if info else [])

    def _subscribers(self, req: api.SubscribersRequest) -> api.SubscribersResponse:
        info = self._topic_info(req.topic)
        return api.SubscribersResponse(subscribers=list(info.subscribers) if info else [])

    def _message_details(self, req: api.MessageDetailsRequest) -> api.MessageDetailsResponse:
        return api.MessageDetailsResponse(typedefs=typedefs(get_message_class(req.type)))

    # --- nodes ------------------------------------------------------------------------------

    def _nodes(self, req: api.NodesRequest) -> api.NodesResponse:
        return api.NodesResponse(nodes=self.graph.node_names())

    def _node_details(self, req: api.NodeDetailsRequest) -> api.NodeDetailsResponse:
        name = _global(req.node)
        if name not in self.graph.node_names():
            return api.NodeDetailsResponse()
        info = self.graph.node_info(name)
        return api.NodeDetailsResponse(
            subscribing=list(info.subscriptions),
            publishing=list(info.publications),
            services=list(info.services),
        )

    # --- services ---------------------------------------------------------------------------

    def _services(self, req: api.ServicesRequest) -> api.ServicesResponse:
        return api.ServicesResponse(services=list(self.graph.service_types()))

    def _services_for_type(self, req: api.ServicesForTypeRequest) -> api.ServicesForTypeResponse:
        found = [n for n, t in self.graph.service_types().items() if t == req.type]
        return api.ServicesForTypeResponse(services=found)

    def _service_type(self, req: api.ServiceTypeRequest) -> api.ServiceTypeResponse:
        return api.ServiceTypeResponse(
            type=self.graph.service_types().get(_global(req.service), "")
        )

    def _service_node(self, req: api.ServiceNodeRequest) -> api.ServiceNodeResponse:
        name = _global(req.service)
        found = [s.provider for s in self.graph.service_infos() if s.name == name]
        return api.ServiceNodeResponse(node=found[0] if found else "")

    def _request_details(
        self, req: api.ServiceRequestDetailsRequest
    ) -> api.ServiceRequestDetailsResponse:
        srv = get_service_type(req.type)
        return api.ServiceRequestDetailsResponse(typedefs=typedefs(srv.request))

    def _response_details(
        self, req: api.ServiceResponseDetailsRequest
    ) -> api.ServiceResponseDetailsResponse:
        srv = get_service_type(req.type)
        return api.ServiceResponseDetailsResponse(typedefs=typedefs(srv.response))

    # --- parameters -------------------------------------------------------------------------

    def _get_param(self, req: api.GetParamRequest) -> api.GetParamResponse:
        name = _global(req.name)
        if self.graph.has_param(name):
            return api.GetParamResponse(value=json.dumps(self.graph.get_param(name)))
        if req.default == "":
            return api.GetParamResponse(value="null")
        try:  # rosapi takes the default as JSON, or failing that as plain text
            default = json.loads(req.default)
        except ValueError:
            default = req.default
        return api.GetParamResponse(value=json.dumps(default))

    def _set_param(self, req: api.SetParamRequest) -> api.SetParamResponse:
        try:
            value = json.loads(req.value)
        except ValueError as exc:
            raise MessageError(
                f"set_param {req.name}: the value must be JSON text (as rosapi takes it), "
                f"got {quote(req.value)}: {exc}"
            ) from None
        self.graph.set_param(_global(req.name), value)
        return api.SetParamResponse()

    def _has_param(self, req: api.HasParamRequest) -> api.HasParamResponse:
        return api.HasParamResponse(exists=self.graph.has_param(_global(req.name)))

    def _delete_param(self, req: api.DeleteParamRequest) -> api.DeleteParamResponse:
        name = _global(req.name)
        if self.graph.has_param(name):  # as rosapi: deleting a missing parameter is no error
            self.graph.delete_param(name)
        return api.DeleteParamResponse()

    def _get_param_names(self, req: api.GetParamNamesRequest) -> api.GetParamNamesResponse:
        return api.GetParamNamesResponse(names=self.graph.param_names())

    def _search_param(self, req: api.SearchParamRequest) -> api.SearchParamResponse:
        name = _global(req.name)
        return api.SearchParamResponse(global_name=name if self.graph.has_param(name) else "")

    def _get_time(self, req: api.GetTimeRequest) -> api.GetTimeResponse:
        return api.GetTimeResponse(time=Time.from_sec(self.graph.now()))
