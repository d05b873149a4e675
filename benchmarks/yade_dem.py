"""Run YADE from Python: the packing file it reads, the YADE scripts beside this file, their results.

YADE (Debian package ``yade``, 2023.02; ``apt-get install -y yade``) runs its own
Python, so the scripts ``yade_triaxial.py`` and ``yade_speed.py`` cannot import
poregas: they take a JSON configuration, read the packing as the text file
:func:`poregas.packing.write_packing` writes, and write JSON (and CSV) results that
the functions here read back. Used by ``dem_vs_yade.py`` and ``dem_speed.py``::

    from yade_dem import yade_speed, yade_triaxial, write_yade_packing
    write_yade_packing("pack.xyzr", packing)
    rate = yade_speed("pack.xyzr", 200)          # particle-steps/s, one thread
    tri = yade_triaxial("pack.xyzr", confining=1e5, strain_rate=10.0, axial_strain_end=0.1)
    tri.summary["peak_deviator_stress"], tri.curve["deviator_stress"]

YADE prints a warning about IPython in a virtualenv when started from one; the
subprocess here runs with the virtualenv's variables removed.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from poregas.io import read_csv
from poregas.packing import Packing, write_packing

HERE = Path(__file__).resolve().parent
TRIAXIAL_SCRIPT = HERE / "yade_triaxial.py"
SPEED_SCRIPT = HERE / "yade_speed.py"


class YadeError(RuntimeError):
    """YADE is missing or a YADE run failed (the message says which and why)."""


@dataclass
class YadeTriaxial:
    """A YADE triaxial test: the curve (columns of ``triaxial.csv``) and its summary."""

    curve: dict[str, np.ndarray]
    summary: dict


def find_yade(executable: str = "yade") -> str:
    """The path of the YADE executable, or :class:`YadeError` saying how to install it."""
    path = shutil.which(executable)
    if path is None:
        raise YadeError(f"{executable!r} not found on PATH: install YADE with 'apt-get install -y yade' (Debian 2023.02)")
    return path


def yade_version(executable: str = "yade") -> str:
    """YADE's version string (``yade --version``), e.g. ``'2023.02a'``."""
    out = subprocess.run([find_yade(executable), "--version"], capture_output=True, text=True, env=_yade_env(1), check=False)
    for line in out.stdout.splitlines():
        if "version" in line.lower():
            return line.split(":", 1)[-1].strip()
    raise YadeError(f"yade --version printed no version: {out.stdout.strip()!r} {out.stderr.strip()[-200:]!r}")


def _yade_env(threads: int) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH", "PYTHONHOME")}
    venv = os.environ.get("VIRTUAL_ENV")
    if venv:  # YADE's own python must come first, not the virtualenv's
        env["PATH"] = os.pathsep.join(p for p in env.get("PATH", "").split(os.pathsep) if not p.startswith(venv))
    env["OMP_NUM_THREADS"] = str(threads)
    env.pop("DISPLAY", None)
    return env


def write_yade_packing(path: str | os.PathLike, packing: Packing) -> Path:
    """Write a 3D ``packing`` as the ``.xyzr`` text both codes read (:func:`poregas.packing.write_packing`).

    YADE is 3D: a 2D packing is refused (poregas's 2D disks have no YADE counterpart
    with the same mass and inertia). Values carry 17 significant digits, so YADE gets
    the grains bit for bit.
    """
    if packing.dim != 3:
        raise ValueError(f"write_yade_packing: YADE runs 3D spheres; the packing is {packing.dim}D")
    return write_packing(path, packing)


def run_yade(script: str | os.PathLike, config: dict, *, threads: int = 1, timeout: float | None = None,
             executable: str = "yade") -> dict:
    """Run a YADE script on ``config`` (written as JSON) and return the JSON it wrote to ``config["out_json"]``.

    Parameters
    ----------
    script : path-like
        ``yade_triaxial.py`` or ``yade_speed.py``.
    config : dict
        The script's configuration; must name ``out_json``.
    threads : int
        YADE's ``-j`` (OpenMP threads), >= 1.
    timeout : float, optional
        Seconds before the run is stopped.

    Returns
    -------
    dict

    Raises
    ------
    YadeError
        If YADE is missing, exits non-zero (the last lines of its output are in the
        message) or writes no result.
    """
    if int(threads) < 1:
        raise ValueError(f"run_yade: threads must be >= 1, got {threads}")
    yade = find_yade(executable)
    out_json = Path(config["out_json"])
    out_json.unlink(missing_ok=True)
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as fh:
        json.dump(config, fh)
        cfg_path = fh.name
    try:
        proc = subprocess.run([yade, "-n", "-x", f"-j{int(threads)}", str(script), cfg_path], capture_output=True,
                              text=True, env=_yade_env(int(threads)), timeout=timeout, check=False,
                              stdin=subprocess.DEVNULL)
    finally:
        os.unlink(cfg_path)
    if proc.returncode != 0 or not out_json.is_file():
        tail = " | ".join((proc.stdout + proc.stderr).strip().splitlines()[-4:])
        raise YadeError(f"{Path(script).name} failed (exit {proc.returncode}): {tail}")
    return json.loads(out_json.read_text())


