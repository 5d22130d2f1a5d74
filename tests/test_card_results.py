"""Results in a card's units and the data overlay (analysis.card_results) on hand-built
cases with known answers."""
import math
import os

import numpy as np
import pandas as pd
import pytest

from analysis import card_results as cr
from yade_scripts.core import card

C, PHI = 600.0, 24.0  # Pa, degrees
CARD = {"grain": {"diameter": "0.1 mm", "density": "2500 kg/m3", "young": "70 GPa", "poisson": 0.22},
        "liquid": {"surface_tension": "0.073 N/m", "water_content": 0.005},
        "test": {"normal_stresses": ["1 kPa", "5 kPa", "20 kPa"], "inertial_number": 0.1}}


def test_the_shear_line_of_synthetic_data(tmp_path):
    sigma = np.array([1.0, 5.0, 10.0, 20.0])
    tau = C / 1e3 + sigma * math.tan(math.radians(PHI))
    f = tmp_path / "d.csv"
    pd.DataFrame({"normal_stress [kPa]": sigma, "shear_stress [kPa]": tau, "error [kPa]": 0.05,
                  "label": "synthetic"}).to_csv(f, index=False)
    f.write_text("# test: direct shear\n" + f.read_text())
    data = cr.read_lab_data(f)
    s = cr.lab_strength(data)
    assert s.cohesion == pytest.approx(C, rel=1e-9) and s.angle == pytest.approx(PHI, rel=1e-9)
    # error of c from the weighted line: sqrt(sum x^2 / (n sum x^2 - (sum x)^2)) sigma_y, in Pa
    x, e = sigma * 1e3, 50.0
    assert s.cohesion_error == pytest.approx(e * math.sqrt((x**2).sum() / (4 * (x**2).sum() - x.sum()**2)), rel=1e-9)
    assert cr.mahalanobis(s.fit, s.fit) == 0.0


def test_the_mohr_envelope_of_synthetic_triaxial_data(tmp_path):
    # sigma_1 at failure = sigma_3 tan^2(45 + phi/2) + 2 c tan(45 + phi/2)
    s3 = np.array([5e3, 20e3, 50e3, 100e3])
    k = math.tan(math.radians(45 + PHI / 2))
    s1 = s3 * k**2 + 2 * C * k
    f = tmp_path / "t.csv"
    f.write_text("# test: triaxial\nsigma_3,sigma_1\n" + "".join(f"{a},{b}\n" for a, b in zip(s3, s1)))
    data = cr.read_lab_data(f, units="Pa")
    s = cr.lab_strength(data)
    assert s.criterion == "Mohr circles"
    assert s.cohesion == pytest.approx(C, rel=1e-6) and s.angle == pytest.approx(PHI, rel=1e-9)


def test_mahalanobis_distance_of_two_lines():
    # intercepts 2 apart, slopes equal, each intercept variance 1 and uncorrelated: d = 2/sqrt(2)
    a = cr.fits.LineFit(0.0, 1.0, np.eye(2), 0, 1, 1)
    b = cr.fits.LineFit(2.0, 1.0, np.eye(2), 0, 1, 1)
    assert cr.mahalanobis(a, b) == pytest.approx(math.sqrt(2))


@pytest.mark.parametrize("text, message", [
    ("normal_stress [kPa],shear_stress [kPa]\n1,1\n", "the first line must name the test"),
    ("# test: ring shear\nnormal_stress [kPa],shear_stress [kPa]\n1,1\n", "unknown test 'ring shear'"),
    ("# test: direct shear\nnormal_stress,shear_stress\n1,1\n", "has no unit"),
    ("# test: direct shear\nnormal_stress [psi],shear_stress [kPa]\n1,1\n", "'psi' is not a stress unit"),
    ("# test: triaxial\nnormal_stress [kPa],shear_stress [kPa]\n1,1\n", "needs columns sigma_3, sigma_1"),
])
def test_bad_data_files_say_why(tmp_path, text, message):
    f = tmp_path / "d.csv"
    f.write_text(text)
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("(", r"\(")):
        cr.read_lab_data(f)


def _runs(c, mu, n1=0.0, n2=0.0):
    names = [n for p in c.points() for n, _ in p.params]
    return pd.DataFrame(dict(run=names, I=0.1, mu_star=mu, mu_star_error=0.01, N1=n1, N1_error=0.01, N2=n2,
                             N2_error=0.01, Phi=0.55, z_c=3.0, z_d=2.0))


def test_simulated_stresses_and_both_criteria_from_the_tensor():
    c = card.parse(CARD)
    sigma = np.array([1e3, 5e3, 20e3])
    mu = (C + sigma * math.tan(math.radians(PHI))) / sigma  # runs on a known shear line
    st = cr.stresses(_runs(c, mu), c)
    assert st["s12"].to_numpy() == pytest.approx(C + sigma * math.tan(math.radians(PHI)))
    s = cr.simulated_strength(st, "simple shear")
    assert s.cohesion == pytest.approx(C, rel=1e-9) and s.angle == pytest.approx(PHI, rel=1e-9)
    # N1 = N2 = 0: sigma_11 = sigma_22, so the circle has centre sigma_22 and radius sigma_12
    assert st["center"].to_numpy() == pytest.approx(sigma) and st["radius"].to_numpy() == pytest.approx(st["s12"])
    m = cr.simulated_strength(st, "triaxial")
    # radius = c' cos(phi') + centre sin(phi'): sin(phi') = tan(PHI), c' cos(phi') = C
    assert math.sin(math.radians(m.angle)) == pytest.approx(math.tan(math.radians(PHI)), rel=1e-9)
    assert m.cohesion * math.cos(math.radians(m.angle)) == pytest.approx(C, rel=1e-9)
    liquid = cr.ended_liquid(_runs(c, mu), c)
    assert liquid["w"].to_numpy() == pytest.approx(c.water_content(5.0))  # z = z_c + z_d = 5, not the card's 6


