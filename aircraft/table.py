"""Load and validate the NF-15B derivative table (``aircraft/nf15b/derivatives.yaml``).

The YAML file is validated with pydantic at the file boundary (every number must carry a
value, a unit and a source) and converted into a plain frozen :class:`DerivativeTable` whose
numbers are in radians, seconds, feet, slugs and pounds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

#: Base derivative keys, in the order of DESIGN.md.
BASE_KEYS: tuple[str, ...] = (
    "CL0", "CLa", "CLq", "CLadot", "CD0", "CDa", "CY0", "CYb", "CYp", "CYr",
    "Cl0", "Clb", "Clp", "Clr", "Cm0", "Cma", "Cmq", "Cmadot", "Cn0", "Cnb", "Cnp", "Cnr",
)  # fmt: skip

#: Coefficients every surface carries, per rad of its own deflection.
SURFACE_COEFFS: tuple[str, ...] = ("CL", "CD", "CY", "Cl", "Cm", "Cn")

#: Surfaces in canonical order; the harness takes them from here (``harness.properties``).
SURFACES: tuple[str, ...] = (
    "aileron_left", "aileron_right", "stab_left", "stab_right",
    "rudder_left", "rudder_right", "canard_left", "canard_right",
)  # fmt: skip

#: Actuator type of each surface.
SURFACE_TYPE: dict[str, str] = {s: s.split("_")[0] for s in SURFACES}

# unit -> factor to the internal unit (rad, s, ft, slug*ft^2, lbs)
_UNIT_FACTORS: dict[str, float] = {
    "1": 1.0,
    "1/rad": 1.0,
    "1/deg": 180.0 / math.pi,
    "rad/rad": 1.0,
    "deg": math.pi / 180.0,
    "rad": 1.0,
    "deg/s": math.pi / 180.0,
    "rad/s": 1.0,
    "ft": 1.0,
    "ft^2": 1.0,
    "in": 1.0,
    "lbs": 1.0,
    "slug*ft^2": 1.0,
    "1/Mach": 1.0,
    "1/(Mach*s)": 1.0,
}


def surface_key(coeff: str, surface: str) -> str:
    """Derivative key of one surface coefficient, e.g. ``Cm_stab_left``.

    Parameters
    ----------
    coeff : str
        Coefficient, one of ``CL CD CY Cl Cm Cn``.
    surface : str
        Surface name (from ``SURFACES``).

    Returns
    -------
    str
    """
    return f"{coeff}_{surface}"


class TableError(ValueError):
    """The derivative table file is invalid (names the file, field and reason)."""


# --- file schema (pydantic, file boundary only) ------------------------------------------
class _Entry(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    value: float | list[float]
    unit: str
    source: str = Field(min_length=1)
    modelling_choice: str | None = None

    def si(self) -> float:
        if isinstance(self.value, list):
            raise ValueError("expected a single number")
        return float(self.value) * _factor(self.unit)

    def si_list(self) -> tuple[float, ...]:
        values = self.value if isinstance(self.value, list) else [self.value]
        return tuple(float(v) * _factor(self.unit) for v in values)


def _factor(unit: str) -> float:
    try:
        return _UNIT_FACTORS[unit]
    except KeyError:
        raise ValueError(f"unknown unit {unit!r}") from None


class _Actuator(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    min: _Entry
    max: _Entry
    rate: _Entry
    lag: _Entry


class _File(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    sources: dict[str, str]
    condition: dict[str, _Entry]
    geometry: dict[str, _Entry]
    mass: dict[str, _Entry]
    inertia: dict[str, _Entry]
    actuators: dict[str, _Actuator]
    canard_schedule: dict[str, _Entry]
    sensors: dict[str, _Entry]
    autothrottle: dict[str, _Entry]
    base: dict[str, _Entry]
    surfaces: dict[str, dict[str, _Entry]]


# --- plain data between layers ------------------------------------------------------------
@dataclass(frozen=True)
class ActuatorSpec:
    """Position limits, rate limit and first-order lag bandwidth of one surface actuator."""

    min_rad: float
    max_rad: float
    rate_radps: float
    lag_radps: float


@dataclass(frozen=True)
class Documented:
    """One number of the table as written: value, unit, source and modelling choice."""

    name: str
    value: float | tuple[float, ...]
    unit: str
    source: str
    modelling_choice: str | None


@dataclass(frozen=True)
class DerivativeTable:
    """The NF-15B derivative table in internal units (rad, s, ft, lbs, slug*ft^2).

    Attributes
    ----------
    alt_ft, mach : float
        Design flight condition.
    wing_area_ft2, span_ft, chord_ft : float
        Reference geometry.
    weight_lbs, fuel_lbs, cg_x_in : float
        Gross weight (fuel included), fuel carried in two tanks at the CG, CG station.
    ixx_slugft2, iyy_slugft2, izz_slugft2, ixz_slugft2 : float
        Inertia; ``ixz`` is the integral of x*z dm (tensor [[Ixx,0,-Ixz],...]).
    actuators : dict[str, ActuatorSpec]
        Per surface (all eight).
    base : dict[str, float]
        Base derivatives per rad (keys :data:`BASE_KEYS`).
    surface : dict[str, dict[str, float]]
        Per surface, per coefficient (:data:`SURFACE_COEFFS`), per rad of deflection.
    canard_mach, canard_gain : tuple of float
        Canard schedule: command = gain(Mach) * alpha, interpolated linearly in Mach.
    gyro_lag_radps : float
        First-order gyro lag bandwidth (0 means none).
    autothrottle_kp, autothrottle_ki : float
        Autothrottle PI gains (throttle per Mach error).
    documented : tuple[Documented, ...]
        Every number as written in the file, for reports.
    path : Path
        The file it was read from.
    """

    alt_ft: float
    mach: float
    wing_area_ft2: float
    span_ft: float
    chord_ft: float
    weight_lbs: float
    fuel_lbs: float
    cg_x_in: float
    ixx_slugft2: float
    iyy_slugft2: float
    izz_slugft2: float
    ixz_slugft2: float
    actuators: dict[str, ActuatorSpec]
    base: dict[str, float]
    surface: dict[str, dict[str, float]]
    canard_mach: tuple[float, ...]
    canard_gain: tuple[float, ...]
    gyro_lag_radps: float
    autothrottle_kp: float
    autothrottle_ki: float
    documented: tuple[Documented, ...]
    path: Path

    def derivative(self, key: str) -> float:
        """Any derivative by its key (base key or ``<coeff>_<surface>``), per rad.

        Parameters
        ----------
        key : str
            A base key (``Cma``, ``Clp``, ...) or a surface key (``Cm_stab_left``); rate
            derivatives are per rad of the nondimensional rate.

        Returns
        -------
        float

        Raises
        ------
        KeyError
            When the key names no derivative of the table.
        """
        if key in self.base:
            return self.base[key]
        coeff, _, surf = key.partition("_")
        return self.surface[surf][coeff]

    def derivative_keys(self) -> tuple[str, ...]:
        """Every derivative key: base keys then per-surface keys in canonical order."""
        return BASE_KEYS + tuple(
            surface_key(c, s) for s in SURFACES for c in SURFACE_COEFFS
        )

    def canard_gain_at(self, mach: float) -> float:
        """Canard schedule gain (rad per rad of alpha) at a Mach number, clamped at the ends.

        Parameters
        ----------
        mach : float
            Mach number; linear interpolation between the schedule's breakpoints.

        Returns
        -------
        float
            Gain, rad of canard per rad of alpha.
        """
        xs, ys = self.canard_mach, self.canard_gain
        if mach <= xs[0]:
            return ys[0]
        if mach >= xs[-1]:
            return ys[-1]
        for i in range(len(xs) - 1):
            if xs[i] <= mach <= xs[i + 1]:
                frac = (mach - xs[i]) / (xs[i + 1] - xs[i])
                return ys[i] + frac * (ys[i + 1] - ys[i])
        raise AssertionError("unreachable")


def model_dir() -> Path:
    """The installed folder holding the NF-15B model (``derivatives.yaml``, ``nf15b.xml``)."""
    return Path(__file__).resolve().parent / "nf15b"


def default_table_path() -> Path:
    """Path of the shipped derivative table."""
    return model_dir() / "derivatives.yaml"


def _need(section: dict[str, Any], key: str, where: str) -> Any:
    if key not in section:
        raise ValueError(f"{where}: missing {key!r}")
    return section[key]


def _convert(doc: _File, path: Path) -> DerivativeTable:
    documented: list[Documented] = []

    def note(name: str, entry: _Entry) -> None:
        value = tuple(entry.value) if isinstance(entry.value, list) else entry.value
        documented.append(Documented(name, value, entry.unit, entry.source,
                                     entry.modelling_choice))

    for section_name in ("condition", "geometry", "mass", "inertia", "canard_schedule",
                         "sensors", "autothrottle", "base"):
        for key, entry in getattr(doc, section_name).items():
            note(f"{section_name}.{key}", entry)
    for kind, act in doc.actuators.items():
        for field in ("min", "max", "rate", "lag"):
            note(f"actuators.{kind}.{field}", getattr(act, field))
    for surf, coeffs in doc.surfaces.items():
        for coeff, entry in coeffs.items():
            note(f"surfaces.{surf}.{coeff}", entry)
    for d in documented:
        if d.source not in doc.sources:
            raise ValueError(f"{d.name}: source {d.source!r} is not listed under 'sources'")
        if d.source == "choice" and not d.modelling_choice:
            raise ValueError(f"{d.name}: a modelling choice needs its reason")

    missing = [k for k in BASE_KEYS if k not in doc.base]
    extra = [k for k in doc.base if k not in BASE_KEYS]
    if missing or extra:
        raise ValueError(f"base: missing {missing}, unknown {extra}")
    if set(doc.surfaces) != set(SURFACES):
        raise ValueError(f"surfaces: expected exactly {list(SURFACES)}")
    surface: dict[str, dict[str, float]] = {}
    for s in SURFACES:
        coeffs = doc.surfaces[s]
        if set(coeffs) != set(SURFACE_COEFFS):
            raise ValueError(f"surfaces.{s}: expected exactly {list(SURFACE_COEFFS)}")
        surface[s] = {c: coeffs[c].si() for c in SURFACE_COEFFS}

    actuators: dict[str, ActuatorSpec] = {}
    for s in SURFACES:
        act = _need(doc.actuators, SURFACE_TYPE[s], "actuators")
        spec = ActuatorSpec(act.min.si(), act.max.si(), act.rate.si(), act.lag.si())
        if not spec.min_rad < 0.0 < spec.max_rad or spec.rate_radps <= 0 or spec.lag_radps <= 0:
            raise ValueError(f"actuators.{SURFACE_TYPE[s]}: need min < 0 < max, rate > 0, lag > 0")
        actuators[s] = spec

    mach_pts = _need(doc.canard_schedule, "mach", "canard_schedule").si_list()
    gains = _need(doc.canard_schedule, "gain", "canard_schedule").si_list()
    if len(mach_pts) != len(gains) or len(mach_pts) < 2 or list(mach_pts) != sorted(mach_pts):
        raise ValueError("canard_schedule: mach and gain need equal lengths >= 2, mach increasing")

    def get(section: str, key: str) -> float:
        return _need(getattr(doc, section), key, section).si()

    return DerivativeTable(
        alt_ft=get("condition", "alt_ft"),
        mach=get("condition", "mach"),
        wing_area_ft2=get("geometry", "wing_area_ft2"),
        span_ft=get("geometry", "span_ft"),
        chord_ft=get("geometry", "chord_ft"),
        weight_lbs=get("mass", "weight_lbs"),
        fuel_lbs=get("mass", "fuel_lbs"),
        cg_x_in=get("mass", "cg_x_in"),
        ixx_slugft2=get("inertia", "ixx_slugft2"),
        iyy_slugft2=get("inertia", "iyy_slugft2"),
        izz_slugft2=get("inertia", "izz_slugft2"),
        ixz_slugft2=get("inertia", "ixz_slugft2"),
        actuators=actuators,
        base={k: doc.base[k].si() for k in BASE_KEYS},
        surface=surface,
        canard_mach=mach_pts,
        canard_gain=gains,
        gyro_lag_radps=get("sensors", "gyro_lag"),
        autothrottle_kp=get("autothrottle", "kp"),
        autothrottle_ki=get("autothrottle", "ki"),
        documented=tuple(documented),
        path=path,
    )


def load_table(path: str | Path | None = None) -> DerivativeTable:
    """Read, validate and convert a derivative table.

    Parameters
    ----------
    path : str or Path, optional
        YAML file; the shipped ``aircraft/nf15b/derivatives.yaml`` when omitted.

    Returns
    -------
    DerivativeTable

    Raises
    ------
    TableError
        When the file is missing, not YAML, or fails validation (message names file and field).
    """
    file = Path(path) if path is not None else default_table_path()
    try:
        raw = yaml.safe_load(file.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise TableError(f"{file}: cannot read derivative table: {exc}") from exc
    try:
        doc = _File.model_validate(raw)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"])
        raise TableError(f"{file}: {where}: {first['msg']}") from exc
    try:
        return _convert(doc, file)
    except ValueError as exc:
        raise TableError(f"{file}: {exc}") from exc
