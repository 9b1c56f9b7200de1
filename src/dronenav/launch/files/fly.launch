<launch>
  <!-- The whole lab system: the map, the planner, the safety layer, the controller and the
       simulated quadrotor. Run it with: dronenav launch fly.launch map_file:=gap.yaml -->

  <!-- A packaged map's name (medium0.yaml, gap.yaml, ...) or a path to any map_server YAML. -->
  <arg name="map_file" default="medium0.yaml"/>
  <!-- How far (in cells) the planner keeps the path from obstacles. -->
  <arg name="safe_distance" default="1"/>
  <!-- The search algorithm: jps (A*'s optimal paths, jump-point pruned), astar (the lab's A*),
       dijkstra, greedy, theta_star, ..., or yours: my_astar.py:AStarPlanner -->
  <arg name="planner" default="jps"/>
  <!-- Where /map comes from: "file" (map_server publishes the map file) or "sensed"
       (slam_mapping builds it in flight from range_sensor's scans; the map file is then the
       world the sensor sees and the drone can hit, on /world). -->
  <arg name="map_source" default="file"/>
  <!-- How the planner treats unknown cells: "free" (planned through) or "blocked"; empty:
       free on a sensed map, the planner's own default (blocked) on a map file. -->
  <arg name="unknown" default=""/>
  <!-- The range sensor (map_source:=sensed): beams, reach in metres, noise in metres. -->
  <arg name="beams" default="8"/>
  <arg name="range_max" default="10.0"/>
  <arg name="sensor_noise" default="0.0"/>
  <!-- Who flies to the goal: "planner" (path_planner plans on /map) or a Bug algorithm that
       sees only the range sensor, no map: bug0, bug1, bug2 or tangent (bug_navigator). -->
  <arg name="navigator" default="planner"/>

  <!-- The map file goes in as a string parameter rather than args="...", so a path with
       spaces (or a name that looks like a number) arrives intact. -->
  <node name="map_server" pkg="dronenav" type="map_server" output="screen">
    <param name="map_file" type="str" value="$(arg map_file)"/>
    <remap if="$(eval map_source == 'sensed')" from="/map" to="/world"/>
  </node>

  <node if="$(eval navigator == 'planner')" name="path_planner" pkg="dronenav" type="path_planner" output="screen">
    <param name="safe_distance" value="$(arg safe_distance)"/>
    <param name="planner" value="$(arg planner)"/>
    <param if="$(eval unknown != '' or map_source == 'sensed')" name="unknown" type="str"
           value="$(eval unknown or 'free')"/>
    <!-- A map being discovered changes all the time: replan when a change is in the way. -->
    <param if="$(eval map_source == 'sensed')" name="replan" type="str" value="blocked"/>
  </node>

  <node unless="$(eval navigator == 'planner')" name="bug_navigator" pkg="dronenav" type="bug_navigator" output="screen">
    <param name="algorithm" type="str" value="$(arg navigator)"/>
  </node>

  <node name="state_safety" pkg="dronenav" type="state_safety" output="screen"/>

  <node name="position_controller" pkg="dronenav" type="position_controller" output="screen"/>

  <node name="quadrotor_sim" pkg="dronenav" type="quadrotor_sim" output="screen">
    <remap if="$(eval map_source == 'sensed')" from="/map" to="/world"/>
  </node>

  <group if="$(eval map_source == 'sensed')">
    <node name="range_sensor" pkg="dronenav" type="range_sensor" output="screen">
      <param name="beams" value="$(arg beams)"/>
      <param name="range_max" value="$(arg range_max)"/>
      <param name="noise" value="$(arg sensor_noise)"/>
      <remap from="/map" to="/world"/>
    </node>
    <node name="slam_mapping" pkg="dronenav" type="slam_mapping" output="screen">
      <!-- the frontiers it publishes for the page keep the planner's distance -->
      <param name="frontier_clearance" value="$(arg safe_distance)"/>
    </node>
  </group>

  <!-- A Bug navigator's range sensor on the map file (the world is /map itself). -->
  <node if="$(eval map_source != 'sensed' and navigator != 'planner')" name="range_sensor" pkg="dronenav" type="range_sensor" output="screen">
    <param name="beams" value="$(arg beams)"/>
    <param name="range_max" value="$(arg range_max)"/>
    <param name="noise" value="$(arg sensor_noise)"/>
  </node>
</launch>
