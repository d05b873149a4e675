"""Side by side: the triaxial test of poregas (``poregas.dem.triaxial_job``) and of YADE 2023.02 on the same packing.

One jammed periodic pack of equal spheres is made with ``generate_packing`` and
written once (17 digits); both codes read that file, put the grains in six rigid
walls at the grains' bounding box (``poregas.dem.triaxial.wall_sample``;
YADE ``utils.aabbWalls``; the grain-wall friction is the grains' ``--friction``, as in
poregas's engine, unless ``--wall-friction`` says otherwise), consolidate isotropically to the confining stress by
servo walls until every wall stress is within 1 % and the unbalanced force ratio
is below 0.01 (with the grain friction ``--consolidation-friction``, default 0:
``poregas dem triaxial``'s default for wall samples), then switch to ``--friction`` and shorten the z axis at a constant wall speed (engineering
strain rate) with the lateral walls servo'd to the confining stress. The same
material and contact law in both (``FrictMat`` + ``Law2_ScGeom_FrictPhys_CundallStrack``:
``kn = 2 E r1 r2 / (r1 + r2)``, ``kn = E r`` on a wall, ``ks = stiffness_ratio kn``,
Coulomb friction, Cundall local damping, rotation on, no gravity). What differs
by default (each code's own choices): the time step (poregas ``0.2 sqrt(m/k)``, YADE
``dt_safety * PWaveTimeStep()``), a contact's relative velocity (YADE's
``avoidGranularRatcheting`` takes the radii as lever arms, poregas ``r - overlap/2``,
the arm YADE's torques use too), the servo's wall stiffness (poregas's
``Control(gain=0.75, memory=0.8)``, ``poregas.dem.triaxial.WALL_SERVO``, is YADE's
``TriaxialStressController`` rule with the stiffness summed every step rather than
every tenth), the start of the axial loading (YADE's ``strainDamping`` 0.99 brings
the walls to speed in about 100 steps, poregas at once) and the cap on a servo wall's
demanded speed (YADE ``max_vel`` 1 m/s, poregas 1e-3 mean radii per step times the gain;
both cap the demand and then add the memory of the last move). ``--matched`` runs YADE on
poregas's choice of all five (``--same-dt`` the time step alone).

The servo's cap decides where the consolidation ends: a wall sample consolidated without
friction never stops creeping (its grains slide into denser arrangements at constant
stress: porosity 0.40894 -> 0.40877 over 2,000 steps at 1,000 spheres, in both codes), so
the first check where the unbalanced force is below 0.01 sets how long it creeps before the
loading. poregas capped the sum of demand and memory (its walls closed at most at the cap,
YADE's at up to 3.75 times its own): its unbalanced force fell more slowly (0.013 against
0.008 after 400 steps on the seed-1 pack), its consolidation ended later on 8 of 9 packs
(2,500 steps against YADE's 400 on seed 1, the creep in between), and its samples peaked
later and dilated more. With YADE's order both end together (400 / 400, 2,450 / 2,400).

Where the consolidation ends is a chance event on a pack that creeps. Both codes stop at the first check (every
poregas record, 50 steps here: ``--matched`` gives YADE the same ``check_every``) where every wall stress is within
1 % of s3 and the unbalanced force (the net force before local damping over the mean contact force, YADE's
``unbalancedForce()``) is below 0.01. On the 2,000-sphere seed-5 pack both codes' porosity agrees within 1e-6 for
the first 2,000 steps, then the two trajectories part (chaos) while the pack creeps from porosity 0.39803 to 0.3966
with the unbalanced force between 0.01 and 0.05; the first dip below 0.01 came at 12,850 steps in YADE and 14,400 in
poregas. Neither is wrong: the rule is the same, its outcome is a first passage of a fluctuating signal. Packs that
do not creep can part too: at the crossing the two codes' unbalanced forces on states 3e-6 apart in porosity differ
by up to 20 % either way (2,000 spheres, seed 2, step 300: poregas 0.0093, YADE 0.0115, so 300 steps against 900;
1,000 spheres, seed 1, step 400: 0.0104 against 0.0084).
``--same-consolidation`` makes YADE consolidate for exactly poregas's steps.

The comparison (:data:`TARGET`, :data:`ENSEMBLE_SE`): the peak deviator stress per pack,
and, over the packs of ``--seeds``, the means of the volumetric strain at the peak
(:func:`ensemble`). The latter is not a per-pack quantity: the peak of a dense sample
is a flat top along which the sample dilates at 0.6-1.2 volumetric per axial strain,
so the round-off of one code (a pack moved by 1e-12) moves it by 10-46 % at 2,000
spheres and by 6 % to a factor 2 at 1,000, for peak deviators within 0.6 %.

Prints both summaries side by side with the relative differences of the peak
deviator stress and of the volumetric strain at the peak (the issue's target:
within 10 %; the peak's strains of both curves by one function,
``poregas.dem.triaxial.peak``: the vertex of a parabola fitted to the records
within 5 % of the largest deviator, beside the largest record's, ``*_at_max``), poregas's volumetric strain at YADE's peak axial strain (the same
comparison with the peak's position, which the noise of a flat peak moves, taken
from the reference) and the rms gap between the curves, and writes to ``--out``: ``comparison.json``, both curves
(``poregas_triaxial.csv``, ``yade_triaxial.csv``), the pack (``pack.xyzr``) and
``dem_vs_yade.png`` (deviator and volumetric strain against axial strain, both
codes). Run::

    apt-get install -y yade            # once (Debian 2023.02)
    NUMBA_THREADING_LAYER=omp NUMBA_NUM_THREADS=1 python benchmarks/dem_vs_yade.py --n 1000 --seed 1 --out /tmp/dem_vs_yade

About 1,000 grains take a minute or two per code on one thread. ``--seeds 1 2 3``
runs several packs and prints the mean relative differences and :func:`ensemble`'s
comparison too; runs of other seeds may share ``--out`` (each seed's folder holds its
``comparison.json``). ``--reanalyse`` reads the curves runs wrote under ``--out`` and
compares their peaks again, per seed and over the seeds, without running either code.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from yade_dem import write_yade_packing, yade_triaxial, yade_version

TARGET = 0.10  # the tolerance on both compared quantities
#: The comparison of a quantity that round-off moves within one code (the volumetric strain at the peak of a flat
#: top: 20-110 % between two runs of one code on packs 1e-12 apart) is over packs, not per pack: the means over
#: the seeds within TARGET, and the mean paired difference within this many standard errors of zero.
ENSEMBLE_SE = 2.0
COMPARED = ("peak_deviator_stress", "volumetric_strain_at_peak")
#: The peak's strains of the largest record alone (the old comparison; ill-conditioned on a flat top).
AT_MAX = ("axial_strain_at_max", "volumetric_strain_at_max")
SHOWN = ("n_grains", "dt", "consolidation_steps", "steps", "seconds", "porosity_start", "coordination_start",
         "peak_deviator_stress", "axial_strain_at_peak", "volumetric_strain_at_peak", *AT_MAX,
         "peak_friction_angle_deg",
         "residual_friction_angle_deg", "final_volumetric_strain", "max_confining_error")


class _Consolidation:
    """A triaxial schedule cut at the end of its consolidation (the driver's schedule protocol)."""

    def __init__(self, schedule) -> None:
        self.schedule = schedule

    def next(self, model, done: int):
        if self.schedule.start_row(model.state.rows) is not None:
            return None
        return self.schedule.next(model, done)

    def total(self) -> None:
        return None


def dense_sample(pack, args):
    """``pack`` in its walls consolidated without friction to the confining stress: a dense, finite pack.

    The usual way to a dense sample (YADE's triaxial tutorial, PFC's): friction
    off while the walls close, so the grains rearrange to a dense state; the test
    then runs with friction from this pack. The walls of the new pack are its
    grains' bounding box again (both codes put them there). poregas's engine does
    the consolidation (the same for both codes afterwards).
    """
    from poregas.dem import DEMSimulation, Material
    from poregas.dem.triaxial import TriaxialSchedule, wall_sample
    from poregas.packing import Box, Packing

    sample = wall_sample(pack)
    mat = Material(density=args.density, young=args.young, stiffness_ratio=args.stiffness_ratio, friction=0.0,
                   local_damping=args.damping)
    sim = DEMSimulation(sample, mat, steps_per_record=100)
    sched = TriaxialSchedule(args.confining, 2, 1.0, args.axial_strain, periodic=False, dim=3, steps_per_record=100,
                             wall_speed_cap=1e-3 * float(sample.mean_radius) / sim.dt)
    sim.run(_Consolidation(sched))
    x = np.array(sim.state.x, dtype=float)
    r = sample.radii
    lo = (x - r[:, None]).min(axis=0)
    hi = (x + r[:, None]).max(axis=0)
    return Packing(x, r.copy(), Box(hi - lo, periodic=False, origin=lo))


def residual_angle(curve: dict, fraction: float) -> float:
    """Mean mobilised friction angle over the records with axial strain >= (1 - fraction) x the final one."""
    ea, q, s3 = (np.asarray(curve[k], float) for k in ("axial_strain", "deviator_stress", "confining_stress"))
    tail = ea >= (1.0 - fraction) * ea[-1]
    return float(np.degrees(np.arcsin(q[tail] / (q[tail] + 2.0 * s3[tail]))).mean())


def poregas_side(pack_file: Path, args) -> tuple[dict, dict]:
    """poregas's triaxial job on the pack file: (curve, summary)."""
    from poregas.dem.job import TriaxialConfig, triaxial_job

    config = TriaxialConfig(dim=3, packing=str(pack_file), confining=args.confining, friction=args.friction,
                            axial_strain=args.axial_strain, strain_rate=args.strain_rate, young=args.young,
                            density=args.density, stiffness_ratio=args.stiffness_ratio, damping=args.damping,
                            wall_friction=args.wall_friction, consolidation_friction=args.consolidation_friction,
                            cell="walls")
    t = time.perf_counter()
    res = triaxial_job(config)
    wall = time.perf_counter() - t
    curve = {k: np.asarray(v) for k, v in res.curve.items()}
    s = res.summary()
    s["wall_seconds"] = wall
    s["coordination_start"] = float(curve["coordination"][0])
    s["final_volumetric_strain"] = float(curve["volumetric_strain"][-1])
    return curve, s


def yade_model(args, ps: dict) -> dict:
    """YADE's options that differ from poregas's model: its own (default) or, with ``--matched``, poregas's.

    poregas takes a contact's relative velocity at lever arms ``r - overlap/2`` (YADE's
    ``avoidGranularRatcheting`` takes the radii), sums the servo's wall stiffness every
    step (YADE every tenth), moves the axial walls at full speed from the first step
    (YADE's ``strainDamping`` 0.99 reaches it in about 100 steps) and caps a servo wall's
    demanded speed at ``ps["wall_speed_cap"]`` (1e-3 mean radii per step; YADE's ``max_vel``
    1 m/s before its gain 0.75, so ``max_vel = cap / gain`` is poregas's cap; YADE scales it
    by ``3 L_axis / (Lx + Ly + Lz)``, 0.98-1.02 on these samples) and checks the end of the consolidation at every
    record (``ps["steps_per_record"]`` steps; YADE's script every 100 by default). ``ps``: poregas's summary.
    With ``--same-consolidation`` YADE consolidates for exactly poregas's ``consolidation_steps`` (the end of the
    consolidation decided once, by poregas's check).
    """
    if args.matched:
        model = {"avoid_ratcheting": False, "stiffness_update_interval": 1, "strain_damping": 0.0,
                 "max_vel": ps["wall_speed_cap"] / ps["servo_gain"], "check_every": int(ps["steps_per_record"])}
    else:
        model = {"avoid_ratcheting": True, "stiffness_update_interval": 10, "strain_damping": 0.99, "max_vel": 1.0,
                 "check_every": 100}
    if args.same_consolidation:
        model["consolidation_steps"] = int(ps["consolidation_steps"])
    return model


def yade_side(pack_file: Path, args, rate: float, ps: dict, out: Path) -> tuple[dict, dict]:
    """YADE's triaxial on the pack file: (curve, summary), with the poregas summary's derived keys (``ps``: poregas's
    summary on the same pack, whose dt and servo cap ``--same-dt`` / ``--matched`` give YADE)."""
    dt = ps["dt"] if args.same_dt else None
    t = time.perf_counter()
    res = yade_triaxial(pack_file, confining=args.confining, strain_rate=rate, axial_strain_end=args.axial_strain,
                        young=args.young, stiffness_ratio=args.stiffness_ratio, friction=args.friction,
                        density=args.density, local_damping=args.damping, wall_friction=args.wall_friction, dt=dt,
                        dt_safety=args.yade_dt_safety, record_every=args.yade_record_every, rattler_below=3,
                        consolidation_friction=args.consolidation_friction, **yade_model(args, ps),
                        out_dir=out, timeout=args.timeout)
    from poregas.dem.triaxial import peak

    s = dict(res.summary)
    s["wall_seconds"] = time.perf_counter() - t
    c = {k: np.asarray(v) for k, v in res.curve.items()}
    s.update(peak(c["axial_strain"], c["deviator_stress"], c["volumetric_strain"]))  # poregas's definition
    s["porosity_start"] = s["consolidation"]["porosity"]
    s["coordination_start"] = float(c["coordination"][0])
    s["final_volumetric_strain"] = float(c["volumetric_strain"][-1])
    s["residual_friction_angle_deg"] = residual_angle(c, 0.2)
    s["max_confining_error"] = float(np.max(np.abs(c["confining_stress"] / args.confining - 1.0)))
    return c, s


def curve_differences(pc: dict, yc: dict, peak_strain: float) -> dict:
    """The two curves on a common axial-strain grid (linear interpolation, 400 points).

    ``volumetric_strain_at_reference_peak``: poregas's volumetric strain at YADE's
    peak axial strain (the volumetric strain at the peak with the peak's position
    taken from the reference, which the noise of a flat peak moves by a few 0.1 %
    of axial strain); ``rms_deviator`` over YADE's peak deviator and
    ``rms_volumetric`` over YADE's largest |volumetric strain|: the root-mean-square
    gap between the curves.
    """
    ep, ey = np.asarray(pc["axial_strain"], float), np.asarray(yc["axial_strain"], float)
    grid = np.linspace(0.0, min(ep[-1], ey[-1]), 400)

    def on_grid(c, e, k):
        return np.interp(grid, e, np.asarray(c[k], float))

    qp, qy = on_grid(pc, ep, "deviator_stress"), on_grid(yc, ey, "deviator_stress")
    vp, vy = on_grid(pc, ep, "volumetric_strain"), on_grid(yc, ey, "volumetric_strain")
    return {
        "volumetric_strain_at_reference_peak": float(np.interp(peak_strain, ep, np.asarray(pc["volumetric_strain"]))),
        "rms_deviator": float(np.sqrt(np.mean((qp - qy) ** 2)) / np.max(qy)),
        "rms_volumetric": float(np.sqrt(np.mean((vp - vy) ** 2)) / np.max(np.abs(vy))),
    }


PEAK_KEYS = ("peak_deviator_stress", "axial_strain_at_peak", "volumetric_strain_at_peak", *AT_MAX)


def perturbed(pack, k: int, scale: float = 1e-12):
    """``pack`` with every centre moved by a relative ``scale`` (round-off size; seed ``k``): the same test, another
    realisation of its chaos."""
    from poregas.packing import Box, Packing

    rng = np.random.default_rng(1000 + k)
    x = pack.centers * (1.0 + scale * rng.uniform(-1.0, 1.0, pack.centers.shape))
    return Packing(x, pack.radii.copy(), Box(pack.box.lengths.copy(), periodic=pack.box.periodic.copy(),
                                             origin=pack.box.origin.copy()))


def round_off_spread(pack, args, rate: float, folder: Path, ps: dict, ys: dict) -> dict:
    """Both codes again on ``args.perturbed`` copies of the pack moved by 1e-12 of their coordinates.

    A DEM run is chaotic: a round-off change of the start gives another realisation with the same statistics.
    The spread of each code's own peak over these realisations is how far the peak's position is defined; a
    difference between the codes within it is no difference. Returns each code's values per realisation (the
    unperturbed run first) and their range.
    """
    runs = {"poregas": [{k: ps[k] for k in PEAK_KEYS}], "yade": [{k: ys[k] for k in PEAK_KEYS}]}
    for k in range(1, args.perturbed + 1):
        sub = folder / f"perturbed{k}"
        sub.mkdir(exist_ok=True)
        f = write_yade_packing(sub / "pack.xyzr", perturbed(pack, k))
        _, p = poregas_side(f, args)
        _, y = yade_side(f, args, rate, p, sub)
        runs["poregas"].append({key: p[key] for key in PEAK_KEYS})
        runs["yade"].append({key: y[key] for key in PEAK_KEYS})
    out = {"runs": runs}
    for code, rows in runs.items():
        for key in PEAK_KEYS:
            v = np.array([r[key] for r in rows])
            out[f"{code}_{key}_range"] = [float(v.min()), float(v.max())]
            print(f"  round-off spread, {code:7s} {key:28s}: {', '.join(f'{x:.5g}' for x in v)}")
    return out


def rel_diff(ours: float, ref: float) -> float:
    """``(ours - ref) / |ref|`` (inf when the reference is 0)."""
    return (ours - ref) / abs(ref) if ref != 0 else math.inf


def plot(curves: list[tuple[str, dict, str]], path: Path, title: str) -> None:
    """Deviator and volumetric strain against axial strain, every curve in one PNG."""
    from poregas.plots.figure import new_figure, save_figure

    fig, axes = new_figure(2)
    for label, c, style in curves:
        ea = 100.0 * np.asarray(c["axial_strain"], float)
        axes[0].plot(ea, np.asarray(c["deviator_stress"], float) / 1e3, style, lw=1.0, label=label)
        axes[1].plot(ea, 100.0 * np.asarray(c["volumetric_strain"], float), style, lw=1.0, label=label)
    axes[0].set_ylabel("deviator stress s1 - s3 (kPa)")
    axes[1].set_ylabel("volumetric strain (%, contraction > 0)")
    for ax in axes:
        ax.set_xlabel("axial strain (%)")
        ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=9)
    save_figure(fig, path)


