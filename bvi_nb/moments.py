r"""Exact response statistics of a crossing from the roughness PSD (no sampling).

With linear tyre contact (``contact="linear"``, the paper's model) the coupled
bridge-vehicle equations are linear in the roughness ``r``, though time-varying (the
contact points move). Every response ``y(t)`` -- deck displacement at an output, tyre force
-- is therefore the smooth-deck response plus a linear functional of the profile:

.. math::

    y(t) = y_0(t) + \int h(t, s)\, r(s)\, ds .

For a harmonic profile ``r(x) = cos(2 pi f x)`` or ``sin(2 pi f x)`` the deviation from
the smooth response is ``h_c(f, t)`` or ``h_s(f, t)``; write ``H(f, t) = h_c + i h_s``.
The spectral representation of the random profile (paper eq. 3, one-sided PSD ``G(f)``
[m^3/cycle]) ``r = sum_k A_k cos(2 pi f_k x + phi_k)`` with ``A_k = sqrt(2 G(f_k) df)``
and independent uniform phases gives ``y - y_0 = sum_k A_k (cos phi_k h_c - sin phi_k
h_s)``, hence ``E[y] = y_0`` exactly and

.. math::

    \operatorname{Var} y(t) = \sum_k \tfrac12 A_k^2 |H(f_k, t)|^2
      \;\to\; \int_{f_{min}}^{f_{max}} G(f)\, |H(f, t)|^2\, df

as ``df -> 0``. This is the time-domain form of the pseudo-excitation method for
non-stationary responses of linear time-varying systems (Lin, Zhang & Zhao, "Pseudo
excitation algorithm for nonstationary random seismic responses", Eng. Struct. 16 (1994)
270-276; applied to vehicle-bridge systems by Lu, Kennedy & Lin and by Zhang, Zhang &
Lin, e.g. "Non-stationary random vibration analysis for train-bridge systems subjected to
horizontal earthquakes", Eng. Struct. 32 (2010) 3571-3582): the "pseudo excitation"
``sqrt(G) e^{i 2 pi f x}`` is marched through the *same* solver as a Monte Carlo sample.

Two wheel tracks
----------------
With left and right tracks of equal PSD and real coherency ``rho(f)`` (the construction of
:func:`bvi_nb.roughness.sample_tracks`), the left-only and right-only harmonic responses
``H_L`` and ``H_R`` combine as

.. math::

    \operatorname{Var} y = \int G(f) \big(|H_L|^2 + |H_R|^2
                            + 2 \rho(f) \operatorname{Re}(H_L \overline{H_R})\big)\, df .

Quadrature and convergence rule
-------------------------------
``f`` runs over a uniform grid of nodes on the PSD band ``[f_min, f_max]``; the integral
is a *product trapezoid rule*: ``|H|^2`` is interpolated linearly between nodes and
integrated against ``G`` (8-point Gauss-Legendre in ``ln f`` per panel), so the
steep power law near ``f_min`` costs nothing extra. Without ``n_frequencies`` the grid
starts at 33 nodes and is doubled (new nodes at the panel midpoints, the old ones are
kept, so every node is marched once) until the variance changes by less than ``rtol``
times its peak at every time step and output (each output and tyre force scaled by its
own peak over time), up to ``max_frequencies`` nodes. The trapezoid error falls 4-fold
per doubling, so the error left is about a third of the last change.

Cost: ``2 n_f`` marches of one sample each (``4 n_f`` with two tracks of partial
coherence), batched like Monte Carlo samples, plus the smooth-deck march; ``n_f`` is the
number of nodes reported as ``ResponseStatistics.frequencies``.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from . import validation
from .outputs import Output
from .roughness import (
    Profiles,
    TrackProfiles,
    check_psd,
    isotropic_coherence,
    power_law_exponent,
)
from .simulate import (
    CrossingOptions,
    SpeedProfile,
    TensileContactWarning,
    crossing,
    crossing_options,
    plan_crossing,
    widest_track,
)

__all__ = ["ResponseStatistics", "response_statistics", "basis_responses", "harmonic_responses",
           "trapezoid_weights", "track_coherence"]

#: Nodes of the first frequency grid of the refinement.
INITIAL_FREQUENCIES = 33
#: Samples per batched basis march.
BASIS_BATCH = 256
_GAUSS = np.polynomial.legendre.leggauss(8)


@dataclass(frozen=True, eq=False)
class ResponseStatistics:
    """Exact mean and standard deviation histories of a crossing (SI units).

    Attributes
    ----------
    t : ndarray (nt,)
        Time [s].
    mean, std : ndarray (nt, n_outputs)
        Mean (the smooth-deck response, exactly) and standard deviation of the deck
        displacement at the outputs [m], upward positive.
    static : ndarray (nt, n_outputs)
        Quasi-static displacement (the DAF denominator) [m].
    tyre_force_mean, tyre_force_std : ndarray (nt, n_wheels)
        Mean (smooth surface) and standard deviation of every wheel's tyre force [N],
        compression positive (wheel order of :attr:`bvi_nb.simulate.Crossing.tyre_force`).
    output_labels : tuple of str
    frequencies : ndarray (n_f,)
        Spatial-frequency nodes [cycle/m].
    weights : ndarray (n_f,)
        Quadrature weights ``integral G(f) hat_j(f) df`` [m^2] (they sum to the profile
        variance).
    n_marches : int
        Single-sample marches spent on the harmonic basis (the smooth one not counted).
    converged : bool
        Whether the refinement met ``rtol`` (always ``True`` for a fixed ``n_frequencies``).
    change : float
        Last refinement's largest change of the variance, relative to each output's peak
        (``nan`` for a fixed grid).
    """

    t: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    static: np.ndarray
    tyre_force_mean: np.ndarray
    tyre_force_std: np.ndarray
    output_labels: tuple[str, ...]
    frequencies: np.ndarray
    weights: np.ndarray
    n_marches: int
    converged: bool
    change: float

    def std_peak(self) -> np.ndarray:
        """Largest standard deviation of each output over the crossing [m], (n_outputs,)."""
        return self.std.max(axis=0)

    def tensile_probability(self) -> np.ndarray:
        """Gaussian estimate of ``P(tyre force < 0)`` at each step, (nt, n_wheels) [-].

        The random-phase response is a sum of many independent terms, hence close to
        Gaussian; a value that is not small means ``contact="linear"`` pulls the deck.
        """
        from scipy.special import ndtr

        with np.errstate(divide="ignore", invalid="ignore"):
            z = np.where(self.tyre_force_std > 0,
                         -self.tyre_force_mean / self.tyre_force_std, -np.inf)
        return ndtr(z)


def track_coherence(psd, coherence: str | Callable | None, f: np.ndarray,
                    track: float | None) -> np.ndarray | None:
    """Coherency ``rho(f)`` [-] of :func:`bvi_nb.roughness.sample_tracks`'s two tracks.

    ``None`` for one profile read by every wheel (``coherence=None`` or ``"identical"``).
    """
    if coherence is None or coherence == "identical":
        return None
    if coherence == "independent":
        return np.zeros_like(f)
    if coherence == "isotropic":
        return isotropic_coherence(f, track, power_law_exponent(psd))
    if callable(coherence) and not isinstance(coherence, str):
        rho = np.asarray(coherence(f), dtype=float) * np.ones_like(f)
        if not np.all(np.isfinite(rho)) or np.any(rho < 0) or np.any(rho > 1):
            raise ValueError("coherence(f) must return values in [0, 1]")
        return rho
    raise ValueError("coherence must be None, 'identical', 'independent', 'isotropic' or a "
                     f"callable, got {coherence!r}")


def _harmonic_rows(f: np.ndarray, is_sin: np.ndarray, x: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Elevation and slope of ``cos(2 pi f x)`` (or ``sin`` where ``is_sin``), (n, M)."""
    arg = 2.0 * np.pi * np.outer(f, x)
    k = 2.0 * np.pi * f[:, None]
    cos, sin = np.cos(arg), np.sin(arg)
    flip = is_sin[:, None]
    return np.where(flip, sin, cos), np.where(flip, k * cos, -k * sin)


