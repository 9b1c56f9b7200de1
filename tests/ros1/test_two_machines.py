"""Two machines' worth: the master and the simulator in one network namespace, the planner in
another, joined by a virtual Ethernet pair and nothing else, with ``ROS_IP`` and
``ROS_MASTER_URI`` set as on two real machines. The test makes the namespaces with
``ip netns`` (it needs root) and removes them again."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

from tests.ros1.lab import DRONENAV, child, ros_env, rospy_script
from tests.ros1.roscore import require_ros1
from tests.support import require

pytestmark = [pytest.mark.slow, pytest.mark.timeout(400)]

MASTER_PORT = 21311  # the namespace's own port space: nothing else listens there


@dataclass(frozen=True)
class Machine:
    netns: str
    ip: str

    def run(self, argv: list[str]) -> list[str]:
        """``argv`` run inside this machine's namespace."""
        return ["ip", "netns", "exec", self.netns, *argv]


def _ip(*argv: str) -> None:
    subprocess.run(["ip", *argv], check=True, capture_output=True, timeout=30)


def _can_make_namespaces() -> bool:
    if shutil.which("ip") is None or os.geteuid() != 0:
        return False
    probe = f"dnprobe{os.getpid()}"
    made = subprocess.run(["ip", "netns", "add", probe], capture_output=True, timeout=30)
    if made.returncode != 0:
        return False
    subprocess.run(["ip", "netns", "del", probe], capture_output=True, timeout=30)
    return True


@pytest.fixture
def machines() -> Iterator[tuple[Machine, Machine]]:
    """Two namespaces joined by a veth pair: 10.213.N.1 (a) and 10.213.N.2 (b)."""
    require_ros1()
    require(_can_make_namespaces(), "network namespaces (root and `ip netns`, from iproute2)")
    tag = os.getpid() % 100_000
    subnet = f"10.213.{tag % 250}"
    a, b = Machine(f"dn{tag}a", f"{subnet}.1"), Machine(f"dn{tag}b", f"{subnet}.2")
    try:
        for machine in (a, b):
            _ip("netns", "add", machine.netns)
        _ip("link", "add", f"dnv{tag}a", "type", "veth", "peer", "name", f"dnv{tag}b")
        for machine, end in ((a, f"dnv{tag}a"), (b, f"dnv{tag}b")):
            _ip("link", "set", end, "netns", machine.netns)
            _ip("netns", "exec", machine.netns, "ip", "addr", "add", f"{machine.ip}/24", "dev", end)
            _ip("netns", "exec", machine.netns, "ip", "link", "set", end, "up")
            _ip("netns", "exec", machine.netns, "ip", "link", "set", "lo", "up")
        yield a, b
    finally:
        for machine in (a, b):  # removing a namespace removes its end of the pair
            subprocess.run(["ip", "netns", "del", machine.netns], capture_output=True, timeout=30)


HALF_THE_LAB = """<launch>
  <node name="map_server" pkg="dronenav" type="map_server">
    <param name="map_file" value="gap.yaml"/>
  </node>
  <node name="state_safety" pkg="dronenav" type="state_safety"/>
  <node name="position_controller" pkg="dronenav" type="position_controller"/>
  <node name="quadrotor_sim" pkg="dronenav" type="quadrotor_sim"/>
</launch>
"""


def test_the_planner_on_another_machine_flies_the_drone(
    machines: tuple[Machine, Machine], tmp_path: Path
) -> None:
    a, b = machines
    master = f"http://{a.ip}:{MASTER_PORT}"
    on_a = ros_env(master, tmp_path / "a", ROS_IP=a.ip)
    on_b = ros_env(master, tmp_path / "b", ROS_IP=b.ip)
    launch = tmp_path / "half.launch"
    launch.write_text(HALF_THE_LAB)
    roscore = a.run(["roscore", "-p", str(MASTER_PORT)])
    with child(roscore, on_a, "roscore on a") as core:
        core.out.wait_for("started core service", timeout_s=60)
        lab = a.run([*DRONENAV, "launch", str(launch), "--ros1", "--no-bridge"])
        planner = b.run([sys.executable, "-m", "dronenav.stack.ros1.node", "path_planner",
                         "_safe_distance:=2"])  # fmt: skip
        with child(lab, on_a, "lab on a") as sim, child(planner, on_b, "planner on b") as plan:
            sim.out.wait_for("started 4 node(s)", timeout_s=240)
            deadline = time.monotonic() + 240
            while True:  # the planner, on b, registers with the master on a
                nodes = subprocess.run(
                    a.run(["rosnode", "list"]), env=on_a, capture_output=True, text=True,
                    timeout=30,
                ).stdout.split()  # fmt: skip
                if "/path_planner" in nodes:
                    break
                assert plan.process.poll() is None, plan.out.rest()
                assert time.monotonic() < deadline, f"no /path_planner: {nodes}"
                time.sleep(1.0)
            assert {"/map_server", "/quadrotor_sim", "/state_safety"} <= set(nodes), nodes
            # the planner's rospy node gives the master b's address
            info = subprocess.run(
                a.run(["rosnode", "info", "/path_planner"]), env=on_a, capture_output=True,
                text=True, timeout=30,
            ).stdout  # fmt: skip
            assert f"http://{b.ip}:" in info, info
            with child(a.run(rospy_script("gps_probe.py", "-2", "-1", "5", "0.5", "150")), on_a,
                       "probe on a") as probe:  # fmt: skip
                probe.out.wait_for("listening", timeout_s=30)
                goal = ["rostopic", "pub", "-1", "/uav/input/goal", "geometry_msgs/Vector3",
                        "{x: -2, y: -1, z: 5}"]  # fmt: skip
                subprocess.run(b.run(goal), env=on_b, check=True, capture_output=True, timeout=60)
                reached = probe.out.wait_for(" ", timeout_s=170)
            assert reached.startswith("reached"), f"{reached}\n{plan.out.text}\n{sim.out.text}"
            assert "planned" in plan.out.wait_for("planned", timeout_s=10)
            assert plan.interrupt() == 0
            assert sim.interrupt() == 0
