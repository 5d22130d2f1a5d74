"""Energy balance of a run from YADE's energy tracker (``O.energy`` with
``O.trackEnergy = True``): the plugin's law (potentials ``elastPotential``,
``capPotential``; dissipations ``plastDissip``, ``viscDissip``, ``tangStiffDissip``,
``capFormation``), NewtonIntegrator's ``kinetic`` and SimpleShearServo's ``cellWork`` (the
cell's work on the grains, negative when energy goes in). Their sum is conserved up to the
time-integration error; this module measures how well.
"""
from typing import NamedTuple

POTENTIALS = ("kinetic", "elastPotential", "capPotential")
DISSIPATIONS = ("plastDissip", "viscDissip", "tangStiffDissip", "capFormation")
WORK = "cellWork"
# Largest accepted imbalance, as a fraction of the energy turnover over the stretch, the
# mean of the work put in and the energy dissipated (equal in steady shear; a stretch
# near rest where bridges form does little work but dissipates their surface energy). It
# falls with the time step (the leapfrog's kinetic energy lags half a step): at I = 0.562
# (make stability, N = 256) the static step alone, factors 0.1 / 0.05 / 0.025, left
# 6.0-10.5 % / 2.1-3.7 % / 0.1-1.9 % dry and 1.9-3.0 % / 0.5-1.3 % / up to 2.3 % wet; the
# rule with its collision limit (core.timestep) 0.1-1.6 % over the 18 cases (MODEL.md section 6).
TOLERANCE = 0.02


class Balance(NamedTuple):
    work: float          # energy put in by the cell over the stretch (> 0 when it shears)
    stored: float        # change of kinetic + elastic + capillary energy
    dissipated: float    # dissipated over the stretch
    imbalance: float     # (stored + dissipated - work) / turnover
    turnover: float      # (|work| + |dissipated|) / 2
    parts: dict          # each named change over the stretch


def balance(start, end):
    """The balance between two readings of the tracker (dicts name -> value, e.g.
    ``dict(O.energy.items())``); names missing from a reading count as 0."""
    change = {k: end.get(k, 0.0) - start.get(k, 0.0) for k in POTENTIALS + DISSIPATIONS + (WORK,)}
    work = -change[WORK]
    stored = sum(change[k] for k in POTENTIALS)
    dissipated = sum(change[k] for k in DISSIPATIONS)
    turnover = 0.5 * (abs(work) + abs(dissipated))
    return Balance(work, stored, dissipated, (stored + dissipated - work) / turnover if turnover else float("nan"), turnover,
                   change)