def basis_responses(bridge, vehicle, options, smooth, x: np.ndarray,
                    rows: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]], n_rows: int,
                    f_max: float, side: str | None = None,
                    batch: int = BASIS_BATCH) -> np.ndarray:
    """Deviation from the smooth response for deterministic roughness inputs, batched.

    Parameters
    ----------
    bridge, vehicle
        As for :func:`bvi_nb.simulate.crossing`.
    options : CrossingOptions
        The crossing's options (``dt`` fixed, linear contact), as
        :func:`bvi_nb.simulate.plan_crossing` builds them.
    smooth : Crossing
        The smooth-surface crossing with the same arguments.
    x : ndarray (M,)
        Profile grid [m] (read from ``x[0]`` as the solver does).
    rows : callable
        ``rows(index)`` returns the elevation [m] and slope [-] of inputs ``index``,
        shape (len(index), M) each.
    n_rows : int
        Number of inputs.
    f_max : float
        Highest roughness frequency [cycle/m] declared to the solver's time-step check.
    side : {None, "left", "right"}
        ``None``: every wheel reads the input; ``"left"``/``"right"``: only the wheels
        of that track read it (the other track smooth).
    batch : int
        Inputs per batched march.

    Returns
    -------
    ndarray (n_rows, nt, n_outputs + n_wheels)
        Each output's quantity (per unit input) then tyre force [N per unit input].
    """
    base = np.concatenate([smooth.response[0], smooth.tyre_force[0]], axis=1)
    out = np.empty((n_rows,) + base.shape)
    for s0 in range(0, n_rows, batch):
        idx = np.arange(s0, min(s0 + batch, n_rows))
        elevation, slope = rows(idx)
        profile = Profiles(x, elevation, slope, f_max=f_max)
        if side is not None:
            zero = Profiles(x, np.zeros_like(elevation), np.zeros_like(slope), f_max=f_max)
            profile = (TrackProfiles(profile, zero, 1.0) if side == "left"
                       else TrackProfiles(zero, profile, 1.0))
        with warnings.catch_warnings():  # unit inputs pull any tyre: irrelevant here
            warnings.simplefilter("ignore", TensileContactWarning)
            res = crossing(bridge, vehicle, profile=profile, options=options)
        out[idx] = np.concatenate([res.response, res.tyre_force], axis=2) - base
    return out


