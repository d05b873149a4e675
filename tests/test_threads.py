"""poregas.set_num_threads: numba's thread count for the calling thread, validated; results independent of it."""

from __future__ import annotations

import functools
import os
import subprocess
import sys
import textwrap

import numba
import pytest

import poregas
from poregas import threads
from poregas.cli import _common
from poregas.cli.main import apply_threads, main


def test_set_num_threads_sets_numba_s_count_and_returns_the_previous_one():
    before = numba.get_num_threads()
    try:
        assert poregas.set_num_threads(1) == before
        assert numba.get_num_threads() == 1
        assert poregas.set_num_threads(numba.config.NUMBA_NUM_THREADS) == 1
        assert numba.get_num_threads() == numba.config.NUMBA_NUM_THREADS
    finally:
        numba.set_num_threads(before)


@pytest.mark.parametrize("n", [0, -1, "too many"])
def test_set_num_threads_refuses_a_count_outside_numba_s_pool_naming_its_size(n):
    high = numba.config.NUMBA_NUM_THREADS
    n = high + 1 if n == "too many" else n
    before = numba.get_num_threads()
    with pytest.raises(ValueError, match=rf"^set_num_threads: n must be between 1 and {high} .*NUMBA_NUM_THREADS.*got {n}$"):
        poregas.set_num_threads(n)
    assert numba.get_num_threads() == before  # nothing changed


@pytest.mark.parametrize("n", [1.0, True, "2", None])
def test_set_num_threads_refuses_a_non_integer(n):
    with pytest.raises(TypeError, match="set_num_threads: n must be an integer number of threads"):
        poregas.set_num_threads(n)


_SAME_PACK = textwrap.dedent("""
    import numpy as np, poregas
    from poregas.packing import pack_job, PackConfig
    config = PackConfig(n=1000, distribution="lognormal", std=0.3, seed={seed})
    packs = []
    for t in (1, 2):
        poregas.set_num_threads(t)
        packs.append(pack_job(config).packing)
    a, b = packs
    same = np.array_equal(a.centers, b.centers) and np.array_equal(a.radii, b.radii) and \\
        np.array_equal(a.box.lengths, b.box.lengths)
    print("same" if same else "differ", a.n)
""")


