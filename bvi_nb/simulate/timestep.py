"""The time-step policy of a crossing: the default step and the checks of a given one.

A step must resolve every vehicle frequency and the highest roughness frequency seen at
the speed with at least :data:`MIN_STEPS_PER_PERIOD` steps per period, and so must every
retained bridge mode up to the excitation frequency (:func:`excitation_frequency`).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np

from .. import validation
from .coupling import front_start, placements, rear_start
from .speed import SpeedProfile, checked_speed, travel

__all__ = ["CUTOFF_FACTOR", "DEFAULT_STEPS_PER_PERIOD", "MIN_STEPS_PER_PERIOD",
           "checked_dt", "crossing_bytes", "default_dt", "excitation_frequency"]

#: Minimum steps per period of the vehicle and of the highest roughness frequency.
MIN_STEPS_PER_PERIOD = 10


#: Steps per period used when ``dt`` is chosen automatically.
DEFAULT_STEPS_PER_PERIOD = 20


#: Bridge modes up to ``CUTOFF_FACTOR`` times the excitation frequency must be resolved.
CUTOFF_FACTOR = 2.0


def _check_vehicle_entries(vehicle) -> None:
    """Lane and entry of each ``(vehicle, lane_y, entry_x)`` entry must be real numbers."""
    if isinstance(vehicle, Sequence) and not isinstance(vehicle, str):
        for item in vehicle:
            if isinstance(item, Sequence) and len(item) in (2, 3):
                for name, value in zip(("lane_y", "entry_x"), item[1:], strict=False):
                    validation.real(name, value, "m")


def _vehicle_frequencies(vehicle) -> list[float]:
    """Natural frequencies [Hz] of a vehicle's own dofs (none for a force or a mass)."""
    return [float(f) for f in np.atleast_1d(vehicle.natural_frequencies_hz)]


def excitation_frequency(placements, speed: float, f_road: float | None,
                         first_bridge_hz: float) -> float:
    """Highest frequency [Hz] the crossing excites resonantly: the largest of the bridge's
    first frequency, the vehicles' frequencies and ``v f_road`` (the highest roughness
    frequency seen at speed ``v``; ``None`` = smooth)."""
    candidates = [float(first_bridge_hz)]
    for place in placements:
        candidates += _vehicle_frequencies(place.vehicle)
    if f_road is not None:
        candidates.append(speed * f_road)
    return max(candidates)


def _shown(dt: float, limit: float) -> tuple[str, str]:
    """``dt`` and ``limit`` [s] printed with enough digits to show that ``dt > limit``
    (4 at least, up to 17)."""
    for digits in range(4, 18):
        a, b = f"{dt:.{digits}g}", f"{limit:.{digits}g}"
        if a != b:
            return a, b
    return f"{dt:.17g}", f"{limit:.17g}"


def _check_bridge_dt(dt: float, bridge_hz: np.ndarray, f_exc: float) -> dict:
    """Resolution of the retained bridge modes ``bridge_hz`` [Hz] by the step ``dt`` [s].

    Modes up to the cut-off ``f_c = CUTOFF_FACTOR * f_exc`` respond dynamically to the
    crossing; they need ``MIN_STEPS_PER_PERIOD`` steps per period. Modes above ``f_c`` are
    driven quasi-statically (dynamic magnification below ``1 / (1 - 1/CUTOFF_FACTOR^2)``),
    and Newmark's average-acceleration scheme -- unconditionally stable, and exact for the
    quasi-static response -- carries them unresolved. A ``dt`` that leaves modes up to
    ``f_exc`` (the resonantly excited band) unresolved is refused; one that leaves modes in
    ``(f_exc, f_c]`` unresolved gives a ``UserWarning``. Returns a summary for
    ``Crossing.info``.
    """
    f_c = CUTOFF_FACTOR * f_exc
    steps = 1.0 / (bridge_hz * dt)
    info = {"excitation_hz": f_exc, "cutoff_hz": f_c,
            "modes_below_cutoff": int(np.sum(bridge_hz <= f_c)),
            "min_steps_below_cutoff": float(np.min(steps[bridge_hz <= f_c], initial=np.inf)),
            "unresolved_modes_above_cutoff": int(np.sum((bridge_hz > f_c)
                                                        & (steps < MIN_STEPS_PER_PERIOD)))}
    for band, top in (("excitation band", f_exc), ("cut-off", f_c)):
        inside = np.flatnonzero(bridge_hz <= top)
        if inside.size == 0:
            continue
        j = inside[np.argmax(bridge_hz[inside])]
        limit = 1.0 / (bridge_hz[j] * MIN_STEPS_PER_PERIOD)
        if dt <= limit * (1 + 1e-12):
            continue
        shown, need = _shown(dt, limit)
        message = (f"time step dt = {shown} s gives {steps[j]:.6g} steps per period of "
                   f"bridge mode {j + 1} ({bridge_hz[j]:.7g} Hz), below the {band} "
                   f"{top:.4g} Hz of this crossing (excitation {f_exc:.4g} Hz = max of the "
                   f"bridge's first, the vehicles' and the roughness frequencies): need "
                   f"dt <= T/{MIN_STEPS_PER_PERIOD} = {need} s")
        if band == "excitation band":
            raise ValueError(message)
        warnings.warn(message + "; its response is not resolved", UserWarning, stacklevel=4)
    return info


