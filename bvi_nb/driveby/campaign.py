"""Drive-by campaigns: many passes at random speeds on random roads, and what they detect."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

from .. import roughness, simulate, validation, vehicles
from ..montecarlo.execution import progress_bar, run_in_order
from .identify import FrequencyEstimate, identify_frequency, residual
from .spectra import _band, spectrum

__all__ = ["Campaign", "SIGNALS", "campaign", "detection_probability", "pair_grid"]

SIGNALS = ("contact", "acceleration", "residual")


@dataclass(frozen=True)
class Campaign:
    """The passes of a campaign and the frequency identified on each.

    Attributes
    ----------
    speeds : ndarray (n_passes,)
        Speed of each pass [m/s].
    frequency : FrequencyEstimate
        The peak in the band on each pass [Hz].
    signal : str
        ``"contact"`` (contact-point response), ``"acceleration"`` (the vehicle's) or
        ``"residual"`` (of two identical vehicles' contact-point responses).
    """

    speeds: np.ndarray
    frequency: FrequencyEstimate
    signal: str


def _pass_signal(c, signal: str):
    if signal == "residual":
        return residual(c.contact_point_response(0), c.contact_point_response(1))
    return c.contact_point_response(0) if signal == "contact" else c.vehicle_response(0)


def pair_grid(bridge, vehicle, *, speed: float, spacing: float, approach: float,
              f_road: float | None) -> tuple[list, float, float]:
    """Two identical vehicles ``spacing`` [m] apart, with a time step [s] and an approach
    [m] (lengthened by less than ``spacing``) on which the trailing vehicle passes every
    point a whole number of steps after the leading one: ``dt = spacing / (speed m)`` no
    longer than the crossing's default, and ``L + approach + spacing`` a whole number of
    spacings, so the crossing is a whole number of steps too."""
    convoy = [vehicles.Placement(vehicle, entry_x=0.0),
              vehicles.Placement(vehicle, entry_x=-spacing)]
    length = float(bridge.length)
    approach = spacing * np.ceil((length + approach + spacing) / spacing - 1e-9) - length - spacing
    dt0 = simulate.default_dt(bridge, convoy, speed=speed, f_road=f_road, approach=approach)
    lag = int(np.ceil(spacing / (speed * dt0) - 1e-9))
    return convoy, spacing / (speed * lag), float(max(approach, 0.0))


@dataclass(frozen=True)
class _Passes:
    """A chunk of a campaign's passes, the unit of work an executor runs: pass ``k`` of
    the campaign, for ``k = first, first + 1, ...``, at ``speeds[k - first]`` [m/s]."""

    bridge: object
    vehicle: object
    first: int
    speeds: tuple
    settings: dict

    @property
    def count(self) -> int:
        return len(self.speeds)


def _one_pass(task: _Passes, k: int, v: float) -> tuple[float, float]:
    """The peak frequency [Hz] in the band and the spectrum's resolution [Hz] of pass ``k``
    at ``v`` [m/s] (roughness sample ``k`` of the campaign's root seed)."""
    s = task.settings
    psd, fleet, step, run_in = s["psd"], task.vehicle, s["dt"], s["approach"]
    if s["signal"] == "residual":
        fleet, step, run_in = pair_grid(task.bridge, task.vehicle, speed=v,
                                        spacing=s["spacing"], approach=s["approach"],
                                        f_road=None if psd is None else psd.f_max)
    profile = None
    if psd is not None:
        length = simulate.path_length(task.bridge, fleet, approach=run_in, speed=v) + 1.0
        dx = min(0.05, 0.5 / psd.f_max)
        profile = roughness.sample(psd, length=length, dx=dx, n_samples=1, seed=s["seed"],
                                   start=k)
    c = simulate.crossing(task.bridge, fleet, speed=v, profile=profile, dt=step,
                          n_modes=s["n_modes"], approach=run_in)
    spec = spectrum(_pass_signal(c, s["signal"]), resolution_hz=s["resolution_hz"])
    return float(identify_frequency(spec, s["band"]).per_pass[0]), spec.resolution_hz


def _run_passes(task: _Passes) -> tuple[list, float]:
    """The peaks [Hz] of a chunk's passes, in order, and their coarsest resolution [Hz]."""
    found = [_one_pass(task, k, v) for k, v in enumerate(task.speeds, start=task.first)]
    return [p for p, _ in found], max(r for _, r in found)


def campaign(bridge, vehicle, *, speeds: tuple[float, float], n_passes: int,
             band: tuple[float, float], psd=None, seed: int = 0, signal: str = "contact",
             n_modes: int | None = None, approach: float = 0.0, dt: float | None = None,
             resolution_hz: float | None = None, spacing: float = 5.0,
             progress: bool = False, executor=None, chunk_size: int | None = None
             ) -> Campaign:
    """Cross ``bridge`` ``n_passes`` times with ``vehicle`` and identify a frequency each time.

    Pass ``k`` has a speed drawn uniformly in ``speeds`` and roughness sample ``k`` of
    ``psd`` with root ``seed`` (:func:`bvi_nb.roughness.sample`), so a pass's numbers do not
    depend on how many passes the campaign has.

    Parameters
    ----------
    bridge : Bridge
        The bridge as it is (e.g. ``bridge.with_damage(...)``).
    vehicle : Oscillator or QuarterCar
        The test vehicle (one tyre).
    speeds : (float, float)
        Range of speeds [m/s].
    n_passes : int
        Number of passes.
    band : (float, float)
        Where to look for the bridge's frequency [Hz].
    psd : HondaPSD or ISO8608PSD, optional
        Road roughness (``None``: smooth).
    seed : int
        Root seed of speeds and roughness.
    signal : str
        ``"contact"`` or ``"acceleration"``.
    n_modes, approach, dt :
        As :func:`bvi_nb.simulate.crossing` (``approach`` [m], ``dt`` [s]).
    resolution_hz : float, optional
        As :func:`bvi_nb.driveby.spectrum` (default: the whole pass).
    spacing : float
        Distance between the two vehicles of ``signal="residual"`` [m] (the approach is
        lengthened by less than ``spacing`` and ``dt`` chosen so the trailing vehicle is a
        whole number of steps behind, :func:`pair_grid`).
    progress : bool
        A tqdm bar over passes.
    executor : concurrent.futures.Executor, "processes", "none" or None
        Where the passes run, in chunks (:func:`bvi_nb.montecarlo.executor_scope`): in this
        process (``None``, ``"none"``), a pool of processes, or a dask client's executor.
        The numbers do not depend on it.
    chunk_size : int, optional
        Passes per task (default: the campaign in about eight tasks).

    Returns
    -------
    Campaign
    """
    validation.bridge("bridge", bridge)
    n = validation.count("n_passes", n_passes, maximum=10**6)
    lo, hi = validation.reals("speeds", speeds, length=2, unit="m/s")
    if lo <= 0 or hi < lo:
        raise ValueError(f"speeds must be (low, high) [m/s] with 0 < low <= high, got {speeds}")
    validation.one_of("signal", signal, SIGNALS)
    _band(band)
    spacing = validation.positive("spacing", spacing, "m")
    root = np.random.SeedSequence(validation.seed("seed", seed))
    draws = np.random.default_rng(root.spawn(1)[0]).uniform(lo, hi, n)
    chunk = (max(1, -(-n // 8)) if chunk_size is None
             else validation.count("chunk_size", chunk_size))
    settings = {"psd": psd, "seed": seed, "signal": signal, "n_modes": n_modes,
                "approach": approach, "dt": dt, "resolution_hz": resolution_hz,
                "spacing": spacing, "band": tuple(band)}
    tasks = [_Passes(bridge, vehicle, first, tuple(float(v) for v in draws[first:first + chunk]),
                     settings) for first in range(0, n, chunk)]
    peaks, resolution, bar = [], [0.0], progress_bar(n, progress, "passes")

    def consume(found: list, coarsest: float) -> None:
        peaks.extend(found)
        resolution[0] = max(resolution[0], coarsest)

    run_in_order(executor, _run_passes, tasks, consume, bar)
    if bar is not None:
        bar.close()
    return Campaign(speeds=draws, signal=signal, frequency=FrequencyEstimate(
        per_pass=np.array(peaks), band=tuple(band), resolution_hz=resolution[0]))


def detection_probability(healthy: FrequencyEstimate, damaged: FrequencyEstimate, *,
                          n_passes: int, false_alarm: float = 0.05) -> float:
    """Probability that the mean frequency of ``n_passes`` passes reveals the damage.

    Decide "damaged" when the mean of ``n_passes`` identified frequencies falls below the
    threshold that the healthy bridge's passes cross with probability ``false_alarm``
    (one-sided, a stiffness loss lowers the frequencies). With the pass-to-pass means and
    standard deviations ``mu, sigma`` of the two campaigns and the normal approximation of a
    mean of ``n`` passes,

        P_D = Phi( (mu_h - z_{1-alpha} sigma_h / sqrt(n) - mu_d) / (sigma_d / sqrt(n)) ).

    Parameters
    ----------
    healthy, damaged : FrequencyEstimate
        Identified frequencies of campaigns on the two bridges [Hz].
    n_passes : int
        Passes averaged per decision.
    false_alarm : float
        Probability ``alpha`` of calling a healthy bridge damaged.

    Returns
    -------
    float
        ``P_D`` in [0, 1]; 1 or 0 when both scatters are zero (noise-free smooth passes).
    """
    validation.instance("healthy", healthy, FrequencyEstimate, "bvi_nb.driveby.FrequencyEstimate")
    validation.instance("damaged", damaged, FrequencyEstimate, "bvi_nb.driveby.FrequencyEstimate")
    n = validation.count("n_passes", n_passes)
    alpha = validation.probability("false_alarm", false_alarm)
    root_n = np.sqrt(n)
    threshold = healthy.mean - stats.norm.ppf(1 - alpha) * healthy.sd / root_n
    if damaged.sd == 0:
        return float(damaged.mean < threshold)
    return float(stats.norm.cdf((threshold - damaged.mean) / (damaged.sd / root_n)))