def test_a_pack_made_with_one_and_with_two_threads_is_identical(seed):
    # a fresh interpreter with a pool of two threads, whatever NUMBA_NUM_THREADS the suite runs under
    env = os.environ | {"NUMBA_NUM_THREADS": "2"}
    run = subprocess.run([sys.executable, "-c", _SAME_PACK.format(seed=seed(8))], env=env, check=False,
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == ["same", "1000"]


# --- the threading layer poregas chooses ---------------------------------------------------------------------

_DEFAULT = threads.NUMBA_DEFAULT_LAYERS
_OURS = threads.PREFERRED_LAYERS


@pytest.mark.parametrize("environ, requested, current, started, changed, says", [
    ({}, "default", _DEFAULT, False, True, "poregas set numba's threading-layer order to 'omp tbb workqueue'"),
    ({}, "default", _OURS, True, True, "poregas set"),  # after the import: poregas's order, started or not
    ({"NUMBA_THREADING_LAYER": "tbb"}, "tbb", _DEFAULT, False, False, "NUMBA_THREADING_LAYER=tbb set in the env"),
    ({"NUMBA_THREADING_LAYER_PRIORITY": "workqueue omp tbb"}, "default", ("workqueue", "omp", "tbb"), False, False,
     "NUMBA_THREADING_LAYER_PRIORITY='workqueue omp tbb' set in the environment"),
    ({}, "threadsafe", _DEFAULT, False, False, "numba.config.THREADING_LAYER = 'threadsafe' set by the program"),
    ({}, "default", ("workqueue", "tbb", "omp"), False, False,
     "numba.config.THREADING_LAYER_PRIORITY = 'workqueue tbb omp' set by the program"),
    ({}, "default", _DEFAULT, True, False, "numba's threading layer had started before poregas was imported"),
    ({"NUMBA_THREADING_LAYER": " "}, "default", _DEFAULT, False, True, "poregas set"),  # blank counts as unset
])
def test_the_layer_order_is_poregas_s_only_where_nobody_chose_one(environ, requested, current, started, changed, says):
    choice = threads._decide(environ, requested, current, started)
    assert choice.changed is changed
    assert choice.priority == (_OURS if changed else current)
    assert choice.requested == requested
    assert choice.reason.startswith(says)


_LAYER_PROBE = textwrap.dedent("""
    import json, os, numba
    {before}
    import poregas
    numba.get_num_threads()  # starts numba's threading layer without compiling anything
    print(json.dumps({{"priority": numba.config.THREADING_LAYER_PRIORITY, "layer": poregas.threading_layer(),
                      "changed": poregas.threading_layer_choice().changed, "wait": poregas.choose_openmp_wait(),
                      "env": sorted(k for k in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT") if k in os.environ)}}))
""")


_CHOSEN = ("NUMBA_THREADING_LAYER", "NUMBA_THREADING_LAYER_PRIORITY", "OMP_WAIT_POLICY", "GOMP_SPINCOUNT")


def _probe(before: str = "", **env: str) -> dict:
    """numba's order and layer, poregas's decision and libgomp's wait policy in a fresh interpreter."""
    import json
    import re

    clean = {k: v for k, v in os.environ.items() if k not in _CHOSEN}
    # OMP_DISPLAY_ENV: libgomp prints the settings it read when it loaded (OMP_WAIT_POLICY = 'PASSIVE')
    run = subprocess.run([sys.executable, "-c", _LAYER_PROBE.format(before=before)],
                         env=clean | {"OMP_DISPLAY_ENV": "TRUE"} | env, check=False, capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 0, run.stderr
    got = json.loads(run.stdout.strip().splitlines()[-1])
    policy = re.search(r"OMP_WAIT_POLICY = '(\w+)'", run.stderr)
    got["wait_policy"] = policy.group(1) if policy else None
    return got


@functools.cache
def _first_loadable(order: tuple[str, ...]) -> str:
    """The first layer of ``order`` whose library loads here (numba's own test of each, in a fresh interpreter)."""
    modules = {"tbb": "tbbpool", "omp": "omppool", "workqueue": "workqueue"}
    for name in order:
        check = "from numba.np.ufunc.parallel import _check_tbb_version_compatible as c; c(); " if name == "tbb" else ""
        run = subprocess.run([sys.executable, "-c", f"{check}import numba.np.ufunc.{modules[name]}"],
                             check=False, capture_output=True, timeout=120)
        if run.returncode == 0:
            return name
    raise AssertionError("no threading layer loads")


def test_import_poregas_makes_numba_start_the_first_loadable_layer_of_poregas_s_order():
    got = _probe()
    assert got["priority"] == list(_OURS)
    assert got["changed"] is True
    assert got["layer"] == _first_loadable(_OURS)  # omp wherever an OpenMP runtime loads
    if got["layer"] == "omp":  # libgomp read the passive policy when poregas loaded it; the environment is as it was
        assert got["wait_policy"] == "PASSIVE" and got["wait"].startswith("poregas loaded OpenMP with OMP_WAIT_POLICY")
        assert got["env"] == []


def test_the_user_s_openmp_wait_policy_is_kept():
    got = _probe(OMP_WAIT_POLICY="ACTIVE")
    assert got["wait"] == "OpenMP waiting as the environment sets it (OMP_WAIT_POLICY=ACTIVE)"
    if got["layer"] == "omp":
        assert got["wait_policy"] == "ACTIVE"


def test_a_layer_the_user_or_the_program_chose_is_the_layer_numba_runs():
    assert _probe(NUMBA_THREADING_LAYER="workqueue")["layer"] == "workqueue"
    got = _probe("numba.config.THREADING_LAYER_PRIORITY = ['workqueue', 'omp', 'tbb']")
    assert (got["layer"], got["changed"]) == ("workqueue", False)
    started = _probe("numba.get_num_threads()")  # numba's own order, started before poregas came
    assert (started["priority"], started["changed"]) == (list(_DEFAULT), False)
    assert started["layer"] == _first_loadable(_DEFAULT)


# --- the cores available and the default thread count ---------------------------------------------------------

def _cgroup_tree(tmp_path, files: dict[str, str], self_cgroup: str):
    for rel, text in files.items():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(text)
    proc = tmp_path / "proc_self_cgroup"
    proc.write_text(self_cgroup)
    return tmp_path, proc


@pytest.mark.parametrize("files, self_cgroup, limit", [
    ({"cpu.max": "150000 100000\n"}, "0::/\n", 1.5),                                   # v2, container root
    ({"job/cpu.max": "50000 100000\n", "cpu.max": "max 100000\n"}, "0::/job\n", 0.5),  # v2, own cgroup
    ({"cpu.max": "max 100000\n"}, "0::/\n", None),                                     # v2, no quota
    ({"cpu/cpu.cfs_quota_us": "250000\n", "cpu/cpu.cfs_period_us": "100000\n"}, "1:cpu:/\n", 2.5),  # v1
    ({"cpu,cpuacct/a/cpu.cfs_quota_us": "100000\n", "cpu,cpuacct/a/cpu.cfs_period_us": "100000\n"},
     "4:cpu,cpuacct:/a\n", 1.0),
    ({"cpu/cpu.cfs_quota_us": "-1\n", "cpu/cpu.cfs_period_us": "100000\n"}, "1:cpu:/\n", None),  # v1, no quota
    ({}, "", None),                                                                                # no cgroup
])
def test_the_cgroup_cpu_quota_is_read_as_quota_over_period(tmp_path, files, self_cgroup, limit):
    root, proc = _cgroup_tree(tmp_path, files, self_cgroup)
    assert threads._cgroup_cpu_limit(root, proc) == limit


@pytest.mark.parametrize("affinity, limit, cores", [(8, None, 8), (8, 1.5, 2), (8, 0.5, 1), (8, 2.0, 2), (2, 16.0, 2)])
def test_available_cores_is_the_affinity_capped_by_the_quota_rounded_up(monkeypatch, affinity, limit, cores):
    monkeypatch.setattr(threads.os, "sched_getaffinity", lambda pid: set(range(affinity)))
    monkeypatch.setattr(threads, "_cgroup_cpu_limit", lambda: limit)
    assert threads.available_cores() == cores


def test_the_default_thread_count_is_the_available_cores_within_numba_s_pool(monkeypatch):
    pool = numba.config.NUMBA_NUM_THREADS
    assert 1 <= poregas.default_num_threads() == min(pool, poregas.available_cores()) <= len(os.sched_getaffinity(0))
    monkeypatch.setattr(threads, "available_cores", lambda: pool + 5)
    assert threads.default_num_threads() == pool
    monkeypatch.setattr(threads, "available_cores", lambda: 1)
    assert threads.default_num_threads() == 1


# --- poregas --threads ------------------------------------------------------------------------------------------

def test_apply_threads_sets_the_count_given_or_the_default():
    before = numba.get_num_threads()
    try:
        assert apply_threads(1) == 1 and numba.get_num_threads() == 1
        assert apply_threads(None) == poregas.default_num_threads() == numba.get_num_threads()
    finally:
        numba.set_num_threads(before)


def test_the_threads_option_above_numba_s_pool_is_refused_naming_the_option_and_range(capsys, tmp_path):
    high = numba.config.NUMBA_NUM_THREADS
    with pytest.raises(_common.UserError, match=rf"^--threads must be between 1 and {high} .*NUMBA_NUM_THREADS.*"
                                                rf"got {high + 1}$"):
        apply_threads(high + 1)
    code = main(["--threads", str(high + 1), "pack", "--n", "20", "--out", str(tmp_path / "p"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith(f"poregas pack: error: --threads must be between 1 and {high}")
    assert not (tmp_path / "p" / "packing.xyzr").exists()


def test_the_version_line_names_the_layer_order_and_the_default_thread_count(capsys):
    with pytest.raises(SystemExit):
        main(["--version"])
    out = " ".join(capsys.readouterr().out.split())  # argparse wraps the line
    assert out.startswith(f"poregas {poregas.__version__} (numba {numba.__version__}; threading layer order ")
    assert f"{poregas.default_num_threads()} threads by default" in out


# --- the same bytes under every layer and thread count ----------------------------------------------------------

_SAME_BYTES = textwrap.dedent("""
    import hashlib, json
    import numpy as np
    import poregas, numba
    from poregas.dem import DEMSimulation, Material
    from poregas.levelset import PQSConfig, pqs_job
    from poregas.packing import Box, generate_packing

    def digest(*arrays):
        h = hashlib.sha256()
        for a in arrays:
            h.update(np.ascontiguousarray(a).tobytes())
        return h.hexdigest()

    res = pqs_job(PQSConfig(geometry="slit2d", cycle="drainage", max_steps=3)).result
    pqs = digest(res.phi, *[res.curve[k] for k in sorted(res.curve)])
    pack = generate_packing(n=300, seed={seed})
    box = Box(pack.box.lengths * 0.998e-3, True)
    vel = np.random.default_rng({seed}).normal(size=pack.centers.shape) * 1e-3
    sim = DEMSimulation((pack.centers * 0.998e-3, pack.radii * 1e-3, box), Material(friction=0.5, local_damping=0.2),
                        velocities=vel)
    sim.advance(300)
    s = sim.state
    print(json.dumps({{"layer": poregas.threading_layer(), "threads": numba.get_num_threads(), "pqs": pqs,
                      "dem": digest(s.x, s.v, s.w, s.f)}}))
""")


@pytest.mark.slow  # 6 fresh interpreters, each a 3-step PQS and 300 DEM steps: about 2 minutes on 2 quiet cores
def test_a_pqs_and_a_dem_run_are_byte_identical_under_every_layer_and_thread_count(seed):
    import json

    rows = []
    for layer in ("omp", "tbb", "workqueue"):
        if layer != _first_loadable((layer,) + tuple(x for x in _OURS if x != layer)):
            continue  # that layer's library does not load here
        for n in (1, 2):
            env = {k: v for k, v in os.environ.items() if k not in _CHOSEN}
            env |= {"NUMBA_THREADING_LAYER": layer, "NUMBA_NUM_THREADS": str(n)}
            run = subprocess.run([sys.executable, "-c", _SAME_BYTES.format(seed=seed(5))], env=env,
                                 check=False, capture_output=True, text=True, timeout=1800)
            assert run.returncode == 0, run.stderr
            rows.append(json.loads(run.stdout.strip().splitlines()[-1]))
    assert {(r["layer"], r["threads"]) for r in rows} >= {("omp", 1), ("omp", 2), ("workqueue", 1), ("workqueue", 2)}
    assert len({r["pqs"] for r in rows}) == 1 and len({r["dem"] for r in rows}) == 1, rows
