"""The liquid content: saturation (Eq. 5) and the pendular-range check."""
from typing import NamedTuple

from yade_scripts.core.model import PENDULAR_RANGE
from yade_scripts.core.units import saturation  # noqa: F401  (Eq. 5; the card refuses S > 1 with it)


class PendularCheck(NamedTuple):
    pendular: bool
    note: str


def pendular_check(volume_ratio):
    """Whether V/a^3 lies in the pendular range 1e-4 ... 8e-3 of MODEL.md, and why not."""
    low, high = PENDULAR_RANGE
    if volume_ratio < low:
        return PendularCheck(False, f"V/a^3 = {volume_ratio:g} < {low:g}: too little liquid to form bridges on rough grains")
    if volume_ratio > high:
        return PendularCheck(False, f"V/a^3 = {volume_ratio:g} > {high:g}: bridges on one grain would merge (funicular)")
    return PendularCheck(True, f"V/a^3 = {volume_ratio:g} is within the pendular range {low:g} ... {high:g}")
