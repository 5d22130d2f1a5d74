"""The scene as plain values (``core.scene_spec``): each force model's capillary slope at
contact against the derivative of its force and against the plugin's, and a built scene
against its spec."""
import math

import pytest

from yade_scripts.core import model, plan, registry, scene_spec, units
from yade_scripts.core.params import ShearParams

GAMMA = 0.3


@pytest.mark.parametrize("volume", [1e-4, 1e-3, 8e-3])
@pytest.mark.parametrize("name", ["maugis", "maugis_printed", "soulie"])
def test_each_models_slope_is_the_derivative_of_its_force_as_the_gap_opens(name, volume):
    r1, r2, h = 0.4, 0.6, 1e-7  # unequal grains: a = 4 R* = 0.96
    a = model.effective_diameter(r1, r2)
    force = (lambda x: model.maugis_force(x, a, volume, GAMMA, 1.0, form=model.MAUGIS_FORMS[name])) \
        if name in model.MAUGIS_FORMS else (lambda x: model.soulie_force(x, r1, r2, volume, GAMMA, 1.0))
    # the force grows as |F - F(0)| ~ slope h (Maugis: exactly linear near contact at first order)
    numeric = abs(float(force(h)) - float(force(1e-12))) / (h - 1e-12)
    assert model.contact_slope(name, r1, r2, volume, GAMMA) == pytest.approx(numeric, rel=1e-4)


def test_every_force_model_of_the_plugin_has_a_slope():
    for name in registry.FORCE_MODELS:
        assert model.contact_slope(name, 0.5, 0.5, 1e-3, GAMMA) >= 0
    assert model.contact_slope("none", 0.5, 0.5, 1e-3, GAMMA) == 0.0
    with pytest.raises(ValueError, match="no contact slope"):
        model.contact_slope("bogus", 0.5, 0.5, 1e-3, GAMMA)


def test_the_planner_times_each_force_model_by_its_own_slope():
    # small V, small P*, soft grains: the capillary stiffness sets the step, and the models differ there
    steps = {m: plan.time_step(ShearParams(P_star=0.01, V=1e-4, kappa=1000, force_model=m, I=1e-3))
             for m in ("maugis", "maugis_printed", "soulie")}
    slopes = {m: model.contact_slope(m, 0.5, 0.5, 1e-4, units.surface_tension(0.01)) for m in steps}
    assert len(set(steps.values())) == 3
    for m in steps:  # static limit 0.1 sqrt(m / slope)
        assert steps[m] == pytest.approx(0.1 * math.sqrt(units.MASS / slopes[m]), rel=1e-12)


def test_a_spec_holds_what_the_parameters_ask_for_and_nothing_else():
    dry = scene_spec.spec(ShearParams(P_star=math.inf, record_every=0.01))
    assert dry.liquid == dict(force_model="none", damping_ratio=ShearParams.damping)
    assert list(dry.runners) == ["recorder"]
    wet = scene_spec.spec(ShearParams(P_star=1.0, record_every=0.01, snapshot_every=0.5, liquid_every=0.01))
    assert list(wet.runners) == list(scene_spec.RUNNER_SETTINGS)  # liquid first: a record sees the new V
    assert wet.runners["snapshotter"] == pytest.approx(50 * wet.runners["recorder"], abs=50)
    conserved = scene_spec.spec(ShearParams(P_star=1.0, D0=0.2), volume_ratio=2e-3)
    assert conserved.liquid["volume_ratio"] == 2e-3 and conserved.liquid["rupture_factor"] == pytest.approx(0.2 / 2e-3 ** (1 / 3))
    assert conserved.dt == scene_spec.time_step(ShearParams(P_star=1.0, D0=0.2), 2e-3)


@pytest.mark.yade
def test_the_plugin_gives_the_same_slopes():
    from yade_scripts.pendular import capillary_physics
    for name in ("maugis", "maugis_printed", "soulie"):
        for volume in (1e-4, 1e-3, 8e-3):
            ip2 = capillary_physics(surface_tension=GAMMA, volume_ratio=volume, force_model=name)
            for r1, r2 in ((0.5, 0.5), (0.4, 0.6)):
                a = model.effective_diameter(r1, r2)
                assert ip2.contactSlope(r1, r2) == pytest.approx(
                    model.contact_slope(name, r1, r2, volume * a**3, GAMMA), rel=1e-12), (name, volume, r1, r2)


@pytest.mark.yade
def test_a_built_scene_is_its_spec(cache, tmp_path):
    from yade_scripts import shear, shear_scene
    assert list(shear_scene.RUNNERS) == list(scene_spec.RUNNER_SETTINGS)
    for m in ("maugis_printed", "soulie"):
        p = ShearParams(N=64, P_star=0.05, V=1e-4, force_model=m, I=0.01, strain=0.01, record_every=0.001)
        run = shear.ShearRun.create(p, str(tmp_path / m), cache=cache)
        spec = scene_spec.spec(p)
        assert shear.O.dt == spec.dt
        assert run.servo.gain == spec.servo["gain"] and run.servo.maxStrainRate == spec.servo["maxStrainRate"]
        assert shear.O.engines[-1].iterPeriod == spec.runners["recorder"]
        ip2 = shear._functors()[1]
        assert ip2.contactSlope(0.5, 0.5) == pytest.approx(scene_spec.stiffnesses(p)[1], rel=1e-12)