def yade_triaxial(packing_file: str | os.PathLike, *, confining: float, strain_rate: float, axial_strain_end: float,
                  young: float = 1e8, stiffness_ratio: float = 0.25, friction: float = 0.5, density: float = 2650.0,
                  local_damping: float = 0.7, wall_friction: float = 0.0, walls=None, axial_axis: int = 2,
                  dt_safety: float = 0.5, dt: float | None = None, stress_tol: float = 0.01,
                  unbalanced_tol: float = 0.01, record_every: int = 200, rattler_below: int = 3,
                  consolidation_friction: float | None = None, avoid_ratcheting: bool = True,
                  stiffness_update_interval: int = 10, strain_damping: float = 0.99, check_every: int = 100,
                  consolidation_steps: int | None = None, max_vel: float = 1.0, out_dir: str | os.PathLike | None = None, timeout: float | None = None) -> YadeTriaxial:
    """The triaxial test of ``yade_triaxial.py`` on a packing file, one thread (see that script for the model).

    Parameters
    ----------
    packing_file : path-like
        3D ``.xyzr`` file (:func:`write_yade_packing`).
    confining, strain_rate, axial_strain_end : float
        Confining stress (Pa), axial strain rate (1/s) and final axial strain, > 0.
    young, stiffness_ratio, friction, density, local_damping, wall_friction : float
        The material (YADE ``FrictMat``: ``poisson = stiffness_ratio``,
        ``frictionAngle = atan(friction)``), Cundall damping and the wall friction.
    walls : ((lo_x, lo_y, lo_z), (hi_x, hi_y, hi_z)), optional
        Inner wall faces; default the grains' bounding box.
    axial_axis : int
    dt_safety, dt : float
        ``O.dt = dt_safety * PWaveTimeStep()``, or ``dt`` itself.
    stress_tol, unbalanced_tol : float
        End of consolidation (relative wall-stress error and YADE's unbalanced force).
    record_every : int
        Steps between two rows of the curve.
    rattler_below : int
        Grains with fewer contacts are left out of the coordination.
    consolidation_friction : float, optional
        Grain friction during the consolidation (grain-wall: the lower of it and
        ``wall_friction``); the loading switches every contact to ``friction``
        (``wall_friction`` on walls). None: ``friction`` throughout.
    avoid_ratcheting, stiffness_update_interval, strain_damping
        YADE's ``avoidGranularRatcheting`` (True, its default: a contact's relative
        velocity from the radii; False: from the contact point, lever arms
        ``r - overlap/2`` as poregas), the steps between two sums of the servo's wall
        stiffness (10, YADE's default; poregas: 1) and the smoothing of the axial wall
        speed (0.99; poregas: 0, the speed at once).
    check_every, consolidation_steps : int
        Steps between two checks of the consolidation criterion (100); or consolidate for
        exactly ``consolidation_steps`` (None: until the criterion holds).
    max_vel : float
        ``TriaxialStressController.max_vel`` (m/s, YADE's default 1): the cap on a servo
        wall's demanded move per step over dt (times ``3 L_axis / (Lx + Ly + Lz)``),
        before its memory adds 0.8 of the last move; poregas's ``max_wall_velocity``
        is the same cap times the gain 0.75.
    out_dir : path-like, optional
        Where ``yade_triaxial.csv`` and ``yade_summary.json`` go (default a
        temporary folder, removed).
    timeout : float, optional

    Returns
    -------
    YadeTriaxial
        Cost: YADE's run, about ``n_grains * steps / 0.65e6`` seconds.
    """
    tmp = None
    if out_dir is None:
        tmp = tempfile.TemporaryDirectory(prefix="yade_triaxial_")
        out_dir = tmp.name
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    config = {
        "packing": str(Path(packing_file).resolve()),
        "out_csv": str(out / "yade_triaxial.csv"),
        "out_json": str(out / "yade_summary.json"),
        "young": young, "stiffness_ratio": stiffness_ratio, "friction": friction, "density": density,
        "local_damping": local_damping, "wall_friction": wall_friction, "confining": confining,
        "consolidation_friction": consolidation_friction,
        "strain_rate": strain_rate, "axial_strain_end": axial_strain_end, "axial_axis": axial_axis,
        "walls": None if walls is None else [list(map(float, walls[0])), list(map(float, walls[1]))],
        "dt_safety": dt_safety, "dt": dt, "stress_tol": stress_tol, "unbalanced_tol": unbalanced_tol,
        "record_every": int(record_every), "rattler_below": int(rattler_below),
        "avoid_ratcheting": bool(avoid_ratcheting), "stiffness_update_interval": int(stiffness_update_interval),
        "strain_damping": float(strain_damping), "check_every": int(check_every),
        "consolidation_steps": None if consolidation_steps is None else int(consolidation_steps),
        "max_vel": float(max_vel),
    }
    try:
        summary = run_yade(TRIAXIAL_SCRIPT, config, threads=1, timeout=timeout)
        curve = {k: np.asarray(v) for k, v in read_csv(config["out_csv"]).items()}
    finally:
        if tmp is not None:
            tmp.cleanup()
    return YadeTriaxial(curve=curve, summary=summary)


