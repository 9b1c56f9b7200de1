"""Loading launch files into plans: one test per tag and rule, and the errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from dronenav.launch import LaunchError, LaunchPlan, files_dir, load_launch
from dronenav.planning import DEFAULT_PLANNER
from tests.launch.helpers import write


def load(folder: Path, body: str, args: dict[str, str] | None = None, **env: str) -> LaunchPlan:
    return load_launch(write(folder, "test.launch", body), args or {}, env=env)


def error(folder: Path, body: str, args: dict[str, str] | None = None, **env: str) -> LaunchError:
    with pytest.raises(LaunchError) as info:
        load(folder, body, args, **env)
    return info.value


# --- <node> ---------------------------------------------------------------------------------


def test_node_fields(tmp_path: Path) -> None:
    plan = load(
        tmp_path,
        """
        <launch>
          <node name="talker" pkg="dronenav" type="echo" args="a 'b c' d" output="screen"/>
        </launch>
        """,
    )
    (node,) = plan.nodes
    assert (node.name, node.namespace, node.pkg, node.type) == ("talker", "/", "dronenav", "echo")
    assert node.full_name == "/talker"
    assert node.args == ("a", "b c", "d")
    assert node.line == 2
    assert node.file == tmp_path / "test.launch"


def test_node_ns_attribute(tmp_path: Path) -> None:
    plan = load(tmp_path, '<launch><node name="n" pkg="dronenav" type="echo" ns="uav1"/></launch>')
    assert plan.nodes[0].full_name == "/uav1/n"


def test_duplicate_node_names_are_an_error(tmp_path: Path) -> None:
    exc = error(
        tmp_path,
        """
        <launch>
          <node name="n" pkg="dronenav" type="echo"/>
          <node name="n" pkg="dronenav" type="echo"/>
        </launch>
        """,
    )
    assert exc.line == 3
    assert "a node named /n is already declared at" in str(exc)
    assert "test.launch:2" in str(exc)


def test_unknown_package_lists_known(tmp_path: Path) -> None:
    exc = error(tmp_path, '<launch><node name="n" pkg="lab" type="echo"/></launch>')
    assert "unknown package 'lab'; known packages: dronenav" in str(exc)


@pytest.mark.parametrize(
    ("attrs", "message"),
    [
        ('name="a/b"', "must be a base name"),
        ('name="1abc"', "invalid graph name"),
        ('name="n" output="file"', "'file' is not log or screen"),
        ('name="n" respawn="maybe"', "respawn: 'maybe' is not true or false"),
        ('name="n" machine="robot"', "machine: not supported"),
        ('name="n" launch-prefix="gdb -ex run"', "launch-prefix: not supported"),
        ('name="n" clear_params="true"', "clear_params=true is not supported"),
        ('name="n" args="\'unclosed"', "attribute args: No closing quotation"),
    ],
)
def test_bad_node_attributes(tmp_path: Path, attrs: str, message: str) -> None:
    exc = error(tmp_path, f'<launch>\n<node pkg="dronenav" type="echo" {attrs}/></launch>')
    assert message in str(exc)
    assert exc.line == 2


def test_accepted_node_attributes_that_change_nothing(tmp_path: Path) -> None:
    plan = load(
        tmp_path,
        '<launch><node name="n" pkg="dronenav" type="echo" respawn="true" required="false"'
        ' respawn_delay="2" cwd="node" output="log"/></launch>',
    )
    assert plan.nodes[0].full_name == "/n"


# --- <arg> ----------------------------------------------------------------------------------

ARGS = """
<launch>
  <arg name="map_file" default="medium0.yaml"/>
  <arg name="fixed" value="42"/>
  <arg name="derived" default="$(arg map_file)_copy"/>
  <param name="map" value="$(arg map_file)"/>
  <param name="fixed" value="$(arg fixed)"/>
  <param name="derived" value="$(arg derived)"/>
