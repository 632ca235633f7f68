"""Bridge-surface roughness: PSD models and random profiles (paper eqs. 1-3).

Conventions
-----------
* Spatial frequency ``f`` in cycle/m; circular spatial frequency ``w = 2 pi f`` in rad/m.
* PSDs are **one-sided**: ``G(f)`` in m^3/cycle (= m^2 per cycle/m), so that the profile
  variance is ``integral G(f) df`` over the band (paper eq. 1); the circular form is
  ``G(w) = G(f) / (2 pi)`` in m^3/rad (paper eq. 2).
* Elevation ``r(x)`` in m, upward positive; ``slope`` is ``dr/dx`` (dimensionless), so the
  rate seen by a vehicle at speed ``v`` is ``dr/dt = v dr/dx``.

Sampling (Shinozuka's spectral representation, paper eq. 3)
-----------------------------------------------------------
``r(x) = sum_n A_n cos(2 pi f_n x + phi_n)``, ``A_n = sqrt(2 G(f_n) df)``, ``f_n = n df``,
``n = 0 .. N-1`` (the ``n = 0`` term is zero), ``phi_n`` independent and uniform on
``[0, 2 pi)``. This is eq. (3) written in cycle/m: ``sqrt(2) (G(w_n) dw)^(1/2)`` with the
one-sided circular PSD ``G(w) = G(f)/(2 pi)`` and ``dw = 2 pi df`` gives the same ``A_n``.

The frequency grid is tied to the spatial grid ``x_m = m dx``: ``df = 1 / (2 N dx)``, so one
period ``1/df`` holds exactly ``M = 2N`` grid points -- the paper's anti-aliasing bound
``M >= 2N`` met with equality -- and the series runs up to the Nyquist frequency
``1/(2 dx)``; terms above the PSD's upper cut-off are zero. Two consequences are checked
with a clear ``ValueError``: the PSD's upper cut-off must not exceed the Nyquist frequency
(otherwise fewer than ``2N`` points per period would carry ``N`` non-zero terms: aliasing),
and the period ``2 N dx`` must be at least the requested length (otherwise the profile
repeats itself along the bridge).

``method="sum"`` evaluates the cosine series directly (vectorised over samples as two
matrix products, cost ~ non-zero terms x points); ``method="fft"`` evaluates the same
series with one real inverse FFT of length ``2N`` per sample and quantity (Shinozuka &
Deodatis 1991, cost ~ N log N whatever the length). Both use the same phases, so they agree
to rounding. The FFT wins for profiles about as long as the period; for a bridge-length
profile with the long default period (see :func:`default_n_terms`) the BLAS-backed sum can
be faster -- notebook 01 measures both. Slopes come from the analytic derivative of the
series, not from finite differences.

Seeds
-----
Sample ``k`` (counted from 0 over a whole study) draws its ``N`` phases from
``numpy.random.default_rng(SeedSequence(seed, spawn_key=(k,)))`` -- the ``k``-th child of
``SeedSequence(seed)``. A chunk of samples ``k .. k+m-1`` can therefore be regenerated alone
with ``sample(..., n_samples=m, start=k)`` and is identical to the same rows of a larger
set.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.fft
from scipy.interpolate import CubicHermiteSpline

from . import validation

__all__ = [
    "HondaPSD",
    "ISO8608PSD",
    "Profiles",
    "TrackProfiles",
    "honda",
    "isotropic_coherence",
    "iso8608",
    "sample",
    "sample_tracks",
    "HONDA_CONDITIONS",
    "ISO8608_CLASSES",
    "PAPER_PAVEMENTS",
    "DEFAULT_F_MIN",
    "DEFAULT_F_MAX",
]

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
#: The seed paper's two pavements mapped onto Honda conditions (our assumption).
PAPER_PAVEMENTS: dict[str, str] = {"normal": "ordinary", "damaged": "damaged"}


def _check_band(f_min: float, f_max: float) -> None:
    validation.real("f_min", f_min, "cycle/m")
    validation.real("f_max", f_max, "cycle/m")
    if f_min <= 0:
        raise ValueError(f"f_min must be > 0 cycle/m (power law diverges at 0), got {f_min}")
    if f_min >= f_max:
        raise ValueError(f"need f_min < f_max, got f_min={f_min} >= f_max={f_max} cycle/m")


def _power_law_integral(coef: float, exponent: float, f_min: float, f_max: float) -> float:
    """Integral of ``coef * f**-exponent`` over ``[f_min, f_max]``."""
    if np.isclose(exponent, 1.0):
        return coef * np.log(f_max / f_min)
    p = 1.0 - exponent
    return coef * (f_max**p - f_min**p) / p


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
        f = np.asarray(f, dtype=float)
        coef, exponent = self._coefficient_exponent()
        inside = (f >= self.f_min) & (f <= self.f_max)
        out = np.zeros_like(f)
        out[inside] = coef * f[inside] ** (-exponent)
        return out

    def circular(self, omega: np.ndarray | float) -> np.ndarray:
        """One-sided PSD ``G(w) = G(f)/(2 pi)`` [m^3/rad] at ``w`` [rad/m] (eq. 2)."""
        omega = np.asarray(omega, dtype=float)
        return self(omega / (2 * np.pi)) / (2 * np.pi)

    def variance(self) -> float:
        """Profile variance ``integral G(f) df`` over the band [m^2]."""
        coef, exponent = self._coefficient_exponent()
        return float(_power_law_integral(coef, exponent, self.f_min, self.f_max))

    def std(self) -> float:
        """Profile standard deviation (root of :meth:`variance`) [m]."""
        return float(np.sqrt(self.variance()))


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

    def _coefficient_exponent(self) -> tuple[float, float]:
        return self.a, self.b

    def gd0(self, n0: float = ISO_N0) -> float:
        """``G(n0)`` [m^3/cycle] at the ISO 8608 reference frequency ``n0`` [cycle/m]."""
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
        validation.positive("Gd(n0)", self.gd0, "m^3/cycle")
        validation.positive("waviness", self.waviness)
        validation.positive("n0", self.n0, "cycle/m")
        _check_band(self.f_min, self.f_max)

    def _coefficient_exponent(self) -> tuple[float, float]:
        return self.gd0 * self.n0**self.waviness, self.waviness

    def iso_class(self) -> str:
        """ISO 8608 class whose band holds ``G(n0 = 0.1 cycle/m)``."""
        return iso_class_of(self.gd0 * (ISO_N0 / self.n0) ** (-self.waviness))


def iso_class_of(gd0: float) -> str:
    """ISO 8608 class (``"A"`` .. ``"H"``) of a PSD level ``Gd(0.1 cycle/m)`` [m^3/cycle].

    Bands are half-open ``[lower, upper)``; values below class A's lower limit
    (8e-6 m^3) are reported as ``"A"``.
    """
    if not np.isfinite(gd0) or gd0 <= 0:
        raise ValueError(f"Gd(n0) must be > 0 m^3/cycle, got {gd0}")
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

    The seed paper's two pavements are also accepted: ``"normal"`` = "ordinary" (ISO C) and
    ``"damaged"`` (ISO D). Why one class apart: the paper's Table 1 has ``DAF - 1`` about 1.8
    times larger on damaged than on normal pavement for the stiff Vehicle I at every node,
    close to the factor 2 in roughness amplitude between adjacent ISO classes.

    Parameters
    ----------
    condition : str
        "very good", "good", "ordinary", "damaged" or the paper's "normal".
    b : float
        Exponent (1.94).
    f_min, f_max : float
        Cut-offs [cycle/m].
    """
    validation.positive("exponent b", b)  # before a = Gd(n0) n0^b is formed from it
    key = str(condition).strip().lower().replace("_", " ")
    key = PAPER_PAVEMENTS.get(key, key)
    if key not in HONDA_CONDITIONS:
        choices = list(HONDA_CONDITIONS) + [k for k in PAPER_PAVEMENTS if k not in HONDA_CONDITIONS]
        raise ValueError(f"unknown pavement condition {condition!r}; choose one of {choices}")
    gd0 = ISO8608_CLASSES[HONDA_CONDITIONS[key]]
    return HondaPSD(a=gd0 * ISO_N0**b, b=b, f_min=f_min, f_max=f_max)


