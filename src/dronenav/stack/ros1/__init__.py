"""dronenav's nodes on a real ROS 1 graph, one process each, as roslaunch runs ROS nodes
(see docs/ros1.md), in parts taken one at a time.

``dronenav.stack.ros1.launcher`` starts a launch plan's nodes as processes on a master
(:class:`~dronenav.stack.ros1.launcher.Ros1Launch`, what ``dronenav launch --ros1`` and
``dronenav fly --ros1`` run); ``dronenav.stack.ros1.node`` is one node's process
(``python -m dronenav.stack.ros1.node TYPE ...``, also behind the ROS package's executables),
with dronenav's rosbridge endpoint and page as the node type ``rosbridge_websocket``;
``dronenav.stack.ros1.package`` writes dronenav as a ROS package for ``roslaunch`` and
``rosrun``.

This package imports none of them: ``python -m dronenav.stack.ros1.node`` must be the first
to load its module.
"""

__all__: list[str] = []