def test_a_quasistatic_card_reports_eq10s_limit_of_each_chain():
    c = card.parse(dict(CARD, test={"normal_stresses": ["1 kPa", "5 kPa"], "rate": "quasistatic"}))
    rows = []
    for p in c.points():
        for name, q in p.params:  # mu* = mu_0 + 0.8 I^0.6, 1/Phi = 1/0.6 + 0.5 I^0.8 exactly
            rows.append(dict(run=name, I=q.I, P_star=q.P_star, mu_star=0.35 + 0.8 * q.I**0.6, mu_star_error=1e-3,
                             Phi=1 / (1 / 0.6 + 0.5 * q.I**0.8), Phi_error=1e-4, N1=0.0, N1_error=0.01, N2=0.0,
                             N2_error=0.01, z_c=3.0, z_d=2.0))
    limits, why = cr.quasistatic_limits(pd.DataFrame(rows), c)
    assert not why and len(limits) == 2 and (limits["I"] == 0).all()
    assert limits["mu_star"].to_numpy() == pytest.approx([0.35, 0.35], rel=1e-6)
    st = cr.stresses(limits, c)
    assert st["s12"].to_numpy() == pytest.approx([350.0, 1750.0], rel=1e-6)
    short, why = cr.quasistatic_limits(pd.DataFrame(rows[:3] + rows[4:]), c)  # 3 runs at 1 kPa: no fit there
    assert len(short) == 1 and "needs 4" in next(iter(why.values()))


def test_the_report_section_gives_both_criteria_and_the_data_beside_them(tmp_path):
    from analysis import card_report
    c = card.parse(CARD)
    sigma = np.array([1e3, 5e3, 20e3])
    runs = _runs(c, (C + sigma * math.tan(math.radians(PHI))) / sigma)
    md = "\n".join(card_report.card_section(runs, c, str(tmp_path)))
    assert "**simple shear**" in md and "**Mohr circles**" in md
    assert f"c = {C / 1e3:.3g} ± " in md and f"phi = {PHI:.3g} ± " in md and "kappa policy 'study'" in md
    f = tmp_path / "d.csv"
    f.write_text("# test: direct shear\nnormal_stress [kPa],shear_stress [kPa]\n1,1.1\n5,2.8\n20,9.6\n")
    md = "\n".join(card_report.card_section(runs, c, str(tmp_path), cr.read_lab_data(f)))
    assert "The data (direct shear, compared as simple shear)" in md and "Mahalanobis distance" in md
    assert (tmp_path / "strength_direct_shear.png").exists() and (tmp_path / "card_p_q.png").exists()


def _card_folder(root, c, mu, unsteady):
    """Run folders of the card's runs, mu* given per stress; the run named ``unsteady`` ended
    unsteady (values, but not a steady flow)."""
    from yade_scripts.core import runfolder
    for p, m in zip(c.points(), mu):
        for name, q in p.params:
            f = runfolder.RunFolder(os.path.join(root, name))
            f.start(dict(q.to_record(), averaging_start=2.0, rupture_distance=q.rupture_distance))
            values = dict(mu_star=(m, 0.002), Phi=(0.55, 1e-3), z_c=(3.0, 0.01), z_d=(2.0, 0.01), N1=(0.0, 0.01),
                          N2=(0.0, 0.01), capillary_22=(-0.1, 0.001))
            f.write_summary(dict(params=q.to_record(), status="unsteady" if name == unsteady else "complete",
                                 cpu=60.0, wall=60.0, steps=1,
                                 values={k: dict(mean=v, error=e, converged=True) for k, (v, e) in values.items()}))


def _card_part(report_md):
    return report_md[report_md.index("## In the card's units"):]


def test_both_reports_give_the_card_the_runs_that_count(tmp_path):
    from analysis.report import batch_report
    from analysis.study_report import study_report
    c = card.parse(dict(CARD, test={"normal_stresses": ["2 kPa", "5 kPa", "10 kPa", "20 kPa"], "inertial_number": 0.1}))
    sigma = np.array([2e3, 5e3, 10e3, 20e3])
    mu = (C + sigma * math.tan(math.radians(PHI))) / sigma
    mu[1] = 2.0  # the unsteady run's value: far off the line, so its entering would show
    unsteady = c.points()[1].params[0][0]
    _card_folder(str(tmp_path / "runs"), c, mu, unsteady)
    study = _card_part(open(study_report(str(tmp_path / "runs"), str(tmp_path / "study"), card=c)).read())
    batch = _card_part(open(batch_report(str(tmp_path / "runs"), str(tmp_path / "batch"), card=c)).read())
    assert study == batch
    assert f"Card runs left out (`analysis.study.left_out`): {unsteady} (still drifting" in study
    assert unsteady not in study.split("Card runs left out")[0]  # not in the table, not in the lines
    assert f"c = {C / 1e3:.3g} ± " in study and f"phi = {PHI:.3g} ± " in study
    assert "also those below the Mohr-Coulomb line's bound P* >= 1" in study  # 2 kPa: P* = 0.87
