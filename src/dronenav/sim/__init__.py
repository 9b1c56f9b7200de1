"""Simulation: the quadrotor's physics and the obstacle world, nothing above them.

* :mod:`dronenav.sim.quadrotor`: rigid-body point-mass physics with a lagging attitude, clipped
  thrust, drag, gravity and ground contact, integrated at a fixed step.
* :mod:`dronenav.sim.world`: obstacle columns over a map's occupied cells: contact and
  clearance in metres.

The package is a pure layer: it imports none of the graph, nodes, launch, stack, web or cli
(the quadrotor_sim node wraps it; headless missions live in :mod:`dronenav.stack.mission`).
"""
