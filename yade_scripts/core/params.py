"""Dimensionless parameters of a shear run, checked before anything runs (no YADE needed)."""
import dataclasses
import math
import warnings

from . import model
from .registry import DEFAULT_MODEL, FORCE_MODELS, RENAMED_MODELS
from .timestep import IMPACT_FRACTION

MIN_START = 0.5  # strain: the earliest averaging start of a target run without steady_from
LOOPS = ("fast", "generic")  # the plugin's PendularLoop, or YADE's InteractionLoop
# Version of the meaning of the force-model names, recorded with every run's parameters.
# 1 (folders without `law_version`): "maugis" was Eq. 4 as printed in the study and
# "maugis_radius" the sphere-sphere form. 2: "maugis" is the sphere-sphere form (the
# default, MODEL.md) and "maugis_printed" the printed one.
LAW_VERSION = 2
_INVALID = "invalid shear parameters: "
_TODAYS_NAMES = {1: {"maugis": "maugis_printed", "maugis_radius": "maugis"}}


@dataclasses.dataclass(frozen=True)
class ShearParams:
    """One stress-controlled simple-shear run (symbols of MODEL.md).

    Lengths in grain diameters ``a``, strains dimensionless, ``P_star = inf`` for dry grains.
    ``D0`` None means ``V^(1/3)``. ``steady_from`` (strain where averaging starts) None
    means half the run. ``snapshot_every`` 0: no snapshots. ``checkpoint_every``: strain
    between ``O.save`` checkpoints (0: none). ``liquid_every`` > 0: MODEL.md's
    liquid-conserving variant, V rescaled every ``liquid_every`` of strain so that the total
    liquid z V stays at its value at the first rescaling, or at ``liquid_total`` (z V/a^3,
    e.g. from a water content: ``core.card``) when that is > 0 (``V`` is then the initial
    volume; D0 follows V^(1/3), or stays put when ``D0`` is given); 0: V fixed per bridge.
    ``loop``: ``fast`` (the plugin's PendularLoop) or ``generic`` (YADE's InteractionLoop),
    the same physics to rounding. ``target_mu``, ``target_phi``: relative error bars wanted
    on mu* and Phi (0: off); with either on, the run stops once its window is steady and
    meets them (``core.stopping``), ``strain`` is the largest strain allowed and
    ``steady_from`` the earliest averaging start (None: ``MIN_START``). ``dt_factor`` and
    ``impact_fraction``: the time step, the smaller of ``dt_factor`` of the static contact
    time and ``impact_fraction`` of the fastest collision's (``core.timestep``; 0: no
    collision limit, the rule of records written before it).
    """
    N: int = 4000
    kappa: float = 8400.0
    mu: float = 0.3
    poisson: float = 0.3
    I: float = 0.1
    P_star: float = math.inf
    V: float = 1e-3
    D0: float = None
    hysteresis: bool = True
    force_model: str = DEFAULT_MODEL
    damping: float = 1.5
    seed: int = 1
    strain: float = 10.0
    record_every: float = 0.01
    snapshot_every: float = 0.0
    endings: bool = False
    dt_factor: float = 0.1
    impact_fraction: float = IMPACT_FRACTION
    aspect: float = 1.0
    steady_from: float = None
    checkpoint_every: float = 1.0
    servo_factor: float = 4.0
    liquid_every: float = 0.0
    liquid_total: float = 0.0
    loop: str = "fast"
    target_mu: float = 0.0
    target_phi: float = 0.0

    def __post_init__(self):
        if self.force_model in RENAMED_MODELS:
            now = RENAMED_MODELS[self.force_model]
            warnings.warn(f"force_model {self.force_model!r} is now called {now!r} (law version {LAW_VERSION})",
                          DeprecationWarning, stacklevel=3)
            object.__setattr__(self, "force_model", now)
        problems = list(self._problems())
        if problems:
            raise ValueError(_INVALID + "; ".join(problems))

    def _problems(self):
        def bad(name, ok, rule):
            return None if ok else f"{name} = {getattr(self, name)!r} (needs {rule})"

        finite = {k: isinstance(v, (int, float)) and math.isfinite(v)
                  for k, v in dataclasses.asdict(self).items() if isinstance(v, (int, float)) and not isinstance(v, bool)}
        checks = [
            bad("N", isinstance(self.N, int) and self.N >= 8, "an integer >= 8"),
            bad("kappa", finite["kappa"] and self.kappa > 0, "> 0"),
            bad("mu", finite["mu"] and self.mu >= 0, ">= 0"),
            bad("poisson", finite["poisson"] and -1 < self.poisson <= 0.5, "-1 < poisson <= 0.5"),
            bad("I", finite["I"] and 0 < self.I <= 1, "0 < I <= 1"),
            bad("P_star", self.P_star > 0 and not math.isnan(self.P_star), "> 0, inf for dry grains"),
            bad("V", finite["V"] and self.V >= 0, ">= 0"),
            bad("D0", self.D0 is None or (math.isfinite(self.D0) and self.D0 >= 0), ">= 0, or None for V^(1/3)"),
            bad("force_model", self.force_model in FORCE_MODELS, "one of " + ", ".join(FORCE_MODELS)),
            bad("damping", finite["damping"] and self.damping >= 0, ">= 0"),
            bad("strain", finite["strain"] and self.strain > 0, "> 0"),
            bad("record_every", finite["record_every"] and 0 < self.record_every <= self.strain, "0 < record_every <= strain"),
            bad("snapshot_every", finite["snapshot_every"] and self.snapshot_every >= 0, ">= 0"),
            bad("dt_factor", finite["dt_factor"] and 0 < self.dt_factor <= 0.3, "0 < dt_factor <= 0.3"),
            bad("impact_fraction", finite["impact_fraction"] and 0 <= self.impact_fraction <= 0.1,
                "0 <= impact_fraction <= 0.1 (0: no impact limit)"),
            bad("aspect", finite["aspect"] and 0.25 <= self.aspect <= 8, "0.25 <= aspect <= 8"),
            bad("steady_from", self.steady_from is None or 0 <= self.steady_from < self.strain, "0 <= steady_from < strain"),
            bad("checkpoint_every", finite["checkpoint_every"] and self.checkpoint_every >= 0, ">= 0"),
            bad("servo_factor", finite["servo_factor"] and self.servo_factor >= 1, ">= 1"),
            bad("loop", self.loop in LOOPS, "one of " + ", ".join(LOOPS)),
            bad("target_mu", finite["target_mu"] and 0 <= self.target_mu < 1, "0 <= target_mu < 1 (0: off)"),
            bad("target_phi", finite["target_phi"] and 0 <= self.target_phi < 1, "0 <= target_phi < 1 (0: off)"),
            bad("liquid_every", finite["liquid_every"] and 0 <= self.liquid_every <= self.strain, "0 <= liquid_every <= strain"),
            bad("liquid_total", finite["liquid_total"] and 0 <= self.liquid_total <= 1, "0 <= liquid_total <= 1 (0: the first rescaling's)"),
        ]
        yield from (c for c in checks if c)
        if math.isfinite(self.P_star) and (self.V == 0 or self.force_model == "none"):
            yield f"P_star = {self.P_star} asks for liquid but V = {self.V}, force_model = {self.force_model!r} (use P_star = inf for dry grains)"
        if self.liquid_every > 0 and not self.wet:
            yield f"liquid_every = {self.liquid_every} conserves liquid, but P_star = inf is dry"
        if self.liquid_total > 0 and self.liquid_every == 0:
            yield f"liquid_total = {self.liquid_total} is the liquid the conserving variant holds: it needs liquid_every > 0"

    @property
    def wet(self):
        return math.isfinite(self.P_star)

    @property
    def rupture_factor(self):
        """D0 / V^(1/3), the form the Ip2 functor takes."""
        if self.D0 is None:
            return 1.0
        return self.D0 / self.V ** (1.0 / 3.0) if self.V > 0 else 0.0

    @property
    def rupture_distance(self):
        """D0 in units of a (``model.rupture_distance``)."""
        return model.rupture_distance(self.V, self.D0)

    @property
    def targets(self):
        """The error targets that are on: {"mu_star": target_mu, "Phi": target_phi}, without the zeros."""
        return {n: t for n, t in (("mu_star", self.target_mu), ("Phi", self.target_phi)) if t > 0}

    @property
    def averaging_start(self):
        """Where averaging starts: ``steady_from``, or half the run; for a target run the
        earliest start (``steady_from``, or ``stopping.MIN_START``), the data deciding the rest."""
        if self.steady_from is not None:
            return self.steady_from
        return min(MIN_START, self.strain / 2) if self.targets else self.strain / 2

    @classmethod
    def from_mapping(cls, values):
        """From a dict (a parameter-table row): unknown names raise TypeError, values that do
        not fit a field's type ValueError naming every such field."""
        names = {f.name: f for f in dataclasses.fields(cls)}
        unknown = sorted(set(values) - set(names))
        if unknown:
            raise TypeError(f"unknown shear parameter(s) {unknown}; expected some of {sorted(names)}")
        typed, wrong = {}, []
        for k, v in values.items():
            try:
                typed[k] = _coerce(names[k], v)
            except (TypeError, ValueError, KeyError):
                wrong.append(f"{k} = {v!r} is not {_TYPE_NAMES[names[k].type]}")
        try:
            params = cls(**typed)
        except ValueError as e:  # out of range: reported together with the wrong types
            wrong.append(str(e).removeprefix(_INVALID))
        if wrong:
            raise ValueError(_INVALID + "; ".join(wrong))
        return params

    def as_dict(self):
        return dataclasses.asdict(self)

    def to_record(self):
        """The parameters as a run folder stores them (``params.json``, checkpoints,
        summaries): ``as_dict`` plus the ``law_version`` that gives ``force_model`` its meaning."""
        return dict(self.as_dict(), law_version=LAW_VERSION)

    @classmethod
    def from_record(cls, record):
        """Inverse of ``to_record``, for records of any law version (see ``upgrade_record``)."""
        return cls.from_mapping({k: v for k, v in upgrade_record(record).items() if k != "law_version"})


