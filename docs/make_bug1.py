"""Draw docs/bug1_trap.png: Bug 1 flown on bug_trap through the whole stack (simulated time).

Run: python docs/make_bug1.py
The map as ``dronenav map show --png`` draws it, the track flown (blue, from the mission's
report), the hit point (red) and the leave point (green), the start and the goal.
"""

from __future__ import annotations

import logging
from pathlib import Path

from PIL import ImageDraw

from dronenav.maps import load_map, world_bounds
from dronenav.maps.render import render_image
from dronenav.stack import MissionConfig, run_mission

SIZE = 640
#: render_image's margins left of and above the plot, pixels.
LEFT, TOP = 64, 16


def main() -> None:
    logging.basicConfig(level=logging.CRITICAL)
    goal = (0.0, 10.0, 5.0)
    report = run_mission(MissionConfig("bug_trap", [goal], navigator="bug1", timeout_s=600.0))
    (leg,) = report.goals
    grid = load_map("bug_trap")
    x0, y0, x1, y1 = world_bounds(grid)
    ppm = SIZE / max(x1 - x0, y1 - y0)

    def px(x: float, y: float) -> tuple[float, float]:
        return (LEFT + (x - x0) * ppm, TOP + (y1 - y) * ppm)

    image = render_image(grid, SIZE)
    draw = ImageDraw.Draw(image)
    draw.line([px(x, y) for x, y in leg.path], fill=(40, 90, 220), width=3)
    account = leg.navigator or {}

    def dot(x: float, y: float, colour: tuple[int, int, int], label: str) -> None:
        cx, cy = px(x, y)
        draw.ellipse([cx - 7, cy - 7, cx + 7, cy + 7], fill=colour, outline="black")
        draw.text((cx + 10, cy - 6), label, fill="black")

    dot(0.0, 0.0, (120, 120, 120), "start")
    dot(goal[0], goal[1], (250, 200, 0), "goal")
    for x, y in account.get("hit_points", []):
        dot(x, y, (220, 30, 30), f"hit ({x:.1f}, {y:.1f})")
    for x, y in account.get("leave_points", []):
        dot(x, y, (30, 170, 60), f"leave ({x:.1f}, {y:.1f})")
    draw.text(
        (LEFT + 8, TOP + 8),
        f"Bug 1: flown {leg.flown_m:.1f} m in {leg.sim_time_s:.1f} s, "
        f"{report.collisions} collisions",
        fill="black",
    )
    out = Path(__file__).with_name("bug1_trap.png")
    image.save(out)
    print(f"wrote {out}: flown {leg.flown_m:.2f} m, {leg.sim_time_s:.2f} s simulated")


if __name__ == "__main__":
    main()
