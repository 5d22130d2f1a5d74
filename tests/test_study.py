"""The study: its grid as tables, its report on a synthetic study folder with known
constitutive parameters, and the conversion to geomechanics units."""
import math
import os

import numpy as np
import pandas as pd
import pytest

from analysis import __main__ as cli
from analysis import fits, geomechanics, study
from yade_scripts.core import collect, runfolder
from yade_scripts.core import study as grid
from yade_scripts.core import table as param_table
from yade_scripts.core.params import ShearParams

# Synthetic truth: mu_0(P*) = MU_1 + COHESION / P* (a Mohr-Coulomb line in F0/a^2 units),
# mu* = mu_0 + C I^ALPHA, 1/Phi = 1/PHI_0 + E I^NU, with error bars MU_ERR and PHI_ERR.
MU_1, COHESION, C, ALPHA = 0.35, 0.4, 0.6, 0.7
PHI_0, E, NU = 0.59, 0.4, 0.8
MU_ERR, PHI_ERR = 0.004, 0.0008
P_STARS = (1.0, 2.0, 5.0, math.inf)
INERTIAL = (0.01, 0.0316, 0.1, 0.178, 0.316, 0.562)


def _mu0(p_star):
    return MU_1 + COHESION / p_star


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """Run folders with params.json and summary.json only (what the report reads besides
    snapshots), the values drawn about the truth with their error bars."""
    root = tmp_path_factory.mktemp("study")
    rng = np.random.default_rng(12)
    for ps in P_STARS:
        for i in INERTIAL:
            p = ShearParams(N=4000, I=i, P_star=ps, strain=10, steady_from=4)
            mu = _mu0(ps) + C * i**ALPHA + rng.normal(0, MU_ERR)
            phi = 1 / (1 / PHI_0 + E * i**NU) + rng.normal(0, PHI_ERR)
            values = dict(mu_star=(mu, MU_ERR), Phi=(phi, PHI_ERR), z_c=(4.0, 0.01), z_d=(0.5, 0.01),
                          capillary_22=(-0.3 / ps if math.isfinite(ps) else 0.0, 0.002), N1=(0.05, 0.01), N2=(0.02, 0.01))
            f = runfolder.RunFolder(str(root / f"main-P{ps:g}-I{i:g}"))
            f.start(dict(p.to_record(), averaging_start=4.0, rupture_distance=p.rupture_distance))
            f.write_summary(dict(params=p.to_record(), status="complete", cpu=3600.0, wall=1800.0, steps=1,
                                 values={k: dict(mean=m, error=e, converged=True) for k, (m, e) in values.items()}))
    return str(root)


def _table(path):
    t = collect.batch_table(path)
    t["family"] = [grid.family(r) for r in t.to_dict("records")]
    return t


def test_eq10_fits_recover_the_parameters_within_their_error_bars(folder):
    series = study.constitutive_fits(_table(folder))
    assert [f.p_star for f in series] == sorted(P_STARS)
    for f in series:
        truth = {"mu_0": _mu0(f.p_star), "c": C, "alpha": ALPHA, "Phi_0": PHI_0, "e": E, "nu": NU}
        for fit in (f.friction, f.dilatancy):
            for name, v, e in zip(fit.names, fit.values, fit.errors):
                assert abs(v - truth[name]) < 3 * e, (f.p_star, name, v, e)  # 3 sigma: 1 in 370 misses
            assert fit.dof == len(INERTIAL) - 3
        assert f.cpu == pytest.approx(len(INERTIAL) * 3600.0)


def test_eq10_is_fitted_to_state_points_with_the_replicas_scatter_as_their_error():
    # Two replicas per I at mu_true -+ d and Phi_true -+ d_phi, each stating an error 20x
    # smaller than d: the combined point sits on the law with error d (between-replica:
    # within sqrt(chi2) = (e/sqrt 2) sqrt(2 d^2/e^2)), so the fit must equal a fit of the exact
    # law with errors d, and not the one the replicas' own error bars would give.
    d, d_phi, i = 0.01, 0.002, np.array(INERTIAL)
    mu = _mu0(1.0) + C * i**ALPHA
    phi = 1 / (1 / PHI_0 + E * i**NU)
    rows = [dict(family="main", N=1000, I=x, P_star=1.0, seed=seed, cpu=10.0, status="complete",
                 mu_star=m + sign * d, mu_star_error=d / 20, Phi=f + sign * d_phi, Phi_error=d_phi / 20)
            for x, m, f in zip(i, mu, phi) for seed, sign in ((1, -1), (2, 1))]
    (f,) = study.fits_by_p_star(pd.DataFrame(rows))
    assert (f.points, f.runs, f.cpu) == (len(i), 2 * len(i), 20.0 * len(i))
    for got, want in ((f.friction, fits.friction_law(i, mu, np.full(len(i), d))),
                      (f.dilatancy, fits.dilatancy_law(i, phi, np.full(len(i), d_phi)))):
        np.testing.assert_allclose(got.values, want.values, rtol=1e-6)
        np.testing.assert_allclose(got.errors, want.errors, rtol=1e-6)
    np.testing.assert_allclose(f.friction.values, [_mu0(1.0), C, ALPHA], rtol=1e-6)


