"""The liquid-conserving variant (``liquid_every``): V rescaled so that z V stays put."""
import os

import numpy as np
import pytest

from yade_scripts import shear
from yade_scripts.core import runfolder, units
from yade_scripts.core.params import ShearParams

pytestmark = [pytest.mark.yade, pytest.mark.slow]

O = shear.O
EVERY = 0.01


@pytest.fixture(scope="module")
def conserving(tmp_path_factory, cache):
    """A wet run from a dense packing (bridges break as it dilates), recorded twice per
    rescaling, stopped half-way and resumed from its checkpoint to its end: (time series with
    a column ``rescaled``, total liquid of the first part and of the resumed part)."""
    out = str(tmp_path_factory.mktemp("run"))
    p = ShearParams(N=200, I=0.1, P_star=1.0, strain=0.3, record_every=EVERY / 2, liquid_every=EVERY,
                    checkpoint_every=0.3)
    log = open(os.devnull, "w")
    first = shear.ShearRun.create(p, out, cache=cache, log=log)
    first.run()
    second = shear.ShearRun.resume(out, strain=0.6, log=log)
    second.run()
    folder = runfolder.RunFolder(out)
    period = round(EVERY / (units.shear_rate(p.I) * folder.params()["dt"]))
    ts = folder.timeseries()
    return ts.assign(rescaled=ts["iter"] % period == 0), first.liquid, second.liquid


def test_total_liquid_is_conserved_to_the_rescaling_resolution(conserving):
    ts, liquid, resumed = conserving
    assert resumed == liquid  # the target survives the checkpoint
    total = ts["z_b"] * ts["V"]
    # At a rescaling z V is the first rescaling's value exactly; between two, bridges form
    # and break at fixed V, so z V drifts by at most the relative change of z over one
    # interval.
    at = ts[ts["rescaled"]]
    assert len(at) >= 50
    np.testing.assert_allclose(at["z_b"] * at["V"], liquid, rtol=1e-12)
    step = np.abs(np.diff(at["z_b"].to_numpy())).max() / ts["z_b"].min()
    assert np.abs(total[ts["strain"] >= at["strain"].iloc[0]] / liquid - 1).max() <= step + 1e-12
    assert 0 < step < 0.2


def test_volume_follows_the_bridge_count(conserving):
    ts, liquid, _ = conserving
    at = ts[ts["rescaled"]]
    assert at["V"].iloc[0] == pytest.approx(1e-3, rel=1e-12)  # the first rescaling keeps V
    # Bridges formed at contact outlive it (they break beyond D0), so the first strains add
    # bridges and V shrinks with 1/z: z rises from 5.9-6.05 to 6.55-6.71 within strain 0.6
    # (four runs; two threads make each trajectory differ). Where z ends is a fluctuation
    # (0 to +4.5% over the start in those runs), so the bound is on the smallest V.
    assert at["V"].min() < 0.98 * at["V"].iloc[0]
    np.testing.assert_allclose(at["V"] / at["V"].iloc[0], at["z_b"].iloc[0] / at["z_b"], rtol=1e-12)


def test_dry_runs_refuse_it():
    with pytest.raises(ValueError, match="liquid_every"):
        ShearParams(P_star=float("inf"), liquid_every=0.01)


def test_a_given_total_liquid_is_held_from_the_first_rescaling(tmp_path, cache):
    """``liquid_total`` (z V/a^3, e.g. a water content's): V starts at the given V and
    becomes liquid_total / z at the first rescaling, and z V stays there."""
    total = 8e-3  # about 1.3x the z V of V = 1e-3 at the start (z ~ 6)
    p = ShearParams(N=200, I=0.1, P_star=1.0, strain=0.1, record_every=EVERY, liquid_every=EVERY, liquid_total=total,
                    checkpoint_every=0)
    run = shear.ShearRun.create(p, str(tmp_path), cache=cache, log=open(os.devnull, "w"))
    run.run()
    ts = runfolder.RunFolder(str(tmp_path)).timeseries()
    assert run.liquid == total
    later = ts[ts["strain"] >= 2 * EVERY]  # records at rescalings (record_every = liquid_every)
    np.testing.assert_allclose(later["z_b"] * later["V"], total, rtol=1e-9)
    # the first rescaling's own total would be about 6e-3 (V = 1e-3 at z ~ 6), and V <= 1e-3 as
    # z grows; the given 8e-3 keeps V = 8e-3/z above 1e-3 for any z < 8
    assert (later["V"] > 1e-3).all()


def test_a_total_without_the_variant_is_refused():
    with pytest.raises(ValueError, match="liquid_total = 0.008 .* needs liquid_every > 0"):
        ShearParams(P_star=1.0, liquid_total=8e-3)
