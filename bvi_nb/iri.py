"""International Roughness Index (IRI) by ASTM E1926 (Sayers 1995, TRR 1501).

The IRI of a longitudinal profile is the output of the *golden quarter car* driven over it
at 80 km/h: the suspension stroke rate divided by the speed (in slope units, m/m), rectified
and averaged over the length, and reported in m/km (= mm/m).

The golden car
--------------
Parameters normalised by the sprung mass (Sayers, Gillespie & Queiroz 1986, World Bank
Technical Paper 45/46; Sayers 1995): tyre rate ``K1 = 653`` 1/s^2, suspension rate
``K2 = 63.3`` 1/s^2, damping ``C = 6`` 1/s, unsprung-to-sprung mass ratio ``mu = 0.15``, at
``v = 80 km/h``. With ``z = [z_s, z_s', z_u, z_u']`` and the road elevation ``y``,

    z' = A z + B y,
    A = [[0, 1, 0, 0], [-K2, -C, K2, C], [0, 0, 0, 1], [K2/mu, C/mu, -(K1+K2)/mu, -C/mu]],
    B = [0, 0, 0, K1/mu].

Differentiating once and dividing by ``v`` gives the same equations for the states in
slope units driven by the profile slope; the output is ``Z1 - Z3 = (z_s' - z_u')/v``.

The algorithm (ASTM E1926, Sayers 1995)
---------------------------------------
1. *Moving average.* With the spacing ``dx``, ``k = max(1, nint(0.25 m / dx))``; the
   smoothed slope is ``s_i = (y[i+k] - y[i]) / (k dx)``, the slope averaged over a base
   length ``k dx`` (the 250 mm moving average of the profile, differentiated). ``nint``
   rounds halves up, as Fortran's ``NINT``.
2. *Initialisation.* ``Z = [s0, 0, s0, 0]`` with ``s0`` the slope over the first 11 m,
   ``(y[i11] - y[0]) / (i11 dx)``, ``i11 = nint(11 m / dx)``: the car starts in equilibrium
   on that grade (``[s0, 0, s0, 0]`` is the steady state for a constant slope ``s0``).
3. *Recursion* at the profile's spacing: ``Z <- ST Z + PR s_i`` with the state transition
   ``ST = expm(A dx / v)`` (:func:`scipy.linalg.expm`) and ``PR = A^-1 (ST - I) B``, the exact
   response when the slope is constant over each interval (the profile linear between
   points). :func:`state_transition` returns them; at ``dx = 0.25`` and 0.05 m they match
   the values listed in World Bank Technical Paper 46 (p. 36), as reproduced by open
   implementations of the algorithm, to their 7 printed digits (tested; the printed
   ``PR[0]`` carries the single precision of the original program, 2e-5 at 0.25 m).
4. *Rectified slope.* ``IRI = 1000 * mean_i |Z1 - Z3|`` [m/km] over the ``M - k`` steps.

The steady-state gain of the whole chain at spatial frequency ``f`` [cycle/m] is
``|H(f)| * sinc(pi f k dx) * sinc(pi f dx)`` (:func:`slope_gain`): the golden car's
slope-rate transfer function (:func:`golden_car_transfer`), the moving average, and the
interval-constant slope of step 3. As ``dx -> 0`` the last factor tends to 1 and the moving
average to the continuous 250 mm one: that is the limit :meth:`ISO8608PSD.expected_iri
<bvi_nb.roughness.ISO8608PSD.expected_iri>` evaluates unless given ``dx``.

This module imports nothing from :mod:`bvi_nb.roughness` (which imports it): a profile is
anything with ``x`` [m] and ``elevation`` [m] of shape ``(n_samples, M)``.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from . import validation

__all__ = ["BASE_LENGTH", "GOLDEN_CAR", "INITIAL_LENGTH", "SPEED", "golden_car_matrices",
           "golden_car_transfer", "iri", "iri_from_elevation", "moving_average_points",
           "slope_gain", "state_transition"]

#: Golden quarter car of ASTM E1926, normalised by the sprung mass: ``K1`` tyre and ``K2``
#: suspension rates [1/s^2], ``C`` damping [1/s], ``mu`` unsprung/sprung mass ratio [-].
GOLDEN_CAR: dict[str, float] = {"K1": 653.0, "K2": 63.3, "C": 6.0, "mu": 0.15}

#: Simulated speed [m/s]: 80 km/h.
SPEED = 80.0 / 3.6

#: Base length of the moving average [m] (250 mm).
BASE_LENGTH = 0.25

#: Length over which the initial slope is taken [m] (11 m, 0.5 s at 80 km/h).
INITIAL_LENGTH = 11.0


def golden_car_matrices() -> tuple[np.ndarray, np.ndarray]:
    """State matrix ``A`` [1/s, 1/s^2] (4, 4) and input vector ``B`` [1/s^2] (4,) of the
    golden car in time, states ``[z_s, z_s', z_u, z_u']`` (module docstring)."""
    k1, k2, c, mu = (GOLDEN_CAR[k] for k in ("K1", "K2", "C", "mu"))
    a = np.array([[0.0, 1.0, 0.0, 0.0],
                  [-k2, -c, k2, c],
                  [0.0, 0.0, 0.0, 1.0],
                  [k2 / mu, c / mu, -(k1 + k2) / mu, -c / mu]])
    b = np.array([0.0, 0.0, 0.0, k1 / mu])
    return a, b


def state_transition(dx: float) -> tuple[np.ndarray, np.ndarray]:
    """The recursion's matrices at spacing ``dx`` [m]: ``ST = expm(A dx/v)`` (4, 4) and
    ``PR = A^-1 (ST - I) B`` (4,) [-] (Sayers 1995; ASTM E1926)."""
    dx = validation.positive("dx", dx, "m")
    a, b = golden_car_matrices()
    st = scipy.linalg.expm(a * (dx / SPEED))
    pr = np.linalg.solve(a, (st - np.eye(4)) @ b)
    return st, pr


def golden_car_transfer(f: np.ndarray | float) -> np.ndarray:
    """Complex gain from profile slope to ``(z_s' - z_u')/v`` of the golden car [-].

    ``H(f) = [1, 0, -1, 0] (i w I - A)^-1 B`` with ``w = 2 pi f v`` [rad/s], ``v = 80
    km/h``: the relative displacement of sprung and unsprung mass per unit road elevation,
    which is also the slope-rate output per unit input slope. ``H(0) = 0``.

    Parameters
    ----------
    f : array_like
        Spatial frequency [cycle/m], >= 0.
    """
    f = np.asarray(f, dtype=float)
    if not np.all(np.isfinite(f)) or np.any(f < 0):
        raise ValueError("golden_car_transfer: f must be finite and >= 0 cycle/m")
    a, b = golden_car_matrices()
    omega = 2.0 * np.pi * f.ravel() * SPEED
    lhs = 1j * omega[:, None, None] * np.eye(4) - a  # (n, 4, 4)
    z = np.linalg.solve(lhs, np.broadcast_to(b, (omega.size, 4))[..., None])[..., 0]
    return (z[:, 0] - z[:, 2]).reshape(f.shape)


def _nint(value: float) -> int:
    """Round half up (Fortran ``NINT`` for positive values)."""
    return int(np.floor(value + 0.5))


def moving_average_points(dx: float) -> int:
    """``k = max(1, nint(0.25 m / dx))``: the moving average spans ``k`` intervals."""
    dx = validation.positive("dx", dx, "m")
    return max(1, _nint(BASE_LENGTH / dx))


def slope_gain(f: np.ndarray | float, *, dx: float | None = None) -> np.ndarray:
    """Steady-state amplitude gain from profile slope to the rectified variable [-].

    ``|H(f)| * sinc(pi f B)`` with ``B = 0.25`` m (the continuous definition), or with
    ``dx`` [m] the algorithm at that spacing: ``|H(f)| * sinc(pi f k dx) * sinc(pi f dx)``
    (the moving average over ``k`` intervals and the interval-constant slope). ``sinc(u) =
    sin(u)/u``. A sinusoidal profile of amplitude ``a`` and frequency ``f`` has the
    steady-state IRI ``1000 (2/pi) 2 pi f a slope_gain(f)`` [m/km].

    Parameters
    ----------
    f : array_like
        Spatial frequency [cycle/m], >= 0.
    dx : float, optional
        Profile spacing [m].
    """
    f = np.asarray(f, dtype=float)
    gain = np.abs(golden_car_transfer(f))
    if dx is None:
        return gain * np.sinc(f * BASE_LENGTH)
    k = moving_average_points(dx)
    return gain * np.abs(np.sinc(f * k * dx) * np.sinc(f * dx))


def _spacing(x: np.ndarray, name: str) -> float:
    """The uniform spacing of ``x`` [m]; ``ValueError`` if it is not uniform."""
    steps = np.diff(x)
    dx = float((x[-1] - x[0]) / (x.size - 1))
    if not np.all(steps > 0):
        raise ValueError(f"{name} must be strictly increasing [m]")
    if np.max(np.abs(steps - dx)) > 1e-6 * dx:
        raise ValueError(
            f"{name} must be uniformly spaced for the IRI (ASTM E1926 works at one spacing); "
            f"its steps range {steps.min():.6g}..{steps.max():.6g} m: resample it first")
    return dx


def _rectified_slope(elevation: np.ndarray, dx: float) -> np.ndarray:
    """``|Z1 - Z3|`` [-] of every step, shape (n_samples, M - k), vectorised over samples.

    Each state is updated elementwise in a fixed order, so a sample's numbers do not depend
    on how many samples share the call.
    """
    n_samples, n_points = elevation.shape
    k = moving_average_points(dx)
    i11 = max(1, _nint(INITIAL_LENGTH / dx))
    slope = (elevation[:, k:] - elevation[:, :-k]) / (k * dx)  # (S, M - k)
    s0 = (elevation[:, i11] - elevation[:, 0]) / (i11 * dx)
    st, pr = state_transition(dx)
    z = [s0.copy(), np.zeros(n_samples), s0.copy(), np.zeros(n_samples)]
    out = np.empty_like(slope)
    for i in range(slope.shape[1]):
        s = slope[:, i]
        z = [st[r, 0] * z[0] + st[r, 1] * z[1] + st[r, 2] * z[2] + st[r, 3] * z[3] + pr[r] * s
             for r in range(4)]
        out[:, i] = np.abs(z[0] - z[2])
    return out


def _segment_means(rectified: np.ndarray, dx: float, n_points: int, segment: float
                   ) -> np.ndarray:
    """Means of the rectified slope over consecutive segments of ``segment`` [m]."""
    per = _nint(segment / dx)
    if abs(per * dx - segment) > 1e-6 * segment:
        raise ValueError(f"segment must be a whole number of spacings dx = {dx:g} m, got "
                         f"{segment!r} m")
    n_segments = (n_points - 1) // per
    if n_segments < 1:
        raise ValueError(f"segment = {segment:g} m is longer than the profile "
                         f"({(n_points - 1) * dx:g} m)")
    means = np.empty((rectified.shape[0], n_segments))
    for j in range(n_segments):
        block = rectified[:, j * per:(j + 1) * per]
        means[:, j] = block.mean(axis=1)
    return means


def _iri_array(x: np.ndarray, elevation: np.ndarray, segment: float | None, name: str
               ) -> np.ndarray:
    dx = _spacing(x, f"{name} x")
    length = float(x[-1] - x[0])
    need = INITIAL_LENGTH + BASE_LENGTH
    if length < need:
        raise ValueError(f"{name} is {length:g} m long; the IRI needs at least {need:g} m "
                         f"(11 m to start the car, plus the 250 mm moving average)")
    if segment is not None:
        segment = validation.positive("segment", segment, "m")
    validation.check_memory(f"IRI of {elevation.shape[0]} profiles of {x.size} points",
                            3 * 8 * elevation.size)
    rectified = _rectified_slope(elevation, dx)
    if segment is None:
        return 1000.0 * rectified.mean(axis=1)
    return 1000.0 * _segment_means(rectified, dx, x.size, segment)


def iri(profile, *, segment: float | None = None) -> np.ndarray:
    """IRI [m/km] of every sample of a profile set (ASTM E1926; module docstring).

    The golden car runs once over the whole profile (started on the grade of its first
    11 m); with ``segment`` the rectified slope is averaged over consecutive segments of
    that length from ``x[0]``: a step belongs to the segment holding its start, and the last
    segment may be short by the ``k - 1`` steps the moving average needs at the end.
    A trailing part shorter than ``segment`` is left out.

    Parameters
    ----------
    profile : Profiles
        Uniformly spaced profiles (``x`` [m], ``elevation`` [m] of shape (n_samples, M)),
        sampled, measured or with defects; at least 11.25 m long. For two wheel tracks
        (``TrackProfiles``) call it on ``.left`` and ``.right``.
    segment : float, optional
        Segment length [m] (e.g. 100), a whole number of spacings.

    Returns
    -------
    ndarray
        Shape (n_samples,), or (n_samples, n_segments) with ``segment`` [m/km].
    """
    if hasattr(profile, "left") and hasattr(profile, "right"):
        raise ValueError("iri takes one wheel track's Profiles; for TrackProfiles call "
                         "iri(profile.left) and iri(profile.right) (their mean is the MRI)")
    if not (hasattr(profile, "x") and hasattr(profile, "elevation")):
        raise ValueError(f"profile must be a Profiles (x, elevation), got "
                         f"{type(profile).__name__}")
    x = np.asarray(profile.x, dtype=float)
    elevation = np.atleast_2d(np.asarray(profile.elevation, dtype=float))
    return _iri_array(x, elevation, segment, "profile")


def iri_from_elevation(x: np.ndarray, elevation: np.ndarray, *,
                       segment: float | None = None) -> float | np.ndarray:
    """IRI [m/km] of one profile given as plain arrays (as :func:`iri`).

    Parameters
    ----------
    x : array_like, shape (M,)
        Uniformly spaced positions [m].
    elevation : array_like, shape (M,)
        Elevation [m].
    segment : float, optional
        Segment length [m].

    Returns
    -------
    float, or ndarray (n_segments,) with ``segment``
    """
    x = validation.array("x", x, unit="m")
    elevation = validation.array("elevation", elevation, unit="m")
    if x.ndim != 1 or x.size < 2:
        raise ValueError(f"x must be a 1-D array of positions [m], got shape {x.shape}")
    if elevation.shape != x.shape:
        raise ValueError(f"elevation must have the shape of x {x.shape}, got "
                         f"{elevation.shape}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(elevation))):
        raise ValueError("x and elevation must be finite")
    out = _iri_array(x, elevation[None, :], segment, "elevation")[0]
    return float(out) if segment is None else out
