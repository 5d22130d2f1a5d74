"""A material card: a study set up in physical units (a small TOML file), turned into the
model's dimensionless runs. The one owner of the card's format; ``cli/card.py`` writes a
table from it, ``analysis.card_results`` reports in its units.

The card (every dimensional value a string with its unit, e.g. ``"0.1 mm"``)::

    [grain]
    diameter = "0.1 mm"         # a
    density = "2500 kg/m3"      # rho_s
    young = "70 GPa"            # E
    poisson = 0.22              # nu
    friction = 0.3              # mu (contacts)
    [liquid]                    # leave it out for dry grains
    surface_tension = "0.073 N/m"
    density = "1000 kg/m3"      # rho_l (default water)
    water_content = 0.005       # gravimetric w; or saturation = S; or bridge_volume = V/a^3 or "... m3"
    bridges_per_grain = 6       # z, turning w or S into V per bridge (default 6)
    solid_fraction = 0.6        # Phi, with saturation only (default 0.6)
    conserve = false            # true: hold the total liquid z V instead of V per bridge
    allow_outside_pendular = false  # true: run a V/a^3 outside the pendular range (a warning)
    [test]
    normal_stresses = ["1 kPa", "5 kPa", "20 kPa"]
    inertial_number = 0.1       # or shear_rate = "0.01 1/s", or rate = "quasistatic"
    [model]                     # all optional
    kappa = "study"             # or "real"
    N = 256
    strain = 10
    target_mu = 0.01
    target_phi = 0.001
    hysteresis = true
    rupture_distance = 0.1      # D0/a (default V^(1/3))

Conversions (MODEL.md; ``units``): at normal stress sigma, ``P* = a sigma / (pi Gamma)``,
the grains' own ``kappa = (E/(1-nu^2)/sigma)^(2/3)``, ``I = gdot sqrt(m/(a sigma))`` with
``m = rho_s pi a^3/6``. Liquid: V per bridge from Eq. 5 with the stated z,
``w = (rho_l/rho_s) 3 z V/(pi a^3)`` and ``S = (3z/pi) Phi/(1-Phi) V/a^3``, each run with V
fixed per bridge; the water content a run ends with comes from its own z (the report).
Refused: more liquid than pore space (``S > 1`` at the card's z and Phi, whatever else the
card says), and a V/a^3 outside the pendular range (``model.PENDULAR_RANGE``) unless
``allow_outside_pendular = true``. Every problem of a card is told at once.
With ``conserve = true`` the total liquid is the input instead: ``z V/a^3 = w pi rho_s/(3
rho_l)`` (no z assumed), held by the liquid-conserving variant (``liquid_total``, rescaled
every ``CONSERVE_EVERY`` of strain), V per bridge following the bridges there are.

Kappa policy, stated in every output: ``real`` runs each stress at its grains' kappa (glass
at 1-20 kPa: 2.5e4-1.8e5, 1.7-4.6x the steps per strain of 8400); ``study`` runs at the
study's 8400: the rigid limit, where mu*, Phi and z no longer depend on kappa once the
deflection ``h/a ~ 1/kappa`` is small, so stiffer real grains give the same rheology.

Rates: a shear rate giving I below ``QUASISTATIC_BELOW`` (real tests: 1e-6 to 1e-9) is
mapped to ``quasistatic``, and the card says so: per stress, a chain at the study's
quasistatic inertial numbers (``study.QUASISTATIC``), run with ``--continuation``, whose
Eq. 10 limit mu_0 is the result.
"""
import math
import tomllib
from typing import NamedTuple

from . import study, units
from .model import PENDULAR_RANGE
from .params import ShearParams

