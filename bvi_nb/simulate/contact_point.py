"""The surface under a wheel, recovered from what the vehicle measures (drive-by monitoring).

A single-wheel vehicle (an :class:`~bvi_nb.vehicles.Oscillator` or a
:class:`~bvi_nb.vehicles.QuarterCar`) is held on the surface by its tyre: the dynamic part
of the tyre force balances the vehicle's inertia,

    k_t z + c_t z' = P(t) = sum_i m_i u_i''(t),    z = u_c - u_w,

with ``u_c`` the contact point (deck displacement plus road profile under the wheel),
``u_w`` the wheel's own displacement (the oscillator's mass, the quarter car's axle),
``k_t, c_t`` the tyre (the oscillator's spring and damper) and ``m_i u_i''`` the inertia of
every vehicle mass. Hence the contact-point forms of Yang et al. (2018) and their damped
variants:

* ``"undamped"``: ``u_c = u_w + P / k_t``; for an oscillator ``u_v + u_v'' / omega_v^2``;
* ``"damped"``: ``z`` from the first-order equation above, integrated by the trapezoidal
  rule (the march's Newmark average acceleration) from the quasi-static start
  ``z(0) = P(0) / k_t``;
* ``"quarter_car"``: the damped form with ``P = m_b z_b'' + m_a z_a''`` of a quarter car.

The vehicle's accelerations are what an accelerometer on it reads; its displacement is what
integrating them gives (here the march's own).

References
----------
Yang, Y.B., Zhang, B., Qian, Y. & Wu, Y. (2018). Contact-point response for modal
identification of bridges by a moving test vehicle. Int. J. Struct. Stab. Dyn. 18(5),
1850073.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal as sps

from .. import validation

__all__ = ["CONTACT_POINT_FORMS", "VehicleSignal", "contact_point", "measured"]

CONTACT_POINT_FORMS = ("auto", "undamped", "damped", "quarter_car")


@dataclass(frozen=True)
class VehicleSignal:
    """A signal recorded on a vehicle during a crossing, per roughness sample.

    Attributes
    ----------
    t : ndarray (n,)
        Time [s] since the crossing's start.
    x : ndarray (n,)
        Position of the wheel [m] along the bridge (0 at the left support).
    values : ndarray (n_samples, n)
        The signal, in ``units``.
    sampling_rate : float
        ``1 / (t[1] - t[0])`` [Hz].
    quantity, units : str
        What it is (``"contact-point displacement"``, ``"vehicle acceleration"``) and its
        unit (``"m"``, ``"m/s^2"``).
    """

    t: np.ndarray
    x: np.ndarray
    values: np.ndarray
    sampling_rate: float
    quantity: str
    units: str

    @property
    def n_passes(self) -> int:
        """Number of samples (passes) carried."""
        return self.values.shape[0]


def _single_wheel(crossing, vehicle: int):
    n_veh = len(crossing.vehicles)
    if isinstance(vehicle, bool) or not isinstance(vehicle, (int, np.integer)) or not (
            0 <= vehicle < n_veh):
        raise ValueError(f"vehicle must be an index 0..{n_veh - 1} of the crossing's "
                         f"vehicles, got {vehicle!r}")
    model = crossing.vehicles[vehicle]
    wheels = np.flatnonzero(crossing.wheel_vehicle == vehicle)
    points = model.contact_points()
    if len(points) != 1 or points[0].kind != "tyre":
        raise ValueError(
            f"the contact-point response needs a vehicle on one tyre (an Oscillator or a "
            f"QuarterCar); vehicle {vehicle} is a {type(model).__name__} with "
            f"{len(points)} contact point(s) of kind {[p.kind for p in points]}")
    return model, int(wheels[0]), points[0]


def _inertia_force(model, acc: np.ndarray) -> np.ndarray:
    """``sum_i m_i u_i''`` [N] of a single-wheel vehicle (all DOFs vertical translations)."""
    masses = np.diag(np.asarray(model.mass_matrix, dtype=float))
    return acc @ masses


def _wheel_displacement(model, dofs: np.ndarray) -> np.ndarray:
    coupling = np.atleast_1d(np.asarray(model.contact_points()[0].coupling, dtype=float))
    return dofs @ coupling


def _damped_gap(force: np.ndarray, k: float, c: float, dt: float) -> np.ndarray:
    """``z`` of ``k z + c z' = P`` by the trapezoidal rule from ``z(0) = P(0) / k``:
    ``z_{n+1} = (b z_n + (P_n + P_{n+1}) / 2) / a`` with ``a, b = c/dt +- k/2``, as a
    first-order recursive filter (scipy.signal.lfilter) over every pass at once."""
    a, b = c / dt + k / 2, c / dt - k / 2
    num, den = [0.5 / a, 0.5 / a], [1.0, -b / a]
    z0 = force[:, :1] / k
    gap, _ = sps.lfilter(num, den, force, axis=1, zi=z0 - num[0] * force[:, :1])
    return gap


def contact_point(crossing, vehicle: int = 0, form: str = "auto") -> VehicleSignal:
    """The contact-point displacement [m] of a single-wheel vehicle, from its own motion.

    Parameters
    ----------
    crossing : Crossing
        A crossing with this vehicle.
    vehicle : int
        Index of the vehicle in the crossing.
    form : str
        ``"auto"`` (the exact form of the model: ``"undamped"`` for an oscillator without
        damping, ``"damped"`` with it, ``"quarter_car"`` for a quarter car), ``"undamped"``
        (``u_w + P / k_t``: the tyre damping ignored, the usual drive-by formula),
        ``"damped"`` or ``"quarter_car"`` (the tyre damping kept); see the module text.

    Returns
    -------
    VehicleSignal
        ``values`` (n_samples, nt) [m]: deck displacement plus road profile under the
        wheel, to the march's precision when the form is exact for the model.
    """
    if form not in CONTACT_POINT_FORMS:
        raise ValueError(f"form must be one of {CONTACT_POINT_FORMS}, got {form!r}")
    model, wheel, tyre = _single_wheel(crossing, vehicle)
    is_quarter = model.n_dof == 2
    if form == "auto":
        form = "quarter_car" if is_quarter else ("damped" if tyre.damping > 0 else "undamped")
    if form == "quarter_car" and not is_quarter:
        raise ValueError(f"form='quarter_car' needs a QuarterCar; vehicle {vehicle} is a "
                         f"{type(model).__name__}")
    acc = crossing.vehicle_dof_accelerations[vehicle]
    force = _inertia_force(model, acc)
    u_w = _wheel_displacement(model, crossing.vehicle_dofs[vehicle])
    if form == "undamped" or tyre.damping == 0:
        gap = force / tyre.stiffness
    else:
        gap = _damped_gap(force, tyre.stiffness, tyre.damping, crossing.dt)
    return VehicleSignal(t=crossing.t, x=crossing.wheel_position[:, wheel], values=u_w + gap,
                         sampling_rate=1.0 / crossing.dt,
                         quantity="contact-point displacement", units="m")


def measured(sig: VehicleSignal, *, snr_db: float | None = None, seed: int | None = None,
             sampling_rate: float | None = None) -> VehicleSignal:
    """What a sensor records of ``sig``: white noise at a stated SNR, another sampling rate.

    Parameters
    ----------
    sig : VehicleSignal
        The clean signal.
    snr_db : float, optional
        Signal-to-noise ratio [dB]: Gaussian white noise of standard deviation
        ``rms(signal) / 10^(snr_db / 20)`` per pass, seeded by ``seed``.
    seed : int, optional
        Seed of the noise (required with ``snr_db``: the same seed, the same noise).
    sampling_rate : float, optional
        The sensor's rate [Hz], at most the march's: the signal is low-pass filtered at
        0.4 times that rate (8th-order Butterworth, forward and backward, so no phase
        shift) and then read at the sensor's instants by linear interpolation.

    Returns
    -------
    VehicleSignal
    """
    validation.instance("sig", sig, VehicleSignal, "bvi_nb.simulate.VehicleSignal")
    if snr_db is not None:
        snr = validation.real("snr_db", snr_db, "dB")
        if seed is None:
            raise ValueError("seed must be given with snr_db (the noise is seeded)")
        seed = validation.seed("seed", seed)
    t, x, values, fs = sig.t, sig.x, sig.values, sig.sampling_rate
    if sampling_rate is not None:
        rate = validation.positive("sampling_rate", sampling_rate, "Hz")
        if rate > fs * (1 + 1e-12):
            raise ValueError(f"sampling_rate must be <= the march's rate {fs:.6g} Hz, got "
                             f"{rate:g} Hz (use a smaller dt for a faster sensor)")
        if rate < fs * (1 - 1e-12):
            sos = sps.butter(8, 0.4 * rate, fs=fs, output="sos")
            smooth = sps.sosfiltfilt(sos, values, axis=1)
            t_new = np.arange(0.0, t[-1] + 1e-12, 1.0 / rate)
            values = np.stack([np.interp(t_new, t, row) for row in smooth])
            x, t, fs = np.interp(t_new, t, x), t_new, rate
    if snr_db is not None:
        rms = np.sqrt(np.mean(values ** 2, axis=1, keepdims=True))
        noise = np.random.default_rng(seed).standard_normal(values.shape)
        values = values + noise * rms / 10 ** (snr / 20)
    return VehicleSignal(t=t, x=x, values=values, sampling_rate=float(fs),
                         quantity=sig.quantity, units=sig.units)
