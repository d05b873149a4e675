"""Quasi-static drainage with wetting-phase trapping in infinite-acting and finite pore networks."""

from .job import DrainConfig, DrainJobResult, drain_job
from .quasistatic import Invasion, drain, invade_and_trap
from .result import SUMMARY_KEYS, DrainageResult

__all__ = ["SUMMARY_KEYS", "DrainConfig", "DrainJobResult", "DrainageResult", "Invasion", "drain", "drain_job",
           "invade_and_trap"]
