"""dronenav messages to and from rospy's (genpy's) message classes, field by field.

The genpy class of a type is Debian's (``nav_msgs.msg.OccupancyGrid``) when its MD5 sum is the
one dronenav's definition gives, else one genpy generates from dronenav's definition; either
way both ends of a connection agree on the wire. Numeric arrays cross as lists (genpy packs
them with ``struct``) and come back as numpy arrays of the field's dtype; ``uint8[]`` stays
``bytes`` both ways.
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np

from dronenav.msgs import Message, ServiceType, Time
from dronenav.msgs._base import FieldSpec

_DTYPES = {
    "int8": np.int8,
    "int16": np.int16,
    "int32": np.int32,
    "int64": np.int64,
    "uint16": np.uint16,
    "uint32": np.uint32,
    "uint64": np.uint64,
    "float32": np.float32,
    "float64": np.float64,
}


class Converter:
    """Finds (or generates) the genpy class of each dronenav type, once, and converts."""

    def __init__(self, ros: Any) -> None:
        self._ros = ros  # the loaded ROS modules (see _rospy.RosModules)
        self._lock = threading.Lock()
        self._classes: dict[str, Any] = {}
        self._services: dict[str, Any] = {}

    # --- classes ------------------------------------------------------------------------------

    def ros_class(self, cls: type[Message]) -> Any:
        """The genpy class for the dronenav message class ``cls``."""
        with self._lock:
            found = self._classes.get(cls._type)
            if found is None:
                found = self._classes[cls._type] = self._find(cls)
            return found

    def _find(self, cls: type[Message]) -> Any:
        try:
            debian = self._ros.roslib_message.get_message_class(cls._type)
        except Exception:  # a package that is not installed, or broken: generate instead
            debian = None
        if debian is None:  # a service's request or response lives in its package's srv
            for part, attribute in (("Request", "_request_class"), ("Response", "_response_class")):
                if cls._type.endswith(part):
                    try:
                        srv = self._ros.roslib_message.get_service_class(cls._type[: -len(part)])
                    except Exception:
                        srv = None
                    debian = getattr(srv, attribute, None)
        if debian is not None and getattr(debian, "_md5sum", None) == cls.md5sum():
            return debian
        return self._generate(cls)

    def _generate(self, cls: type[Message]) -> Any:
        """genpy's class for ``cls`` generated from dronenav's definition, as
        ``genpy.dynamic.generate_dynamic`` does, but compiled in memory: that one writes a
        temporary module, adds its folder to ``sys.path`` for good and leaves the file open."""
        dynamic, genmsg = self._ros.genpy_dynamic, self._ros.genmsg
        context = genmsg.MsgContext.create_default()
        core, *dependencies = cls.full_definition().split("\n" + "=" * 80 + "\n")
        specs = {cls._type: genmsg.msg_loader.load_msg_from_string(context, core, cls._type)}
        for text in dependencies:
            name, spec = dynamic._generate_dynamic_specs(context, specs, text)
            specs[name] = spec
        context = genmsg.MsgContext.create_default()
        for name, spec in specs.items():
            context.register(name, spec)
        lines = []
        for name, spec in specs.items():
            for line in dynamic.msg_generator(context, spec, {}):
                lines.append(dynamic._gen_dyn_modify_references(line, name, list(specs)))
        namespace: dict[str, Any] = {"__name__": f"dronenav_ros1_{cls._type.replace('/', '_')}"}
        exec(compile("\n".join(lines), f"<genpy {cls._type}>", "exec"), namespace)
        found = {}
        for name, spec in specs.items():
            package, base = genmsg.package_resource_name(name)
            generated = namespace[dynamic._gen_dyn_name(package, base)]
            generated._spec = spec
            found[name] = generated
        return found[cls._type]

    def ros_service_class(self, srv: ServiceType) -> Any:
        """The rospy service class (``_request_class``, ``_response_class``, ``_md5sum``)."""
        with self._lock:
            found = self._services.get(srv.name)
        if found is not None:
            return found
        try:
            debian = self._ros.roslib_message.get_service_class(srv.name)
        except Exception:
            debian = None
        request, response = self.ros_class(srv.request), self.ros_class(srv.response)
        if (
            debian is not None
            and debian._request_class._md5sum == request._md5sum
            and debian._response_class._md5sum == response._md5sum
        ):
            found = debian
        else:
            found = type(
                srv.name.replace("/", "_"),
                (),
                {
                    "_type": srv.name,
                    "_md5sum": self._service_md5(srv),
                    "_request_class": request,
                    "_response_class": response,
                },
            )
        with self._lock:
            self._services.setdefault(srv.name, found)
            return self._services[srv.name]

    def _service_md5(self, srv: ServiceType) -> str:
        """The service MD5 sum as genmsg computes it from the two definitions."""
        genmsg = self._ros.genmsg
        context = genmsg.MsgContext.create_default()
        text = srv.request._spec.text + "\n---\n" + srv.response._spec.text
        for dependency in (srv.request, srv.response):
            for part in dependency.full_definition().split("=" * 80)[1:]:
                header, _, body = part.strip().partition("\n")
                name = header.removeprefix("MSG: ").strip()
                genmsg.msg_loader.load_msg_from_string(context, body, name)
        spec = genmsg.msg_loader.load_srv_from_string(context, text, srv.name)
        return str(genmsg.compute_md5(context, spec))

    # --- values -------------------------------------------------------------------------------

    def to_ros(self, msg: Message) -> Any:
        """The genpy message holding the same values as ``msg``."""
        out = self.ros_class(type(msg))()
        for spec in msg._spec.fields:
            setattr(out, spec.name, self._to_ros_value(spec, getattr(msg, spec.name)))
        return out

    def _to_ros_value(self, spec: FieldSpec, value: Any) -> Any:
        if isinstance(value, np.ndarray):
            return value.tolist()
        if isinstance(value, Message):
            return self.to_ros(value)
        if isinstance(value, Time):
            kind = (
                self._ros.genpy.Duration if spec.base_type == "duration" else self._ros.genpy.Time
            )
            return kind(value.secs, value.nsecs)
        if isinstance(value, list):
            item = FieldSpec(spec.name, spec.type)
            return [self._to_ros_value(item, v) for v in value]
        return value

    def from_ros(self, cls: type[Message], ros_msg: Any) -> Message:
        """The dronenav ``cls`` message holding the values of the genpy message ``ros_msg``."""
        values = {}
        for spec in cls._spec.fields:
            values[spec.name] = self._from_ros_value(spec, getattr(ros_msg, spec.name))
        return cls(**values)

    def _from_ros_value(self, spec: FieldSpec, value: Any) -> Any:
        base = spec.base_type
        if spec.is_array:
            if base == "uint8":
                return bytes(value)
            dtype = _DTYPES.get(base)
            if dtype is not None:
                return np.array(value, dtype=dtype)
            item = FieldSpec(spec.name, spec.type)
            return [self._from_ros_value(item, v) for v in value]
        if base in ("time", "duration"):
            return Time(value.secs, value.nsecs)
        if not spec.is_builtin:
            from dronenav.msgs import get_message_class

            return self.from_ros(get_message_class(spec.type), value)
        if base == "bool":
            return bool(value)
        return value
