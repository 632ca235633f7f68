"""Drive-by studies (``[method] kind = "drive-by"``): a campaign per case, its dataset and
summary rows.

Each case runs :func:`bvi_nb.driveby.campaign` with the case's bridge, test vehicle and
road: ``n_passes`` passes at speeds drawn uniformly in ``speed (1 +- speed_spread)`` [m/s],
pass ``k`` on roughness sample ``k`` of the study's seed (the campaign's own seeding). All
cases share the seed, so pass ``k`` of every case reads roughness sample ``k`` (the same
random phases) and draws the same uniform variate for its speed (common random numbers, as
the Monte Carlo cases share their samples); with ``detect`` the intact and the damaged
bridge see the same passes too, and :func:`bvi_nb.driveby.detection_probability` compares
them for each number of ``passes_per_decision``.

The dataset has the dimensions ``case``, ``pass`` and (with ``detect``) ``decision``:
``frequency (case, pass)`` [Hz] the frequency identified on each pass (of the damaged
bridge when ``bridge.damage`` is given), ``pass_speed (case, pass)`` [m/s], and with
``detect`` ``frequency_damaged (case, pass)`` [Hz] (``frequency`` is then the intact
bridge's) and ``detection_probability (case, decision)`` with the coordinate
``passes_per_decision``; the case coordinates are those of the other methods
(:func:`.results.case_coords`).
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from .. import driveby
from ..roughness import default_n_terms, profile_bytes
from ..simulate import crossing_bytes, default_dt, path_length, placements
from .cases import CaseInputs
from .results import case_coords
from .schema import Study, StudyError

__all__ = ["build_dataset", "estimate", "run_case", "speed_range", "summary_rows"]

#: Profile grid spacing of a campaign's passes at most [m] (:func:`bvi_nb.driveby.campaign`).
_DX = 0.05


def speed_range(speed: float, spread: float) -> tuple[float, float]:
    """The passes' speed range [m/s] of a case at ``speed`` [m/s]: ``speed (1 +- spread)``."""
    return speed * (1.0 - spread), speed * (1.0 + spread)


def _campaign(study: Study, ci: CaseInputs, bridge, progress: bool,
              executor=None) -> driveby.Campaign:
    method, run = study.method, study.run
    extra = {} if method.spacing is None else {"spacing": method.spacing}
    return driveby.campaign(bridge, ci.vehicle,
                            speeds=speed_range(ci.speed, method.speed_spread),
                            n_passes=method.n_passes, band=tuple(method.band), psd=ci.psd,
                            seed=study.seed, signal=method.signal, n_modes=run.n_modes,
                            approach=run.approach, dt=run.dt,
                            resolution_hz=method.resolution_hz, progress=progress,
                            executor=executor, **extra)


def run_case(study: Study, ci: CaseInputs, key: str, progress: bool, executor=None) -> dict:
    """The outcome of one drive-by case: ``pass_speed`` and ``frequency`` per pass and,
    with ``detect``, ``frequency_damaged`` and ``detection_probability`` per decision."""
    method = study.method
    if not method.detect:
        c = _campaign(study, ci, ci.bridge, progress, executor)
        return {"pass_speed": c.speeds, "frequency": c.frequency.per_pass,
                "fingerprint": key}
    healthy = _campaign(study, ci, ci.intact, progress, executor)
    damaged = _campaign(study, ci, ci.bridge, progress, executor)
    probability = [driveby.detection_probability(healthy.frequency, damaged.frequency,
                                                 n_passes=n, false_alarm=method.false_alarm)
                   for n in method.passes_per_decision]
    return {"pass_speed": healthy.speeds, "frequency": healthy.frequency.per_pass,
            "frequency_damaged": damaged.frequency.per_pass,
            "detection_probability": np.array(probability), "fingerprint": key}


def estimate(study: Study, ci: CaseInputs, path) -> dict:
    """Passes, steps of the slowest pass and memory of a drive-by case (the keys of
    :func:`.runner.plan_study`'s estimates, and ``passes``); a ``band`` or
    ``resolution_hz`` that the passes' spectra cannot give is refused."""
    method, run = study.method, study.run
    low, high = speed_range(ci.speed, method.speed_spread)
    f_road = ci.psd.f_max
    fleet, dt, approach = ci.vehicle, run.dt, run.approach
    if method.signal == "residual":
        fleet, dt, approach = driveby.pair_grid(
            ci.bridge, ci.vehicle, speed=low, spacing=method.spacing or 5.0,
            approach=run.approach, f_road=f_road)
    dt = dt or default_dt(ci.bridge, fleet, speed=low, f_road=f_road, approach=approach)
    places = placements(fleet, None, ci.bridge)
    rear = min(p.entry_x + c.offset for p in places for c in p.vehicle.contact_points())
    travel = float(ci.bridge.length) - (rear - approach)
    steps = int(np.ceil(travel / low / dt - 1e-9)) + 1
    lag = (method.spacing or 5.0) if method.signal == "residual" else 0.0
    _check_spectrum(study, ci, path, (travel - lag) / high, 0.5 / dt)
    passes = method.n_passes * (2 if method.detect else 1)
    modes = run.n_modes or ci.bridge.n_dof
    length = path_length(ci.bridge, fleet, approach=approach, speed=low) + 1.0
    dx = min(_DX, 0.5 / f_road)
    memory = crossing_bytes(steps, 1, len(places), modes, 0) + profile_bytes(
        1, int(length / dx) + 2, default_n_terms(ci.psd, length, dx))
    dataset = 8.0 * passes * 2 + 8.0 * len(method.passes_per_decision or ())
    return {"dt_s": dt, "steps": steps, "modes": modes, "marches": passes,
            "samples_per_march": 1, "work": float(passes * steps), "passes": passes,
            "memory_bytes": memory + dataset, "dataset_bytes": dataset}


