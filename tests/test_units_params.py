"""Units, the physical-value converter and parameter checks (no YADE)."""
import math

import pytest

from yade_scripts.core import units
from yade_scripts.core.params import LAW_VERSION, ShearParams, upgrade_record


def test_glass_beads_stiffness_numbers():
    # MODEL.md: glass beads (E = 70 GPa, nu = 0.3) give kappa ~ 8400 at 100 kPa, ~39000 at 10 kPa.
    assert units.from_physical(70e9, 0.3, 1e-4, 2500, 0, 1e5)["kappa"] == pytest.approx(8400, rel=0.01)
    assert units.from_physical(70e9, 0.3, 1e-4, 2500, 0, 1e4)["kappa"] == pytest.approx(39000, rel=0.01)


def test_water_reduced_pressure_and_inertial_number():
    # Water, a = 0.1 mm: P* = 1 at sigma_22 = pi Gamma / a ~ 2.3 kPa.
    sigma = math.pi * 0.073 / 1e-4
    d = units.from_physical(70e9, 0.3, 1e-4, 2500, 0.073, sigma, shear_rate=10.0)
    assert d["P_star"] == pytest.approx(1.0, rel=1e-12)
    m = 2500 * math.pi * 1e-12 / 6
    assert d["I"] == pytest.approx(10.0 * math.sqrt(m / (1e-4 * sigma)), rel=1e-12)
    assert math.isinf(units.from_physical(70e9, 0.3, 1e-4, 2500, 0, sigma)["P_star"])


def test_internal_units_reproduce_the_dimensionless_numbers():
    kappa, nu, p_star, I = 8400.0, 0.3, 0.436, 0.01
    E = units.young_modulus(kappa, nu)
    assert (E / (1 - nu**2) / units.PRESSURE) ** (2 / 3) == pytest.approx(kappa, rel=1e-12)
    gamma = units.surface_tension(p_star)
    assert units.DIAMETER * units.PRESSURE / (math.pi * gamma) == pytest.approx(p_star, rel=1e-12)
    gdot = units.shear_rate(I)
    assert gdot * math.sqrt(units.MASS / (units.DIAMETER * units.PRESSURE)) == pytest.approx(I, rel=1e-12)
    assert units.DENSITY * math.pi / 6 == pytest.approx(units.MASS)


@pytest.mark.parametrize("bad", [dict(I=0), dict(I=2), dict(N=3), dict(kappa=-1), dict(mu=float("nan")),
                                 dict(P_star=0), dict(V=-1e-3), dict(D0=-0.1), dict(force_model="capillary"),
                                 dict(record_every=0), dict(record_every=2, strain=1), dict(steady_from=12),
                                 dict(P_star=1, V=0), dict(P_star=1, force_model="none"), dict(poisson=0.7)])
def test_invalid_parameters_are_named(bad):
    with pytest.raises(ValueError) as e:
        ShearParams(**bad)
    assert next(iter(bad)) in str(e.value)


def test_table_values_are_coerced_and_unknown_names_refused():
    p = ShearParams.from_mapping({"N": "300", "P_star": "1", "hysteresis": "False", "I": 0.01})
    assert (p.N, p.P_star, p.hysteresis, p.I, p.wet) == (300, 1.0, False, 0.01, True)
    with pytest.raises(TypeError, match="Pstar"):
        ShearParams.from_mapping({"Pstar": 1})


def test_rupture_factor_and_window():
    assert ShearParams(V=1e-3).rupture_factor == 1.0
    assert ShearParams(V=1e-3, D0=0.01).rupture_factor == pytest.approx(0.1)
    assert ShearParams(V=1e-3).rupture_distance == pytest.approx(0.1, rel=1e-12)  # MODEL.md: D0 = V^(1/3)
    assert ShearParams(V=1e-3, D0=0.01).rupture_distance == 0.01
    assert ShearParams(strain=10).averaging_start == 5
    assert ShearParams(strain=10, steady_from=3).averaging_start == 3


def test_the_default_law_and_its_version_are_recorded():
    p = ShearParams()
    assert p.force_model == "maugis" and p.to_record()["law_version"] == LAW_VERSION == 2
    assert ShearParams.from_record(p.to_record()) == p
    with pytest.warns(DeprecationWarning, match="maugis_radius"):
        assert ShearParams(force_model="maugis_radius").force_model == "maugis"


def test_old_records_keep_the_law_they_ran():
    # Law version 1 (no law_version): "maugis" was the printed form, "maugis_radius" today's maugis.
    with pytest.warns(UserWarning, match="'maugis_printed'"):
        assert ShearParams.from_record(dict(P_star=1.0, force_model="maugis")).force_model == "maugis_printed"
    with pytest.warns(UserWarning, match="'maugis_radius' is today's 'maugis'"):
        assert upgrade_record(dict(P_star=1.0, force_model="maugis_radius"))["force_model"] == "maugis"
    assert upgrade_record(dict(P_star=1.0, force_model="soulie", law_version=1))["force_model"] == "soulie"
    assert upgrade_record(dict(P_star=1.0, force_model="maugis", law_version=2))["force_model"] == "maugis"
    assert upgrade_record({"N": 10}) == {"N": 10, "law_version": 2}
    with pytest.raises(ValueError, match="law version 3"):
        upgrade_record(dict(force_model="maugis", law_version=3))
