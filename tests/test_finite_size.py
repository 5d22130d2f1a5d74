"""Finite size (``analysis.finite_size``): the 1/N trend through a state point's sizes, its
departure at the chains' N with an error bar checked against noisy draws, the verdict, and
the report pooled from two folders of hand-built runs."""
import numpy as np
import pandas as pd
import pytest

from analysis import __main__ as cli
from analysis import finite_size as fs
from yade_scripts.core import runfolder
from yade_scripts.core.params import ShearParams

SIZES = np.array([500.0, 1000.0, 2000.0])


def test_an_exact_one_over_n_trend_is_recovered():
    # y = 0.5 + 20/N: y_inf 0.5, departure at N = 1000 (20/1000)/0.5 = 4 %, a perfect fit
    y_inf, _, rel, _, p, _ = fs.trend(SIZES, 0.5 + 20 / SIZES, np.full(3, 1e-3), 1000, 0.01)
    assert y_inf == pytest.approx(0.5, rel=1e-12)
    assert rel == pytest.approx(0.04, rel=1e-10)
    assert p == pytest.approx(1.0)


def test_the_departures_error_is_the_spread_of_noisy_draws():
    # 4000 draws of the three sizes about y = 0.6 + 5/N with errors 0.002, 0.0015, 0.001:
    # the spread of the fitted y_inf and departure equals the errors the fit states (the
    # ratio's error includes the intercept-slope covariance), within the spread's own 3 %.
    rng = np.random.default_rng(3)
    err = np.array([0.002, 0.0015, 0.001])
    draws = np.array([fs.trend(SIZES, 0.6 + 5 / SIZES + rng.normal(0, err), err, 1000, 0.01)[:4]
                      for _ in range(4000)])
    assert draws[:, 0].std() == pytest.approx(draws[:, 1].mean(), rel=0.03)
    assert draws[:, 2].std() == pytest.approx(draws[:, 3].mean(), rel=0.03)
    assert draws[:, 2].mean() == pytest.approx(5 / (1000 * 0.6), abs=3 * draws[:, 3].mean() / np.sqrt(4000))


@pytest.mark.parametrize("departure, error, expected", [
    (0.002, 0.003, "within"),      # 0.002 + 1.96 * 0.003 = 0.0079 <= 0.01
    (0.002, 0.005, "undecided"),   # 0.0118 > 0.01 > 0.002 - ...
    (-0.02, 0.004, "beyond"),      # 0.02 - 0.0078 > 0.01
    (0.012, 0.002, "undecided"),   # 0.012 - 0.0039 = 0.0081 <= 0.01
])
def test_the_verdict(departure, error, expected):
    assert fs.verdict(departure, error, 0.01) == expected


def test_the_replicas_that_would_decide_an_undecided_verdict():
    # 0.002 +- 0.005: within once 1.96 e <= 0.008, e = 0.00408, (0.005 / 0.00408)^2 = 1.50 times the replicas
    assert fs.replicas_to_decide(0.002, 0.005, 0.01) == pytest.approx((0.005 * 1.96 / 0.008) ** 2)
    f = fs.replicas_to_decide(0.012, 0.002, 0.01)  # beyond once 1.96 e < 0.002
    assert f == pytest.approx((0.002 * 1.96 / 0.002) ** 2)
    assert fs.verdict(0.012, 0.002 / np.sqrt(f) * 0.999, 0.01) == "beyond"
    assert fs.replicas_to_decide(0.002, 0.003, 0.01) == 1 and fs.replicas_to_decide(0.01, 0.001, 0.01) == np.inf


def test_size_trends_need_three_sizes():
    points = pd.DataFrame(dict(P_star=[1.0] * 3 + [np.inf] * 2, I=[0.1] * 5, N=[500, 1000, 2000, 500, 1000],
                               mu_star=[0.7, 0.66, 0.64, 0.43, 0.42], mu_star_error=[0.004] * 5,
                               Phi=[0.55, 0.55, 0.55, 0.576, 0.576], Phi_error=[1e-4] * 5))
    trends = fs.size_trends(points)
    assert [(t.P_star, t.name) for t in trends] == [(1.0, "mu_star"), (1.0, "Phi")]
    assert trends[0].sizes == (500, 1000, 2000)
    # mu* = 0.62 + 40/N through all three exactly
    assert trends[0].large_n == pytest.approx(0.62, rel=1e-9)
    assert trends[0].verdict == "beyond"   # 40/1000/0.62 = 6.5 % at N = 1000
    assert trends[1].verdict == "within"  # flat; at Phi errors of 5e-4 the fit's own would leave it undecided


def _run(root, name, n, ps, seed, mu, phi, err=(0.004, 0.0004)):
    p = ShearParams(N=n, I=0.1, P_star=ps, strain=8, seed=seed)
    f = runfolder.RunFolder(str(root / name))
    f.start(p.to_record())
    f.write_summary(dict(params=p.to_record(), status="complete", cpu=100.0, wall=100.0, steps=1,
                         values=dict(mu_star=dict(mean=mu, error=err[0], converged=True),
                                     Phi=dict(mean=phi, error=err[1], converged=True))))


def test_the_report_pools_folders_and_combines_replicas(tmp_path):
    # N = 500 and 2000 in one folder, N = 1000 in another, two replicas each: mu* = 0.4 + 10/N
    # exactly (replicas at +-0.001), so y_inf 0.4 and 2.5 % at N = 1000, beyond 1 %.
    a, b = tmp_path / "sizes", tmp_path / "reference"
    for n, root in ((500, a), (1000, b), (2000, a)):
        for seed, d in ((1, 0.001), (2, -0.001)):
            _run(root, f"qsN{n}-Pinf-I0.1-seed{seed}", n, float("inf"), seed, 0.4 + 10 / n + d, 0.58 + d / 10)
    out = tmp_path / "report"
    cli.main(["finite-size", str(a), str(b), "--out", str(out)])
    table = pd.read_csv(out / "finite_size.csv")
    mu = table[table["name"] == "mu_star"].iloc[0]
    assert mu["large_n"] == pytest.approx(0.4, abs=1e-9)
    assert mu["departure"] == pytest.approx(10 / 1000 / 0.4, rel=1e-9)
    assert mu["verdict"] == "beyond"
    assert table[table["name"] == "Phi"].iloc[0]["verdict"] == "within"
    text = (out / "report.md").read_text()
    assert "6 runs at 3 state points" in text and (out / "finite_size.png").exists()


def test_the_report_says_what_is_missing(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        cli.main(["finite-size", str(tmp_path), "--out", str(tmp_path / "r")])
    assert stop.value.code == 2 and "no run folders" in capsys.readouterr().err
