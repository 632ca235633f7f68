"""Spectra of signals recorded on a passing vehicle, one pass or averaged over passes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal as sps

from .. import validation
from ..simulate.contact_point import VehicleSignal

__all__ = ["Spectrum", "spectrum"]


def _band(band) -> tuple[float, float]:
    """``band`` as ``(low, high)`` [Hz], both >= 0 and ``high > low``."""
    lo, hi = validation.reals("band", band, length=2, unit="Hz")
    if lo < 0 or not hi > lo:
        raise ValueError(f"band must be (low, high) with 0 <= low < high [Hz], got {band}")
    return float(lo), float(hi)


def _window(window) -> str:
    """``window`` if scipy.signal knows it as a window name (``get_window`` decides)."""
    if isinstance(window, str):
        try:
            sps.get_window(window, 8)
            return window
        except ValueError:
            pass
    raise ValueError(f"window must be the name of a scipy.signal window such as 'hann', "
                     f"'hamming' or 'boxcar', got {window!r}")


@dataclass(frozen=True)
class Spectrum:
    """One-sided power spectral densities of a vehicle signal, per pass.

    Attributes
    ----------
    f : ndarray (nf,)
        Frequency [Hz].
    psd : ndarray (n_passes, nf)
        PSD of each pass [units^2/Hz].
    resolution_hz : float
        Frequency resolution of the window [Hz]: ``sampling_rate / segment`` samples (the
        bin spacing of ``f`` is finer when zero-padded).
    window : str
        The taper (scipy.signal window name).
    segment : int
        Samples per Welch segment (the whole pass for a single-segment periodogram).
    units : str
        The signal's unit; the PSD is in ``units^2/Hz``.
    """

    f: np.ndarray
    psd: np.ndarray
    resolution_hz: float
    window: str
    segment: int
    units: str

    @property
    def mean(self) -> np.ndarray:
        """The PSD averaged over passes (nf,) [units^2/Hz]."""
        return self.psd.mean(axis=0)

    @property
    def n_passes(self) -> int:
        """Number of passes."""
        return self.psd.shape[0]


def spectrum(sig: VehicleSignal, *, resolution_hz: float | None = None, window: str = "hann",
             band: tuple[float, float] | None = None, pad: int = 8) -> Spectrum:
    """Welch PSD of every pass of a vehicle signal.

    Parameters
    ----------
    sig : VehicleSignal
        E.g. :meth:`~bvi_nb.simulate.Crossing.contact_point_response` or
        :meth:`~bvi_nb.simulate.Crossing.vehicle_response`.
    resolution_hz : float, optional
        Window resolution [Hz]: segments of ``sampling_rate / resolution_hz`` samples, half
        overlapping. Default: the whole pass as one segment (the finest resolution a pass
        allows, ``1 / duration``), as drive-by studies do for one crossing.
    window : str
        Taper of each segment (default Hann).
    band : (float, float), optional
        Keep only frequencies in this range [Hz].
    pad : int
        Zero-padding factor of each segment's FFT (>= 1): a finer bin spacing for locating
        peaks, not a finer resolution.

    Returns
    -------
    Spectrum
    """
    validation.instance("sig", sig, VehicleSignal, "bvi_nb.simulate.VehicleSignal")
    window = _window(window)
    band = None if band is None else _band(band)
    n = sig.values.shape[1]
    fs = sig.sampling_rate
    if resolution_hz is None:
        segment = n
    else:
        res = validation.positive("resolution_hz", resolution_hz, "Hz")
        segment = int(round(fs / res))
        if segment > n:
            raise ValueError(f"resolution_hz={res:g} Hz needs {segment} samples per segment, "
                             f"but the pass has {n} ({n / fs:.3g} s): at best "
                             f"{fs / n:.3g} Hz")
    pad = validation.count("pad", pad, minimum=1, maximum=64)
    f, psd = sps.welch(sig.values, fs=fs, window=window, nperseg=segment,
                       noverlap=segment // 2, nfft=segment * pad, detrend="linear",
                       axis=1)
    if band is not None:
        lo, hi = band
        keep = (f >= lo) & (f <= hi)
        if not keep.any():
            raise ValueError(f"band must hold at least one frequency of the spectrum "
                             f"(0..{f[-1]:.3g} Hz, spacing {f[1] - f[0]:.3g} Hz), got {band}")
        f, psd = f[keep], psd[:, keep]
    return Spectrum(f=f, psd=psd, resolution_hz=fs / segment, window=window, segment=segment,
                    units=sig.units)