def harmonic_responses(bridge, vehicle, options, smooth, f: np.ndarray,
                       x: np.ndarray, f_max: float, side: str | None = None,
                       batch: int = BASIS_BATCH) -> np.ndarray:
    """Deviation from the smooth response for unit harmonic roughness inputs.

    Arguments as for :func:`basis_responses`, with ``f`` (n_f,) the spatial frequencies
    [cycle/m] of the inputs ``cos(2 pi f x)`` and ``sin(2 pi f x)``.

    Returns
    -------
    ndarray (2, n_f, nt, n_outputs + n_wheels)
        ``[0]`` for ``cos(2 pi f x)``, ``[1]`` for ``sin``; displacement [m per m of
        roughness] then tyre force [N per m].
    """
    def rows(idx):
        return _harmonic_rows(f[idx % f.size], idx >= f.size, x)

    out = basis_responses(bridge, vehicle, options, smooth, x, rows, 2 * f.size,
                          f_max, side, batch)
    return out.reshape((2, f.size) + out.shape[1:])


def trapezoid_weights(psd, nodes: np.ndarray) -> np.ndarray:
    """Product-trapezoid weights ``w_j = integral G(f) hat_j(f) df`` [m^2] on ``nodes``.

    ``hat_j`` is the piecewise-linear hat of node ``j`` [cycle/m] (``nodes > 0``); ``G`` is
    integrated by 8-point Gauss-Legendre in ``ln f`` on every panel, so
    ``sum_j w_j |H(f_j)|^2`` is exact when ``|H|^2`` is linear between nodes, however
    steep ``G``.
    """
    a, b = nodes[:-1], nodes[1:]
    xi, omega = _GAUSS
    lo, hi = np.log(a)[:, None], np.log(b)[:, None]  # in ln f, where f G(f) is smooth
    f = np.exp(0.5 * (lo + hi) + 0.5 * (hi - lo) * xi)  # (n_panels, 8)
    g = psd(f) * f * omega * 0.5 * (hi - lo)
    right = np.sum(g * (f - a[:, None]), axis=1) / (b - a)
    left = np.sum(g, axis=1) - right
    weights = np.zeros(nodes.size)
    weights[:-1] += left
    weights[1:] += right
    return weights


def _spectral_terms(h: list[np.ndarray], rho: np.ndarray | None) -> np.ndarray:
    """``|H|^2`` (one profile) or ``|H_L|^2 + |H_R|^2 + 2 rho Re(H_L conj H_R)``."""
    if rho is None:
        (hc, hs), = h
        return hc**2 + hs**2
    (lc, ls), (rc, rs) = h
    r = rho[:, None, None]
    return lc**2 + ls**2 + rc**2 + rs**2 + 2.0 * r * (lc * rc + ls * rs)


def _relative_change(new: np.ndarray, old: np.ndarray) -> float:
    """Largest ``|new - old|`` over time relative to each column's peak of ``new``."""
    peak = new.max(axis=0)
    live = peak > 0
    if not np.any(live):
        return 0.0
    return float(np.max(np.abs(new - old)[:, live] / peak[live]))