CARD_FILE = "card.toml"  # the card as stored in a sweep folder and in each run folder
POLICIES = ("study", "real")
QUASISTATIC = "quasistatic"
QUASISTATIC_BELOW = min(study.QUASISTATIC["I"])  # the lowest I the quasistatic protocol runs
BRIDGES_PER_GRAIN = 6.0
CONSERVE_EVERY = 0.01  # strain between the conserving variant's rescalings (the study's)
SOLID_FRACTION = 0.6
MAX_DEFLECTION = 0.01  # h/a ~ 1/kappa: above this the grains are too soft for the model
WARN_P_STAR = (0.1, 10.0)  # the study's range of P*
UNITS = {
    "length": {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6, "µm": 1e-6},
    "pressure": {"Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "GPa": 1e9},
    "density": {"kg/m3": 1.0, "kg/m^3": 1.0, "g/cm3": 1e3, "g/cm^3": 1e3},
    "surface tension": {"N/m": 1.0, "mN/m": 1e-3},
    "rate": {"1/s": 1.0, "/s": 1.0, "s^-1": 1.0},
    "volume": {"m3": 1.0, "m^3": 1.0, "mm3": 1e-9, "mm^3": 1e-9, "um3": 1e-18, "um^3": 1e-18},
}


class CardError(ValueError):
    """A card that cannot be used; the message names the field."""


def quantity(value, dimension, field):
    """``"0.1 mm"`` -> 1e-4 (SI) for a value of ``dimension`` (a key of ``UNITS``)."""
    if isinstance(value, bool) or not isinstance(value, str):
        raise CardError(f"{field}: give the value with its unit as a string, e.g. "
                        f"\"{1} {next(iter(UNITS[dimension]))}\" (got {value!r})")
    parts = value.split()
    if len(parts) != 2:
        raise CardError(f"{field}: {value!r} is not 'number unit'")
    try:
        number = float(parts[0])
    except ValueError:
        raise CardError(f"{field}: {parts[0]!r} is not a number") from None
    factor = UNITS[dimension].get(parts[1])
    if factor is None:
        raise CardError(f"{field}: the unit {parts[1]!r} is not one of {dimension} "
                        f"({', '.join(UNITS[dimension])})")
    if not (math.isfinite(number) and number > 0):
        raise CardError(f"{field}: must be finite and > 0, got {value!r}")
    return number * factor


def _number(value, field, low, high, closed_low=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise CardError(f"{field}: a plain number is wanted, got {value!r}")
    ok = (low <= value if closed_low else low < value) and value <= high
    if not ok:
        raise CardError(f"{field}: {value!r} is outside {'[' if closed_low else '('}{low:g}, {high:g}]")
    return float(value)


class Point(NamedTuple):
    """One normal stress of the card: physical sigma (Pa), its dimensionless numbers and run."""
    sigma: float
    p_star: float
    kappa_real: float
    I: float                 # None: quasistatic (a chain)
    params: list             # [(description, ShearParams)]


class Card(NamedTuple):
    diameter: float
    grain_density: float
    young: float
    poisson: float
    friction: float
    surface_tension: float   # 0: dry
    liquid_density: float
    volume_ratio: float      # V/a^3 per bridge
    liquid_given: str        # how V was given, in words
    stresses: tuple          # Pa
    inertial_number: float   # None: quasistatic
    rate_note: str
    policy: str
    model: dict              # ShearParams fields the card sets (N, strain, targets, ...)
    warnings: tuple

    @property
    def wet(self):
        return self.surface_tension > 0

    def grain_mass(self):
        return self.grain_density * math.pi * self.diameter**3 / 6

    def dimensionless(self, sigma):
        """``units.from_physical`` at normal stress ``sigma``: kappa, P_star, time_scale."""
        return units.from_physical(self.young, self.poisson, self.diameter, self.grain_density,
                                   self.surface_tension, sigma)

    def p_star(self, sigma):
        return self.dimensionless(sigma)["P_star"]

    def kappa_real(self, sigma):
        return self.dimensionless(sigma)["kappa"]

    def kappa(self, sigma):
        return self.kappa_real(sigma) if self.policy == "real" else study.KAPPA

    def water_content(self, z):
        """Gravimetric w of the card's bridges at ``z`` bridges per grain."""
        return units.water_content(z, self.volume_ratio, self.liquid_density, self.grain_density)

    def run_stresses(self):
        """{run name: its normal stress in Pa} of the card's runs."""
        return {name: p.sigma for p in self.points() for name, _ in p.params}

    def points(self):
        """One ``Point`` per normal stress, with its runs (a chain when quasistatic)."""
        out = []
        for sigma in self.stresses:
            ps, kappa = self.p_star(sigma), self.kappa(sigma)
            label = f"s{sigma / 1e3:g}kPa"
            base = dict(self.model, kappa=kappa, mu=self.friction, poisson=self.poisson, P_star=ps,
                        V=self.volume_ratio if self.wet else ShearParams.V)
            if self.inertial_number is None:
                runs = [(f"{label}-I{i:g}", ShearParams.from_mapping(dict(base, I=i))) for i in study.QUASISTATIC["I"]]
            else:
                runs = [(f"{label}-I{self.inertial_number:g}", ShearParams.from_mapping(dict(base, I=self.inertial_number)))]
            out.append(Point(sigma, ps, self.kappa_real(sigma), self.inertial_number, runs))
        return out


MODEL_FIELDS = {"N": ("N", int), "strain": ("strain", float), "target_mu": ("target_mu", float),
                "target_phi": ("target_phi", float), "hysteresis": ("hysteresis", bool),
                "rupture_distance": ("D0", float), "seed": ("seed", int)}
KINDS = {bool: "true or false", int: "a whole number", float: "a number"}


def _table(data, name, required=True):
    t = data.get(name)
    if t is None and not required:
        return None
    if not isinstance(t, dict):
        raise CardError(f"[{name}]: the section is missing" if t is None else f"[{name}] must be a table")
    return t


def _need(section, table, key):
    if key not in table:
        raise CardError(f"{section}.{key}: missing")
    return table[key]


def _unknown(section, table, known):
    extra = sorted(set(table) - set(known))
    if extra:
        raise CardError(f"{section}: unknown field(s) {', '.join(extra)} (known: {', '.join(known)})")


def _one_of(section, table, keys, last_hint=""):
    """The one key of ``keys`` that ``table`` holds, or CardError."""
    given = [k for k in keys if k in table]
    if len(given) != 1:
        raise CardError(f"{section}: give exactly one of {', '.join(keys)}{last_hint}"
                        + (f" (got {', '.join(given)})" if given else ""))
    return given[0]


def _liquid(liquid, grain):
    """(Gamma, rho_l, V/a^3, how V was given)."""
    known = ("surface_tension", "density", "water_content", "saturation", "bridge_volume", "bridges_per_grain",
             "solid_fraction", "conserve", "allow_outside_pendular")
    _unknown("liquid", liquid, known)
    gamma = quantity(_need("liquid", liquid, "surface_tension"), "surface tension", "liquid.surface_tension")
    rho_l = quantity(liquid.get("density", "1000 kg/m3"), "density", "liquid.density")
    z = _number(liquid.get("bridges_per_grain", BRIDGES_PER_GRAIN), "liquid.bridges_per_grain", 0, 12)
    key = _one_of("liquid", liquid, ("water_content", "saturation", "bridge_volume"))
    if key == "water_content":
        w = _number(liquid[key], "liquid.water_content", 0, 1)
        v = units.bridge_volume(w, z, rho_l, grain["density"])
        how = f"gravimetric water content w = {w:g} at z = {z:g} bridges per grain (Eq. 5)"
    elif key == "saturation":
        s = _number(liquid[key], "liquid.saturation", 0, 1)
        phi = _number(liquid.get("solid_fraction", SOLID_FRACTION), "liquid.solid_fraction", 0, 0.74)
        v = units.volume_for_saturation(s, z, phi)
        how = f"saturation S = {s:g} at z = {z:g} bridges per grain and Phi = {phi:g} (Eq. 5)"
    else:
        b = liquid[key]
        v = quantity(b, "volume", "liquid.bridge_volume") / grain["diameter"]**3 if isinstance(b, str) else \
            _number(b, "liquid.bridge_volume (V/a^3)", 0, 1)
        how = f"volume per bridge V/a^3 = {v:.4g}"
    conserve = liquid.get("conserve", False)
    if not isinstance(conserve, bool):
        raise CardError(f"liquid.conserve: true or false, got {conserve!r}")
    _refuse_impossible_liquid(liquid, key, v, z)
    return gamma, rho_l, v, how, conserve


def _refuse_impossible_liquid(liquid, key, v, z):
    """More liquid than pore space (Eq. 5's S > 1 at the card's z and Phi) is an error, and so
    is V/a^3 outside the pendular range unless ``allow_outside_pendular = true``."""
    allow = liquid.get("allow_outside_pendular", False)
    if not isinstance(allow, bool):
        raise CardError(f"liquid.allow_outside_pendular: true or false, got {allow!r}")
    phi = float(liquid.get("solid_fraction", SOLID_FRACTION))
    s = units.saturation(z, phi, v)
    if s > 1:
        hint = (f"; water_content is a fraction of the grains' mass ({liquid[key]:g} is {100 * liquid[key]:g} %: "
                f"for {liquid[key]:g} % write {liquid[key] / 100:g})" if key == "water_content" else "")
        raise CardError(f"liquid.{key}: V/a^3 = {v:.3g} per bridge is a saturation S = {s:.3g} at z = {z:g} and "
                        f"Phi = {phi:g} (Eq. 5): more liquid than pore space{hint}")
    if outside_pendular(v) and not allow:
        raise CardError(f"liquid.{key}: V/a^3 = {v:.3g} per bridge (saturation S = {s:.3g}) is "
                        f"{outside_pendular(v)} of the model (MODEL.md); allow_outside_pendular = true runs it "
                        f"anyway, with a warning")


def outside_pendular(v):
    """``"outside the pendular range low ... high"`` for a V/a^3 outside ``PENDULAR_RANGE``,
    else the empty string."""
    low, high = PENDULAR_RANGE
    return "" if low <= v <= high else f"outside the pendular range {low:g} ... {high:g}"


def _rate(test, grain, stresses):
    """(I or None, a note) from the test section (``grain``: the grain section's SI values)."""
    key = _one_of("test", test, ("inertial_number", "shear_rate", "rate"), ' = "quasistatic"')
    if key == "rate":
        if test[key] != QUASISTATIC:
            raise CardError(f"test.rate: only \"{QUASISTATIC}\" is known, got {test[key]!r}")
        return None, "quasistatic, as asked: Eq. 10's mu_0 per stress, from a chain in I"
    if key == "inertial_number":
        i = _number(test[key], "test.inertial_number", 0, 1)
        return i, f"I = {i:g}, as given"
    gdot = quantity(test[key], "rate", "test.shear_rate")
    inertial = [units.from_physical(grain["young"], grain["poisson"], grain["diameter"], grain["density"], 0.0, s,
                                    shear_rate=gdot)["I"] for s in stresses]
    if max(inertial) < QUASISTATIC_BELOW:
        return None, (f"shear rate {gdot:g} 1/s gives I = {min(inertial):.2g} ... {max(inertial):.2g}, below the "
                      f"lowest I the protocol runs ({QUASISTATIC_BELOW:g}): mapped to quasistatic, Eq. 10's mu_0 "
                      f"per stress from a chain in I")
    if min(inertial) < QUASISTATIC_BELOW:
        raise CardError(f"test.shear_rate: {gdot:g} 1/s gives I = {min(inertial):.2g} ... {max(inertial):.2g}, "
                        f"across the quasistatic bound {QUASISTATIC_BELOW:g}: set one inertial_number, or rate = "
                        f"\"quasistatic\"")
    if len(set(round(math.log(i), 9) for i in inertial)) > 1:
        raise CardError(f"test.shear_rate: one rate gives a different I at each stress ({min(inertial):.3g} ... "
                        f"{max(inertial):.3g}); the card runs one I: give inertial_number")
    return inertial[0], f"shear rate {gdot:g} 1/s: I = {inertial[0]:.3g}"


class _Problems:
    """The problems of one card, gathered so that all are told at once (as the table checker
    does): ``attempt`` runs one part of the parse and keeps its CardError."""

    def __init__(self):
        self.found = []

    def attempt(self, part, *args):
        try:
            return part(*args)
        except CardError as e:
            self.found.append(str(e))
            return None

    def raise_any(self):
        if len(self.found) == 1:
            raise CardError(self.found[0])
        if self.found:
            raise CardError(f"the card has {len(self.found)} problems:\n  " + "\n  ".join(self.found))


def _grain(data, problems):
    g = _table(data, "grain")
    _unknown("grain", g, ("diameter", "density", "young", "poisson", "friction"))
    fields = dict(diameter=lambda: quantity(_need("grain", g, "diameter"), "length", "grain.diameter"),
                  density=lambda: quantity(_need("grain", g, "density"), "density", "grain.density"),
                  young=lambda: quantity(_need("grain", g, "young"), "pressure", "grain.young"),
                  poisson=lambda: _number(_need("grain", g, "poisson"), "grain.poisson", -1, 0.5),
                  friction=lambda: _number(g.get("friction", ShearParams.mu), "grain.friction", 0, 10, closed_low=True))
    grain = {k: problems.attempt(f) for k, f in fields.items()}
    return grain if None not in grain.values() else None


def _stresses(test):
    raw = _need("test", test, "normal_stresses")
    if not isinstance(raw, list) or not raw:
        raise CardError("test.normal_stresses: a list of stresses with units, e.g. [\"1 kPa\", \"5 kPa\"]")
    stresses = tuple(quantity(s, "pressure", f"test.normal_stresses[{k}]") for k, s in enumerate(raw))
    if len(set(stresses)) != len(stresses):
        raise CardError("test.normal_stresses: a stress is given twice")
    return stresses


def _model(data):
    """(kappa policy, {ShearParams field: value}) of the optional [model] section."""
    m = _table(data, "model", required=False) or {}
    _unknown("model", m, ("kappa",) + tuple(MODEL_FIELDS))
    policy = m.get("kappa", "study")
    if policy not in POLICIES:
        raise CardError(f"model.kappa: {policy!r} is not a policy ({' or '.join(POLICIES)})")
    model = {}
    for key, (field, kind) in MODEL_FIELDS.items():
        if key in m:
            value = m[key]
            ok = isinstance(value, bool) if kind is bool else isinstance(value, (int, float)) and \
                not isinstance(value, bool) and (kind is float or float(value).is_integer())
            if not ok:
                raise CardError(f"model.{key}: {KINDS[kind]} is wanted, got {value!r}")
            model[field] = kind(value)
    return policy, model


def parse(data):
    """A ``Card`` from the card's TOML data (a dict), or ``CardError`` naming the field of
    every problem found (all of them at once)."""
    problems = _Problems()
    problems.attempt(_unknown, "card", data, ("grain", "liquid", "test", "model"))
    grain = problems.attempt(_grain, data, problems)
    liquid = problems.attempt(_table, data, "liquid", False)
    parsed = problems.attempt(_liquid, liquid, grain) if grain is not None and liquid is not None else None
    gamma, rho_l, v, how, conserve = parsed or (0.0, 1000.0, 0.0, "dry", False)
    test = problems.attempt(_table, data, "test")
    if test is not None:
        problems.attempt(_unknown, "test", test, ("normal_stresses", "inertial_number", "shear_rate", "rate"))
    stresses = problems.attempt(_stresses, test) if test is not None else None
    # a shear rate needs the grain to become I; the other rates are told without it
    ready = test is not None and stresses is not None and (grain is not None or "shear_rate" not in test)
    rate = problems.attempt(_rate, test, grain, stresses) if ready else None
    model = problems.attempt(_model, data)
    problems.raise_any()
    (inertial, note), (policy, model) = rate, model
    if conserve:  # the total liquid z V is the input: the liquid-conserving variant holds it, whatever z becomes
        z = float(liquid.get("bridges_per_grain", BRIDGES_PER_GRAIN))
        model.update(liquid_every=CONSERVE_EVERY, liquid_total=z * v)
        how += (f"; conserved: the total liquid z V/a^3 = {z * v:.4g} held by the liquid-conserving variant "
                f"(V/a^3 = {v:.4g} only at the start)")
    card = Card(grain["diameter"], grain["density"], grain["young"], grain["poisson"], grain["friction"], gamma,
                rho_l, v, how, stresses, inertial, note, policy, model, ())
    return card._replace(warnings=tuple(_check(card)))


def _check(card):
    """Errors for what the model cannot run (CardError, all at once); the warnings for the rest."""
    out, problems = [], _Problems()
    for k, s in enumerate(card.stresses):
        kappa = card.kappa_real(s)
        if 1 / kappa > MAX_DEFLECTION:
            problems.found.append(f"test.normal_stresses[{k}]: at {s / 1e3:g} kPa these grains have kappa = "
                                  f"{kappa:.3g}, a deflection h/a ~ 1/kappa = {1 / kappa:.2g} above {MAX_DEFLECTION:g}: "
                                  f"too soft for the model (Hertz contacts between rigid-like grains)")
        ps = card.p_star(s)
        if card.wet and not WARN_P_STAR[0] <= ps <= WARN_P_STAR[1]:
            out.append(f"{s / 1e3:g} kPa is P* = {ps:.3g}, outside the study's P* {WARN_P_STAR[0]:g} ... "
                       f"{WARN_P_STAR[1]:g}")
    if card.wet and outside_pendular(card.volume_ratio):  # allowed, or parse refused it
        out.append(f"V/a^3 = {card.volume_ratio:.3g} is {outside_pendular(card.volume_ratio)}")
    problems.raise_any()
    try:
        card.points()  # the runs' own checks (ShearParams)
    except ValueError as e:
        raise CardError(f"model: {e}") from None
    return out


def load(path):
    """The ``Card`` of a file; ``CardError`` for a file that is not TOML or not a good card."""
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except tomllib.TOMLDecodeError as e:
        raise CardError(f"{path}: not TOML: {e}") from None
    return parse(data)


def policy_note(card):
    """The kappa policy, in words (every output states it)."""
    if card.policy == "real":
        return ("kappa policy 'real': each stress runs at its grains' own kappa = (E/(1-nu^2)/sigma)^(2/3), "
                "dearer the stiffer the grains")
    return (f"kappa policy 'study': every run at the study's kappa = {study.KAPPA:g}, the rigid limit (mu*, Phi and "
            f"z do not depend on kappa once h/a ~ 1/kappa is small), not the grains' own kappa")


def unit_lines(card):
    """What one internal unit means for this card, per stress: [(sigma, {name: value})]."""
    out = []
    for p in card.points():
        time_scale = card.dimensionless(p.sigma)["time_scale"]
        out.append((p.sigma, dict(length_m=card.diameter / units.DIAMETER, stress_pa=p.sigma / units.PRESSURE,
                                  mass_kg=card.grain_mass() / units.MASS, time_s=time_scale)))
    return out
