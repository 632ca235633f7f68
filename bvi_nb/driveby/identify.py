"""The bridge's frequency read from vehicle spectra, and the two-vehicle residual."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import validation
from ..simulate.contact_point import VehicleSignal
from .spectra import Spectrum, _band

__all__ = ["FrequencyEstimate", "identify_frequency", "residual"]


@dataclass(frozen=True)
class FrequencyEstimate:
    """A frequency identified on every pass, with its pass-to-pass scatter.

    Attributes
    ----------
    per_pass : ndarray (n_passes,)
        The peak frequency of each pass's spectrum in the band [Hz].
    band : (float, float)
        The band searched [Hz].
    resolution_hz : float
        The spectra's window resolution [Hz] (of a campaign's passes, which differ in
        length: the coarsest).
    """

    per_pass: np.ndarray
    band: tuple[float, float]
    resolution_hz: float

    @property
    def mean(self) -> float:
        """Mean over passes [Hz]."""
        return float(self.per_pass.mean())

    @property
    def sd(self) -> float:
        """Pass-to-pass standard deviation [Hz] (0 for a single pass)."""
        n = self.per_pass.size
        return float(self.per_pass.std(ddof=1)) if n > 1 else 0.0

    @property
    def standard_error(self) -> float:
        """Standard error of :attr:`mean` [Hz]: ``sd / sqrt(n_passes)``."""
        return self.sd / np.sqrt(self.per_pass.size)


def _refine(f: np.ndarray, p: np.ndarray, k: int) -> float:
    """Parabolic interpolation of ``log p`` through the bin ``k`` and its neighbours."""
    if k == 0 or k == f.size - 1:
        return float(f[k])
    y0, y1, y2 = np.log(np.maximum(p[k - 1:k + 2], np.finfo(float).tiny))
    denom = y0 - 2 * y1 + y2
    shift = 0.0 if denom == 0 else 0.5 * (y0 - y2) / denom
    return float(f[k] + np.clip(shift, -1, 1) * (f[1] - f[0]))


def identify_frequency(spec: Spectrum, band: tuple[float, float]) -> FrequencyEstimate:
    """The highest peak of each pass's spectrum in ``band`` [Hz].

    The peak bin is refined by a parabola through the logarithm of the PSD at it and its
    neighbours (exact for a Gaussian peak), so a zero-padded spectrum locates a peak to a
    fraction of the resolution; two peaks closer than :attr:`Spectrum.resolution_hz` are
    not told apart.

    Parameters
    ----------
    spec : Spectrum
        From :func:`bvi_nb.driveby.spectrum`.
    band : (float, float)
        Where to look [Hz], e.g. around the bridge's first frequency, away from the
        vehicle's own.

    Returns
    -------
    FrequencyEstimate
    """
    validation.instance("spec", spec, Spectrum, "bvi_nb.driveby.Spectrum")
    lo, hi = _band(band)
    keep = np.flatnonzero((spec.f >= lo) & (spec.f <= hi))
    if keep.size < 3:
        held = (f"{spec.f[0]:.3g}..{spec.f[-1]:.3g} Hz, spacing {spec.f[1] - spec.f[0]:.3g} "
                f"Hz" if spec.f.size > 1 else f"{spec.f.size} frequency(ies)")
        raise ValueError(f"band must be (low, high) [Hz] holding at least 3 frequencies of "
                         f"the spectrum ({held}), got {band}")
    f = spec.f[keep[0]:keep[-1] + 1]
    peaks = [_refine(f, p, int(np.argmax(p))) for p in spec.psd[:, keep[0]:keep[-1] + 1]]
    return FrequencyEstimate(per_pass=np.array(peaks), band=(lo, hi),
                             resolution_hz=spec.resolution_hz)


def residual(leading: VehicleSignal, trailing: VehicleSignal) -> VehicleSignal:
    """The residual of two identical vehicles in a row on the same road.

    The trailing vehicle passes every point ``lag`` steps after the leading one; its signal
    shifted back by the lag less the leading one's cancels what the road alone puts into
    both (exactly when the bridge does not move and both start alike), leaving the bridge's
    part.

    Parameters
    ----------
    leading, trailing : VehicleSignal
        The same quantity of the two vehicles of one crossing (same time base), e.g.
        ``crossing.contact_point_response(0)`` and ``(1)``.

    Returns
    -------
    VehicleSignal
        ``trailing(t + lag) - leading(t)`` on the leading vehicle's time and position, over
        the steps both signals cover.
    """
    if leading.t.shape != trailing.t.shape or not np.allclose(leading.t, trailing.t):
        raise ValueError("leading and trailing must share one time base (one crossing)")
    dt = 1.0 / leading.sampling_rate
    gap = leading.x[0] - trailing.x[0]
    speed = (leading.x[-1] - leading.x[0]) / (leading.t[-1] - leading.t[0])
    lag = gap / (speed * dt)
    if gap <= 0 or abs(lag - round(lag)) > 1e-6 * max(1.0, lag):
        raise ValueError(
            f"the trailing vehicle must follow the leading one by a whole number of time "
            f"steps: spacing {gap:.6g} m at {speed:.6g} m/s is {lag:.6g} steps of "
            f"{dt:.6g} s (choose dt or the spacing so that spacing / (speed dt) is whole)")
    lag = int(round(lag))
    n = leading.t.size - lag
    values = trailing.values[:, lag:] - leading.values[:, :n]
    return VehicleSignal(t=leading.t[:n], x=leading.x[:n], values=values,
                         sampling_rate=leading.sampling_rate,
                         quantity=f"two-vehicle residual of {leading.quantity}",
                         units=leading.units)