def _integrate(spectral: Callable[[np.ndarray], np.ndarray], psd, n_f: int, refine: bool,
               rtol: float, max_frequencies: int, fits: Callable[[int], bool]):
    """``integral G(f) spectral(f) df`` on ``n_f`` uniform nodes, doubled while ``refine``
    and the change exceeds ``rtol``, and while the next level ``fits(n_nodes)`` in memory;
    returns ``(nodes, variance, change, converged, stopped)`` (``stopped``: the memory
    limit ended the refinement, the last level is returned)."""
    f = np.linspace(psd.f_min, psd.f_max, n_f)
    terms = spectral(f)
    variance = np.einsum("k,k...->...", trapezoid_weights(psd, f), terms)
    change, converged, stopped = np.nan, not refine, False
    while not converged and 2 * f.size - 1 <= max_frequencies:
        if not fits(2 * f.size - 1):
            stopped = True
            break
        mid = 0.5 * (f[:-1] + f[1:])
        both = np.empty((2 * f.size - 1,) + terms.shape[1:])
        both[0::2], both[1::2] = terms, spectral(mid)
        f = np.append(np.ravel(np.column_stack([f[:-1], mid])), psd.f_max)
        terms = both
        old, variance = variance, np.einsum("k,k...->...", trapezoid_weights(psd, f), terms)
        change = _relative_change(variance, old)
        converged = change < rtol
    return f, variance, change, converged, stopped


def _profile_grid(length: float, dx: float) -> np.ndarray:
    """The grid :func:`bvi_nb.roughness.sample` uses for ``length`` and ``dx`` [m]."""
    n_points = int(np.floor(length / dx + 1e-9)) + 1
    if (n_points - 1) * dx < length - 1e-9 * length:
        n_points += 1
    return np.arange(n_points) * dx


