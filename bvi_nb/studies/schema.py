"""The study file's schema: a TOML document validated by pydantic models.

Every table refuses keys it does not know (``extra="forbid"``); a number is in SI units
(m, s, kg, N, Pa) or a string with its unit (``"60 km/h"``, ``"250 mm"``), and a unit of
the wrong kind (``speed = "60 kg"``) is refused. A *sweepable* scalar (``speed``,
``lane_y``, ``road.iso_class``, ``road.condition``, ``road.paper``, ``bridge.damping_ratio``,
``vehicle``) may be a list of values or a range ``{start, stop, step}`` (``stop``
included): each point of the product of the sweeps is one case (:mod:`.cases`).

The first error is reported as :class:`StudyError` with the file, the key path
(``road.iso_class[1]``) and the reason.
"""

from __future__ import annotations

import math
import re
import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    model_validator,
)

__all__ = ["BeamBridge", "Convoy", "Damage", "Defect", "DriveBy", "Exact", "JointSpec",
           "Measured",
           "MonteCarlo", "PSDSpec", "SectionSpec",
           "OutputSpec", "PaperBridge", "PlateBridge", "Range", "Road", "RunOptions",
           "SlabGirderBridge", "Study", "StudyError", "SupportSpec", "Superposition",
           "UNITS", "VehicleSpec", "parse", "read_study_file", "to_si"]

#: Units a string value may carry, by kind: name -> factor to SI.
UNITS: dict[str, dict[str, float]] = {
    "length": {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "km": 1e3, "ft": 0.3048, "in": 0.0254},
    "speed": {"m/s": 1.0, "km/h": 1 / 3.6, "mph": 0.44704},
    "mass": {"kg": 1.0, "t": 1e3},
    "mass per length": {"kg/m": 1.0, "t/m": 1e3},
    "flexural rigidity": {"N m^2": 1.0, "N*m^2": 1.0, "kN m^2": 1e3, "MN m^2": 1e6},
    "force": {"N": 1.0, "kN": 1e3},
    "stiffness": {"N/m": 1.0, "kN/m": 1e3, "MN/m": 1e6},
    "frequency": {"Hz": 1.0, "kHz": 1e3},
}
_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(\S.*?)\s*$")


class StudyError(ValueError):
    """A study file refused: ``file``, the key path ``key`` and the ``reason``."""

    def __init__(self, file: str | Path, key: str, reason: str):
        self.file, self.key, self.reason = str(file), key, reason
        super().__init__(f"{file}: {key or '(top level)'}: {reason}")


def to_si(value: Any, kind: str) -> Any:
    """``value`` in SI: a number unchanged, ``"<number> <unit>"`` converted by
    :data:`UNITS` [kind]; a unit of another kind is refused."""
    if isinstance(value, bool):
        raise ValueError(f"{str(value).lower()} is not a number or '<number> <unit>'")
    if not isinstance(value, str):
        return value
    match = _QUANTITY.match(value)
    if match is None:
        raise ValueError(f"{value!r} is not a number or '<number> <unit>' "
                         f"(units of {kind}: {', '.join(UNITS[kind])})")
    number, unit = float(match.group(1)), match.group(2)
    if unit not in UNITS[kind]:
        raise ValueError(f"unit {unit!r} is not a unit of {kind} "
                         f"(allowed: {', '.join(UNITS[kind])})")
    return number * UNITS[kind][unit]


def _si(kind: str):
    return BeforeValidator(lambda v: to_si(v, kind))


Length = Annotated[float, _si("length")]
Speed = Annotated[float, _si("speed")]
Mass = Annotated[float, _si("mass")]
Force = Annotated[float, _si("force")]
Stiffness = Annotated[float, _si("stiffness")]
MassPerLength = Annotated[float, _si("mass per length")]
Rigidity = Annotated[float, _si("flexural rigidity")]
Frequency = Annotated[float, _si("frequency")]
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
PositiveLength = Annotated[Length, Field(gt=0, allow_inf_nan=False)]


