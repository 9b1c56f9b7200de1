"""Quadrotor physics: a point mass with thrust along a lagging body axis, drag, gravity, ground.

The model is deliberately small but honest about what makes a multirotor lag its commands:

* an inner loop turns a world-frame velocity command (m/s) into a desired acceleration, hence a
  desired thrust vector (newtons): its direction gives the desired roll and pitch (clipped to
  ``max_tilt``), its projection on the current body axis the thrust, clipped to ``max_thrust``;
* roll and pitch follow the desired tilt with a first-order lag of time constant
  ``attitude_tau`` (seconds), yaw follows the commanded yaw rate;
* the body accelerates by ``(thrust * body_z - drag * v) / mass - g``;
* the ground (z = 0) stops any downward motion; a drone on the ground that is not lifting off
  stays put.

Everything is in SI units in the world frame (x east, y north, z up, metres), integrated with a
fixed step (semi-implicit Euler) so that a run is exactly reproducible. This module knows
nothing of topics or nodes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

#: Standard gravity, m/s^2.
GRAVITY = 9.80665

#: The simulated drone's radius for obstacle contact, metres: a disc of this radius around its
#: x, y touching an occupied cell is a collision.
DRONE_RADIUS = 0.2


@dataclass(frozen=True, slots=True)
class QuadrotorParams:
    """Physical constants of the simulated quadrotor.

    Attributes:
        mass: kilograms.
        max_thrust: the most the rotors can push together, newtons.
        drag: linear drag coefficient, N per m/s (the same on every axis).
        attitude_tau: time constant of the roll/pitch response, seconds.
        max_tilt: largest roll or pitch the inner loop will command, radians.
        velocity_gain: gain of the inner velocity loop, 1/s (desired acceleration per m/s of
            velocity error).
        step: fixed integration step, seconds (1/200 s by default).
    """

    mass: float = 1.0
    max_thrust: float = 25.0
    drag: float = 0.3
    attitude_tau: float = 0.12
    max_tilt: float = 0.6
    velocity_gain: float = 3.0
    step: float = 0.005

    def __post_init__(self) -> None:
        for name in ("mass", "max_thrust", "attitude_tau", "max_tilt", "velocity_gain", "step"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive finite number, got {value!r}")
        if not (math.isfinite(self.drag) and self.drag >= 0):
            raise ValueError(f"drag must be >= 0 N/(m/s), got {self.drag!r}")
        if self.max_tilt >= math.pi / 2:
            raise ValueError(f"max_tilt must be below pi/2 rad, got {self.max_tilt!r}")
        if self.max_thrust <= self.mass * GRAVITY:
            raise ValueError(
                f"max_thrust {self.max_thrust} N cannot lift mass {self.mass} kg "
                f"(needs more than {self.mass * GRAVITY:.2f} N)"
            )


@dataclass(frozen=True, slots=True)
class QuadrotorState:
    """Where the quadrotor is and how it moves (metres, m/s, radians)."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    vz: float = 0.0
    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0
    thrust: float = 0.0
    on_ground: bool = True


@dataclass(frozen=True, slots=True)
class VelocityCommand:
    """What the position controller asks for: world-frame velocity (m/s), yaw rate (rad/s)."""

    vx: float = 0.0
    vy: float = 0.0
    vz: float = 0.0
    yaw_rate: float = 0.0


@dataclass(frozen=True, slots=True)
class StepEvents:
    """What happened during one step: ``touchdown_speed`` is the downward speed (m/s) at which
    the drone met the ground in this step, 0 when it did not."""

    touchdown_speed: float = 0.0


def _clip(value: float, low: float, high: float) -> float:
    return low if value < low else high if value > high else value


def _finite_or_zero(value: float) -> float:
    # A NaN command must not poison the state: it is treated as "no motion requested".
    return value if math.isfinite(value) else 0.0


def desired_force(
    state: QuadrotorState, command: VelocityCommand, params: QuadrotorParams
) -> tuple[float, float, float]:
    """The thrust vector (newtons, world frame) that would drive the velocity toward ``command``
    at ``velocity_gain``, the drag the body will feel fed forward, never pulling downwards."""
    k, m = params.velocity_gain, params.mass
    ax = k * (_finite_or_zero(command.vx) - state.vx) + params.drag * state.vx / m
    ay = k * (_finite_or_zero(command.vy) - state.vy) + params.drag * state.vy / m
    az = k * (_finite_or_zero(command.vz) - state.vz) + params.drag * state.vz / m
    # A free fall is the most a quadrotor can do: the rotors never pull downwards.
    return m * ax, m * ay, max(m * (az + GRAVITY), 1e-6)


