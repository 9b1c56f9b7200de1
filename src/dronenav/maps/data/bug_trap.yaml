# bug_trap: 30 x 30 m, a cup open towards the start, between the start and the goal.
# Start (0, 0), goal (0, 10): the goal is straight above, behind the cup's bottom
# (y = 6 m); the cup's sides run down to y = -3 m, past the start. Bug 1 heads for the
# goal, hits the inside of the cup, and must follow the whole boundary (inside and
# outside) before leaving from its closest point: 132.1 m flown in all (dronenav mission
# --navigator bug1), while a planned path around one side is about 35 m.
image: bug_trap.pgm
mode: trinary
resolution: 1.0
origin: [-15.0, -15.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
