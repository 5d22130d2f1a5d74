"""Capillary branch of the contact law on two grains driven kinematically."""
import math

import numpy as np
import pytest
from yade import Vector3

from yade_scripts.core import model
from tests.pair import O, RADIUS, gap, pair_scene, phys
from yade_scripts.pendular import capillary_physics

pytestmark = pytest.mark.yade

GAMMA, V = 1.0, 1e-3  # a = 1
D0 = V ** (1 / 3)
F0 = math.pi * GAMMA
SPEED = 1.0  # 1e-4 per step with dt = 1e-4


def approach_touch_separate(ip2):
    """Approach from h = 0.05, touch, separate beyond D0; return per-step records."""
    _, b2, _ = pair_scene(ip2, gap=0.05)
    rec = []
    b2.state.vel = Vector3(-SPEED, 0, 0)
    for _ in range(560):  # to an overlap of 6e-3
        O.step()
        p = phys()
        rec.append(("in", gap() if p else None, p.fCap if p else 0.0, p.bridge if p else False))
    b2.state.vel = Vector3(SPEED, 0, 0)
    for _ in range(1200):  # back out to h = 0.114 > D0
        O.step()
        p = phys()
        rec.append(("out", gap() if p else None, p.fCap if p else 0.0, p.bridge if p else False))
    return rec


@pytest.fixture(scope="module")
def hysteretic():
    return approach_touch_separate(capillary_physics(surface_tension=GAMMA, volume_ratio=V))


def test_no_attraction_on_approach(hysteretic):
    before_touch = [r for r in hysteretic if r[0] == "in" and (r[1] is None or r[1] > 0)]
    assert len(before_touch) > 400
    assert all(r[2] == 0.0 for r in before_touch)


def test_exactly_minus_F0_in_contact(hysteretic):
    touching = [r for r in hysteretic if r[1] is not None and r[1] <= 0]
    assert len(touching) > 100
    assert all(r[2] == pytest.approx(-F0, rel=1e-14) for r in touching)


def test_separation_follows_eq4(hysteretic):
    out = np.array([(r[1], r[2]) for r in hysteretic if r[0] == "out" and r[1] is not None and 0 < r[1] <= D0])
    assert len(out) > 900  # many gaps between contact and D0
    ref = model.maugis_force(out[:, 0], 1.0, V, GAMMA, D0)
    assert np.max(np.abs(out[:, 1] / ref - 1)) < 1e-9


def test_rupture_beyond_D0_erases_interaction(hysteretic):
    out = [r for r in hysteretic if r[0] == "out"]
    first_gone = next(i for i, r in enumerate(out) if r[1] is None or r[1] > D0)
    # the last bridged gap is within one step (1e-4) of D0; beyond it no force and no interaction
    assert out[first_gone - 1][1] == pytest.approx(D0, abs=1.01e-4)
    assert all(r[2] == 0.0 and r[1] is None for r in out[first_gone:])


def test_reapproach_without_touching_gives_no_force():
    ip2 = capillary_physics(surface_tension=GAMMA, volume_ratio=V)
    _, b2, _ = pair_scene(ip2, gap=0.0005)
    b2.state.vel = Vector3(-SPEED, 0, 0)
    for _ in range(10):
        O.step()
    assert phys().bridge
    b2.state.vel = Vector3(SPEED, 0, 0)
    while phys() is not None:
        O.step()
    b2.state.vel = Vector3(-SPEED, 0, 0)
    forces = []
    for _ in range(int(0.9 * D0 / 1e-4)):  # come back to h ~ 0.1 D0, never touching
        O.step()
        forces.append(O.forces.f(1).norm())
    assert max(forces) == 0.0 and phys() is None


def test_no_hysteresis_attracts_from_D0():
    ip2 = capillary_physics(surface_tension=GAMMA, volume_ratio=V, hysteresis=False)
    assert ip2.detectionFactor(RADIUS) == pytest.approx(1 + D0)
    _, b2, _ = pair_scene(ip2, gap=D0 + 0.005)
    b2.state.vel = Vector3(-SPEED, 0, 0)
    first = None
    for _ in range(200):
        O.step()
        p = phys()
        if p is not None and p.bridge and first is None:
            first = (gap(), p.fCap)
    h, f = first
    assert D0 - 1e-4 < h <= D0  # the first step at or inside D0
    assert f == pytest.approx(float(model.maugis_force(h, 1.0, V, GAMMA, D0)), rel=1e-9)


def test_default_law_is_the_sphere_sphere_radius_form(hysteretic):
    # MODEL.md: 2V/(pi R h^2) with R = a/2 under the root, written out here by hand.
    assert capillary_physics().forceModel == "maugis"
    out = np.array([(r[1], r[2]) for r in hysteretic if r[0] == "out" and r[1] is not None and 0 < r[1] <= D0])
    h, f = out.T
    radius_form = -math.pi * GAMMA * (1 - 1 / np.sqrt(1 + 2 * V / (math.pi * RADIUS * h**2)))
    printed_form = -math.pi * GAMMA * (1 - 1 / np.sqrt(1 + 2 * V / (math.pi * 1.0 * h**2)))
    assert np.max(np.abs(f / radius_form - 1)) < 1e-9
    assert np.max(np.abs(f / printed_form - 1)) > 0.1  # the two forms differ: the check can tell