def tilt_for(force: tuple[float, float, float], yaw: float, max_tilt: float) -> tuple[float, float]:
    """The (roll, pitch) in radians that points the body's up axis along ``force`` at heading
    ``yaw``, each clipped to ``max_tilt`` (ZYX Euler angles: positive roll tips toward -y)."""
    fx, fy, fz = force
    cy, sy = math.cos(yaw), math.sin(yaw)
    forward = fx * cy + fy * sy
    left = fx * sy - fy * cy
    pitch = _clip(math.atan2(forward, fz), -max_tilt, max_tilt)
    roll = _clip(math.atan2(left, math.hypot(forward, fz)), -max_tilt, max_tilt)
    return roll, pitch


def body_z(roll: float, pitch: float, yaw: float) -> tuple[float, float, float]:
    """The body's up axis in the world frame for ZYX Euler angles (radians)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return (cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr)


def step(
    state: QuadrotorState, command: VelocityCommand, params: QuadrotorParams
) -> tuple[QuadrotorState, StepEvents]:
    """Advance ``state`` by one fixed step of ``params.step`` seconds under ``command``."""
    dt = params.step
    fx, fy, fz = desired_force(state, command, params)
    roll_cmd, pitch_cmd = tilt_for((fx, fy, fz), state.yaw, params.max_tilt)
    # Exact solution of the first-order lag over one step (stable for any dt).
    blend = math.exp(-dt / params.attitude_tau)
    roll = roll_cmd + (state.roll - roll_cmd) * blend
    pitch = pitch_cmd + (state.pitch - pitch_cmd) * blend
    yaw = math.remainder(state.yaw + _finite_or_zero(command.yaw_rate) * dt, math.tau)
    zx, zy, zz = body_z(roll, pitch, yaw)
    # Thrust is what the desired force needs along the axis the body actually has.
    thrust = _clip(fx * zx + fy * zy + fz * zz, 0.0, params.max_thrust)
    m, c = params.mass, params.drag
    ax = (thrust * zx - c * state.vx) / m
    ay = (thrust * zy - c * state.vy) / m
    az = (thrust * zz - c * state.vz) / m - GRAVITY
    vx, vy, vz = state.vx + ax * dt, state.vy + ay * dt, state.vz + az * dt
    x, y, z = state.x + vx * dt, state.y + vy * dt, state.z + vz * dt
    touchdown = 0.0
    on_ground = False
    if z <= 0.0:
        z = 0.0
        if vz < 0.0:
            if not state.on_ground:
                touchdown = -vz
            vz = 0.0
        # Resting on the ground: friction holds it until the thrust lifts it.
        if thrust * zz <= m * GRAVITY:
            vx = vy = vz = 0.0
            on_ground = True
    new = QuadrotorState(x, y, z, vx, vy, vz, roll, pitch, yaw, thrust, on_ground)
    return new, StepEvents(touchdown_speed=touchdown)


class Quadrotor:
    """A quadrotor that integrates :func:`step` at its fixed step whatever the caller's period.

    ``advance(seconds)`` runs as many whole steps as fit in the time accumulated so far, so the
    trajectory depends only on the command history, not on how often it is called.
    """

    def __init__(self, params: QuadrotorParams, state: QuadrotorState | None = None) -> None:
        self.params = params
        self.state = state or QuadrotorState()
        self.command = VelocityCommand()
        self.max_touchdown_speed = 0.0
        self._pending = 0.0

    def set_command(self, command: VelocityCommand) -> None:
        self.command = command

    def advance(self, seconds: float) -> list[StepEvents]:
        """Integrate ``seconds`` of flight; return the events of the steps that had any."""
        if not (math.isfinite(seconds) and seconds >= 0):
            raise ValueError(f"cannot advance by {seconds!r} seconds")
        self._pending += seconds
        events: list[StepEvents] = []
        dt = self.params.step
        # A small tolerance keeps 0.01 s from being 1.9999 steps of 0.005 s.
        while self._pending >= dt - 1e-9:
            self._pending -= dt
            self.state, event = step(self.state, self.command, self.params)
            if event.touchdown_speed > 0:
                self.max_touchdown_speed = max(self.max_touchdown_speed, event.touchdown_speed)
                events.append(event)
        return events

    def reset(self, state: QuadrotorState) -> None:
        self.state = replace(state)
        self.command = VelocityCommand()
        self._pending = 0.0