def compare_peaks(pc: dict, ps: dict, yc: dict, ys: dict) -> tuple[dict, dict]:
    """Print both summaries side by side and the peak comparison; (relative differences, curve gaps).

    The differences: :data:`COMPARED` (the peak by ``poregas.dem.triaxial.peak`` on both curves),
    ``volumetric_strain_at_max`` (the largest record's, the old comparison) and poregas's volumetric strain at
    YADE's peak axial strain.
    """
    diffs = {k: rel_diff(ps[k], ys[k]) for k in (*COMPARED, "volumetric_strain_at_max")}
    curves = curve_differences(pc, yc, ys["axial_strain_at_peak"])
    diffs["volumetric_strain_at_yade_peak_strain"] = rel_diff(curves["volumetric_strain_at_reference_peak"],
                                                              ys["volumetric_strain_at_peak"])
    print(f"{'':30s} {'poregas':>14s} {'YADE':>14s} {'rel. diff':>10s}")
    for k in SHOWN:
        a, b = ps.get(k), ys.get(k)
        if a is None or b is None:
            continue
        d = rel_diff(float(a), float(b)) if k in diffs or k.startswith("peak") or k in AT_MAX else None
        print(f"{k:30s} {float(a):14.6g} {float(b):14.6g} {'' if d is None else f'{100 * d:+9.2f}%'}")
    print(f"  top of the curve (q within {100 * ps['peak_window']:g} % of its largest): axial strain "
          f"{ps['peak_top'][0]:.4f}-{ps['peak_top'][1]:.4f} poregas, {ys['peak_top'][0]:.4f}-{ys['peak_top'][1]:.4f} YADE")
    for k in (*COMPARED, "volumetric_strain_at_max"):
        ok = abs(diffs[k]) <= TARGET
        print(f"  {k}: poregas vs YADE {100 * diffs[k]:+.2f} % ({'within' if ok else 'OUTSIDE'} the {100 * TARGET:.0f} % target)")
    print(f"  volumetric strain of poregas at YADE's peak axial strain: {curves['volumetric_strain_at_reference_peak']:.6g} "
          f"({100 * diffs['volumetric_strain_at_yade_peak_strain']:+.2f} %)")
    print(f"  curves' rms gap: deviator {100 * curves['rms_deviator']:.2f} % of YADE's peak, volumetric "
          f"{100 * curves['rms_volumetric']:.2f} % of YADE's largest |volumetric strain|")
    return diffs, curves


