<launch>
  <!-- The whole lab system: the map, the planner, the safety layer, the controller and the
       simulated quadrotor. Run it with: dronenav launch fly.launch map_file:=gap.yaml -->

  <!-- A packaged map's name (medium0.yaml, gap.yaml, ...) or a path to any map_server YAML. -->
  <arg name="map_file" default="medium0.yaml"/>
  <!-- How far (in cells) the planner keeps the path from obstacles. -->
  <arg name="safe_distance" default="1"/>
  <!-- The search algorithm: astar, dijkstra, greedy, jps, ..., or yours: my_astar.py:AStarPlanner -->
  <arg name="planner" default="astar"/>

  <!-- The map file goes in as a string parameter rather than args="...", so a path with
       spaces (or a name that looks like a number) arrives intact. -->
  <node name="map_server" pkg="dronenav" type="map_server" output="screen">
    <param name="map_file" type="str" value="$(arg map_file)"/>
  </node>

  <node name="path_planner" pkg="dronenav" type="path_planner" output="screen">
    <param name="safe_distance" value="$(arg safe_distance)"/>
    <param name="planner" value="$(arg planner)"/>
  </node>

  <node name="state_safety" pkg="dronenav" type="state_safety" output="screen"/>

  <node name="position_controller" pkg="dronenav" type="position_controller" output="screen"/>

  <node name="quadrotor_sim" pkg="dronenav" type="quadrotor_sim" output="screen"/>
</launch>