def _check_dt(dt: float, placements, speed: float, f_road: float | None,
              bridge_hz: np.ndarray | None = None) -> dict:
    """Refuse a step ``dt`` [s] that under-resolves a vehicle, the roughness or the bridge.

    ``bridge_hz`` are the retained bridge modes' frequencies [Hz] (see
    :func:`_check_bridge_dt`); ``None`` skips the bridge check.
    """
    for place in placements:
        veh = place.vehicle
        if veh.shortest_period is None:
            continue
        limit = veh.shortest_period / MIN_STEPS_PER_PERIOD
        if dt > limit * (1 + 1e-12):
            f_top = float(np.max(veh.natural_frequencies_hz))
            highest = " (its highest)" if veh.n_dof > 1 else ""
            shown, need = _shown(dt, limit)
            raise ValueError(
                f"time step dt = {shown} s under-resolves the vehicle frequency "
                f"{f_top:.3g} Hz{highest}: need dt <= T/{MIN_STEPS_PER_PERIOD} = "
                f"{need} s")
    if f_road is not None:
        limit = 1.0 / (speed * f_road) / MIN_STEPS_PER_PERIOD
        if dt > limit * (1 + 1e-12):
            shown, need = _shown(dt, limit)
            raise ValueError(
                f"time step dt = {shown} s under-resolves the shortest roughness wavelength "
                f"{1 / f_road:.3g} m at {speed:g} m/s ({speed * f_road:.6g} Hz): need dt <= "
                f"{need} s")
    if bridge_hz is None:
        return {}
    f_exc = excitation_frequency(placements, speed, f_road, bridge_hz[0])
    return _check_bridge_dt(dt, np.asarray(bridge_hz, dtype=float), f_exc)


def _default_dt(bridge, placements, speed, f_road, crossing_time) -> float:
    candidates = [1.0 / bridge.frequencies(1)[0] / 50.0, crossing_time / 200.0]
    for place in placements:
        if place.vehicle.shortest_period is not None:
            candidates.append(place.vehicle.shortest_period / DEFAULT_STEPS_PER_PERIOD)
    if f_road is not None:
        candidates.append(1.0 / (speed * f_road) / DEFAULT_STEPS_PER_PERIOD)
    return float(min(candidates))


