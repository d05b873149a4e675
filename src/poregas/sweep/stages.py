"""The commands a sweep runs, as chains of stages: each stage is one command's config, job and writer.

A sweep's ``command`` names a chain (:data:`CHAINS`): ``pack`` is one stage,
``network`` and ``drain`` pack first (``pack`` then ``network`` / ``drain``:
the run packs, writes ``packing.xyzr`` and networks or drains that file, as
``poregas pack`` followed by ``poregas drain packing.xyzr`` would), ``pqs``,
``dem triaxial`` and ``dem uniaxial`` are one stage each. A ``network`` or
``drain`` sweep that gives ``packing`` (a file) skips the pack stage.

A stage's options are the options of the command's real parser
(:func:`stage_options`) that are fields of its config class; fields the sweep
sets itself (the chained ``packing`` file, the run's ``checkpoint_dir``) are
not options. :func:`run_stage` builds the config, calls the command's job
function and its ``write`` into the run's folder, and returns the summary.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
from pathlib import Path
from typing import Any

__all__ = ["CHAINS", "FILE_OPTIONS", "STAGE_COMMAND", "chain_for", "make_config", "run_stage", "stage_options"]

#: The commands a sweep runs and their stages, in order.
CHAINS: dict[str, tuple[str, ...]] = {
    "pack": ("pack",),
    "network": ("pack", "network"),
    "drain": ("pack", "drain"),
    "pqs": ("pqs",),
    "dem triaxial": ("triaxial",),
    "dem uniaxial": ("uniaxial",),
}

#: The command line of each stage (the parser whose options it takes).
STAGE_COMMAND: dict[str, tuple[str, ...]] = {
    "pack": ("pack",), "network": ("network",), "drain": ("drain",), "pqs": ("pqs",),
    "triaxial": ("dem",), "uniaxial": ("dem",),
}

#: Options whose values are input files (resolved against the sweep file's folder; their bytes are hashed).
FILE_OPTIONS = ("packing", "table", "image")

#: Config fields the sweep sets itself, per stage: never options of a sweep.
_SET_BY_SWEEP = {"checkpoint_dir", "progress"}

#: The file the pack stage writes and a chained network / drain stage reads.
PACKING_FILE = "packing.xyzr"


def _config_class(stage: str) -> type:
    if stage == "pack":
        from ..packing.job import PackConfig

        return PackConfig
    if stage == "network":
        from ..network.job import NetworkConfig

        return NetworkConfig
    if stage == "drain":
        from ..drainage.job import DrainConfig

        return DrainConfig
    if stage == "pqs":
        from ..levelset.job import PQSConfig

        return PQSConfig
    if stage == "triaxial":
        from ..dem.job import TriaxialConfig

        return TriaxialConfig
    from ..dem.uniaxial import UniaxialConfig

    return UniaxialConfig


@functools.cache
def _parser_actions(command: tuple[str, ...]) -> dict[str, argparse.Action]:
    """The actions of a command's real parser (``poregas CMD``), by destination."""
    from ..cli.main import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    cmd = sub.choices[command[0]]
    return {a.dest: a for a in cmd._actions if a.dest not in ("help", "config", "out", "quiet")}


@functools.cache
def stage_options(stage: str, chained: bool = False) -> dict[str, bool]:
    """The options of a stage: option name (config field) -> whether it takes a list of values (``nargs``).

    The names are the destinations of the command's real parser that are
    fields of the stage's config class (so output-only flags such as
    ``--no-plots`` are not among them). ``chained``: the stage reads the
    pack the stage before it wrote, so ``packing`` is not an option.
    """
    fields = {f.name for f in dataclasses.fields(_config_class(stage))} - _SET_BY_SWEEP
    if chained:
        fields.discard("packing")
    out = {}
    for dest, action in _parser_actions(STAGE_COMMAND[stage]).items():
        if dest in fields:
            out[dest] = action.nargs in ("+", "*") or (isinstance(action.nargs, int) and action.nargs > 1)
    return out


def chain_for(command: str, grid_keys) -> tuple[str, ...]:
    """The stages of ``command``: :data:`CHAINS`, without the pack stage when ``packing`` is given."""
    chain = CHAINS[command]
    if len(chain) > 1 and "packing" in set(grid_keys):
        return chain[1:]
    return chain


def make_config(stage: str, options: dict[str, Any], folder: Path | None = None, chained: bool = False):
    """The stage's config from its options (validated by ``Config.from_options``, messages naming ``--option``).

    ``folder``: the run's folder, giving a chained stage its ``packing`` file
    and a checkpointing stage (``pqs``, ``dem``) its ``checkpoint_dir``; None
    (validation before any run) puts placeholders there.
    """
    opts = dict(options)
    base = Path("run") if folder is None else Path(folder)
    if chained:
        opts["packing"] = str(base / PACKING_FILE)
    if stage in ("pqs", "triaxial", "uniaxial") and folder is not None:
        opts["checkpoint_dir"] = str(base / "checkpoint")
    return _config_class(stage).from_options(opts)


def run_stage(stage: str, options: dict[str, Any], folder: Path, *, chained: bool = False,
              plots: bool = True) -> dict:
    """Run one stage into ``folder`` with the command's own job and ``write``; return its summary.

    Raises what the job raises (TypeError, ValueError with the command's one-line messages).
    Cost: the command's job and its files.
    """
    config = make_config(stage, options, folder, chained)
    if stage == "pack":
        from ..cli.pack import write
        from ..packing.job import pack_job

        result = pack_job(config)
        write(result, folder)
        return result.summary()
    if stage == "network":
        from ..cli.network import write
        from ..network.job import network_job

        result = network_job(config, packing=config.load_packing())
        return write(result, folder, plots=plots)
    if stage == "drain":
        from ..cli.drain import write
        from ..drainage.job import drain_job

        result = drain_job(config, packing=config.load_packing())
        summary = write(result, folder, plots=plots)
        return summary | ({"warnings": list(result.warnings)} if result.warnings else {})
    if stage == "pqs":
        from ..cli.pqs import write
        from ..levelset.job import check_option_users, plan_pqs, run_plan

        check_option_users(dataclasses.asdict(config))
        notes: list[str] = []
        job = run_plan(plan_pqs(config, on_warning=notes.append))
        summary = write(job, folder)
        return summary | ({"warnings": notes} if notes else {})
    if stage == "triaxial":
        from ..cli.dem import write
        from ..dem.job import triaxial_job

        return write(triaxial_job(config), folder)
    from ..cli.dem_fluid import write
    from ..dem.uniaxial import uniaxial_job

    return write(uniaxial_job(config), folder)
