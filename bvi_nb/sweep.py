"""Speed sweeps: mean and smooth-surface DAF against speed and the speed parameter alpha.

For every speed ``v`` a Monte Carlo crossing gives the mean DAF over ``n_samples``
roughness samples and the DAF for the smooth surface, at each output node: the same numbers
as :func:`bvi_nb.montecarlo.run` (same profiles, time step and DAF), computed in one batched
march per speed that carries the smooth surface as a zero profile.

The speed parameter of a single moving load (Frýba) is

    alpha = v / (2 f_1 L)

with ``f_1`` the bridge's first natural frequency [Hz] and ``L`` the span [m]; ``alpha =
1`` is the classical critical speed of a simply supported beam, and a single moving force
has its largest DAF (about 1.7 when undamped and measured during the crossing) near
``alpha ~ 0.5-0.6``. Every speed uses the same seed, so sample ``k`` has the same profile
at every speed (common random numbers: the curves are smooth in ``v``).

The DAF is that of :meth:`bvi_nb.simulate.Crossing.daf`: the maximum over the crossing of
``|dynamic| / max |static|`` (no free vibration after the vehicle leaves).
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from . import validation
from .analytic import fryba_deflection
from .moments import response_statistics
from .roughness import Profiles, sample
from .simulate import crossing, default_dt, path_length

__all__ = ["SpeedSweep", "SweepTable", "speed_sweep", "speed_parameter", "ExactSDSweep",
           "exact_sd_sweep", "fryba_daf"]


@dataclass(frozen=True, eq=False)
class SpeedSweep:
    """Result of :func:`speed_sweep` (SI units).

    Attributes
    ----------
    speeds : ndarray (n_speeds,)
        Vehicle speeds [m/s].
    alpha : ndarray (n_speeds,)
        Speed parameter ``v / (2 f_1 L)`` [-].
    mean_daf, smooth_daf : ndarray (n_speeds, n_outputs)
        Mean DAF over the roughness samples and DAF on the smooth surface; equal when
        there is no roughness (``psd=None``, ``n_samples=0``).
    std_daf : ndarray (n_speeds, n_outputs)
        Sample standard deviation of the DAF (``ddof=1``; zeros for fewer than 2 samples).
    output_labels : tuple of str
    first_frequency : float
        ``f_1`` [Hz].
    length : float
        Span ``L`` [m].
    n_samples : int
        Roughness samples per speed (0 for a smooth surface).
    """

    speeds: np.ndarray
    alpha: np.ndarray
    mean_daf: np.ndarray
    smooth_daf: np.ndarray
    std_daf: np.ndarray
    output_labels: tuple[str, ...]
    first_frequency: float
    length: float
    n_samples: int

    def critical_speed(self) -> float:
        """Speed at which ``alpha = 1``, ``2 f_1 L`` [m/s]."""
        return 2.0 * self.first_frequency * self.length

    def peak(self, output: int = 0, smooth: bool = False) -> tuple[float, float, float]:
        """``(speed [m/s], alpha [-], DAF)`` of the largest (mean or smooth) DAF at an output."""
        daf = (self.smooth_daf if smooth else self.mean_daf)[:, output]
        i = int(np.argmax(daf))
        return float(self.speeds[i]), float(self.alpha[i]), float(daf[i])

    def standard_error(self) -> np.ndarray:
        """Standard error of each mean DAF, ``std_daf / sqrt(n_samples)`` [-].

        Returns
        -------
        numpy.ndarray
            ``(n_speeds, n_outputs)``; NaN for fewer than 2 samples, where there is no spread
            to estimate an error from (a zero would read as an exact mean).
        """
        if self.n_samples < 2:
            return np.full(np.shape(self.mean_daf), np.nan)
        return self.std_daf / np.sqrt(self.n_samples)

    def table(self, error_bars: float = 2.0, digits: int = 3) -> SweepTable:
        """The sweep as a table: per speed, ``mean ± error_bars SE`` and the smooth DAF.

        Shown as HTML in Jupyter and as text by ``print``/``repr``; ``digits`` decimals.
        """
        return SweepTable(self, error_bars=error_bars, digits=digits)


class SweepTable:
    """A :class:`SpeedSweep` as a table (HTML in Jupyter, text for ``print``).

    One row per speed: ``v`` [m/s], ``alpha`` [-] and, per output, the mean DAF ``±
    error_bars`` standard errors and the smooth-surface DAF (only the smooth DAF when the
    sweep has no samples); a caption with ``f_1`` [Hz], ``L`` [m] and ``2 f_1 L`` [m/s],
    and a last line per output with its largest mean DAF.

    Parameters
    ----------
    sweep : SpeedSweep
    error_bars : float
        Half-width of the interval in standard errors (>= 0; 2 is about 95 %).
    digits : int
        Decimals of the DAFs (>= 0).
    """

    def __init__(self, sweep: SpeedSweep, error_bars: float = 2.0, digits: int = 3):
        if not np.isfinite(error_bars) or error_bars < 0:
            raise ValueError(f"error_bars must be a finite number >= 0, got {error_bars!r}")
        if isinstance(digits, bool) or int(digits) != digits or digits < 0:
            raise ValueError(f"digits must be an integer >= 0, got {digits!r}")
        self.sweep, self.error_bars, self.digits = sweep, float(error_bars), int(digits)

    def caption(self) -> str:
        """What the table shows, with the bridge's ``f_1``, ``L`` and ``2 f_1 L``."""
        sw = self.sweep
        head = (f"f1 = {sw.first_frequency:.2f} Hz, L = {sw.length:.2f} m, "
                f"2 f1 L = {sw.critical_speed():.0f} m/s; ")
        if sw.n_samples == 0:
            return head + "DAF on the smooth surface"
        if sw.n_samples == 1:
            return head + "DAF of one rough sample (no standard error) / smooth DAF"
        return head + (f"mean DAF ± {self.error_bars:g} SE over n = {sw.n_samples} samples "
                       "/ smooth DAF")

    def header(self) -> list[str]:
        """Column titles."""
        return ["v [m/s]", "alpha [-]", *self.sweep.output_labels]

    def rows(self) -> list[list[str]]:
        """The formatted cells, one list per speed."""
        sw, d = self.sweep, self.digits
        half = self.error_bars * sw.standard_error()
        out = []
        for i, v in enumerate(sw.speeds):
            if sw.n_samples == 0:
                cells = [f"{s:.{d}f}" for s in sw.smooth_daf[i]]
            elif sw.n_samples == 1:  # one sample: a value, no standard error
                cells = [f"{m:.{d}f} / {s:.{d}f}" for m, s
                         in zip(sw.mean_daf[i], sw.smooth_daf[i], strict=True)]
            else:
                cells = [f"{m:.{d}f} ± {e:.{d}f} / {s:.{d}f}" for m, e, s
                         in zip(sw.mean_daf[i], half[i], sw.smooth_daf[i], strict=True)]
            out.append([f"{v:g}", f"{sw.alpha[i]:.3f}", *cells])
        return out

    def peaks(self) -> list[str]:
        """Per output: its largest mean (smooth when no samples) DAF, with ``± error_bars``
        standard errors from 2 samples on, its speed and alpha."""
        sw, d = self.sweep, self.digits
        half = self.error_bars * sw.standard_error()
        lines = []
        for o, label in enumerate(sw.output_labels):
            v, a, daf = sw.peak(o)
            i = int(np.argmax(sw.mean_daf[:, o]))
            error = (f" ± {half[i, o]:.{d}f} ({self.error_bars:g} SE)" if sw.n_samples >= 2
                     else "")
            lines.append(f"largest {'mean ' if sw.n_samples else ''}DAF at {label}: "
                         f"{daf:.{d}f}{error} at v = {v:g} m/s (alpha = {a:.3f})")
        return lines

    def __repr__(self) -> str:
        rows = [self.header(), *self.rows()]
        widths = [max(len(r[j]) for r in rows) for j in range(len(rows[0]))]
        text = ["  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)) for r in rows]
        return "\n".join([self.caption(), *text, *self.peaks()])

    def _repr_html_(self) -> str:
        esc = html.escape
        head = "".join(f"<th>{esc(c)}</th>" for c in self.header())
        body = "".join("<tr>" + "".join(f"<td>{esc(c)}</td>" for c in r) + "</tr>"
                       for r in self.rows())
        foot = "<br>".join(esc(line) for line in self.peaks())
        return (f"<table><caption>{esc(self.caption())}</caption><thead><tr>{head}</tr></thead>"
                f"<tbody>{body}</tbody></table><p>{foot}</p>")


def _path_length(bridge, vehicle, lane_y) -> float:
    """Profile length of :func:`bvi_nb.montecarlo.run` (:func:`bvi_nb.simulate.path_length`)."""
    return path_length(bridge, vehicle, lane_y=lane_y)


def speed_parameter(bridge, speed) -> np.ndarray | float:
    """``alpha = v / (2 f_1 L)`` [-] for speed(s) ``v`` [m/s] on ``bridge``."""
    validation.bridge("bridge", bridge)
    factor = 1.0 / (2.0 * float(bridge.frequencies(1)[0]) * float(bridge.length))
    return np.asarray(speed, dtype=float) * factor


def speed_sweep(
    bridge,
    vehicle,
    psd,
    speeds: Sequence[float],
    *,
    n_samples: int,
    seed: int,
    n_modes: int | None = 40,
    nodes: Sequence[int] | None = None,
    lane_y: float | None = None,
    dx: float = 0.05,
    progress: bool = False,
    callback=None,
    static_correction: bool | None = None,
    outputs=None,
) -> SpeedSweep:
    """Mean and smooth-surface DAF at each node for a range of speeds.

    Parameters
    ----------
    bridge : Bridge
        E.g. :func:`bvi_nb.paper.bridge` or :func:`bvi_nb.bridges.beam`.
    vehicle : MovingForce, MovingMass, Oscillator or list of (vehicle, lane_y, entry_x)
    psd : HondaPSD, ISO8608PSD or None
        Roughness PSD; ``None`` (or ``n_samples=0``) sweeps the smooth surface only.
    speeds : sequence of float
        Speeds [m/s], each > 0.
    n_samples : int
        Roughness samples per speed (>= 0).
    seed : int
        Root seed, the same at every speed.
    n_modes : int or None
        Bridge modes kept (capped at the bridge's number of dofs); ``None`` = full FE.
    nodes : sequence of int, optional
        Output nodes; default the crossing's default output (the middle of each span, on
        the lane).
    lane_y : float, optional
        Lane [m]; default the deck's centre line.
    dx : float
        Roughness grid [m].
    progress : bool
        tqdm bar over the speeds.
    callback : callable, optional
        Called as ``callback(done, total)`` after every speed (e.g. to drive an
        ``ipywidgets.IntProgress``).
    static_correction : bool, optional
        As for :func:`bvi_nb.simulate.crossing`: ``True`` adds to the displacements of the
        ``n_modes``-mode model the quasi-static response of the modes left out (the
        mode-acceleration method), so that a slow crossing's DAF tends to 1, as the full
        FE model's does; without it the truncated modes' static deflection is missing from
        the numerator while the DAF's denominator is the full model's (a DAF below 1 at
        midspan at low speed). No effect with ``n_modes=None``.
    outputs : list of Output, optional
        What to record instead of ``nodes`` (:class:`bvi_nb.outputs.Output`: moments,
        shears, reactions, ...), as for :func:`bvi_nb.simulate.crossing`.

    Returns
    -------
    SpeedSweep
    """
    validation.bridge("bridge", bridge)
    _check_callback(callback)
    speeds = _speeds(speeds)
    n_samples = validation.count("n_samples", n_samples, minimum=0)
    n_samples = n_samples if psd is not None else 0
    lane_y = _lane(lane_y)
    if n_modes is not None:
        n_modes = min(validation.count("n_modes", n_modes), bridge.n_dof)

    profiles = None
    if n_samples > 0:
        # as montecarlo.run: samples 0..n-1 of the seed over the path, one batched march per
        # speed carrying a zero profile first (the smooth surface) -- the same numbers as
        # montecarlo.run (per-sample arithmetic does not depend on the batch), half the work
        rough = sample(psd, length=_path_length(bridge, vehicle, lane_y), dx=dx,
                       n_samples=n_samples, seed=seed)
        profiles = Profiles(rough.x, np.vstack([np.zeros_like(rough.x), rough.elevation]),
                            np.vstack([np.zeros_like(rough.x), rough.slope]), f_max=rough.f_max)

    mean = smooth = std = None
    labels: tuple[str, ...] = ()
    bar = None
    if progress:
        try:
            from tqdm.auto import tqdm
        except ImportError:  # tqdm is optional: no bar
            tqdm = None
        if tqdm is not None:
            bar = tqdm(total=speeds.size, desc="speed sweep", unit="speed")
    try:
        for i, v in enumerate(speeds):
            dt = None
            if profiles is not None:
                dt = default_dt(bridge, vehicle, speed=float(v), lane_y=lane_y, f_road=psd.f_max)
            res = crossing(bridge, vehicle, speed=float(v), lane_y=lane_y, profile=profiles,
                           dt=dt, n_modes=n_modes, nodes=nodes, outputs=outputs,
                           static_correction=static_correction)
            daf = res.daf()
            if mean is None:
                mean, smooth = np.empty((2, speeds.size, daf.shape[1]))
                std = np.zeros((speeds.size, daf.shape[1]))
            smooth[i] = daf[0]
            if profiles is None:
                mean[i] = daf[0]
            else:
                mean[i] = daf[1:].mean(axis=0)
                if n_samples > 1:
                    std[i] = daf[1:].std(axis=0, ddof=1)
            labels = res.output_labels
            if bar is not None:
                bar.update(1)
            if callback is not None:
                callback(i + 1, speeds.size)
    finally:
        if bar is not None:
            bar.close()

    return SpeedSweep(speeds=speeds, alpha=np.asarray(speed_parameter(bridge, speeds)),
                      mean_daf=mean, smooth_daf=smooth, std_daf=std, output_labels=labels,
                      first_frequency=float(bridge.frequencies(1)[0]),
                      length=float(bridge.length), n_samples=n_samples)


@dataclass(frozen=True, eq=False)
class ExactSDSweep:
    """Result of :func:`exact_sd_sweep` (SI units).

    Attributes
    ----------
    speeds, alpha : ndarray (n_speeds,)
        Speeds [m/s] and speed parameters ``v / (2 f_1 L)`` [-].
    std_peak : ndarray (n_speeds, n_outputs)
        Largest exact SD of the displacement over the crossing [m].
    std_peak_ratio : ndarray (n_speeds, n_outputs)
        ``std_peak / max |static|`` [-]: the SD on the DAF's scale.
    smooth_daf : ndarray (n_speeds, n_outputs)
        DAF on the smooth surface.
    n_marches : ndarray (n_speeds,) of int
        Single-sample marches spent per speed.
    output_labels : tuple of str
    """

    speeds: np.ndarray
    alpha: np.ndarray
    std_peak: np.ndarray
    std_peak_ratio: np.ndarray
    smooth_daf: np.ndarray
    n_marches: np.ndarray
    output_labels: tuple[str, ...]


def _check_callback(callback) -> None:
    if callback is not None and not callable(callback):
        raise ValueError(f"callback must be None or a callable callback(done, total), got "
                         f"{callback!r}")


def _speeds(speeds) -> np.ndarray:
    values = validation.array("speeds", speeds, finite=True, unit="m/s")
    values = np.atleast_1d(values).ravel()
    if values.size == 0 or np.any(values <= 0):
        raise ValueError(f"speeds must be a non-empty sequence of speeds > 0 m/s, got "
                         f"{speeds!r}")
    return values


def _lane(lane_y) -> float | None:
    """``lane_y`` [m] checked before it reaches :func:`~bvi_nb.simulate.default_dt`."""
    return None if lane_y is None else validation.real("lane_y", lane_y, "m")


def exact_sd_sweep(bridge, vehicle, psd, speeds: Sequence[float], *,
                   n_modes: int | None = 40, nodes: Sequence[int] | None = None,
                   lane_y: float | None = None, dx: float = 0.05, rtol: float = 1e-3,
                   callback=None, static_correction: bool | None = None,
                   outputs=None) -> ExactSDSweep:
    """The peak of the exact response SD at each output against speed (no sampling).

    One :func:`bvi_nb.moments.response_statistics` per speed (its own converged frequency
    grid, the default time step for the PSD's cut-off), so the curve has no sampling noise.
    ``nodes``, ``lane_y`` and ``n_modes`` default as for :func:`speed_sweep`; ``dx`` [m]
    and ``rtol`` as for ``response_statistics``; ``callback(done, total)`` after each speed;
    ``static_correction`` and ``outputs`` as for :func:`speed_sweep`.
    """
    validation.bridge("bridge", bridge)
    _check_callback(callback)
    speeds = _speeds(speeds)
    lane_y = _lane(lane_y)
    if n_modes is not None:
        n_modes = min(validation.count("n_modes", n_modes), bridge.n_dof)
    peak, ratio, smooth, marches, labels = [], [], [], [], ()
    for i, v in enumerate(speeds):
        st = response_statistics(bridge, vehicle, psd, speed=float(v), lane_y=lane_y,
                                 nodes=nodes, outputs=outputs, n_modes=n_modes, dx=dx,
                                 rtol=rtol, static_correction=static_correction)
        static_peak = np.max(np.abs(st.static), axis=0)
        peak.append(st.std_peak())
        ratio.append(st.std_peak() / static_peak)
        smooth.append(np.max(np.abs(st.mean), axis=0) / static_peak)
        marches.append(st.n_marches)
        labels = st.output_labels
        if callback is not None:
            callback(i + 1, speeds.size)
    return ExactSDSweep(speeds=speeds, alpha=np.asarray(speed_parameter(bridge, speeds)),
                        std_peak=np.array(peak), std_peak_ratio=np.array(ratio),
                        smooth_daf=np.array(smooth), n_marches=np.array(marches),
                        output_labels=labels)


def fryba_daf(alpha, *, n_times: int = 2001, n_terms: int = 200) -> np.ndarray:
    """Midspan DAF of a force crossing an undamped simply supported beam (Frýba) [-].

    ``max |w(L/2, t)| / (P L^3 / 48 EI)`` over the crossing ``0 <= t <= L/v`` (no free
    vibration after the force leaves, the DAF of :func:`speed_sweep`), from
    :func:`bvi_nb.analytic.fryba_deflection`. It depends on the speed parameter ``alpha = v
    / (2 f_1 L)`` alone, so a unit beam is used.

    Parameters
    ----------
    alpha : float or array_like
        Speed parameter(s) [-], each > 0.
    n_times : int
        Times sampled over the crossing (>= 2).
    n_terms : int
        Modes summed in the series.

    Returns
    -------
    ndarray
        The DAF per ``alpha``, same shape as ``alpha``.
    """
    alpha = validation.array("alpha", alpha, finite=True)
    if alpha.size == 0 or np.any(alpha <= 0):
        raise ValueError(f"alpha must be finite and > 0, got {alpha}")
    n_times = validation.count("n_times", n_times, minimum=2)
    n_terms = validation.count("n_terms", n_terms)
    f1 = np.pi / 2.0  # unit beam (L = EI = mu = 1): f1 = (pi / 2) sqrt(EI / mu) / L^2
    out = np.empty(alpha.shape)
    for i, a in np.ndenumerate(alpha):
        v = 2.0 * f1 * a
        t = np.linspace(0.0, 1.0 / v, int(n_times))
        w = fryba_deflection(0.5, t, force=1.0, length=1.0, flexural_rigidity=1.0,
                             mass_per_length=1.0, speed=v, n_terms=n_terms)
        out[i] = np.max(np.abs(w)) * 48.0
    return out
