"""The triaxial test's servo walls follow YADE's TriaxialStressController exactly, also while capped.

YADE moves a stress-controlled wall per step by ``0.75 min(|F - sigma A| / K, max_vel dt) + 0.8`` times its last
move: the demand is capped, then the memory added. A wall far from any grain demands more than the cap at every
step, so its speed after k steps is the geometric sum ``cap (1 - m^k) / (1 - m)`` (memory m), exactly; the plain
rule (m = 0) stays at the cap.
"""

import numpy as np
import pytest

from poregas.dem import Control, DEMSimulation, Material
from poregas.dem.triaxial import WALL_SERVO
from poregas.packing import Box


def _closing_wall(memory: float, steps: int, cap: float) -> tuple[float, float, float]:
    """(speed, distance moved, dt) of a servo wall x+ closing on nothing for ``steps`` steps."""
    r, L = 1e-3, 1e-2
    x = np.array([[2.0 * r, L / 2, L / 2]])  # far from the x+ wall: it never touches
    sim = DEMSimulation((x, np.array([r]), Box(np.full(3, L), False)), Material(young=1e8))
    sim.advance(steps, Control(wall_stress={"x+": 1e4}, gain=WALL_SERVO["gain"], memory=memory, max_wall_velocity=cap))
    s = sim.state
    return float(s.wall_vel[0, 1]), float(L - s.lengths[0]), sim.dt


@pytest.mark.parametrize("memory", [0.0, WALL_SERVO["memory"]])
def test_a_capped_servo_wall_adds_its_memory_after_the_cap(memory):
    cap, k = 0.3, 40
    speed, moved, dt = _closing_wall(memory, k, cap)
    expected = cap * (1.0 - memory**k) / (1.0 - memory) if memory else cap
    assert speed == pytest.approx(expected, rel=1e-12)
    # the wall moves at the start of each step by the last step's velocity: dt (u_0 + ... + u_(k-1)), u_0 = 0
    speeds = [cap * (1.0 - memory**j) / (1.0 - memory) if memory else cap for j in range(k)]
    speeds[0] = 0.0
    assert moved == pytest.approx(dt * sum(speeds), rel=1e-9)