def yade_speed_result(packing_file: str | os.PathLike, n_steps: int, *, threads: int = 1, scale: float = 1.0,
                      compress: float = 0.0, velocity_std: float = 0.0, seed: int = 0, warmup: int = 100, young: float = 1e8, stiffness_ratio: float = 0.25, friction: float = 0.5,
                      density: float = 2650.0, local_damping: float = 0.0, dt_safety: float = 0.5,
                      timeout: float | None = None) -> dict:
    """YADE's speed run (``yade_speed.py``) on a packing file: the whole result dict (rate, seconds, dt, contacts).

    ``scale`` multiplies every length of the file, ``compress`` then shrinks the cell
    and the grain positions affinely by that fraction (contacts under stress),
    ``velocity_std`` and ``seed`` give the grains the random velocities
    ``numpy.random.default_rng(seed).normal(size=(n, 3)) * velocity_std``. The
    assembly of ``dem_speed.py``'s poregas run (radius-1 pack scaled to 1 mm,
    squeezed 0.2 %, velocities 1e-3 m/s from seed 0, local damping 0.2) is
    ``scale=1e-3, compress=0.002, velocity_std=1e-3, seed=0, local_damping=0.2``.
    """
    with tempfile.TemporaryDirectory(prefix="yade_speed_") as tmp:
        config = {
            "packing": str(Path(packing_file).resolve()), "out_json": str(Path(tmp) / "speed.json"),
            "n_steps": int(n_steps), "warmup": int(warmup), "compress": float(compress), "scale": float(scale),
            "velocity_std": float(velocity_std), "seed": int(seed), "young": young,
            "stiffness_ratio": stiffness_ratio, "friction": friction, "density": density,
            "local_damping": local_damping, "dt_safety": dt_safety,
        }
        return run_yade(SPEED_SCRIPT, config, threads=threads, timeout=timeout)


def yade_speed(packing_file: str | os.PathLike, n_steps: int, **options) -> float:
    """Dry DEM particle-steps per second of YADE on ``packing_file``, one thread unless ``threads=`` says otherwise.

    Parameters
    ----------
    packing_file : path-like
        3D ``.xyzr`` file; periodic when it has a ``# box:`` line.
    n_steps : int
        Timed steps (after 100 untimed ones).
    **options
        Keywords of :func:`yade_speed_result` (``threads``, ``compress``, the material).

    Returns
    -------
    float
        ``n_grains * n_steps / seconds`` of ``O.run(n_steps)`` alone.
    """
    return float(yade_speed_result(packing_file, n_steps, **options)["particle_steps_per_second"])


COLLISION_SCRIPT = HERE / "yade_collision.py"


def yade_collision(spheres: np.ndarray, *, dt: float, n_steps: int, young: float = 1e8, stiffness_ratio: float = 0.25,
                   friction: float = 0.5, density: float = 2650.0, timeout: float | None = None) -> dict:
    """Free spheres colliding in YADE (``yade_collision.py``): final ``x, v, w`` arrays and the largest normal force.

    Parameters
    ----------
    spheres : ndarray, shape (n, 10)
        Rows ``x y z r vx vy vz wx wy wz`` (SI).
    dt : float
        YADE's ``O.dt`` (give poregas's, so both integrate the same steps).
    n_steps : int
    young, stiffness_ratio, friction, density : float

    Returns
    -------
    dict
        ``x, v, w`` as ``(n, 3)`` arrays, ``max_normal_force``, ``contact_steps``, ``dt``.
    """
    rows = np.asarray(spheres, float)
    if rows.ndim != 2 or rows.shape[1] != 10:
        raise ValueError(f"yade_collision: spheres must have shape (n, 10), got {rows.shape}")
    with tempfile.TemporaryDirectory(prefix="yade_collision_") as tmp:
        config = {"spheres": rows.tolist(), "dt": float(dt), "n_steps": int(n_steps), "young": young,
                  "stiffness_ratio": stiffness_ratio, "friction": friction, "density": density,
                  "out_json": str(Path(tmp) / "collision.json")}
        out = run_yade(COLLISION_SCRIPT, config, threads=1, timeout=timeout)
    for k in ("x", "v", "w"):
        out[k] = np.asarray(out[k], float)
    return out