</launch>
"""


def test_arg_defaults(tmp_path: Path) -> None:
    plan = load(tmp_path, ARGS)
    assert plan.params == {"/map": "medium0.yaml", "/fixed": 42, "/derived": "medium0.yaml_copy"}
    assert plan.args == {"map_file": "medium0.yaml", "fixed": "42", "derived": "medium0.yaml_copy"}


def test_arg_override_from_the_command_line(tmp_path: Path) -> None:
    plan = load(tmp_path, ARGS, {"map_file": "gap.yaml"})
    assert plan.params["/map"] == "gap.yaml"
    assert plan.params["/derived"] == "gap.yaml_copy"


def test_arg_with_value_cannot_be_overridden(tmp_path: Path) -> None:
    exc = error(tmp_path, ARGS, {"fixed": "7"})
    assert "arg 'fixed' is fixed to '42' (value=) and cannot be set to '7'" in str(exc)
    assert exc.line == 3


def test_unknown_command_line_arg_lists_the_declared_ones(tmp_path: Path) -> None:
    exc = error(tmp_path, ARGS, {"mapfile": "gap.yaml"})
    assert "unknown arg(s) mapfile" in str(exc)
    assert "it declares: derived, fixed, map_file" in str(exc)


def test_required_arg(tmp_path: Path) -> None:
    body = '<launch>\n<arg name="goal"/>\n<param name="g" value="$(arg goal)"/></launch>'
    assert load(tmp_path, body, {"goal": "3"}).params == {"/g": 3}
    exc = error(tmp_path, body)
    assert "arg 'goal' is required but not set (pass goal:=VALUE)" in str(exc)
    assert exc.line == 3


def test_arg_errors(tmp_path: Path) -> None:
    both = error(tmp_path, '<launch><arg name="a" value="1" default="2"/></launch>')
    assert "takes value= or default=, not both" in str(both)
    twice = error(tmp_path, '<launch><arg name="a" default="1"/>\n<arg name="a"/></launch>')
    assert "arg 'a' is declared twice" in str(twice)
    assert twice.line == 2
    undeclared = error(tmp_path, '<launch><param name="p" value="$(arg nope)"/></launch>')
    assert "attribute value: $(arg nope): arg 'nope' is not declared" in str(undeclared)


# --- <param> --------------------------------------------------------------------------------


def test_param_types(tmp_path: Path) -> None:
    plan = load(
        tmp_path,
        """
        <launch>
          <param name="i" value="2"/>
          <param name="f" value="2.5"/>
          <param name="b" value="true"/>
          <param name="s" value="astar"/>
          <param name="as_str" value="2" type="str"/>
          <param name="as_double" value="2" type="double"/>
          <param name="as_bool" value="1" type="bool"/>
          <param name="as_yaml" value="{x: 1, y: [1, 2]}" type="yaml"/>
        </launch>
        """,
    )
    assert plan.params == {
        "/i": 2,
        "/f": 2.5,
        "/b": True,
        "/s": "astar",
        "/as_str": "2",
        "/as_double": 2.0,
        "/as_bool": True,
        "/as_yaml/x": 1,
        "/as_yaml/y": [1, 2],
    }
    assert type(plan.params["/as_double"]) is float


def test_param_bad_type_names_the_param(tmp_path: Path) -> None:
    exc = error(tmp_path, '<launch>\n\n<param name="rate" value="fast" type="int"/></launch>')
    assert exc.line == 3
    assert '<param name="rate">: param rate: invalid literal' in str(exc)


def test_private_param_inside_a_node(tmp_path: Path) -> None:
    plan = load(
        tmp_path,
        """
        <launch>
          <group ns="uav">
            <param name="shared" value="1"/>
            <node name="planner" pkg="dronenav" type="echo">
              <param name="safe_distance" value="2"/>
              <param name="~tilde" value="3"/>
              <param name="/absolute" value="4"/>
            </node>
          </group>
          <param name="/top" value="5"/>
          <param name="top2" value="6"/>
        </launch>
        """,
    )
    assert plan.params == {
        "/uav/shared": 1,
        "/uav/planner/safe_distance": 2,
        "/uav/planner/tilde": 3,
        "/absolute": 4,
        "/top": 5,
        "/top2": 6,
    }


def test_tilde_param_outside_a_node_goes_to_each_later_node_of_its_scope(tmp_path: Path) -> None:
    plan = load(
        tmp_path,
        """
        <launch>
          <node name="before" pkg="dronenav" type="echo"/>
          <group>
            <param name="~gain" value="3"/>
            <node name="a" pkg="dronenav" type="echo"/>
            <node name="b" pkg="dronenav" type="echo"/>
          </group>
          <node name="after" pkg="dronenav" type="echo"/>
        </launch>
        """,
    )
    assert plan.params == {"/a/gain": 3, "/b/gain": 3}


def test_later_param_overrides_earlier(tmp_path: Path) -> None:
    plan = load(
        tmp_path,
        """
        <launch>
          <param name="cage" value="{x: 1, y: 2}" type="yaml"/>
          <param name="cage/x" value="5"/>
          <param name="p" value="1"/>
          <param name="p" value="2"/>
        </launch>
        """,
    )
    assert plan.params == {"/cage/y": 2, "/cage/x": 5, "/p": 2}


def test_param_textfile_relative_to_the_launch_file(tmp_path: Path) -> None:
    (tmp_path / "notes.txt").write_text("hello\n")
    plan = load(tmp_path, '<launch><param name="notes" textfile="notes.txt"/></launch>')
    assert plan.params == {"/notes": "hello\n"}
    missing = error(tmp_path, '<launch><param name="n" textfile="absent.txt"/></launch>')
    assert "textfile" in str(missing) and "absent.txt" in str(missing)


@pytest.mark.parametrize(
    ("attrs", "message"),
    [
        ('value="1"', "missing required attribute 'name'"),
        ('name="p"', "exactly one of value= or textfile="),
        ('name="p" value="1" textfile="x"', "exactly one of value= or textfile="),
        ('name="p" command="xacro robot.urdf"', "command: not supported"),
        ('name="p" binfile="x.bin"', "binfile: not supported"),
        ('name="bad name" value="1"', "param name: invalid graph name"),
        ('name="p" valeu="1"', "unknown attribute 'valeu'; <param> takes: name, value, type"),
    ],
)
def test_bad_param_tags(tmp_path: Path, attrs: str, message: str) -> None:
    exc = error(tmp_path, f"<launch>\n<param {attrs}/>\n</launch>")
    assert message in str(exc)
    assert exc.line == 2
    assert str(tmp_path / "test.launch") in str(exc)


# --- <rosparam> -----------------------------------------------------------------------------


def test_rosparam_inline_yaml_in_a_node_and_at_top(tmp_path: Path) -> None:
    plan = load(
        tmp_path,
        """
        <launch>
          <arg name="cage_x" default="7"/>
          <rosparam>
            rate: 50
            gains: {p: 1.0, d: 0.3}
          </rosparam>
          <rosparam param="names">[a, b]</rosparam>
          <node name="safety" pkg="dronenav" type="echo">
            <rosparam subst_value="true">
              virtual_cage: {x: $(arg cage_x), y: 5}
              acceptance_range: 0.5
            </rosparam>
            <rosparam param="verbatim">$(arg cage_x)</rosparam>
          </node>
        </launch>
        """,
    )
    assert plan.params == {
        "/rate": 50,
        "/gains/p": 1.0,
        "/gains/d": 0.3,
        "/names": ["a", "b"],
        "/safety/virtual_cage/x": 7,
        "/safety/virtual_cage/y": 5,
        "/safety/acceptance_range": 0.5,
        "/safety/verbatim": "$(arg cage_x)",
    }


def test_rosparam_file_and_ns(tmp_path: Path) -> None:
    (tmp_path / "gains.yaml").write_text("p: 2\ni: 0\n")
    plan = load(tmp_path, '<launch><rosparam file="gains.yaml" ns="pid"/></launch>')
    assert plan.params == {"/pid/p": 2, "/pid/i": 0}


def test_rosparam_errors(tmp_path: Path) -> None:
    bad_yaml = error(tmp_path, "<launch>\n<rosparam>\na: [1,\nb: 2\n</rosparam></launch>")
    assert "invalid YAML" in str(bad_yaml)
    assert bad_yaml.line == 2
    scalar = error(tmp_path, "<launch><rosparam>42</rosparam></launch>")
    assert "needs a param= name" in str(scalar)
    dump = error(tmp_path, '<launch><rosparam command="dump" file="x.yaml"/></launch>')
    assert "command='dump' is not supported" in str(dump)


# --- <group>, <remap> -----------------------------------------------------------------------


def test_group_ns_nests_and_scopes_remaps(tmp_path: Path) -> None:
    plan = load(
        tmp_path,
        """
        <launch>
          <remap from="gps" to="/uav/sensors/gps"/>
          <group ns="fleet">
            <group ns="uav1">
              <remap from="input" to="goal"/>
              <node name="a" pkg="dronenav" type="echo">
                <remap from="output" to="/out"/>
              </node>
            </group>
            <node name="b" pkg="dronenav" type="echo"/>
          </group>
          <group ns="/abs">
            <node name="c" pkg="dronenav" type="echo"/>
          </group>
        </launch>
        """,
    )
    a, b, c = plan.nodes
    assert a.full_name == "/fleet/uav1/a"
    assert a.remaps == (("gps", "/uav/sensors/gps"), ("input", "goal"), ("output", "/out"))
    assert b.full_name == "/fleet/b"
    assert b.remaps == (("gps", "/uav/sensors/gps"),)
    assert c.full_name == "/abs/c"


def test_remap_errors(tmp_path: Path) -> None:
    missing = error(tmp_path, '<launch><remap from="a"/></launch>')
    assert "missing required attribute 'to'" in str(missing)
    bad = error(tmp_path, '<launch><remap from="a b" to="c"/></launch>')
    assert "from: invalid graph name" in str(bad)


def test_group_arg_is_scoped_to_the_group(tmp_path: Path) -> None:
    exc = error(
        tmp_path,
        """
        <launch>
          <group><arg name="inner" default="1"/></group>
          <param name="p" value="$(arg inner)"/>
        </launch>
        """,
    )
    assert "arg 'inner' is not declared" in str(exc)


def test_empty_ns_is_an_error(tmp_path: Path) -> None:
    assert "attribute ns is empty" in str(error(tmp_path, '<launch><group ns=""/></launch>'))


# --- if / unless ----------------------------------------------------------------------------


def test_if_and_unless(tmp_path: Path) -> None:
    body = """
    <launch>
      <arg name="sim" default="true"/>
      <node if="$(arg sim)" name="sim" pkg="dronenav" type="echo"/>
      <node unless="$(arg sim)" name="real" pkg="dronenav" type="echo"/>
      <group if="$(arg sim)"><param name="in_group" value="1"/></group>
      <param unless="1" name="never" value="$(arg undeclared)"/>
    </launch>
    """
    on = load(tmp_path, body)
    assert [n.name for n in on.nodes] == ["sim"]
    assert on.params == {"/in_group": 1}
    off = load(tmp_path, body, {"sim": "0"})
    assert [n.name for n in off.nodes] == ["real"]
    assert off.params == {}


def test_if_with_eval(tmp_path: Path) -> None:
    body = """
    <launch>
      <arg name="planner" default="astar"/>
      <arg name="safe_distance" default="1"/>
      <param if="$(eval planner == 'jps')" name="jps_only" value="1"/>
      <param name="margin" value="$(eval safe_distance * 0.5)"/>
    </launch>
    """
    assert load(tmp_path, body).params == {"/margin": 0.5}
    plan = load(tmp_path, body, {"planner": "jps", "safe_distance": "4"})
    assert plan.params == {"/jps_only": 1, "/margin": 2.0}


def test_if_errors(tmp_path: Path) -> None:
    both = error(tmp_path, '<launch><param if="1" unless="0" name="p" value="1"/></launch>')
    assert "cannot have both 'if' and 'unless'" in str(both)
    bad = error(tmp_path, '<launch><param if="yes" name="p" value="1"/></launch>')
    assert "attribute if: 'yes' is not true, false, 1 or 0" in str(bad)


# --- substitutions in context ---------------------------------------------------------------


def test_env_and_optenv_in_a_file(tmp_path: Path) -> None:
    body = """
    <launch>
      <param name="home" value="$(env DRONE_HOME)"/>
      <param name="speed" value="$(optenv DRONE_SPEED 1.0)"/>
    </launch>
    """
    assert load(tmp_path, body, DRONE_HOME="/d").params == {"/home": "/d", "/speed": 1.0}
    assert load(tmp_path, body, DRONE_HOME="/d", DRONE_SPEED="2").params["/speed"] == 2
    exc = error(tmp_path, body)
    assert "environment variable DRONE_HOME is not set" in str(exc)


def test_find_dronenav_is_the_packaged_launch_folder(tmp_path: Path) -> None:
    plan = load(tmp_path, '<launch><param name="where" value="$(find dronenav)"/></launch>')
    assert plan.params["/where"] == str(files_dir())
    assert (files_dir() / "fly.launch").is_file()


def test_dirname(tmp_path: Path) -> None:
    plan = load(tmp_path, '<launch><param name="here" value="$(dirname)"/></launch>')
    assert plan.params["/here"] == str(tmp_path.resolve())


# --- <include> ------------------------------------------------------------------------------


def test_include_with_arg_passing_ns_and_remaps(tmp_path: Path) -> None:
    write(
        tmp_path,
        "uav.launch",
        """
        <launch>
          <arg name="id"/>
          <arg name="gain" default="1"/>
          <param name="id" value="$(arg id)"/>
          <node name="echo" pkg="dronenav" type="echo">
            <param name="gain" value="$(arg gain)"/>
          </node>
        </launch>
        """,
    )
    plan = load(
        tmp_path,
        """
        <launch>
          <arg name="gain" default="4"/>
          <remap from="input" to="/goal"/>
          <include file="$(dirname)/uav.launch" ns="uav1">
            <arg name="id" value="1"/>
            <arg name="gain" value="$(arg gain)"/>
          </include>
          <include file="uav.launch" ns="uav2">
            <arg name="id" value="2"/>
          </include>
        </launch>
        """,
    )
    assert plan.params == {
        "/uav1/id": 1,
        "/uav1/echo/gain": 4,
        "/uav2/id": 2,
        "/uav2/echo/gain": 1,
    }
    assert [n.full_name for n in plan.nodes] == ["/uav1/echo", "/uav2/echo"]
    assert plan.nodes[0].remaps == (("input", "/goal"),)
    assert plan.nodes[0].file == tmp_path / "uav.launch"
    assert plan.files == (
        tmp_path / "test.launch",
        tmp_path / "uav.launch",
        tmp_path / "uav.launch",
    )


def test_include_does_not_see_the_parents_args_unless_pass_all_args(tmp_path: Path) -> None:
    write(tmp_path, "child.launch", '<launch><param name="p" value="$(arg shared)"/></launch>')
    parent = """
    <launch>
      <arg name="shared" default="9"/>
      <include file="child.launch" {extra}/>
    </launch>
    """
    exc = error(tmp_path, parent.format(extra=""))
    assert "arg 'shared' is not declared" in str(exc)
    assert "child.launch:1" in str(exc)
    assert "(included from" in str(exc) and "test.launch:3" in str(exc)
    write(
        tmp_path,
        "child.launch",
        '<launch><arg name="shared"/><param name="p" value="$(arg shared)"/></launch>',
    )
    plan = load(tmp_path, parent.format(extra='pass_all_args="true"'))
    assert plan.params == {"/p": 9}


def test_include_errors(tmp_path: Path) -> None:
    write(tmp_path, "child.launch", '<launch><arg name="a" default="1"/></launch>')
    unused = error(
        tmp_path,
        '<launch><include file="child.launch"><arg name="b" value="2"/></include></launch>',
    )
    assert "unknown arg(s) b: not declared by this file; it declares: a" in str(unused)
    missing = error(tmp_path, '<launch>\n<include file="nope.launch"/></launch>')
    assert "cannot include" in str(missing) and "nope.launch: no such file" in str(missing)
    assert missing.line == 2
    bad_child = error(
        tmp_path,
        '<launch><include file="child.launch"><param name="x" value="1"/></include></launch>',
    )
    assert "unknown tag inside <include>; known: arg" in str(bad_child)


def test_include_cycle_is_an_error(tmp_path: Path) -> None:
    write(tmp_path, "a.launch", '<launch><include file="b.launch"/></launch>')
    write(tmp_path, "b.launch", '<launch><include file="a.launch"/></launch>')
    with pytest.raises(LaunchError, match="include cycle"):
        load_launch(tmp_path / "a.launch", {})


def test_include_of_a_packaged_file_by_find(tmp_path: Path) -> None:
    plan = load(
        tmp_path,
        """
        <launch>
          <include file="$(find dronenav)/fly.launch" ns="uav1">
            <arg name="map_file" value="gap.yaml"/>
          </include>
        </launch>
        """,
    )
    assert plan.nodes[0].full_name == "/uav1/map_server"
    assert plan.params["/uav1/map_server/map_file"] == "gap.yaml"


# --- malformed files ------------------------------------------------------------------------


def test_bad_xml_names_file_and_line(tmp_path: Path) -> None:
    exc = error(tmp_path, '<launch>\n  <node name="n" pkg="dronenav" type="echo">\n</launch>\n')
    assert exc.file == tmp_path / "test.launch"
    assert exc.line == 3
    assert "malformed XML: mismatched tag" in str(exc)
    assert str(exc).startswith(f"{tmp_path / 'test.launch'}:3: ")


def test_unknown_tag(tmp_path: Path) -> None:
    exc = error(tmp_path, "<launch>\n\n  <nodes/>\n</launch>")
    assert exc.line == 3
    assert "<nodes>: unknown tag inside <launch>; known: arg, node, param" in str(exc)


@pytest.mark.parametrize("tag", ["env", "machine", "test", "master"])
def test_roslaunch_tags_that_do_not_apply_say_why(tmp_path: Path, tag: str) -> None:
    exc = error(tmp_path, f"<launch><{tag}/></launch>")
    assert f"<{tag}>: not supported:" in str(exc)


def test_unknown_tag_inside_a_node(tmp_path: Path) -> None:
    exc = error(
        tmp_path,
        '<launch><node name="n" pkg="dronenav" type="echo"><arg name="a"/></node></launch>',
    )
    assert "unknown tag inside <node>; known: remap, param, rosparam" in str(exc)


def test_missing_node_attribute(tmp_path: Path) -> None:
    exc = error(tmp_path, '<launch>\n<node name="n" pkg="dronenav"/></launch>')
    assert exc.line == 2
    assert "<node name=\"n\">: missing required attribute 'type'" in str(exc)


def test_root_must_be_launch(tmp_path: Path) -> None:
    assert "root tag must be <launch>, not <roslaunch>" in str(error(tmp_path, "<roslaunch/>"))


def test_empty_and_absent_files(tmp_path: Path) -> None:
    assert "malformed XML: no element found" in str(error(tmp_path, ""))
    with pytest.raises(LaunchError, match=r"no launch file 'nope.launch'.*packaged: fly.launch"):
        load_launch("nope.launch", {})
    with pytest.raises(LaunchError, match="is a folder"):
        load_launch(tmp_path, {})


# --- the packaged fly.launch ----------------------------------------------------------------


def test_fly_launch_defaults() -> None:
    plan = load_launch("fly.launch", {})
    assert [n.full_name for n in plan.nodes] == [
        "/map_server",
        "/path_planner",
        "/state_safety",
        "/position_controller",
        "/quadrotor_sim",
    ]
    assert all(node.args == () for node in plan.nodes)
    assert plan.params == {
        "/map_server/map_file": "medium0.yaml",
        "/path_planner/safe_distance": 1,
        "/path_planner/planner": DEFAULT_PLANNER,
    }
    assert plan.args == {
        "map_file": "medium0.yaml",
        "safe_distance": "1",
        "planner": DEFAULT_PLANNER,
        "map_source": "file",
        "unknown": "",
        "beams": "8",
        "range_max": "10.0",
        "sensor_noise": "0.0",
        "navigator": "planner",
    }


def test_fly_launch_navigator_flies_a_bug_algorithm_in_place_of_the_planner() -> None:
    plan = load_launch("fly", {"map_file": "bug_trap.yaml", "navigator": "bug1"})
    names = [n.full_name for n in plan.nodes]
    assert "/path_planner" not in names
    assert "/bug_navigator" in names and names[-1] == "/range_sensor"
    assert plan.params["/bug_navigator/algorithm"] == "bug1"
    # the sensor ray-casts the map file itself: nothing is remapped
    assert dict(next(n for n in plan.nodes if n.full_name == "/range_sensor").remaps) == {}


def test_fly_launch_sensed_builds_the_map_in_flight() -> None:
    plan = load_launch("fly", {"map_file": "gap.yaml", "map_source": "sensed", "beams": "36"})
    names = [n.full_name for n in plan.nodes]
    assert names[-2:] == ["/range_sensor", "/slam_mapping"]
    remapped = {n.full_name: dict(n.remaps) for n in plan.nodes}
    # The map file is the world the drone flies in and the sensor sees; /map is the sensed one.
    for name in ("/map_server", "/quadrotor_sim", "/range_sensor"):
        assert remapped[name] == {"/map": "/world"}, name
    assert remapped["/slam_mapping"] == {} and remapped["/path_planner"] == {}
    assert plan.params["/path_planner/unknown"] == "free"
    assert plan.params["/path_planner/replan"] == "blocked"
    assert plan.params["/range_sensor/beams"] == 36


def test_fly_launch_keeps_a_map_path_with_spaces_and_a_numeric_name(tmp_path: Path) -> None:
    plan = load_launch("fly", {"map_file": str(tmp_path / "my maps" / "1.5")})
    assert plan.params["/map_server/map_file"] == str(tmp_path / "my maps" / "1.5")


def test_fly_launch_by_bare_name_with_args() -> None:
    plan = load_launch("fly", {"map_file": "gap.yaml", "safe_distance": "2", "planner": "jps"})
    assert plan.params == {
        "/map_server/map_file": "gap.yaml",
        "/path_planner/safe_distance": 2,
        "/path_planner/planner": "jps",
    }
    with pytest.raises(LaunchError, match="unknown arg"):
        load_launch("fly", {"safe_distanc": "2"})