def test_mohr_coulomb_line_through_the_critical_states(folder):
    crit = study.critical_states(study.constitutive_fits(_table(folder)))
    np.testing.assert_allclose(crit.s22, [1, 2, 5])
    line = crit.line
    assert abs(line.cohesion - COHESION) < 3 * line.cohesion_error
    assert abs(line.friction - MU_1) < 3 * line.friction_error
    assert line.dof == 1 and 0 <= line.p_value <= 1


def test_effective_pressure_rows(folder):
    t = _table(folder)
    rows = study.effective_pressure(t, study.constitutive_fits(t))
    assert [r.p_star for r in rows] == [1.0, 2.0, 5.0]
    r = rows[0]
    assert r.beta == pytest.approx(0.3) and r.inertial_number == 0.01
    phi = t.loc[(t["P_star"] == 1.0) & (t["I"] == 0.01), "Phi"].iloc[0]
    assert (r.rumpf_low, r.rumpf_high) == pytest.approx((phi * 4.0 / math.pi, phi * 4.5 / math.pi))  # Eq. 16
    assert r.predicted == pytest.approx(1.3 * MU_1, abs=3 * r.predicted_error + 1e-9)


def test_the_report_and_its_geomechanics_section(folder, tmp_path, capsys):
    cli.main(["study", folder, "--out", str(tmp_path), "--diameter", "1e-4", "--surface-tension", "0.073",
              "--young", "70e9"])
    text = open(tmp_path / "report.md").read()
    for heading in ("Eq. 10 fits per P*", "Mohr-Coulomb line", "Effective pressure", "geomechanics units"):
        assert heading in text
    assert "24 runs, 24.00 CPU hours" in text
    assert os.path.exists(tmp_path / "mu_star_of_I.png") and os.path.exists(tmp_path / "p_q.png")
    with pytest.raises(SystemExit):
        cli.main(["study", folder, "--diameter", "1e-4"])  # a grain size alone is not enough


def test_geomechanics_against_hand_computed_values():
    glass_water = geomechanics.Material(diameter=1e-4, surface_tension=0.073, young=70e9, poisson=0.3)
    unit = math.pi * 0.073 / 1e-4  # 2293.36 Pa
    assert geomechanics.stress_unit(glass_water) == pytest.approx(2293.3626, rel=1e-6)
    assert geomechanics.normal_stress(1.0, glass_water) / 1e3 == pytest.approx(2.2934, rel=1e-4)  # MODEL.md: ~2.3 kPa
    # MODEL.md: glass beads give kappa = 8400 at 100 kPa.
    assert geomechanics.stiffness_number(1e5 / unit, glass_water) == pytest.approx(8400, rel=1e-3)
    assert geomechanics.stress_at_stiffness(8400, glass_water) == pytest.approx(1e5, rel=2e-3)
    assert geomechanics.friction_angle(1.0) == pytest.approx(45.0)
    p, q = geomechanics.p_q(1.0, 1.0, 1.0, 0.5)
    assert (p, q) == pytest.approx((1.0, math.sqrt(0.75)))
    p, q = geomechanics.p_q(3.0, 0.0, 0.0, 0.0)  # uniaxial: q = |s11 - s22|
    assert (p, q) == pytest.approx((1.0, 3.0))
    assert geomechanics.rumpf_tensile_strength(0.6, 6.0, glass_water) == pytest.approx(0.6 * 6 * 0.073 / 1e-4)
    assert geomechanics.water_content(6.0, 1e-3, glass_water) == pytest.approx(0.4 * 3 * 6 * 1e-3 / math.pi)


def test_study_tables_are_written_from_the_grid_and_pass_the_checker():
    for name, text in grid.tables().items():
        path = os.path.join(grid.FOLDER, name)
        assert open(path).read() == text, f"{name} is stale: python3 -m yade_scripts.cli.study_tables"
        assert param_table.problems(path) == []
    _, rows, _ = param_table.read(os.path.join(grid.FOLDER, "study.table"))
    params = [param_table.parameters(r) for r in rows]
    main = [p for p in params if grid.family(p.to_record()) == "main"]
    assert len(main) == len(grid.INERTIAL_NUMBERS) * len(grid.REDUCED_PRESSURES) == 70
    assert {p.I for p in main} == set(grid.INERTIAL_NUMBERS) and all(p.N == 4000 and p.mu == 0.3 for p in main)
    families = {grid.family(p.to_record()) for p in params}
    assert families == {"main", "stiff", "volume", "rupture", "nohyst", "soulie", "tall", "conserve"}
    conserve = [p for p in params if p.liquid_every > 0]
    assert {p.P_star for p in conserve} == {1.0, 0.436} and min(p.I for p in conserve) == 0.01
    assert all(p.D0 in (0.01, 0.0) for p in params if grid.family(p.to_record()) == "rupture")