def ensemble(runs: list[dict]) -> dict:
    """The comparison over the seeds' packs, for each of :data:`COMPARED` (the issue's criterion, see
    :data:`ENSEMBLE_SE`).

    Per quantity: both codes' means and standard deviations over the packs, the mean paired difference
    (poregas - YADE on the same pack) and its standard error ``sd / sqrt(n)``, both also over YADE's mean, and the
    verdicts ``within_target`` (the means within :data:`TARGET`) and ``within_se`` (the mean difference within
    :data:`ENSEMBLE_SE` standard errors: no difference the packs resolve). O(seeds).
    """
    out = {}
    for k in COMPARED:
        p = np.array([r["poregas"][k] for r in runs], float)
        y = np.array([r["yade"][k] for r in runs], float)
        d = p - y
        se = float(d.std(ddof=1) / math.sqrt(d.size)) if d.size > 1 else math.nan
        ref = abs(float(y.mean()))
        out[k] = {"n": int(d.size), "poregas_mean": float(p.mean()), "yade_mean": float(y.mean()),
                  "poregas_sd": float(p.std(ddof=1)) if d.size > 1 else math.nan,
                  "yade_sd": float(y.std(ddof=1)) if d.size > 1 else math.nan,
                  "mean_difference": float(d.mean()), "standard_error": se,
                  "relative_difference_of_means": float(d.mean()) / ref, "relative_standard_error": se / ref,
                  "within_target": bool(abs(d.mean()) <= TARGET * ref),
                  "within_se": bool(abs(d.mean()) <= ENSEMBLE_SE * se)}
    return out


