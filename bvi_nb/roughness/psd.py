"""Roughness PSD models: Honda's power law and ISO 8608's classes (paper eqs. 1-2).

Conventions
-----------
* Spatial frequency ``f`` in cycle/m; circular spatial frequency ``w = 2 pi f`` in rad/m.
* PSDs are **one-sided**: ``G(f)`` in m^3/cycle (= m^2 per cycle/m), so that the profile
  variance is ``integral G(f) df`` over the band (paper eq. 1); the circular form is
  ``G(w) = G(f) / (2 pi)`` in m^3/rad (paper eq. 2).

A new PSD model is one class: callable as ``G(f)`` [m^3/cycle] on an array of ``f``
[cycle/m], with the band ``f_min``, ``f_max`` [cycle/m] as attributes (see
:func:`check_psd`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import iri as _iri_module
from .. import validation

__all__ = ["DEFAULT_F_MAX", "DEFAULT_F_MIN", "HONDA_CONDITIONS", "ISO8608_BANDS",
           "ISO8608_CLASSES", "ISO_N0", "HondaPSD", "ISO8608PSD", "check_psd", "honda",
           "iso8608", "iso_class_of", "power_law_exponent"]

#: Default lower cut-off [cycle/m]: 20 m wavelength (our assumption, see :func:`honda`).
DEFAULT_F_MIN = 0.05


#: Default upper cut-off [cycle/m]: ~0.3 m wavelength (our assumption, see :func:`honda`).
DEFAULT_F_MAX = 3.3


#: ISO 8608 reference spatial frequency n0 [cycle/m].
ISO_N0 = 0.1


#: ISO 8608 classes: geometric centre of each band of Gd(n0) [m^3/cycle], n0 = 0.1 cycle/m.
ISO8608_CLASSES: dict[str, float] = {
    "A": 16e-6,
    "B": 64e-6,
    "C": 256e-6,
    "D": 1024e-6,
    "E": 4096e-6,
    "F": 16384e-6,
    "G": 65536e-6,
    "H": 262144e-6,
}


#: ISO 8608 band limits of Gd(n0) [m^3/cycle] (lower, upper); class H is open above.
ISO8608_BANDS: dict[str, tuple[float, float]] = {
    c: (g / 2.0, g * 2.0 if c != "H" else np.inf) for c, g in ISO8608_CLASSES.items()
}


#: Honda et al. (1982) pavement conditions mapped onto ISO 8608 classes (our assumption).
HONDA_CONDITIONS: dict[str, str] = {
    "very good": "A",
    "good": "B",
    "ordinary": "C",
    "damaged": "D",
}


def _check_band(f_min: float, f_max: float) -> None:
    validation.real("f_min", f_min, "cycle/m")
    validation.real("f_max", f_max, "cycle/m")
    if f_min <= 0:
        raise ValueError(f"f_min must be > 0 cycle/m (power law diverges at 0), got {f_min}")
    if f_min >= f_max:
        raise ValueError(f"need f_min < f_max, got f_min={f_min} >= f_max={f_max} cycle/m")


#: Natural logarithms of the largest and of the smallest normal double.
_LOG_MAX = math.log(np.finfo(float).max)
_LOG_TINY = math.log(np.finfo(float).tiny)


def _log_power_law_integral(log_coef: float, exponent: float, f_min: float, f_max: float
                            ) -> float:
    """``ln`` of the integral of ``coef * f**-exponent`` over ``[f_min, f_max]``, from
    ``ln coef``, with neither overflow nor cancellation.

    With ``p = 1 - exponent`` and ``s = ln(f_max/f_min)``: the integral is ``coef s`` for
    ``p = 0``, else ``coef f_c^p (1 - exp(-|p| s)) / |p|`` with ``f_c = f_max`` for ``p > 0``
    and ``f_c = f_min`` for ``p < 0`` (the same ``(f_max^p - f_min^p)/p``), written with
    ``expm1`` so that ``|p| s -> 0`` tends to ``coef s`` exactly.
    """
    log_lo, log_hi = math.log(f_min), math.log(f_max)
    # ln(f_max/f_min) without the cancellation of two close logarithms in a narrow band
    span = math.log1p((f_max - f_min) / f_min) if f_max < 2.0 * f_min else log_hi - log_lo
    p = 1.0 - exponent
    if p == 0.0:
        return log_coef + math.log(span)
    x = abs(p) * span
    log_edge = log_hi if p > 0 else log_lo
    return log_coef + p * log_edge + math.log(-math.expm1(-x)) - math.log(abs(p))


def _power_law_integral(coef: float, exponent: float, f_min: float, f_max: float,
                        log_coef: float | None = None) -> float:
    """Integral of ``coef * f**-exponent`` over ``[f_min, f_max]``.

    ``coef (f_max^p - f_min^p) / p`` (``p = 1 - exponent``) where that difference loses
    at most ~4e-14 to cancellation (``|p| ln(f_max/f_min) >= 0.01``) and neither power over-
    or underflows; otherwise the same integral in logarithms
    (:func:`_log_power_law_integral`), exact to rounding at any exponent and band.
    """
    p = 1.0 - exponent
    log_coef = math.log(coef) if log_coef is None else log_coef
    if p == 0.0:
        ratio = f_max / f_min
        if np.isfinite(ratio):
            return coef * np.log(ratio)
    elif abs(p) * (math.log(f_max) - math.log(f_min)) >= 0.01:
        with np.errstate(over="ignore", under="ignore"):
            try:
                direct = coef * (f_max**p - f_min**p) / p
            except OverflowError:
                direct = math.inf
        if np.isfinite(direct) and abs(direct) >= np.finfo(float).tiny and (
                abs(p * math.log(f_max)) < _LOG_MAX and abs(p * math.log(f_min)) < _LOG_MAX):
            return direct
    return math.exp(_log_power_law_integral(log_coef, exponent, f_min, f_max))


def _scaled(value: float, log_factor: float) -> float:
    """``value * exp(log_factor)`` for a message: 0 or inf where it leaves the doubles."""
    with np.errstate(over="ignore", under="ignore"):
        return float(np.exp(np.log(value) + log_factor))


def _check_representable(psd, level: tuple[str, float], shape: tuple[str, float]) -> None:
    """Refuse PSD parameters whose ``G(f)`` or variance double precision cannot hold.

    ``level`` and ``shape`` are the (name, value) of the PSD's level parameter (``a`` or
    ``gd0``, which scales ``G`` and the variance) and of its exponent. Refused: a
    coefficient ``coef`` of ``G = coef f^-w`` outside the normal doubles, ``f^-w`` at a
    cut-off beyond them (``|w ln f| >= 708``), ``G`` above the largest double at a cut-off,
    and a variance ``integral G df`` outside the normal doubles (``2.2e-308 .. 1.8e308``
    m^2).
    """
    (level_name, level_value), (shape_name, shape_value) = level, shape
    log_coef = psd._log_coefficient()
    band = f"on {psd.f_min:g}-{psd.f_max:g} cycle/m"
    given = f"{type(psd).__name__} with {level_name} = {level_value!r} and {shape_name} = " \
            f"{shape_value!r} {band}"
    if not _LOG_TINY < log_coef < _LOG_MAX:
        low = _scaled(level_value, _LOG_TINY - log_coef)
        high = _scaled(level_value, _LOG_MAX - log_coef)
        raise ValueError(f"{given}: the coefficient of G(f) = c f^-{shape_name}, c = "
                         f"exp({log_coef:.6g}), is beyond the normal doubles; for this "
                         f"{shape_name}, {level_name} must lie in {low:.4g} .. {high:.4g} "
                         f"(or choose another {shape_name})")
    for edge in ("f_min", "f_max"):
        log_f = math.log(getattr(psd, edge))
        if abs(shape_value * log_f) >= -_LOG_TINY:
            raise ValueError(f"{given}: {edge}^-{shape_name} = exp({-shape_value * log_f:.6g}) "
                             f"is beyond double precision (|{shape_name} ln {edge}| must stay "
                             f"below {-_LOG_TINY:.0f}); choose a smaller {shape_name} or a "
                             "band nearer 1 cycle/m")
        log_g = log_coef - shape_value * log_f
        if log_g >= _LOG_MAX:
            raise ValueError(f"{given}: G({edge}) = exp({log_g:.6g}) m^3/cycle overflows double "
                             f"precision; {level_name} must be below "
                             f"{_scaled(level_value, _LOG_MAX - log_g):.4g}")
    log_var = _log_power_law_integral(log_coef, shape_value, psd.f_min, psd.f_max)
    if not _LOG_TINY < log_var < _LOG_MAX:
        limit, side = (_LOG_MAX, "below") if log_var >= _LOG_MAX else (_LOG_TINY, "above")
        raise ValueError(
            f"{given}: the profile variance, about 10^{log_var / math.log(10):.1f} m^2, is "
            f"beyond double precision; for this band and {shape_name}, {level_name} must be "
            f"{side} {_scaled(level_value, limit - log_var):.4g}")


class _PowerLawPSD:
    """Shared behaviour of the band-limited power-law PSDs (callable, circular, variance)."""

    f_min: float
    f_max: float

    def _coefficient_exponent(self) -> tuple[float, float]:  # pragma: no cover - abstract
        raise NotImplementedError

    def __call__(self, f: np.ndarray | float) -> np.ndarray:
        """One-sided PSD ``G(f)`` [m^3/cycle] at spatial frequency ``f`` [cycle/m] (eq. 1).

        Zero outside the band. Eq. (1) writes the band with strict inequalities; we include
        the cut-offs themselves (``f_min <= f <= f_max``), which changes no integral.
        """
        f = validation.array("f", f, unit="cycle/m")
        coef, exponent = self._coefficient_exponent()
        inside = (f >= self.f_min) & (f <= self.f_max)
        out = np.zeros_like(f)
        out[inside] = coef * f[inside] ** (-exponent)
        return out

    def circular(self, omega: np.ndarray | float) -> np.ndarray:
        """One-sided PSD ``G(w) = G(f)/(2 pi)`` [m^3/rad] at ``w`` [rad/m] (eq. 2)."""
        omega = validation.array("omega", omega, unit="rad/m")
        return self(omega / (2 * np.pi)) / (2 * np.pi)

    def _log_coefficient(self) -> float:  # pragma: no cover - abstract
        raise NotImplementedError

    def variance(self) -> float:
        """Profile variance ``integral G(f) df`` over the band [m^2].

        Exact to rounding at any accepted parameters: the closed form
        ``coef (f_max^p - f_min^p) / p`` (``p = 1 - exponent``), in logarithms where that
        would cancel, overflow or underflow.
        """
        coef, exponent = self._coefficient_exponent()
        return float(_power_law_integral(coef, exponent, self.f_min, self.f_max,
                                         self._log_coefficient()))

    def std(self) -> float:
        """Profile standard deviation (root of :meth:`variance`) [m]."""
        return float(np.sqrt(self.variance()))

    def expected_iri(self, *, dx: float | None = None) -> float:
        """Expected IRI [m/km] of a profile with this PSD: the long-profile limit.

        The IRI is the length average of the *rectified* slope rate ``o(x)`` of the golden
        quarter car (:mod:`bvi_nb.iri`, ASTM E1926). For a Gaussian profile ``o`` is Gaussian
        with variance

            sigma_o^2 = integral (2 pi f)^2 G(f) g(f)^2 df   over [f_min, f_max],

        ``(2 pi f)^2 G(f)`` being the slope PSD and ``g(f)`` the golden car's steady-state
        slope gain with the 250 mm moving average (:func:`bvi_nb.iri.slope_gain`), and the
        mean of its absolute value is ``E|o| = sqrt(2/pi) sigma_o``, not ``sigma_o``. Over an
        infinitely long profile the length average tends to that mean (ergodicity), so

            E[IRI] = 1000 sqrt(2/pi) sigma_o.

        A finite profile's IRI scatters around this value (by a few per cent for 1 km), and
        starts from the car's initial state, which matters only over the first ~10 m.

        Parameters
        ----------
        dx : float, optional
            Profile spacing [m] of the ASTM algorithm to reproduce: its moving average over
            ``k = max(1, nint(0.25/dx))`` intervals and its interval-constant slope (the
            aliased images above ``1/dx - f_max`` are neglected; the car's gain there is
            below 1e-2). Default: the continuous definition (the limit ``dx -> 0``).
            Must satisfy ``dx <= 1/(2 f_max)``, as for :func:`~bvi_nb.roughness.sample`.

        Returns
        -------
        float
            Expected IRI [m/km].
        """
        from scipy import integrate

        if dx is not None:
            dx = validation.positive("dx", dx, "m")
            if dx > 0.5 / self.f_max * (1 + 1e-12):
                raise ValueError(f"dx must be <= 1/(2 f_max) = {0.5 / self.f_max:.4g} m for "
                                 f"this PSD (f_max = {self.f_max:g} cycle/m), got {dx!r}")

        def integrand(log_f: float) -> float:  # in ln f: the band spans decades
            f = np.exp(log_f)
            gain = float(_iri_module.slope_gain(f, dx=dx))
            return float(self(f)) * (2.0 * np.pi * f) ** 2 * gain**2 * f

        edges = np.log([self.f_min, self.f_max])
        variance, _ = integrate.quad(integrand, edges[0], edges[1], limit=400,
                                     epsabs=0.0, epsrel=1e-10)
        return float(1000.0 * np.sqrt(2.0 / np.pi) * np.sqrt(variance))


@dataclass(frozen=True)
class HondaPSD(_PowerLawPSD):
    """Honda et al. (1982) roughness PSD ``G(f) = a f^-b`` on ``f_min <= f <= f_max``.

    Paper eq. (1).

    Parameters
    ----------
    a : float
        Roughness coefficient [m^3/cycle at f = 1 cycle/m], i.e. ``G(1 cycle/m)``; > 0.
    b : float
        Exponent (dimensionless), 1.94 in the paper.
    f_min, f_max : float
        Cut-off spatial frequencies [cycle/m], ``0 < f_min < f_max``.
    """

    a: float
    b: float = 1.94
    f_min: float = DEFAULT_F_MIN
    f_max: float = DEFAULT_F_MAX

    def __post_init__(self) -> None:
        validation.positive("roughness coefficient a", self.a, "m^3/cycle")
        validation.positive("exponent b", self.b)
        _check_band(self.f_min, self.f_max)
        _check_representable(self, ("a", self.a), ("b", self.b))

    def _coefficient_exponent(self) -> tuple[float, float]:
        return self.a, self.b

    def _log_coefficient(self) -> float:
        return math.log(self.a)

    def gd0(self, n0: float = ISO_N0) -> float:
        """``G(n0)`` [m^3/cycle] at the ISO 8608 reference frequency ``n0`` [cycle/m]."""
        n0 = validation.positive("n0", n0, "cycle/m")
        return float(self.a * n0 ** (-self.b))

    def iso_class(self) -> str:
        """ISO 8608 class whose band holds ``G(n0 = 0.1 cycle/m)``."""
        return iso_class_of(self.gd0())


@dataclass(frozen=True)
class ISO8608PSD(_PowerLawPSD):
    """ISO 8608 roughness PSD ``G(f) = Gd(n0) (f/n0)^-w`` on ``f_min <= f <= f_max``.

    Parameters
    ----------
    gd0 : float
        ``Gd(n0)`` [m^3/cycle], the PSD at the reference frequency ``n0``; > 0.
    waviness : float
        Exponent ``w`` (dimensionless), 2 in ISO 8608.
    n0 : float
        Reference spatial frequency [cycle/m], 0.1 in ISO 8608.
    f_min, f_max : float
        Cut-off spatial frequencies [cycle/m]. ISO 8608 itself covers 0.011-2.83 cycle/m;
        our default is the same bridge-relevant band as :class:`HondaPSD` (0.05-3.3).
    """

    gd0: float
    waviness: float = 2.0
    n0: float = ISO_N0
    f_min: float = DEFAULT_F_MIN
    f_max: float = DEFAULT_F_MAX

    def __post_init__(self) -> None:
        validation.positive("gd0", self.gd0, "m^3/cycle")
        validation.positive("waviness", self.waviness)
        validation.positive("n0", self.n0, "cycle/m")
        _check_band(self.f_min, self.f_max)
        _check_representable(self, ("gd0", self.gd0), ("waviness", self.waviness))

    def _coefficient_exponent(self) -> tuple[float, float]:
        return self.gd0 * self.n0**self.waviness, self.waviness

    def _log_coefficient(self) -> float:
        return math.log(self.gd0) + self.waviness * math.log(self.n0)

    def iso_class(self) -> str:
        """ISO 8608 class whose band holds ``G(n0 = 0.1 cycle/m)``."""
        return iso_class_of(self.gd0 * (ISO_N0 / self.n0) ** (-self.waviness))


def iso_class_of(gd0: float) -> str:
    """ISO 8608 class (``"A"`` .. ``"H"``) of a PSD level ``Gd(0.1 cycle/m)`` [m^3/cycle].

    Bands are half-open ``[lower, upper)``; values below class A's lower limit
    (8e-6 m^3) are reported as ``"A"``.
    """
    validation.positive("gd0", gd0, "m^3/cycle")
    for cls, (_, upper) in ISO8608_BANDS.items():
        if gd0 < upper:
            return cls
    return "H"  # pragma: no cover - H is open above


def iso8608(cls: str, *, f_min: float = DEFAULT_F_MIN, f_max: float = DEFAULT_F_MAX
            ) -> ISO8608PSD:
    """ISO 8608 class preset (``"A"`` .. ``"H"``).

    Uses the **geometric centre** of each class band of ``Gd(n0)`` (A 16e-6 ... H 262144e-6
    m^3/cycle), ``n0 = 0.1`` cycle/m and waviness ``w = 2``. Other tools use the arithmetic
    centre or the upper limit; we use the geometric centre, which is the class value quoted
    in ISO 8608 tables.

    Parameters
    ----------
    cls : str
        Class letter, case-insensitive.
    f_min, f_max : float
        Cut-offs [cycle/m].
    """
    key = str(cls).strip().upper()
    if key not in ISO8608_CLASSES:
        raise ValueError(f"unknown ISO 8608 class {cls!r}; choose one of {list(ISO8608_CLASSES)}")
    return ISO8608PSD(ISO8608_CLASSES[key], f_min=f_min, f_max=f_max)


def honda(condition: str, *, b: float = 1.94, f_min: float = DEFAULT_F_MIN,
          f_max: float = DEFAULT_F_MAX) -> HondaPSD:
    """Honda et al. (1982) pavement preset.

    Honda's numerical values of ``a`` and the cut-offs are not in the seed paper and the
    original could not be consulted, so these presets are **our assumption**, derived as
    follows: the four conditions are mapped onto ISO 8608 classes at the reference
    frequency ``n0 = 0.1`` cycle/m -- "very good" = A, "good" = B, "ordinary" = C,
    "damaged" = D -- and ``a`` is chosen so that the Honda spectrum passes through the
    class's geometric-centre level there: ``a = Gd(n0) * n0**b``. The default cut-offs
    0.05-3.3 cycle/m (wavelengths 20-0.3 m) cover what a ~27 m span and a vehicle tyre
    patch can feel.

    Parameters
    ----------
    condition : str
        "very good", "good", "ordinary" or "damaged".
    b : float
        Exponent (1.94).
    f_min, f_max : float
        Cut-offs [cycle/m].
    """
    validation.positive("exponent b", b)  # before a = Gd(n0) n0^b is formed from it
    key = str(condition).strip().lower().replace("_", " ")
    if key not in HONDA_CONDITIONS:
        raise ValueError(f"unknown pavement condition {condition!r}; choose one of "
                         f"{list(HONDA_CONDITIONS)}")
    gd0 = ISO8608_CLASSES[HONDA_CONDITIONS[key]]
    return HondaPSD(a=gd0 * ISO_N0**b, b=b, f_min=f_min, f_max=f_max)


def check_psd(psd: object) -> None:
    """Refuse ``psd`` unless it is a roughness PSD: callable ``G(f)`` [m^3/cycle] with a
    band ``f_min``, ``f_max`` [cycle/m], ``f_max > 0``."""
    if not (callable(psd) and hasattr(psd, "f_min") and hasattr(psd, "f_max")):
        raise ValueError(
            f"psd must be a roughness PSD (HondaPSD, ISO8608PSD or a callable G(f) with "
            f"f_min and f_max attributes), got {psd!r} ({type(psd).__name__})")
    validation.positive("psd.f_max", psd.f_max, "cycle/m")


def power_law_exponent(psd) -> float:
    """The exponent of a power-law PSD ``G ~ f^-w`` [-]: ISO's waviness ``w`` or Honda's
    ``b``."""
    for name in ("waviness", "b"):
        if hasattr(psd, name):
            return float(getattr(psd, name))
    raise ValueError("the isotropic coherence needs a power-law PSD (HondaPSD or ISO8608PSD)")