# What a run continued from another's state may set for itself: the state's physics (grains,
# liquid, model, N, seed) stays that of the run above; I and the run's settings are its own.
RUN_SETTINGS = ("I", "strain", "steady_from", "record_every", "snapshot_every", "endings", "checkpoint_every",
                "target_mu", "target_phi", "dt_factor", "impact_fraction", "servo_factor", "loop")


def chain_key(params):
    """The fields a continuation keeps (every field but ``RUN_SETTINGS``), as a hashable
    tuple: runs with the same key form one chain down in I."""
    return tuple((k, v) for k, v in params.as_dict().items() if k not in RUN_SETTINGS)


def continuation_problems(above, below):
    """Why ``below`` (ShearParams) cannot continue from the state of ``above``: the fields
    outside ``RUN_SETTINGS`` that differ, as 'name: above -> below'."""
    a, b = dict(chain_key(above)), dict(chain_key(below))
    return [f"{k}: {a[k]!r} -> {b[k]!r}" for k in a if a[k] != b[k] and not (a[k] != a[k] and b[k] != b[k])]


def upgrade_record(record):
    """A stored parameter record with ``force_model`` renamed to today's name of the law the
    run used (a record without ``law_version`` is version 1), and ``law_version`` current.

    Resuming or reporting an old folder thus keeps the law it ran; a wet run whose name
    changes is reported with a warning. A record from a newer law version is refused.
    """
    version = int(record.get("law_version", 1))
    if version > LAW_VERSION:
        raise ValueError(f"parameters written with law version {version}; this package knows versions <= {LAW_VERSION}")
    out = dict(record, law_version=LAW_VERSION)
    if "dt_factor" in out:  # a run recorded before the collision limit ran without it
        out.setdefault("impact_fraction", 0.0)
    if "force_model" not in out:
        return out
    old = out["force_model"]
    for v in range(version, LAW_VERSION):
        out["force_model"] = _TODAYS_NAMES[v].get(out["force_model"], out["force_model"])
    if old != out["force_model"] and math.isfinite(float(out.get("P_star", math.inf))):
        warnings.warn(f"this run was written with law version {version}: its force_model {old!r} is today's "
                      f"{out['force_model']!r}, which is used", stacklevel=2)
    return out


_TYPE_NAMES = {int: "an integer", float: "a number", bool: "True or False", str: "a string"}


def _coerce(field, value):
    """Table cells arrive as numbers or strings; give each field its declared type, refusing
    what would only fit by truncation or guessing (3.5 for an integer, 2 for a flag)."""
    if value is None:
        return None
    if field.type is str:
        if not isinstance(value, str):
            raise TypeError(value)
        return value
    if field.type is bool:
        if isinstance(value, bool):
            return value
        flags = {"1": True, "true": True, "yes": True, "0": False, "false": False, "no": False}
        return flags[str(value).strip().lower()]
    if isinstance(value, bool):
        raise TypeError(value)
    number = float(value)
    if field.type is int:
        if number != int(number):
            raise ValueError(value)
        return int(number)
    return number
