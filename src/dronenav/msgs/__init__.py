"""ROS-shaped messages: ROS's field names, types and defaults, and the rosbridge dict form.

Every class is a dataclass; ``to_dict()`` and ``from_dict()`` convert to and from the plain form
that ``rostopic pub`` (YAML) and rosbridge (JSON) use, with a :class:`MessageError` naming the
type and field for anything that does not fit.
"""

from dronenav.msgs._base import (
    Duration,
    Message,
    MessageError,
    Time,
    get_message_class,
    message,
    message_types,
)
from dronenav.msgs.geometry_msgs import (
    Point,
    Pose,
    PoseStamped,
    Quaternion,
    Twist,
    TwistStamped,
    Vector3,
)
from dronenav.msgs.nav_msgs import GridCells, MapMetaData, OccupancyGrid, Path
from dronenav.msgs.rosgraph_msgs import Log
from dronenav.msgs.sensor_msgs import LaserScan
from dronenav.msgs.srvs import (
    EmptySrv,
    GetMap,
    LoadMap,
    LoadMapRequest,
    LoadMapResponse,
    ServiceType,
    SetBool,
    SetBoolRequest,
    SetBoolResponse,
    Trigger,
    TriggerRequest,
    TriggerResponse,
    get_service_type,
    service,
    service_types,
)
from dronenav.msgs.std_msgs import (
    Bool,
    Empty,
    Float64,
    Header,
    Int32,
    Int32MultiArray,
    MultiArrayDimension,
    MultiArrayLayout,
    String,
    fill_stamp,
    stamp_left_out,
)

__all__ = [
    "Bool",
    "Duration",
    "Empty",
    "EmptySrv",
    "Float64",
    "GetMap",
    "GridCells",
    "Header",
    "Int32",
    "Int32MultiArray",
    "LaserScan",
    "LoadMap",
    "LoadMapRequest",
    "LoadMapResponse",
    "Log",
    "MapMetaData",
    "Message",
    "MessageError",
    "MultiArrayDimension",
    "MultiArrayLayout",
    "OccupancyGrid",
    "Path",
    "Point",
    "Pose",
    "PoseStamped",
    "Quaternion",
    "ServiceType",
    "SetBool",
    "SetBoolRequest",
    "SetBoolResponse",
    "String",
    "Time",
    "Trigger",
    "TriggerRequest",
    "TriggerResponse",
    "Twist",
    "TwistStamped",
    "Vector3",
    "fill_stamp",
    "get_message_class",
    "get_service_type",
    "message",
    "message_types",
    "service",
    "service_types",
    "stamp_left_out",
]