def crossing_bytes(n_steps: float, n_samples: int, n_vehicles: int, n_modes: int,
                   n_outputs: int, kinematics: bool = False, *,
                   n_vehicle_dofs: int | None = None) -> float:
    """Bytes :func:`crossing` holds at its peak for ``n_steps`` steps and ``n_vehicles``
    contacts (wheels), 8 each: the contact rows ``(n_contacts, 3, nt, n_modes)``; the road
    input ``(n_samples, nt, n_contacts, 3)``; the march's histories (outputs, tyre forces,
    deck and contact motion, lift-off flags, the vehicles' DOFs and their accelerations) and
    the outputs' sample-major copy; the outputs with their load-effect terms and the tyre
    forces they read; and the result's per-vehicle force and motion and lift-off fractions.
    ``n_vehicle_dofs`` is the vehicles' DOF count (``None``: two per contact).

    The peak when the march's samples run on two threads (their parts are joined: a second
    copy of the histories); above it on one thread. Against tracemalloc's peak for HS20
    over a three-span beam (7165 steps, a deflection and two moments): 591 MiB counted and
    597 MiB allocated with 200 samples (two threads); 124 and 89 MiB with 40 (one thread).
    """
    dofs = 2 * n_vehicles if n_vehicle_dofs is None else n_vehicle_dofs
    per_sample = (3 * n_vehicles  # road input
                  + n_outputs * (3 if kinematics else 1) + 3 * n_vehicles + n_vehicles / 8
                  + 2 * dofs + n_outputs  # the march's histories, outputs laid out again
                  + n_outputs + n_vehicles + 1  # outputs, tyre forces read, one term
                  + 4 * n_vehicles)  # per-vehicle force and motion (at most), lift-off
    per_step = (3 * n_vehicles * n_modes + n_samples * per_sample
                + 2 * n_outputs + 2 * n_vehicles + n_vehicles**2 + 1)
    return 8.0 * float(n_steps) * per_step


def default_dt(bridge, vehicle, *, speed: float | SpeedProfile, lane_y: float | None = None,
               f_road: float | None = None, approach: float = 0.0) -> float:
    """The time step [s] :func:`crossing` uses when ``dt`` is not given.

    1/20 of the shortest of the vehicle periods and the period ``1/(v f_road)`` of the
    highest roughness frequency ``f_road`` [cycle/m] (``None`` = smooth), at most 1/50 of the
    bridge's first period and 1/200 of the crossing time, then shortened so the crossing is
    a whole number of steps. With a :class:`~bvi_nb.simulate.SpeedProfile` ``v`` is its
    largest speed over the crossing. This step always passes the bridge-mode check of
    :func:`crossing`: it is at most ``1/(20 f_exc)`` = ``1/(10 f_c)``.
    """
    validation.bridge("bridge", bridge)
    places, motion, f_road = _motion(bridge, vehicle, speed, lane_y, f_road, approach)
    crossing_time = motion.motion_time
    dt = _default_dt(bridge, places, motion.max_speed, f_road, crossing_time)
    return crossing_time / int(np.ceil(crossing_time / dt - 1e-9))


def _motion(bridge, vehicle, speed, lane_y, f_road, approach):
    speed = checked_speed(speed)
    approach = validation.non_negative("approach", approach, "m")
    if f_road is not None:
        f_road = validation.positive("f_road", f_road, "cycle/m")
    if lane_y is not None:
        validation.real("lane_y", lane_y, "m")
    _check_vehicle_entries(vehicle)
    places = placements(vehicle, lane_y, bridge)
    rear = rear_start(places, approach)
    motion = travel(speed, float(bridge.length) - rear, reach=-front_start(places, approach))
    return places, motion, f_road


def checked_dt(bridge, vehicle, dt: float, *, speed: float | SpeedProfile,
               lane_y: float | None = None, f_road: float | None = None,
               approach: float = 0.0, n_modes: int | None = None) -> float:
    """The step [s] :func:`crossing` takes for a requested ``dt`` [s] (shortened so the
    crossing is a whole number of steps), refused as the crossing refuses it: a
    ``ValueError`` when it under-resolves a vehicle, the roughness (``f_road``
    [cycle/m]) or the ``n_modes`` retained bridge modes (default all)."""
    dt = validation.positive("dt", dt, "s")
    places, motion, f_road = _motion(bridge, vehicle, speed, lane_y, f_road, approach)
    crossing_time = motion.motion_time
    dt = crossing_time / int(np.ceil(crossing_time / dt - 1e-9))
    n_q = bridge.n_dof if n_modes is None else validation.count("n_modes", n_modes,
                                                                  maximum=bridge.n_dof)
    _check_dt(dt, places, motion.max_speed, f_road, bridge.frequencies(n_q))
    return dt

