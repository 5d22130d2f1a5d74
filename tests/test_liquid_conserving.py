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