# --------------------------------------------------------------------------- profiles


@dataclass(frozen=True)
class Profiles:
    """A set of road profiles on a common grid.

    Users may build one themselves for a deterministic profile (a ramp, a bump, a measured
    profile); one profile has ``elevation.shape == (1, M)`` (a 1-D array is accepted and
    reshaped).

    Parameters
    ----------
    x : ndarray, shape (M,)
        Strictly increasing positions along the path [m]. The solver reads the profile at
        the distance travelled from the start of the path (see :mod:`bvi_nb.simulate`).
    elevation : ndarray, shape (n_samples, M)
        Surface elevation ``r`` [m], upward positive.
    slope : ndarray, shape (n_samples, M)
        ``dr/dx`` [-] at the same points.
    f_max : float, optional
        Highest spatial frequency present [cycle/m] (set by :func:`sample`); the solver uses
        it to check the time step. ``None`` means "unknown": the grid's Nyquist frequency
        ``1/(2 dx)`` is assumed.
    """

    x: np.ndarray
    elevation: np.ndarray
    slope: np.ndarray
    f_max: float | None = None

    def __post_init__(self) -> None:
        x = np.asarray(self.x, dtype=float)
        elevation = np.atleast_2d(np.asarray(self.elevation, dtype=float))
        slope = np.atleast_2d(np.asarray(self.slope, dtype=float))
        if x.ndim != 1 or x.size < 2:
            raise ValueError("profile x must be a 1-D array of at least 2 positions [m]")
        if not np.all(np.diff(x) > 0):
            raise ValueError("profile x must be strictly increasing")
        if elevation.ndim != 2 or elevation.shape[1] != x.size:
            raise ValueError(
                f"elevation must have shape (n_samples, {x.size}), got {elevation.shape}")
        if slope.shape != elevation.shape:
            raise ValueError(f"slope shape {slope.shape} != elevation shape {elevation.shape}")
        if not (np.all(np.isfinite(elevation)) and np.all(np.isfinite(slope))):
            raise ValueError("profile elevation and slope must be finite")
        if self.f_max is not None:
            validation.positive("f_max", self.f_max, "cycle/m")
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "elevation", elevation)
        object.__setattr__(self, "slope", slope)

    @classmethod
    def smooth(cls, length: float, dx: float = 1.0) -> Profiles:
        """A perfectly smooth surface (``r = 0``) of ``length`` [m]."""
        x = np.arange(0.0, length + dx, dx)
        zeros = np.zeros((1, x.size))
        return cls(x, zeros, zeros.copy())

    @property
    def n_samples(self) -> int:
        """Number of profiles."""
        return self.elevation.shape[0]

    @property
    def length(self) -> float:
        """Length covered, ``x[-1] - x[0]`` [m]."""
        return float(self.x[-1] - self.x[0])

    @property
    def highest_frequency(self) -> float:
        """``f_max`` if known, else the grid's Nyquist frequency [cycle/m]."""
        if self.f_max is not None:
            return float(self.f_max)
        return float(0.5 / np.min(np.diff(self.x)))

    def __len__(self) -> int:
        return self.n_samples

    def __getitem__(self, index: int | slice | np.ndarray) -> Profiles:
        """A subset of the samples (always 2-D), e.g. ``profiles[3]`` or ``profiles[:10]``."""
        if isinstance(index, int | np.integer):
            index = slice(int(index), int(index) + 1) if index >= 0 else slice(
                self.n_samples + int(index), self.n_samples + int(index) + 1)
        return Profiles(self.x, self.elevation[index], self.slope[index], self.f_max)

    @cached_property
    def _spline(self) -> CubicHermiteSpline:
        return CubicHermiteSpline(self.x, self.elevation, self.slope, axis=1)

    def _check_inside(self, x: np.ndarray) -> None:
        if not np.all(np.isfinite(x)):
            raise ValueError("profile positions x must be finite [m] (got NaN or inf)")
        tol = 1e-9 * max(1.0, abs(self.x[-1]))
        if x.size and (np.min(x) < self.x[0] - tol or np.max(x) > self.x[-1] + tol):
            raise ValueError(
                f"positions {np.min(x):.3f}..{np.max(x):.3f} m fall outside the profile "
                f"{self.x[0]:.3f}..{self.x[-1]:.3f} m: the profile is shorter than the path")

    def at(self, x: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Elevation [m] and slope [-] at arbitrary positions ``x`` [m].

        Piecewise-cubic Hermite interpolation of the stored elevation and slope, so the
        returned slope is exactly the derivative of the returned elevation and both match
        the stored values at grid points.

        Returns
        -------
        elevation, slope : ndarray, shape ``(n_samples, *x.shape)``
        """
        x = np.asarray(x, dtype=float)
        self._check_inside(x)
        x = np.clip(x, self.x[0], self.x[-1])
        spline = self._spline
        return spline(x), spline(x, 1)

    def curvature(self, x: np.ndarray | float) -> np.ndarray:
        """``d2r/dx2`` [1/m] of the same interpolant at positions ``x`` [m]."""
        x = np.asarray(x, dtype=float)
        self._check_inside(x)
        return self._spline(np.clip(x, self.x[0], self.x[-1]), 2)


# --------------------------------------------------------------------------- sampling


def _phases(seed: int | np.random.SeedSequence, start: int, n_samples: int,
            n_terms: int) -> np.ndarray:
    """Random phases [rad], shape (n_samples, n_terms): one SeedSequence child per sample."""
    if isinstance(seed, np.random.SeedSequence):
        entropy, key = seed.entropy, tuple(seed.spawn_key)
    else:
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
            raise ValueError(f"seed must be a non-negative int or a SeedSequence, got {seed!r}")
        entropy, key = int(seed), ()
    phases = np.empty((n_samples, n_terms))
    for i in range(n_samples):
        child = np.random.SeedSequence(entropy, spawn_key=key + (start + i,))
        phases[i] = np.random.default_rng(child).uniform(0.0, 2.0 * np.pi, n_terms)
    return phases


def default_n_terms(psd: _PowerLawPSD, length: float, dx: float) -> int:
    """Default number of series terms ``N`` (a power of two).

    The smallest ``N = 2^p`` whose period ``2 N dx`` is at least the requested ``length``
    and at least ``64 / f_min``, i.e. ``df <= f_min / 64``; the latter keeps the discretised
    variance ``sum G(f_n) df`` within about 1 % of ``integral G df`` for Honda/ISO spectra
    with their steep low-frequency end.
    """
    period = max(float(length), 64.0 / psd.f_min)
    return int(2 ** np.ceil(np.log2(max(period / (2.0 * dx), 1.0))))


def frequencies(n_terms: int, dx: float) -> np.ndarray:
    """Series frequencies ``f_n = n / (2 N dx)`` [cycle/m], n = 0 .. N-1."""
    return np.arange(n_terms) / (2.0 * n_terms * dx)


def amplitudes(psd: _PowerLawPSD, n_terms: int, dx: float) -> np.ndarray:
    """Series amplitudes ``A_n = sqrt(2 G(f_n) df)`` [m] (eq. 3), with ``A_0 = 0``."""
    f = frequencies(n_terms, dx)
    df = 1.0 / (2.0 * n_terms * dx)
    amp = np.sqrt(2.0 * psd(f) * df)
    amp[0] = 0.0
    return amp


def sample(
    psd: _PowerLawPSD,
    *,
    length: float,
    dx: float,
    n_samples: int,
    seed: int | np.random.SeedSequence,
    n_terms: int | None = None,
    method: str = "fft",
    start: int = 0,
) -> Profiles:
    """Random road profiles by Shinozuka's spectral representation (paper eq. 3).

    Parameters
    ----------
    psd : HondaPSD or ISO8608PSD
        One-sided PSD ``G(f)`` [m^3/cycle] (any callable with ``f_min``/``f_max`` works).
    length : float
        Profile length [m]; points ``x = 0, dx, ..., >= length``.
    dx : float
        Grid spacing [m]; must satisfy ``dx <= 1/(2 f_max)`` (no aliasing, ``M >= 2N``).
    n_samples : int
        Number of profiles.
    seed : int or numpy.random.SeedSequence
        Root seed; sample ``k`` uses child ``k`` (see the module docstring).
    n_terms : int, optional
        Number of series terms ``N``; the frequency step is ``df = 1/(2 N dx)`` and the
        period ``2 N dx`` [m]. Default: :func:`default_n_terms`.
    method : {"fft", "sum"}
        FFT evaluation or the direct cosine sum of eq. (3); same numbers.
    start : int
        Index of the first sample (to regenerate a chunk ``start .. start+n_samples-1``).

    Returns
    -------
    Profiles
        ``x`` (M,), ``elevation`` and ``slope`` (n_samples, M), ``f_max`` = the PSD's upper
        cut-off.
    """
    _check_psd(psd)
    length = validation.positive("length", length, "m")
    dx = validation.positive("dx", dx, "m")
    n_samples = validation.count("n_samples", n_samples)
    start = validation.count("start", start, minimum=0)
    if method not in ("fft", "sum"):
        raise ValueError(f"method must be 'fft' or 'sum', got {method!r}")
    n_terms = default_n_terms(psd, length, dx) if n_terms is None else n_terms
    n_terms = validation.count("n_terms", n_terms, minimum=2)

    df = 1.0 / (2.0 * n_terms * dx)
    points_per_period = 2 * n_terms  # M = 1 / (df dx)
    terms_to_cutoff = int(np.ceil(psd.f_max / df * (1 - 1e-12)))  # dx = 1/(2 f_max) is fine
    if points_per_period < 2 * terms_to_cutoff:
        raise ValueError(
            f"aliasing: M = {points_per_period} grid points per period < 2N = "
            f"{2 * terms_to_cutoff} for the {terms_to_cutoff} terms up to the cut-off "
            f"f_max = {psd.f_max:g} cycle/m; use dx <= 1/(2 f_max) = {0.5 / psd.f_max:.4g} m "
            f"(got dx = {dx:g} m)")
    period = 2.0 * n_terms * dx
    n_points = int(np.floor(length / dx + 1e-9)) + 1
    if (n_points - 1) * dx < length - 1e-9 * length:
        n_points += 1
    if n_points > points_per_period:
        raise ValueError(
            f"the series period 2 N dx = {period:.4g} m (N = {n_terms}) is shorter than the "
            f"requested length {length:g} m: the profile would repeat; increase n_terms to "
            f">= {int(np.ceil(length / (2 * dx)))}")

    validation.check_memory(
        f"{n_samples} profiles of {n_points} points with {n_terms} series terms",
        profile_bytes(n_samples, n_points, n_terms, method),
        hint="sample fewer profiles at a time (Monte Carlo runs do this with chunk_size)")
    x = np.arange(n_points) * dx
    amp = amplitudes(psd, n_terms, dx)
    phases = _phases(seed, start, n_samples, n_terms)
    if method == "sum":
        elevation, slope = _series_sum(amp, phases, frequencies(n_terms, dx), x)
    else:
        elevation, slope = _series_fft(amp, phases, frequencies(n_terms, dx), n_points)
    return Profiles(x, elevation, slope, f_max=float(psd.f_max))


def _check_psd(psd: object) -> None:
    if not (callable(psd) and hasattr(psd, "f_min") and hasattr(psd, "f_max")):
        raise ValueError(
            f"psd must be a roughness PSD (HondaPSD, ISO8608PSD or a callable G(f) with "
            f"f_min and f_max attributes), got {psd!r} ({type(psd).__name__})")
    validation.positive("psd.f_max", psd.f_max, "cycle/m")


def profile_bytes(n_samples: int, n_points: int, n_terms: int, method: str = "fft") -> int:
    """Bytes :func:`sample` allocates: phases, elevation and slope, and the series work
    arrays (the FFT's blocks of 64 samples, or the sum's ``(N, M)`` cosine tables)."""
    arrays = 8 * n_samples * (n_terms + 2 * n_points)
    if method == "fft":
        work = 3 * 16 * min(n_samples, 64) * (n_terms + 1) + 2 * 8 * min(n_samples, 64) * n_terms
    else:
        work = 3 * 8 * n_terms * n_points + 4 * 8 * n_samples * n_terms
    return int(arrays + work)


def _series_sum(amp: np.ndarray, phases: np.ndarray, f: np.ndarray, x: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
    """Direct cosine sum of eq. (3) and its derivative, vectorised over samples."""
    keep = amp > 0
    amp, f, phases = amp[keep], f[keep], phases[:, keep]
    arg = 2.0 * np.pi * np.outer(f, x)  # (N, M)
    cos_arg, sin_arg = np.cos(arg), np.sin(arg)
    a_cos, a_sin = amp * np.cos(phases), amp * np.sin(phases)  # (S, N)
    # cos(u + phi) = cos u cos phi - sin u sin phi
    elevation = a_cos @ cos_arg - a_sin @ sin_arg
    k = 2.0 * np.pi * f
    slope = -(a_cos * k) @ sin_arg - (a_sin * k) @ cos_arg
    return elevation, slope


def _series_fft(amp: np.ndarray, phases: np.ndarray, f: np.ndarray, n_points: int,
                block: int = 64) -> tuple[np.ndarray, np.ndarray]:
    """The same series by one real inverse FFT of length 2N per sample and per quantity.

    With ``f_n = n/(2 N dx)`` and ``x_m = m dx``: ``r_m = Re sum_n c_n exp(2 pi i n m/(2N))``
    with ``c_n = A_n exp(i phi_n)``; ``irfft`` of length ``P = 2N`` returns
    ``(2/P) Re sum_{n=1}^{N-1} c_n exp(...)`` when ``c_0 = c_N = 0``.
    """
    n_terms = amp.size
    n_fft = 2 * n_terms
    scale = n_fft / 2.0
    keep = np.flatnonzero(amp > 0)  # only terms inside the PSD band carry energy
    amp_keep, k = amp[keep], 2.0 * np.pi * f[keep]
    n_samples = phases.shape[0]
    elevation = np.empty((n_samples, n_points))
    slope = np.empty((n_samples, n_points))
    for s0 in range(0, n_samples, block):
        c = amp_keep * np.exp(1j * phases[s0:s0 + block, keep])
        coeffs = np.zeros((c.shape[0], n_terms + 1), dtype=complex)
        coeffs[:, keep] = c
        elevation[s0:s0 + block] = scale * scipy.fft.irfft(coeffs, n=n_fft)[:, :n_points]
        coeffs[:, keep] = 1j * k * c
        slope[s0:s0 + block] = scale * scipy.fft.irfft(coeffs, n=n_fft)[:, :n_points]
    return elevation, slope


# --------------------------------------------------------------------------- two tracks

#: Coherence models of :func:`sample_tracks`.
COHERENCE_MODELS = ("identical", "independent", "isotropic")


def _waviness(psd) -> float:
    for name in ("waviness", "b"):
        if hasattr(psd, name):
            return float(getattr(psd, name))
    raise ValueError("the isotropic coherence needs a power-law PSD (HondaPSD or ISO8608PSD)")


def isotropic_coherence(f: np.ndarray | float, track: float, waviness: float = 2.0
                        ) -> np.ndarray:
    """Coherency of two parallel tracks of a homogeneous isotropic surface [-].

    For a surface whose profile along any line has the power-law PSD ``G(f) ~ f^-w``, the
    2-D spectrum is ``S(k) ~ k^-(w+1)`` and the cross-spectrum of two tracks ``B`` apart
    divided by ``G(f)`` is (Dodds & Robson 1973, J. Sound Vib. 31(2) 175-183, isotropic
    model; the integral is DLMF 10.32.11)

        rho(f) = 2 (pi f B)^nu K_nu(2 pi f B) / Gamma(nu),    nu = w / 2,

    which is ``2 pi f B K_1(2 pi f B)`` for ``w = 2``. Real (no phase) and between 0 and 1:
    1 at long wavelengths, falling to ~0.1 at ``f B ~ 0.5``. The squared coherence is
    ``rho^2``. The band limits of the PSD are ignored (the power law is taken unbounded).

    Parameters
    ----------
    f : array_like
        Spatial frequency [cycle/m], >= 0.
    track : float
        Distance between the tracks ``B`` [m], > 0.
    waviness : float
        Exponent ``w`` of the PSD, > 0.
    """
    from scipy.special import gamma, kv

    if not np.isfinite(track) or track <= 0:
        raise ValueError(f"track must be > 0 m, got {track}")
    if not np.isfinite(waviness) or waviness <= 0:
        raise ValueError(f"waviness must be > 0, got {waviness}")
    f = np.asarray(f, dtype=float)
    nu = 0.5 * waviness
    arg = 2 * np.pi * f * track
    out = np.ones_like(arg)
    pos = arg > 0
    out[pos] = 2 * (0.5 * arg[pos]) ** nu * kv(nu, arg[pos]) / gamma(nu)
    return out


@dataclass(frozen=True)
class TrackProfiles:
    """Left and right wheel-track profiles on a common grid (same samples in each).

    Parameters
    ----------
    left, right : Profiles
        The ``+y`` (left, in the direction of travel) and ``-y`` tracks.
    track : float
        Distance between the tracks the coherence was made for [m].
    coherence : str
        How they were made (``"identical"``, ``"independent"``, ``"isotropic"`` or
        ``"custom"``).
    """

    left: Profiles
    right: Profiles
    track: float
    coherence: str = "custom"

    def __post_init__(self) -> None:
        if not isinstance(self.left, Profiles) or not isinstance(self.right, Profiles):
            raise ValueError("left and right must be Profiles")
        if self.left.x.shape != self.right.x.shape or not np.array_equal(self.left.x,
                                                                         self.right.x):
            raise ValueError("left and right profiles must share the grid x")
        if self.left.n_samples != self.right.n_samples:
            raise ValueError("left and right profiles must have the same number of samples")
        if not np.isfinite(self.track) or self.track <= 0:
            raise ValueError(f"track must be > 0 m, got {self.track}")

    @property
    def n_samples(self) -> int:
        """Number of samples (per track)."""
        return self.left.n_samples

    @property
    def x(self) -> np.ndarray:
        """Grid [m]."""
        return self.left.x

    @property
    def length(self) -> float:
        """Length covered [m]."""
        return self.left.length

    @property
    def highest_frequency(self) -> float:
        """Highest spatial frequency of either track [cycle/m]."""
        return max(self.left.highest_frequency, self.right.highest_frequency)

    def __len__(self) -> int:
        return self.n_samples

    def __getitem__(self, index) -> TrackProfiles:
        """The same subset of samples of both tracks."""
        return TrackProfiles(self.left[index], self.right[index], self.track, self.coherence)


def sample_tracks(
    psd: _PowerLawPSD,
    *,
    track: float,
    coherence: str | Callable[[np.ndarray], np.ndarray] = "isotropic",
    length: float,
    dx: float,
    n_samples: int,
    seed: int | np.random.SeedSequence,
    n_terms: int | None = None,
    method: str = "fft",
    start: int = 0,
) -> TrackProfiles:
    """Left and right wheel-track profiles with the PSD ``psd`` each and a given coherency.

    The left track is exactly :func:`sample` with the same arguments. The right track is
    ``sum_n A_n [rho_n cos(2 pi f_n x + phi_n) + sqrt(1 - rho_n^2) cos(2 pi f_n x + psi_n)]``
    with the left track's phases ``phi_n`` and independent phases ``psi_n``, so both have
    the PSD ``G`` and their cross-spectrum is ``rho(f) G(f)`` (the common-part plus
    independent-part construction of e.g. Liu et al. 2015, Mech. Syst. Signal Process.
    60-61). The phases ``psi`` of sample ``k`` come from
    ``SeedSequence(seed, spawn_key=(k, 1))``, never used by :func:`sample`.

    Parameters
    ----------
    psd, length, dx, n_samples, seed, n_terms, method, start
        As for :func:`sample`.
    track : float
        Distance between the wheel tracks [m], > 0 (e.g. 1.83 m, the AASHTO gauge).
    coherence : {"isotropic", "identical", "independent"} or callable
        ``"isotropic"``: :func:`isotropic_coherence` with the PSD's exponent (Dodds &
        Robson); ``"identical"``: ``rho = 1`` (both tracks the same); ``"independent"``:
        ``rho = 0``; a callable ``rho(f)`` [cycle/m -> -] with values in [0, 1].

    Returns
    -------
    TrackProfiles
    """
    if not np.isfinite(track) or track <= 0:
        raise ValueError(f"track must be > 0 m, got {track}")
    if isinstance(coherence, str):
        if coherence not in COHERENCE_MODELS:
            raise ValueError(f"coherence must be one of {COHERENCE_MODELS} or a callable, "
                             f"got {coherence!r}")
        name = coherence
    elif callable(coherence):
        name = "custom"
    else:
        raise ValueError(f"coherence must be one of {COHERENCE_MODELS} or a callable, "
                         f"got {coherence!r}")
    left = sample(psd, length=length, dx=dx, n_samples=n_samples, seed=seed,
                  n_terms=n_terms, method=method, start=start)
    if name == "identical":
        return TrackProfiles(left, left, float(track), name)
    n_terms = default_n_terms(psd, length, dx) if n_terms is None else int(n_terms)
    f = frequencies(n_terms, dx)
    if name == "independent":
        rho = np.zeros_like(f)
    elif name == "isotropic":
        rho = isotropic_coherence(f, track, _waviness(psd))
    else:
        rho = np.asarray(coherence(f), dtype=float) * np.ones_like(f)
        if not np.all(np.isfinite(rho)) or np.any(rho < 0) or np.any(rho > 1):
            raise ValueError("coherence(f) must return values in [0, 1]")
    amp = amplitudes(psd, n_terms, dx)
    phi = _phases(seed, start, int(n_samples), n_terms)
    psi = _phases_extra(seed, start, int(n_samples), n_terms)
    x = left.x
    series = _series_sum if method == "sum" else None
    parts = []
    for a, ph in ((amp * rho, phi), (amp * np.sqrt(1.0 - rho**2), psi)):
        if not np.any(a > 0):
            parts.append((np.zeros_like(left.elevation), np.zeros_like(left.slope)))
        elif series is not None:
            parts.append(series(a, ph, f, x))
        else:
            parts.append(_series_fft(a, ph, f, x.size))
    right = Profiles(x, parts[0][0] + parts[1][0], parts[0][1] + parts[1][1],
                     f_max=left.f_max)
    return TrackProfiles(left, right, float(track), name)


def _phases_extra(seed, start: int, n_samples: int, n_terms: int) -> np.ndarray:
    """The right track's independent phases: child ``(k, 1)`` of the root seed per sample."""
    if isinstance(seed, np.random.SeedSequence):
        entropy, key = seed.entropy, tuple(seed.spawn_key)
    else:
        entropy, key = int(seed), ()
    phases = np.empty((n_samples, n_terms))
    for i in range(n_samples):
        child = np.random.SeedSequence(entropy, spawn_key=key + (start + i, 1))
        phases[i] = np.random.default_rng(child).uniform(0.0, 2.0 * np.pi, n_terms)
    return phases