def _check_spectrum(study: Study, ci: CaseInputs, path, duration: float,
                    nyquist: float) -> None:
    """The fastest pass (``duration`` [s]) must hold a window of ``resolution_hz`` and three
    spectral bins in ``band``, below the Nyquist frequency ``nyquist`` [Hz]."""
    method = study.method
    low, high = method.band
    if high >= nyquist:
        raise StudyError(path, "method.band", f"f_high = {high:g} Hz is above the passes' "
                         f"Nyquist frequency {nyquist:.4g} Hz ({ci.case.name})")
    finest = 1.0 / duration
    if method.resolution_hz is not None and method.resolution_hz < finest:
        raise StudyError(path, "method.resolution_hz", f"{method.resolution_hz:g} Hz needs a "
                         f"pass of {1 / method.resolution_hz:.4g} s; the fastest pass of "
                         f"{ci.case.name} lasts {duration:.4g} s: at best {finest:.4g} Hz")
    spacing = (method.resolution_hz or finest) / 8  # the spectra's zero-padding of 8
    if high - low < 3 * spacing:
        raise StudyError(path, "method.band", f"[{low:g}, {high:g}] Hz holds fewer than 3 "
                         f"spectral bins of {spacing:.4g} Hz ({ci.case.name}): widen it")


def build_dataset(cases: list, outcomes: list[dict], attrs: dict,
                  passes_per_decision=None) -> xr.Dataset:
    """The dataset of a drive-by study (see the module docstring)."""
    per_pass = ("case", "pass")
    data = {
        "frequency": (per_pass, np.stack([o["frequency"] for o in outcomes]),
                      {"units": "Hz", "long_name": "frequency identified on each pass"
                       + (" (intact bridge)" if passes_per_decision else "")}),
        "pass_speed": (per_pass, np.stack([o["pass_speed"] for o in outcomes]),
                       {"units": "m/s", "long_name": "speed of each pass"}),
        "fingerprint": ("case", np.array([o["fingerprint"] for o in outcomes])),
    }
    coords = {**case_coords(cases),
              "pass": ("pass", np.arange(len(outcomes[0]["frequency"]), dtype=np.int32))}
    if passes_per_decision:
        data["frequency_damaged"] = (
            per_pass, np.stack([o["frequency_damaged"] for o in outcomes]),
            {"units": "Hz", "long_name": "frequency identified on each pass (damaged bridge)"})
        data["detection_probability"] = (
            ("case", "decision"), np.stack([o["detection_probability"] for o in outcomes]),
            {"units": "1", "long_name": "probability of detecting the damage"})
        coords["passes_per_decision"] = ("decision", np.array(passes_per_decision, np.int32),
                                         {"long_name": "passes averaged per decision"})
    return xr.Dataset(data, coords=coords, attrs=attrs)


def summary_rows(dataset: xr.Dataset) -> list[dict]:
    """One row per case: the identified frequency's mean, SD and standard error [Hz] (and
    the damaged bridge's), and the detection probability for each number of passes."""
    rows = []
    detect = "detection_probability" in dataset
    for c in range(dataset.sizes["case"]):
        case = dataset.isel(case=c)
        row = {"case": c, "speed_m_s": float(case["speed"]),
               "vehicle": str(case["vehicle"].values), "road": str(case["road"].values),
               "damping_ratio": float(case["damping_ratio"]),
               "n_passes": dataset.sizes["pass"]}
        names = ("frequency", "frequency_damaged") if detect else ("frequency",)
        for name in names:
            f = case[name].values
            sd = float(f.std(ddof=1))
            row.update({f"{name}_mean_hz": float(f.mean()), f"{name}_sd_hz": sd,
                        f"{name}_se_hz": sd / math.sqrt(f.size)})
        if detect:
            for n, p in zip(dataset["passes_per_decision"].values,
                            case["detection_probability"].values, strict=True):
                row[f"detection_probability_{int(n)}_passes"] = float(p)
        rows.append(row)
    return rows