class _Table(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Range(_Table):
    """``start, start + step, ...`` up to ``stop`` (included when it falls on the grid,
    to 1e-9 of a step)."""

    start: float
    stop: float
    step: float = Field(gt=0)

    @model_validator(mode="after")
    def _ordered(self):
        if self.stop < self.start:
            raise ValueError(f"stop ({self.stop}) must be >= start ({self.start})")
        if self.values().__len__() > 100_000:
            raise ValueError("a range of more than 100000 points")
        return self

    def values(self) -> list[float]:
        n = int(math.floor((self.stop - self.start) / self.step + 1e-9)) + 1
        return [self.start + k * self.step for k in range(n)]


def _sweep_of(kind: str | None):
    """A before-validator turning a unit-carrying scalar, list or range into SI."""
    def convert(value):
        if kind is None:
            return value
        if isinstance(value, list):
            out = []
            for i, v in enumerate(value):
                try:
                    out.append(to_si(v, kind))
                except ValueError as err:
                    raise ValueError(f"[{i}]: {err}") from None
            return out
        if isinstance(value, dict):  # a range: an error names its key (speed.stop)
            out = {}
            for k, v in value.items():
                try:
                    out[k] = to_si(v, kind) if k in ("start", "stop", "step") else v
                except ValueError as err:
                    raise ValueError(f"{k}: {err}") from None
            return out
        return to_si(value, kind)
    return BeforeValidator(convert)


def _nonempty(value):
    if isinstance(value, list) and not value:
        raise ValueError("a sweep needs at least one value")
    return value


def _range_within(allowed, what: str):
    """An after-validator: every point of a range sweep ``allowed`` (a scalar or a list is
    checked by its own field type)."""
    def check(value):
        if isinstance(value, Range):
            bad = [v for v in value.values() if not allowed(v)]
            if bad:
                raise ValueError(f"{what}; the range gives {bad[0]:g}")
        return value
    return AfterValidator(check)


SpeedSweep = Annotated[Positive | list[Positive] | Range, _sweep_of("speed"),
                       BeforeValidator(_nonempty),
                       _range_within(lambda v: v > 0, "a speed must be > 0 m/s")]
LengthSweep = Annotated[float | list[float] | Range, _sweep_of("length"),
                        BeforeValidator(_nonempty)]
RatioSweep = Annotated[Annotated[float, Field(ge=0, lt=1)]
                       | list[Annotated[float, Field(ge=0, lt=1)]] | Range,
                       BeforeValidator(_nonempty),
                       _range_within(lambda v: 0 <= v < 1, "a damping ratio must be in [0, 1)")]


# ------------------------------------------------------------------------------ bridge
class SupportSpec(_Table):
    """A support line at ``x`` [m]: hard, or an elastic bearing of ``stiffness`` [N/m]."""

    x: Length
    stiffness: Stiffness | None = Field(default=None, gt=0)
    rotational_stiffness: float | None = Field(default=None, gt=0)


class JointSpec(_Table):
    """An expansion joint over an interior support: gap [m], depth [m], step [m]."""

    gap: Length = 0.0
    depth: Length = 0.0
    step: Length = 0.0


class Damage(_Table):
    """Stiffness times ``factor`` in the region ``x = [x0, x1]`` (and ``y``, ``line``)."""

    x: tuple[Length, Length]
    y: tuple[Length, Length] | None = None
    line: int | None = Field(default=None, ge=1)
    factor: float = Field(gt=0)


class Defect(_Table):
    """A road feature fixed to the bridge (:mod:`bvi_nb.roughness.defects`)."""

    kind: Literal["bump", "pothole", "step", "joint-gap", "settlement-ramp"]
    x: Length
    length: Length | None = None
    height: Length | None = None
    depth: Length | None = None
    width: Length | None = None


class _BridgeCommon(_Table):
    supports: list[SupportSpec] | None = None
    joints: list[JointSpec | None] | None = None
    damage: list[Damage] = []


class BeamBridge(_BridgeCommon):
    """:func:`bvi_nb.bridges.beam`: an Euler beam, one span or continuous."""

    builder: Literal["beam"]
    length: Length | None = None
    spans: list[PositiveLength] | None = None
    EI: Annotated[Rigidity, Field(gt=0)]  # noqa: N815 (the customary name)
    mass_per_length: Annotated[MassPerLength, Field(gt=0)]
    n_elements: int | list[int] = Field(default=20)
    damping_ratio: RatioSweep = 0.0


class _DeckCommon(_BridgeCommon):
    """What the plate and the slab-girder builders share: plan, mesh and material."""

    length: Length | None = None
    spans: list[PositiveLength] | None = None
    width: Length
    n_x: int | list[int]
    n_y: int = Field(ge=1)
    youngs_modulus: Positive
    poisson_ratio: float = Field(gt=-1, lt=0.5)
    density: Positive
    damping_ratio: RatioSweep = 0.0


class PlateBridge(_DeckCommon):
    """:func:`bvi_nb.bridges.plate`: an isotropic Kirchhoff plate."""

    builder: Literal["plate"]
    thickness: Length


class SectionSpec(_Table):
    """A beam member's section [m^2, m^4] (:class:`bvi_nb.bridges.BeamSection`)."""

    area: Positive
    inertia: Positive
    torsion_constant: float = Field(default=0.0, ge=0)
    polar_inertia: float = Field(default=0.0, ge=0)


class SlabGirderBridge(_DeckCommon):
    """:func:`bvi_nb.bridges.slab_girder`: plates plus girders and cross-beams."""

    builder: Literal["slab_girder"]
    slab_thickness: Length
    girder_lines: list[int] = []
    girder_section: SectionSpec | None = None
    cross_beam_lines: list[int] = []
    cross_beam_section: SectionSpec | None = None
    damping_ratio: RatioSweep = 0.02


class PaperBridge(_BridgeCommon):
    """The seed paper's slab-girder bridge (:func:`bvi_nb.paper.bridge`)."""

    builder: Literal["paper"]
    damping: Literal["calibrated", "literal"] | Positive = "calibrated"

    @model_validator(mode="after")
    def _fixed_layout(self):
        if self.supports is not None or self.joints is not None:
            raise ValueError("supports: the paper's bridge has its own supports; give supports and "
                             "joints with builder 'beam', 'plate' or 'slab_girder'")
        return self


Bridge = Annotated[BeamBridge | PlateBridge | SlabGirderBridge | PaperBridge,
                   Field(discriminator="builder")]


# ------------------------------------------------------------------------------ vehicle
class VehicleSpec(_Table):
    """A vehicle by its parameters: ``kind`` and SI values."""

    kind: Literal["force", "mass", "oscillator", "quarter-car"]
    weight: Force | None = Field(default=None, gt=0)
    mass: Mass | None = Field(default=None, gt=0)
    damping: float | None = Field(default=None, ge=0)
    stiffness: Stiffness | None = Field(default=None, gt=0)
    body_mass: Mass | None = Field(default=None, gt=0)
    axle_mass: Mass | None = Field(default=None, gt=0)
    suspension_stiffness: Stiffness | None = Field(default=None, gt=0)
    suspension_damping: float | None = Field(default=None, ge=0)
    tyre_stiffness: Stiffness | None = Field(default=None, gt=0)
    tyre_damping: float | None = Field(default=None, ge=0)

    _NEEDS = {"force": ("weight",), "mass": ("mass",),
              "oscillator": ("mass", "damping", "stiffness"),
              "quarter-car": ("body_mass", "axle_mass", "suspension_stiffness",
                              "suspension_damping", "tyre_stiffness")}

    @model_validator(mode="after")
    def _complete(self):
        needed = self._NEEDS[self.kind]
        missing = [k for k in needed if getattr(self, k) is None]
        if missing:
            raise ValueError(f"a {self.kind!r} vehicle needs {', '.join(missing)}")
        allowed = set(needed) | ({"tyre_damping"} if self.kind == "quarter-car" else set())
        extra = [k for k in type(self).model_fields
                 if k != "kind" and k not in allowed and getattr(self, k) is not None]
        if extra:
            raise ValueError(f"a {self.kind!r} vehicle takes no {', '.join(extra)}")
        return self


Vehicle = str | VehicleSpec
VehicleSweep = Annotated[Vehicle | list[Vehicle], BeforeValidator(_nonempty)]


class Convoy(_Table):
    """One vehicle of a convoy: on lane ``lane_y`` [m], starting at ``entry_x`` [m]."""

    vehicle: Vehicle
    lane_y: Length | None = None
    entry_x: Length = 0.0


# ------------------------------------------------------------------------------ road
class PSDSpec(_Table):
    """A power-law PSD by its parameters (ISO 8608 ``Gd(n0)`` [m^3/cycle] at ``n0 = 0.1``
    cycle/m, the waviness ``w``, cut-offs [cycle/m])."""

    gd0: Positive
    waviness: Positive = 2.0
    f_min: Positive | None = None
    f_max: Positive | None = None


class Road(_Table):
    """The road's roughness: exactly one of ``iso_class``, ``condition`` (Honda),
    ``paper`` (the paper's pavements, with ``preset``), ``psd`` or ``file`` (a measured
    profile: ERD, or CSV of distance and elevation; relative to the study file's folder;
    ``units`` and ``x_units`` of its values); and ``defects``."""

    iso_class: Annotated[str | list[str], BeforeValidator(_nonempty)] | None = None
    condition: Annotated[str | list[str], BeforeValidator(_nonempty)] | None = None
    paper: Annotated[str | list[str], BeforeValidator(_nonempty)] | None = None
    preset: str | None = None
    psd: PSDSpec | None = None
    file: str | None = None
    units: Literal["m", "mm", "cm", "um", "in", "ft"] | None = None
    x_units: Literal["m", "mm", "cm", "um", "in", "ft"] | None = None
    defects: list[Defect] = []

    @model_validator(mode="after")
    def _one_level(self):
        given = [k for k in ("iso_class", "condition", "paper", "psd", "file")
                 if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("give exactly one of iso_class, condition, paper, psd or file, "
                             "got " + (", ".join(given) or "none"))
        if self.file is None and (self.units or self.x_units):
            raise ValueError("units: units and x_units are those of a measured file")
        if (self.file is not None and not self.file.lower().endswith(".erd")
                and self.units is None):
            raise ValueError("units: a CSV profile's elevations need their unit (units = "
                             "'mm', 'm', ...; a CSV file does not say it)")
        if self.preset is not None and self.paper is None:
            raise ValueError("preset: preset goes with paper = 'normal' or 'damaged'")
        return self


# ------------------------------------------------------------------------------ outputs
class OutputSpec(_Table):
    """An output (:class:`bvi_nb.outputs.Output`): a quantity and its location."""

    quantity: str
    node: int | None = Field(default=None, ge=1)
    point: tuple[Length, Length] | None = None
    x: Length | None = None
    line: int | None = Field(default=None, ge=1)
    cross_beam: int | None = Field(default=None, ge=1)
    y: Length | None = None
    support: int | None = Field(default=None, ge=0)
    fibre: str | None = None


# ------------------------------------------------------------------------------ method
class MonteCarlo(_Table):
    """Monte Carlo over ``n_samples`` roughness samples, every sample marched."""

    kind: Literal["monte-carlo"]
    n_samples: int = Field(ge=2)
    chunk_size: int | None = Field(default=None, ge=1)


class Superposition(_Table):
    """Monte Carlo by superposition of unit-input responses (linear contact)."""

    kind: Literal["superposition"]
    n_samples: int = Field(ge=2)


class Exact(_Table):
    """The exact mean and SD from the PSD (:func:`bvi_nb.moments.response_statistics`)."""

    kind: Literal["exact"]


class Measured(_Table):
    """One crossing over each measured profile of ``road.file`` (its samples)."""

    kind: Literal["measured"]


class DriveBy(_Table):
    """A drive-by campaign per case (:func:`bvi_nb.driveby.campaign`): ``n_passes`` passes
    of the test vehicle at speeds drawn uniformly in ``speed (1 +- speed_spread)``, pass
    ``k`` on roughness sample ``k`` of the study's seed, the peak of each pass's spectrum
    of ``signal`` in ``band`` [Hz]. ``detect``: the same passes on the intact bridge and
    on the damaged one (``bridge.damage``), and the probability of detecting the loss with
    ``passes_per_decision`` passes at the false-alarm rate ``false_alarm``
    (:func:`bvi_nb.driveby.detection_probability`)."""

    kind: Literal["drive-by"]
    n_passes: int = Field(ge=2)
    band: tuple[Frequency, Frequency]
    signal: Literal["contact", "acceleration", "residual"] = "contact"
    speed_spread: float = Field(default=0.0, ge=0, lt=1)
    resolution_hz: Annotated[Frequency, Field(gt=0)] | None = None
    spacing: Annotated[Length, Field(gt=0)] | None = None
    detect: bool = False
    passes_per_decision: list[Annotated[int, Field(ge=1)]] | None = None
    false_alarm: float = Field(default=0.05, gt=0, lt=1)

    @model_validator(mode="after")
    def _consistent(self):
        low, high = self.band
        if not 0 < low < high:
            raise ValueError(f"band: must be [f_low, f_high] with 0 < f_low < f_high [Hz], "
                             f"got [{low:g}, {high:g}]")
        if self.spacing is not None and self.signal != "residual":
            raise ValueError(f"spacing: the vehicles' spacing is for signal 'residual', not "
                             f"{self.signal!r}")
        if self.detect and not self.passes_per_decision:
            raise ValueError("passes_per_decision: detect needs passes_per_decision, a list "
                             "of numbers of passes averaged per decision, e.g. [1, 5, 10]")
        if not self.detect and self.passes_per_decision is not None:
            raise ValueError("passes_per_decision: passes_per_decision goes with "
                             "detect = true")
        return self


Method = Annotated[MonteCarlo | Superposition | Exact | Measured | DriveBy,
                   Field(discriminator="kind")]


class RunOptions(_Table):
    """Where and how: executor, scheduler address, workers, modes, step, march."""

    executor: Literal["none", "processes", "dask-local", "dask"] = "none"
    scheduler: str | None = None
    workers: int | None = Field(default=None, ge=1)
    n_modes: int | None = Field(default=None, ge=1)
    dt: Annotated[float, Field(gt=0)] | None = None
    backend: Literal["auto", "numpy", "compiled"] = "auto"
    contact: Literal["linear", "unilateral"] = "linear"
    approach: Annotated[Length, Field(ge=0)] = 0.0

    @model_validator(mode="after")
    def _scheduler(self):
        if self.executor == "dask" and not self.scheduler:
            raise ValueError("scheduler: executor 'dask' needs scheduler = "
                             "'tcp://host:port'")
        if self.executor != "dask" and self.scheduler:
            raise ValueError(f"scheduler: a scheduler is only for executor 'dask', not "
                             f"{self.executor!r}")
        return self


# ------------------------------------------------------------------------------ study
class Study(_Table):
    """A whole study file."""

    name: str
    description: str = ""
    seed: int = Field(ge=0, lt=2**31)  # a netCDF3 attribute is a 32-bit integer
    bridge: Bridge
    vehicle: VehicleSweep | None = None
    convoy: list[Convoy] | None = None
    road: Road
    speed: SpeedSweep
    lane_y: LengthSweep | None = None
    outputs: list[OutputSpec] | None = None
    method: Method
    run: RunOptions = RunOptions()

    @model_validator(mode="after")
    def _combinations(self):
        if (self.vehicle is None) == (self.convoy is None):
            raise ValueError("vehicle: give exactly one of vehicle and convoy")
        if self.convoy is not None and self.lane_y is not None:
            raise ValueError("lane_y: a convoy gives each vehicle its lane_y; leave out "
                             "lane_y")
        if (self.method.kind == "measured") != (self.road.file is not None):
            raise ValueError("method.kind: a measured road (road.file) goes with method "
                             "'measured', and method 'measured' with road.file; got "
                             f"{self.method.kind!r}")
        if self.method.kind == "drive-by":
            self._drive_by()
        linear_only = self.method.kind in ("superposition", "exact", "drive-by")
        if linear_only and self.run.contact != "linear":
            raise ValueError(f"run.contact: method {self.method.kind!r} needs 'linear'")
        if self.method.kind in ("superposition", "exact") and self.run.executor != "none":
            raise ValueError(f"run.executor: method {self.method.kind!r} runs in this "
                             f"process: executor must be 'none', got {self.run.executor!r}")
        return self

    def _drive_by(self) -> None:
        """The combinations a drive-by campaign refuses (:func:`bvi_nb.driveby.campaign`
        crosses one test vehicle on its default lane, linear contact; its passes run in
        chunks on the study's executor)."""
        if self.vehicle is None:
            raise ValueError("vehicle: method 'drive-by' crosses one test vehicle; give "
                             "vehicle, not convoy")
        specs = self.vehicle if isinstance(self.vehicle, list) else [self.vehicle]
        for i, spec in enumerate(specs):
            if isinstance(spec, VehicleSpec) and spec.kind not in ("oscillator", "quarter-car"):
                where = f"[{i}]" if isinstance(self.vehicle, list) else ""
                raise ValueError(f"vehicle{where}: method 'drive-by' needs a one-tyre test "
                                 f"vehicle, kind 'oscillator' or 'quarter-car', not "
                                 f"{spec.kind!r}")
        for key in ("lane_y", "outputs"):
            if getattr(self, key) is not None:
                raise ValueError(f"{key}: method 'drive-by' crosses on the vehicle's default "
                                 f"lane and records the vehicle, not the bridge: leave out "
                                 f"{key}")
        if self.run.backend != "auto":
            raise ValueError(f"run.backend: method 'drive-by' marches with backend 'auto', "
                             f"got {self.run.backend!r}")
        if self.run.dt is not None and self.method.signal == "residual":
            raise ValueError("run.dt: signal 'residual' chooses its own time step (the "
                             "trailing vehicle a whole number of steps behind): leave out "
                             "run.dt")
        if self.method.detect and not self.bridge.damage:
            raise ValueError("method.detect: detect compares the intact bridge with the "
                             "damaged one: give bridge.damage")


_TAGGED = {"bridge": ("beam", "plate", "slab_girder", "paper"),
           "method": ("monte-carlo", "superposition", "exact", "measured", "drive-by")}


def _path(loc: tuple) -> str:
    """A pydantic error location as a key path (``road.iso_class[1]``), the union tags
    (``beam``, ``VehicleSpec``, ``list[...]``, ``function-after[...]``) dropped."""
    out, previous = "", None
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif previous in _TAGGED and part in _TAGGED[previous]:
            pass
        elif re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", str(part)) and part not in _MODELS \
                and part not in ("str", "float", "int", "bool", "none"):
            out += ("." if out else "") + str(part)
        previous = part
    return out


#: Pydantic's error types for an input of the wrong type (a union member not meant).
_TYPE_ERRORS = {"float_type", "float_parsing", "int_type", "int_parsing", "int_from_float",
                "string_type", "list_type", "model_type", "dict_type", "bool_type",
                "model_attributes_type", "tuple_type"}
_SCOPED = re.compile(r"^([a-z_\[][\w.\[\]]*): (.*)$", re.S)


def _first(errors: list[dict]) -> dict:
    """The error that the writer most likely meant: not a union member of the wrong type,
    the deepest."""
    return min(errors, key=lambda e: (e["type"] in _TYPE_ERRORS, -len(e["loc"]),
                                      e["type"] != "extra_forbidden"))


def parse(document: dict, file: str | Path = "<study>") -> Study:
    """Validate a parsed TOML ``document``; a :class:`StudyError` names the first error's
    key path."""
    try:
        return Study.model_validate(document)
    except ValidationError as err:
        first = _first(err.errors())
        key = _path(first["loc"])
        reason = first["msg"].removeprefix("Value error, ")
        scoped = _SCOPED.match(reason)
        if scoped:  # a combination refused by a model validator names its own key
            sub = scoped.group(1)
            key = key + sub if sub.startswith("[") or not key else f"{key}.{sub}"
            reason = scoped.group(2)
        if first["type"] == "extra_forbidden":
            reason = "unknown key"
        elif first["type"] == "missing":
            reason = "missing field"
        raise StudyError(file, key, reason) from None


def read_study_file(path: str | Path) -> tuple[Study, str]:
    """Read and validate the study file ``path``; return the study and its text."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise StudyError(path, "", f"cannot read the file: {err.strerror}") from None
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise StudyError(path, "", f"not valid TOML: {err}") from None
    return parse(document, path), text


_MODELS = {name for name, value in list(globals().items())
           if isinstance(value, type) and issubclass(value, BaseModel)}
