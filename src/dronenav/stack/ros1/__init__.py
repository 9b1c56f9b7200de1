"""dronenav's nodes on a real ROS 1 graph, one process each, as roslaunch runs ROS nodes
(see docs/ros1.md)."""
