"""The material card (yade_scripts.core.card, cli/card.py): physical units in and back, the
liquid, every bad card's message, and the table it writes (no YADE)."""
import copy
import math
import os

import pytest

from yade_scripts.cli import card as card_cli
from yade_scripts.core import card, table, units
from yade_scripts.sweep.loop import store_card
from yade_scripts.core.runfolder import RunFolder

EXAMPLE = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "yade_scripts", "tables",
                       "glass_beads_water.card.toml")
CARD = {"grain": {"diameter": "0.1 mm", "density": "2500 kg/m3", "young": "70 GPa", "poisson": 0.3},
        "liquid": {"surface_tension": "0.073 N/m", "water_content": 0.005},
        "test": {"normal_stresses": ["1 kPa", "5 kPa", "20 kPa"], "inertial_number": 0.1}}


def _with(**sections):
    data = copy.deepcopy(CARD)
    for name, changes in sections.items():
        if changes is None:
            data.pop(name)
            continue
        data.setdefault(name, {})
        for k, v in changes.items():
            if v is None:
                data[name].pop(k, None)
            else:
                data[name][k] = v
    return data


def test_round_trip_through_the_dimensionless_numbers():
    # P* = a sigma/(pi Gamma) = 1 for 0.1 mm grains and water at sigma = pi 0.073/1e-4 = 2.2934 kPa
    c = card.parse(_with(test={"normal_stresses": ["2.29336 kPa"]}))
    (p,) = c.points()
    assert p.p_star == pytest.approx(1.0, rel=1e-5)
    assert p.p_star * math.pi * c.surface_tension / c.diameter == pytest.approx(2293.36, rel=1e-12)  # and back
    # kappa = (E/(1-nu^2)/sigma)^(2/3): 8400 at 100 kPa with nu = 0.3, about 8150 with nu = 0.22
    assert c.kappa_real(1e5) == pytest.approx(8400, rel=1e-3)
    assert card.parse(_with(grain={"poisson": 0.22})).kappa_real(1e5) == pytest.approx(8153, rel=1e-3)
    # glass at 1-20 kPa: kappa 1.8e5 ... 2.4e4 (nu = 0.22, the 2.5e4-1.8e5)
    glass = card.parse(_with(grain={"poisson": 0.22}))
    assert [round(q.kappa_real, -3) for q in glass.points()] == [176000, 60000, 24000]
    # the internal units: one time unit is (the inertial time) / 100 of the physical one
    (sigma, u), = card.unit_lines(c)
    m = 2500 * math.pi * 1e-12 / 6
    assert u["time_s"] == pytest.approx(math.sqrt(m / (1e-4 * sigma)) / units.INERTIAL_TIME, rel=1e-12)


def test_policies_and_the_runs_they_give():
    study = card.parse(CARD)
    assert {q.params[0][1].kappa for q in study.points()} == {8400.0}
    real = card.parse(_with(model={"kappa": "real"}))
    assert [q.params[0][1].kappa for q in real.points()] == pytest.approx([q.kappa_real for q in real.points()])
    assert "rigid limit" in card.policy_note(study) and "own kappa" in card.policy_note(real)
    assert [n for q in study.points() for n, _ in q.params] == ["s1kPa-I0.1", "s5kPa-I0.1", "s20kPa-I0.1"]


def test_real_shear_rates_map_to_quasistatic_and_say_so():
    # 0.01 1/s on 0.1 mm glass at 1-20 kPa: I = gdot sqrt(m/(a sigma)) ~ 1e-6
    c = card.parse(_with(test={"inertial_number": None, "shear_rate": "0.01 1/s"}))
    assert c.inertial_number is None and "mapped to quasistatic" in c.rate_note
    m = 2500 * math.pi * 1e-12 / 6
    assert f"{0.01 * math.sqrt(m / (1e-4 * 2e4)):.2g}" in c.rate_note
    chain = c.points()[0].params
    assert [p.I for _, p in chain] == sorted((p.I for _, p in chain), reverse=True) and len(chain) >= 4
    fast = card.parse(_with(test={"inertial_number": None, "shear_rate": "1e4 1/s", "normal_stresses": ["5 kPa"]}))
    assert fast.inertial_number == pytest.approx(1e4 * math.sqrt(m / (1e-4 * 5e3)), rel=1e-12)