def print_ensemble(stats: dict, seeds: list[int]) -> None:
    """One line per compared quantity of :func:`ensemble`."""
    print(f"\nover the packs of seeds {' '.join(map(str, seeds))} (poregas - YADE on each pack; mean +- standard error):")
    for k, v in stats.items():
        print(f"  {k}: poregas {v['poregas_mean']:.6g} (sd {v['poregas_sd']:.3g}), YADE {v['yade_mean']:.6g} "
              f"(sd {v['yade_sd']:.3g}); means differ by {100 * v['relative_difference_of_means']:+.2f} "
              f"+- {100 * v['relative_standard_error']:.2f} % ({'within' if v['within_target'] else 'OUTSIDE'} the "
              f"{100 * TARGET:.0f} % target; {'within' if v['within_se'] else 'OUTSIDE'} {ENSEMBLE_SE:g} standard "
              "errors of 0)")


def reanalyse(seed: int, out: Path) -> dict:
    """The peak comparison of the curves a run wrote to ``out/seed<seed>`` (``poregas_triaxial.csv``,
    ``yade_triaxial.csv``), both read by ``poregas.dem.triaxial.peak``; neither code runs."""
    from poregas.dem.triaxial import peak
    from poregas.io import read_csv

    folder = out / f"seed{seed}"
    curves, summaries = [], []
    for name in ("poregas_triaxial.csv", "yade_triaxial.csv"):
        c = {k: np.asarray(v, float) for k, v in read_csv(folder / name).items()}
        curves.append(c)
        summaries.append(peak(c["axial_strain"], c["deviator_stress"], c["volumetric_strain"]))
    print(f"\nseed {seed} ({folder}, reanalysed)")
    diffs, gaps = compare_peaks(curves[0], summaries[0], curves[1], summaries[1])
    return {"seed": seed, "poregas": summaries[0], "yade": summaries[1], "relative_difference": diffs,
            "curves": gaps, "within_target": {k: bool(abs(v) <= TARGET) for k, v in diffs.items()}}