def welch_psd(profiles: Profiles, segment_length: float) -> tuple[np.ndarray, np.ndarray]:
    """Welch estimate of the one-sided PSD of a set of profiles, averaged over samples.

    :func:`scipy.signal.welch` with Hann segments of ``segment_length`` [m] (half
    overlap), sampling rate ``1 / dx``, density scaling: the same convention as the
    package's ``G(f)``, so the estimate is directly comparable with ``psd(f)``.

    Parameters
    ----------
    profiles : Profiles
        Profiles on a uniform grid ``x`` [m], elevation [m], shape (n_samples, M).
    segment_length : float
        Welch segment length [m] (at most the profile length); the frequency resolution
        is ``1 / segment_length`` [cycle/m].

    Returns
    -------
    f : ndarray
        Spatial frequencies [cycle/m], from 0 to the Nyquist frequency ``1 / (2 dx)``.
    G : ndarray
        Sample-averaged one-sided PSD estimate [m^3/cycle].
    """
    from scipy import signal

    x = np.asarray(profiles.x, dtype=float)
    dx = float(x[1] - x[0])
    nperseg = int(round(validation.positive("segment_length", segment_length) / dx))
    if not 2 <= nperseg <= x.size:
        raise ValueError(f"segment_length must be between 2 dx = {2 * dx:g} m and the "
                         f"profile length {x[-1] - x[0] + dx:g} m, got {segment_length!r}")
    f, g = signal.welch(np.atleast_2d(profiles.elevation), fs=1.0 / dx, nperseg=nperseg,
                        axis=-1)
    return f, g.mean(axis=0)