def test_water_content_and_saturation_to_volume_and_back():
    c = card.parse(CARD)
    # V/a^3 = w pi rho_s/(3 z rho_l) = 0.005 pi 2500/(3 6 1000)
    assert c.volume_ratio == pytest.approx(0.005 * math.pi * 2.5 / 18, rel=1e-12)
    assert c.water_content(card.BRIDGES_PER_GRAIN) == pytest.approx(0.005, rel=1e-12)
    s = card.parse(_with(liquid={"water_content": None, "saturation": 0.05, "bridges_per_grain": 5}))
    from analysis.liquid import saturation
    assert saturation(5, card.SOLID_FRACTION, s.volume_ratio) == pytest.approx(0.05, rel=1e-12)
    v = card.parse(_with(liquid={"water_content": None, "bridge_volume": "1e-15 m3"}))
    assert v.volume_ratio == pytest.approx(1e-3, rel=1e-12)  # 1e-15 m^3 / (1e-4 m)^3
    # 10x the liquid: outside the pendular range, an error unless allowed, and then a warning
    wet = card.parse(_with(liquid={"water_content": 0.05, "allow_outside_pendular": True}))
    assert any("pendular range" in w for w in wet.warnings)
    assert any("outside the study's P*" in w for w in card.parse(_with(test={"normal_stresses": ["100 kPa"]})).warnings)


def test_a_conserved_water_content_is_the_total_liquid_whatever_z(tmp_path):
    # z V/a^3 = w pi rho_s/(3 rho_l), the same for any stated z; the runs hold it (liquid_total)
    for z in (4, 6, 8):
        c = card.parse(_with(liquid={"conserve": True, "bridges_per_grain": z}))
        (_, p), = c.points()[0].params
        assert p.liquid_total == pytest.approx(0.005 * math.pi * 2.5 / 3, rel=1e-12) and p.liquid_every > 0
        assert p.V == pytest.approx(p.liquid_total / z, rel=1e-12)
    path, _ = card_cli.write_table(c, str(tmp_path / "t.table"), "test")
    assert table.problems(path) == []


@pytest.mark.parametrize("changes, message", [
    (dict(grain={"diameter": None}), "grain.diameter: missing"),
    (dict(grain={"diameter": "70 GPa"}), "grain.diameter: the unit 'GPa' is not one of length"),
    (dict(grain={"diameter": 1e-4}), "grain.diameter: give the value with its unit"),
    (dict(grain={"diameter": "-1 mm"}), "grain.diameter: must be finite and > 0"),
    (dict(grain={"poisson": 0.7}), "grain.poisson: 0.7 is outside"),
    (dict(grain={"colour": "red"}), "grain: unknown field(s) colour"),
    (dict(liquid={"saturation": 0.1}), "liquid: give exactly one of water_content, saturation, bridge_volume"),
    (dict(liquid={"surface_tension": "73 mN"}), "liquid.surface_tension: the unit 'mN' is not one of surface tension"),
    (dict(test={"normal_stresses": []}), "test.normal_stresses: a list of stresses"),
    (dict(test={"normal_stresses": ["5 kPa", "5000 Pa"]}), "test.normal_stresses: a stress is given twice"),
    (dict(test={"inertial_number": None}), "test: give exactly one of inertial_number, shear_rate"),
    (dict(test={"inertial_number": None, "rate": "slow"}), "test.rate: only \"quasistatic\" is known"),
    (dict(test={"inertial_number": 2.0}), "test.inertial_number: 2.0 is outside"),
    (dict(model={"kappa": "soft"}), "model.kappa: 'soft' is not a policy"),
    (dict(model={"N": "many"}), "model.N: a whole number is wanted"),
    (dict(grain={"young": "1 MPa"}), "test.normal_stresses[1]: at 5 kPa these grains have kappa = 36.4"),  # (1e6/0.91/5e3)^(2/3)
    (dict(test=None), "[test]: the section is missing"),
    (dict(liquid={"conserve": "yes"}), "liquid.conserve: true or false"),
    (dict(liquid={"water_content": 0.05}), "liquid.water_content: V/a^3 = 0.0218 per bridge (saturation S = 0.187) is "
                                           "outside the pendular range 0.0001 ... 0.008"),
    (dict(liquid={"water_content": 0.05, "allow_outside_pendular": "yes"}), "liquid.allow_outside_pendular: true or false"),
    (dict(liquid={"water_content": None, "bridge_volume": 1e-5}), "outside the pendular range"),  # too little
])
def test_every_bad_card_names_its_field(changes, message):
    with pytest.raises(card.CardError) as e:
        card.parse(_with(**changes))
    assert message in str(e.value)


