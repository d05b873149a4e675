"""Whether a dry consolidation sample carries its load step robustly: the settlement after a small force kick.

A frictional 2-D pack of 100 disks sits near the isostatic coordination (about 3.3 contacts a disk, a quarter of
the disks rattlers), and some realisations carry the load step only in a fragile state: at rest under the step
(slowly or suddenly applied, the same settlement to 0.3 %), but a small disturbance of the contact forces sets off
a rearrangement that settles them several times further. In the coupled test the fluid forces are that
disturbance (seepage and local pressure differences of 1-20 % of the mean contact force on a grain), so such a
sample keeps settling long after its excess pressure has drained: the settlement is then a property of the
contact network, not of the consolidation, and Terzaghi's drained end state cannot be met.

The probe, on the dry sample (no fluid): brought to rest at ``confining`` and stepped to ``confining + load``
as :func:`~poregas.dem.consolidation.constrained_modulus` does (settlement ``s`` of the grains touching the upper
wall), then every grain is pushed by a constant force of ``amplitude`` times the mean contact normal force in a
random direction (the forces' mean removed, so the walls' balance is kept) for ``steps`` DEM steps, released and
held ``steps`` more without it (a fragile network may give way only after the release) and let come to rest
under the same wall stress (settlement ``s_k``). ``s_k / s`` is about 1 for a sample that
carries its load and several for a fragile one, depending on the kick's directions (2-D, 100 disks, the
test's options, kick seeds 0-3, the coupled run's DEM step: 1.02, 1.02, 1.01, 1.02 on seed 1; 1.01, 3.55, 5.28,
13.7 on seed 2, which settled 14x its drained settlement in the coupled run; 1.14, 1.07, 1.05, 1.54 on seed 3;
1.02, 0.99, 1.00, 1.01 on seed 4). :func:`carries_load` takes the median over a few kicks.
"""

from __future__ import annotations

import numpy as np

from .consolidation import AXES, ConsolidationConfig, consolidated_sample, consolidation_packing, dry_rest, level
from .control import Control
from .fluid_lab import consolidate

__all__ = ["KICKS", "KICK_AMPLITUDE", "KICK_STEPS", "ROBUST_RATIO", "carries_load", "kicked_settlement"]

#: the kick's force on each grain, as a fraction of the mean contact normal force
KICK_AMPLITUDE = 0.03
#: DEM steps the kick is held (at 100 disks about 140 of the load's wave periods)
KICK_STEPS = 40_000
#: kicks (directions) a sample is tried with
KICKS = 4
#: largest median ``s_k / s`` over the kicks of a sample that carries its load step
ROBUST_RATIO = 1.5


def kicked_settlement(
    config: ConsolidationConfig,
    grains: tuple,
    dt: float,
    *,
    amplitude: float = KICK_AMPLITUDE,
    steps: int = KICK_STEPS,
    seed: int = 0,
) -> tuple[float, float]:
    """``(s, s_k)``: the dry sample's settlement under the load step, and after a force kick (module docstring).

    ``grains`` is the consolidated sample ``(x, r, box)``
    (:func:`~poregas.dem.consolidation.consolidated_sample`), ``dt`` the DEM step, ``seed`` that of the kick's
    directions. ValueError naming ``amplitude`` or ``steps`` when negative. Cost: three dry DEM rests and
    ``steps`` DEM steps (about 3 CPU s at 100 disks).
    """
    if not amplitude >= 0:
        raise ValueError(f"kicked_settlement: amplitude must be >= 0, got {amplitude!r}")
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 0:
        raise ValueError(f"kicked_settlement: steps must be an integer >= 0, got {steps!r}")
    sim, ids, h0 = dry_rest(config, grains, dt)
    top = f"{AXES[grains[2].dim - 1]}+"
    target = config.confining + config.load
    control = Control(wall_stress={top: target})
    consolidate(sim, control, {f"wall_stress_{top}": target})
    settled = h0 - level(sim.state.x, ids, sim.state)
    force = np.random.default_rng(seed).normal(size=sim.state.x.shape)
    force *= amplitude * float(np.abs(sim.contacts().normal_force).mean()) / np.linalg.norm(force, axis=1)[:, None]
    force -= force.mean(axis=0)
    sim.advance(int(steps), control, external_force=force, return_row=False)
    sim.advance(int(steps), control, return_row=False)  # released: a fragile network may give way only now
    consolidate(sim, control, {f"wall_stress_{top}": target})
    return settled, h0 - level(sim.state.x, ids, sim.state)


def carries_load(config: ConsolidationConfig, kicks: int = KICKS) -> tuple[bool, np.ndarray]:
    """Whether the test's dry sample carries its load step: the median ``s_k / s`` of ``kicks`` kicks (seeds
    ``0 .. kicks - 1``) below :data:`ROBUST_RATIO`; ``(verdict, the ratios)``. The sample is
    :func:`~poregas.dem.consolidation.consolidated_sample` of ``config``, at its dry DEM step. Cost: the sample
    and ``kicks`` probes (about 10 CPU s at 100 disks and 4 kicks)."""
    if isinstance(kicks, bool) or not isinstance(kicks, (int, np.integer)) or kicks < 1:
        raise ValueError(f"carries_load: kicks must be an integer >= 1, got {kicks!r}")
    grains, dt = consolidated_sample(config, consolidation_packing(config))
    ratios = np.array([np.divide(*kicked_settlement(config, grains, dt, seed=k)[::-1]) for k in range(kicks)])
    return bool(np.median(ratios) < ROBUST_RATIO), ratios