def compare_one(seed: int, args, out: Path) -> dict:
    from poregas.dem.job import TriaxialConfig
    from poregas.io import write_csv, write_json
    from poregas.packing import generate_packing, read_packing

    folder = out / f"seed{seed}"
    folder.mkdir(parents=True, exist_ok=True)
    if args.packs is not None:  # the very packs of an earlier run: old and new code on the same grains
        pack = read_packing(Path(args.packs) / f"seed{seed}" / "pack.xyzr")
    else:
        pack = generate_packing(args.n, dim=3, mean_radius=args.mean_radius, seed=seed)
        if args.sample == "dense":
            pack = dense_sample(pack, args)
    pack_file = write_yade_packing(folder / "pack.xyzr", pack)
    rate = TriaxialConfig(confining=args.confining, density=args.density, strain_rate=args.strain_rate).rate_for(
        2.0 * float(pack.mean_radius))
    pc, ps = poregas_side(pack_file, args)
    write_csv(folder / "poregas_triaxial.csv", pc)
    yc, ys = yade_side(pack_file, args, rate, ps, folder)
    print(f"\nseed {seed}: {pack.n} spheres ({args.sample} sample), confining {args.confining:g} Pa, friction {args.friction}, "
          f"strain rate {rate:.4g} 1/s, damping {args.damping}")
    diffs, curves = compare_peaks(pc, ps, yc, ys)
    plot([("poregas", pc, "k-"), ("YADE 2023.02", yc, "r--")], folder / "dem_vs_yade.png",
         f"triaxial, {pack.n} spheres, mu = {args.friction}, s3 = {args.confining:g} Pa, seed {seed}")
    spread = round_off_spread(pack, args, rate, folder, ps, ys) if args.perturbed else None
    run = {"seed": seed, "poregas": ps, "yade": ys, "relative_difference": diffs, "curves": curves,
           "round_off_spread": spread,
           "within_target": {k: bool(abs(v) <= TARGET) for k, v in diffs.items()}, "strain_rate": rate,
           "parameters": vars(args),
           "files": {"pack": str(pack_file), "poregas_csv": str(folder / "poregas_triaxial.csv"),
                     "yade_csv": str(folder / "yade_triaxial.csv"), "png": str(folder / "dem_vs_yade.png")}}
    write_json(folder / "comparison.json", run)  # this seed alone (runs of other seeds may share --out)
    return run


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000, help="spheres of the jammed pack (default 1000)")
    ap.add_argument("--sample", choices=("jammed", "dense"), default="dense",
                    help="jammed: generate_packing's periodic pack as it is (poregas's default triaxial sample); "
                         "dense (default): that pack consolidated in its walls without friction first")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1], help="pack seeds (default 1)")
    ap.add_argument("--mean-radius", type=float, default=5e-4, help="grain radius, m (default 5e-4)")
    ap.add_argument("--confining", type=float, default=1e5, help="Pa (default 1e5)")
    ap.add_argument("--friction", type=float, default=0.5)
    ap.add_argument("--axial-strain", type=float, default=0.1)
    ap.add_argument("--strain-rate", type=float, default=None, help="1/s (default: inertial number 1e-3)")
    ap.add_argument("--young", type=float, default=1e8)
    ap.add_argument("--density", type=float, default=2650.0)
    ap.add_argument("--stiffness-ratio", type=float, default=0.25)
    ap.add_argument("--damping", type=float, default=0.2, help="Cundall local damping (default 0.2, poregas's)")
    ap.add_argument("--wall-friction", type=float, default=None,
                    help="grain-wall friction coefficient of both codes (default: --friction)")
    ap.add_argument("--consolidation-friction", type=float, default=0.0,
                    help="grain friction of both codes during the consolidation (default 0, poregas's default for "
                         "wall samples; the loading uses --friction)")
    ap.add_argument("--yade-dt-safety", type=float, default=0.5, help="YADE O.dt = this x PWaveTimeStep() (0.5)")
    ap.add_argument("--same-dt", action="store_true", help="run YADE at poregas's dt instead")
    ap.add_argument("--matched", action="store_true",
                    help="YADE on poregas's model where they differ: poregas's dt (--same-dt), relative velocity at "
                         "lever arms r - overlap/2 (avoidGranularRatcheting off), the wall stiffness summed every "
                         "step, the axial wall speed at once (strainDamping 0), the servo's cap, the end of the "
                         "consolidation checked at every poregas record (check_every = poregas's steps per record)")
    ap.add_argument("--same-consolidation", action="store_true",
                    help="YADE consolidates for exactly poregas's consolidation steps instead of checking the "
                         "criterion itself: a creeping pack, whose first check below the unbalanced-force tolerance "
                         "is a chance event, starts its loading at the same step in both")
    ap.add_argument("--yade-record-every", type=int, default=100, help="YADE steps between curve rows (100)")
    ap.add_argument("--perturbed", type=int, default=0,
                    help="also run both codes on this many copies of each pack moved by 1e-12 of its coordinates "
                         "(round-off): the spread of each code's own peak (default 0)")
    ap.add_argument("--packs", default=None,
                    help="read each seed's pack from DIR/seed<k>/pack.xyzr (an earlier run's --out) instead of "
                         "making it: the same grains for old and new code")
    ap.add_argument("--timeout", type=float, default=3600.0, help="seconds allowed for one YADE run")
    ap.add_argument("--out", default="dem_vs_yade", help="output folder")
    ap.add_argument("--reanalyse", action="store_true",
                    help="compare the peaks of the curves already under --out (per seed) without running the codes")
    args = ap.parse_args(argv)
    if args.wall_friction is None:
        args.wall_friction = args.friction
    if args.matched:
        args.same_dt = True

    from poregas.io import write_json

    out = Path(args.out)
    print(f"YADE {yade_version()}; poregas on one thread (NUMBA_NUM_THREADS) against YADE -j1")
    runs = [reanalyse(seed, out) if args.reanalyse else compare_one(seed, args, out) for seed in args.seeds]
    result = {"runs": runs, "target": TARGET, "parameters": vars(args)}
    if len(runs) > 1:
        mean = {k: float(np.mean([r["relative_difference"][k] for r in runs]))
                for k in (*COMPARED, "volumetric_strain_at_max", "volumetric_strain_at_yade_peak_strain")}
        for k in ("peak_deviator_stress", "volumetric_strain_at_peak", "volumetric_strain_at_max"):
            a = np.mean([r["poregas"][k] for r in runs])
            b = np.mean([r["yade"][k] for r in runs])
            mean[f"{k}_of_means"] = rel_diff(float(a), float(b))
        result["mean_relative_difference"] = mean
        print("\nover seeds " + " ".join(map(str, args.seeds)) + ": "
              + ", ".join(f"{k} {100 * v:+.2f} %" for k, v in mean.items()))
        result["ensemble"] = ensemble(runs)
        print_ensemble(result["ensemble"], args.seeds)
    write_json(out / ("reanalysis.json" if args.reanalyse else "comparison.json"), result)
    print(f"\nwrote {out / ('reanalysis.json' if args.reanalyse else 'comparison.json')} (per-seed curves and PNGs under {out})")


if __name__ == "__main__":
    main()