def test_a_file_that_is_not_toml(tmp_path):
    bad = tmp_path / "bad.card.toml"
    bad.write_text("[grain\ndiameter = ")
    with pytest.raises(card.CardError, match="not TOML"):
        card.load(bad)


def test_the_example_card_gives_a_good_table_and_the_sweep_stores_the_card(tmp_path):
    path, c = card_cli.write(EXAMPLE, str(tmp_path))
    assert table.problems(path) == []
    assert c.volume_ratio == pytest.approx(card.units.bridge_volume(0.005, 6, 1000, 2500), rel=1e-12)
    _, rows, _ = table.read(path)
    params = [table.parameters(r) for r in rows]
    assert [p.P_star for p in params] == pytest.approx([q.p_star for q in c.points()], rel=1e-5)
    assert {p.N for p in params} == {256} and {p.I for p in params} == {0.1}
    md = (tmp_path / card_cli.REPORT).read_text()
    assert "kappa policy 'study'" in md and "gravimetric water content w = 0.005" in md
    folder = RunFolder(str(tmp_path / "s1kPa-I0.1"))
    store_card(str(tmp_path), folder)
    assert card.load(folder.file(card.CARD_FILE)) == c


def test_more_liquid_than_pore_space_is_refused_even_when_allowed():
    # The README's glass beads with w = 0.5 (meant: 0.5 %): V/a^3 = 0.5 pi 2.5/18 = 0.218 per
    # bridge, S = (18/pi) 1.5 V/a^3 = 1.87 at z = 6 and Phi = 0.6 (Eq. 5)
    for allow in (False, True):
        with pytest.raises(card.CardError) as e:
            card.parse(_with(liquid={"water_content": 0.5, "allow_outside_pendular": allow}))
        assert ("liquid.water_content: V/a^3 = 0.218 per bridge is a saturation S = 1.87 at z = 6 and Phi = 0.6 "
                "(Eq. 5): more liquid than pore space; water_content is a fraction of the grains' mass (0.5 is 50 %: "
                "for 0.5 % write 0.005)") in str(e.value)
    s = units.saturation(6, 0.6, 0.5 * math.pi * 2.5 / 18)
    assert s == pytest.approx(18 / math.pi * 1.5 * 0.5 * math.pi * 2.5 / 18, rel=1e-12)
    assert units.volume_for_saturation(s, 6, 0.6) == pytest.approx(0.5 * math.pi * 2.5 / 18, rel=1e-12)


def test_every_problem_is_told_at_once():
    with pytest.raises(card.CardError) as e:
        card.parse(_with(grain={"diameter": "1 GPa", "poisson": 0.7}, test={"inertial_number": 2.0},
                         model={"kappa": "soft"}))
    text = str(e.value)
    assert text.startswith("the card has 4 problems:")
    for part in ("grain.diameter: the unit 'GPa'", "grain.poisson: 0.7 is outside", "test.inertial_number: 2.0 is outside",
                 "model.kappa: 'soft'"):
        assert part in text