def response_statistics(
    bridge,
    vehicle,
    psd,
    *,
    speed: float | SpeedProfile | None = None,
    lane_y: float | None = None,
    nodes: Sequence[int] | None = None,
    points: Sequence[tuple[float, float]] | None = None,
    outputs: Sequence[Output] | None = None,
    dt: float | None = None,
    n_modes: int | None = None,
    approach: float = 0.0,
    n_frequencies: int | None = None,
    coherence: str | Callable | None = None,
    contact: str = "linear",
    dx: float = 0.05,
    rtol: float = 1e-3,
    max_frequencies: int = 4097,
    static_correction: bool | None = None,
    options: CrossingOptions | None = None,
) -> ResponseStatistics:
    """Exact mean and standard deviation of a crossing over a random surface of PSD ``psd``.

    Marches unit harmonic roughness inputs through :func:`bvi_nb.simulate.crossing` and
    integrates ``G(f) |H(f, t)|^2`` over the PSD band (see the module docstring for the
    method, the quadrature and the convergence rule). No sampling error: the only errors
    are the quadrature's (controlled by ``rtol``) and the solver's.

    Parameters
    ----------
    bridge, vehicle, speed, lane_y, nodes, points, outputs, n_modes, approach
        As for :func:`bvi_nb.montecarlo.run` (speed [m/s], lane and points [m]); the
        statistics are of each output's quantity.
    static_correction, options
        As for :func:`bvi_nb.simulate.crossing`.
    psd : HondaPSD or ISO8608PSD
        One-sided roughness PSD [m^3/cycle]; its band ``[f_min, f_max]`` [cycle/m] is
        integrated.
    dt : float, optional
        Time step [s]; default as :func:`bvi_nb.montecarlo.run` (same time grid).
    n_frequencies : int, optional
        A fixed number of uniform frequency nodes (>= 2) instead of the refinement. A fixed
        grid computes all its nodes at once (``n`` terms and ``2 s n`` response histories,
        ``s`` wheel tracks), more than the refinement holds when it reaches the same ``n``
        (``n + (n + 1)/2`` terms and ``s (n + 1)`` histories), so near the memory limit the
        refinement may reach a grid that the same fixed request is refused.
    coherence : str or callable, optional
        ``None`` (or ``"identical"``): one profile read by every wheel. ``"independent"``,
        ``"isotropic"`` or a callable ``rho(f)``: two wheel tracks as in
        :func:`bvi_nb.montecarlo.run` (the widest wheel track of the vehicles).
    contact : str
        Must be ``"linear"``: superposition needs a model linear in the roughness.
    dx : float
        Profile grid spacing [m] of the harmonic inputs (the solver interpolates them as
        it does a sampled profile); ``dx <= 1/(2 f_max)``.
    rtol : float
        Convergence tolerance of the refinement (relative to each output's peak variance).
    max_frequencies : int
        Largest number of nodes the refinement may reach.

    Returns
    -------
    ResponseStatistics
        Cost: ``n_marches = 2 n_f`` single-sample marches (``4 n_f`` with two tracks).
    """
    validation.bridge("bridge", bridge)
    opts = crossing_options(options, speed=speed, lane_y=lane_y, dt=dt, n_modes=n_modes,
                            nodes=nodes, points=points, outputs=outputs, approach=approach,
                            contact=contact, static_correction=static_correction)
    if opts.contact != "linear":
        raise ValueError(f"contact must be 'linear' for exact statistics (superposition needs "
                         f"a model linear in the roughness), got contact={opts.contact!r}")
    check_psd(psd)
    dx = validation.positive("dx", dx, "m")
    rtol = validation.positive("rtol", rtol)
    if dx > 0.5 / psd.f_max * (1 + 1e-12):
        raise ValueError(f"dx = {dx:g} m does not resolve f_max = {psd.f_max:g} cycle/m; "
                         f"use dx <= {0.5 / psd.f_max:.4g} m")
    if n_frequencies is not None:
        n_frequencies = validation.count("n_frequencies", n_frequencies, minimum=2)
    max_frequencies = validation.count("max_frequencies", max_frequencies, minimum=2)
    track = None
    if coherence is not None and coherence != "identical":
        track = widest_track(vehicle, opts.lane_y, bridge)
        if track is None:
            raise ValueError("coherence needs a vehicle with a wheel track (Axle(track=...))")
        track_coherence(psd, coherence, np.array([psd.f_min]), track)  # validate early
    vehicle, kwargs, length, smooth = plan_crossing(bridge, vehicle, psd, opts, dx=dx)
    x = _profile_grid(length, dx)
    sides = (None,) if track is None else ("left", "right")

    n_cols = smooth.response.shape[2] + smooth.tyre_force.shape[2]

    def level_bytes(n_nodes: int, refining: bool) -> float:
        """A level of ``n_nodes`` frequencies: its terms, the responses of the nodes it
        computes (half of them when it refines the previous level) and, refining, the
        previous level's terms."""
        computed = (n_nodes + 1) // 2 if refining else n_nodes
        held = n_nodes + (computed if refining else 0)
        return 8.0 * (held + 2 * len(sides) * computed) * smooth.t.size * n_cols

    def spectral(f: np.ndarray) -> np.ndarray:
        """``|H|^2`` (or the two-track form) at ``f``."""
        h = [harmonic_responses(bridge, vehicle, kwargs, smooth, f, x, psd.f_max, side)
             for side in sides]
        return _spectral_terms(h, track_coherence(psd, coherence, f, track))

    def fits(n_nodes: int) -> bool:
        return level_bytes(n_nodes, True) <= validation.memory_limit()

    n_f = n_frequencies if n_frequencies is not None else INITIAL_FREQUENCIES
    validation.check_memory(
        f"exact statistics on {n_f} frequencies", level_bytes(n_f, False),
        hint=("use fewer frequencies or outputs" if n_frequencies is not None
              else "use fewer outputs"))
    f, variance, change, converged, stopped = _integrate(
        spectral, psd, n_f, n_frequencies is None, rtol, max_frequencies, fits)
    if stopped:
        warnings.warn(f"exact statistics not converged to rtol={rtol:g}: the next level "
                      f"({2 * f.size - 1} frequencies, about "
                      f"{validation.format_bytes(level_bytes(2 * f.size - 1, True))}) would "
                      f"pass the memory limit; returning the last level, {f.size} "
                      f"frequencies (last change {change:.2g})", RuntimeWarning, stacklevel=2)
    elif not converged:
        warnings.warn(f"exact statistics not converged to rtol={rtol:g} with {f.size} "
                      f"frequencies (last change {change:.2g}); raise max_frequencies",
                      RuntimeWarning, stacklevel=2)
    std = np.sqrt(np.maximum(variance, 0.0))
    n_out = smooth.response.shape[2]
    return ResponseStatistics(
        t=smooth.t, mean=smooth.response[0], std=std[:, :n_out], static=smooth.static_response,
        tyre_force_mean=smooth.tyre_force[0], tyre_force_std=std[:, n_out:],
        output_labels=smooth.output_labels, frequencies=f,
        weights=trapezoid_weights(psd, f), n_marches=2 * len(sides) * f.size,
        converged=bool(converged), change=float(change))