def test_old_name_maugis_radius_is_the_default_law():
    ip2 = capillary_physics(surface_tension=GAMMA, volume_ratio=V, force_model="maugis_radius")
    assert ip2.forceModel == "maugis"


def test_unequal_spheres_use_the_derjaguin_radius():
    # R* = R1 R2/(R1+R2): F0 = 4 pi Gamma R*, gap term V/(pi R* h^2) (MODEL.md), absolute V.
    r1, r2, vol = 0.3, 0.6, 1e-3
    r_star = r1 * r2 / (r1 + r2)
    _, b2, _ = pair_scene(capillary_physics(surface_tension=GAMMA, volume=vol), gap=-0.001, radii=(r1, r2))
    O.step()
    assert phys().F0 == pytest.approx(4 * math.pi * GAMMA * r_star, rel=1e-14)
    assert phys().fCap == pytest.approx(-phys().F0, rel=1e-14)
    b2.state.vel = Vector3(SPEED, 0, 0)
    rows = []
    while phys() is not None:
        if gap() > 0:
            rows.append((gap(), phys().fCap))
        O.step()
    h, f = np.array(rows).T
    ref = -4 * math.pi * GAMMA * r_star * (1 - 1 / np.sqrt(1 + vol / (math.pi * r_star * h**2)))
    assert len(h) > 500 and np.max(np.abs(f / ref - 1)) < 1e-9


@pytest.mark.parametrize("name,form", [("maugis_printed", "printed"), ("soulie", None)])
def test_force_model_variants(name, form):
    ip2 = capillary_physics(surface_tension=GAMMA, volume_ratio=V, force_model=name)
    _, b2, _ = pair_scene(ip2, gap=-0.001)
    O.step()
    b2.state.vel = Vector3(SPEED, 0, 0)
    rows = []
    while phys() is not None:
        O.step()
        if phys() is not None:
            rows.append((gap(), phys().fCap))
    h, f = np.array(rows).T
    if form:
        ref = model.maugis_force(h, 1.0, V, GAMMA, D0, form=form)
    else:
        ref = model.soulie_force(h, RADIUS, RADIUS, V, GAMMA, D0)
    assert len(h) > 900
    assert np.max(np.abs(f / ref - 1)) < 1e-9


def test_soulie_weaker_at_contact_than_maugis():
    # MODEL.md: about 10 % weaker at contact for V = 1e-3 a^3
    ratio = model.soulie_force(0.0, 0.5, 0.5, V, GAMMA, D0) / model.maugis_force(0.0, 1.0, V, GAMMA, D0)
    assert 0.85 < ratio < 0.92


def test_dry_pair_has_no_capillary_work():
    for ip2 in (capillary_physics(), capillary_physics(surface_tension=GAMMA, volume_ratio=V, force_model="none"),
                capillary_physics(surface_tension=GAMMA)):
        _, b2, _ = pair_scene(ip2, gap=-0.001)
        O.step()
        assert not phys().wet and phys().fCap == 0.0 and ip2.detectionFactor(RADIUS) == 1.0
        b2.state.vel = Vector3(SPEED, 0, 0)
        for _ in range(15):
            O.step()
        assert phys() is None  # erased as soon as the contact opens


def test_python_and_the_plugin_share_one_list_of_force_models():
    from yade_scripts.core.registry import FORCE_MODELS, RENAMED_MODELS
    assert FORCE_MODELS == ("none", "maugis", "maugis_printed", "soulie") and RENAMED_MODELS == {"maugis_radius": "maugis"}
    for name in FORCE_MODELS:
        assert capillary_physics(force_model=name).forceModel == name
    with pytest.raises(ValueError) as e:
        capillary_physics(force_model="willett")
    assert ", ".join(FORCE_MODELS) in str(e.value)


def test_python_and_the_plugin_share_the_default_model_and_the_stress_parts():
    from yade import wrapper

    from yade_scripts.core.params import ShearParams
    from yade_scripts.core.registry import DEFAULT_MODEL, FORCE_MODELS, STRESS_PARTS
    assert DEFAULT_MODEL == "maugis" == capillary_physics().forceModel == ShearParams().force_model
    ip2 = capillary_physics(surface_tension=0.1, volume_ratio=1e-3)
    pair_scene(ip2, gap=-0.001, periodic=True)
    O.step()
    assert phys().forceModel == FORCE_MODELS.index(DEFAULT_MODEL)  # the index the pair holds
    parts = wrapper.ShearMeasurement().stressParts()
    assert [k for k in parts if k in STRESS_PARTS] == [k for k in parts if hasattr(parts[k], "trace")]
    assert set(STRESS_PARTS) <= set(parts) and len(STRESS_PARTS) == 7
