"""Monte Carlo by superposition: samples as combinations of marched harmonic responses.

With linear contact a sample's response is the smooth response plus a linear function of
its profile. :func:`bvi_nb.roughness.sample` writes the profile of sample ``k`` as
``r = sum_n A_n (cos phi_n cos(2 pi f_n x) - sin phi_n sin(2 pi f_n x))`` on the series
grid ``f_n = n / (2 N dx)`` with the phases ``phi`` of ``SeedSequence(seed)``'s child
``k``. Marching ``cos(2 pi f_n x)`` and ``sin(2 pi f_n x)`` once for every ``n`` with
``A_n > 0`` gives the basis ``B`` (rows: harmonics; columns: every step of every output
and tyre force), and sample ``k`` is ``w = w_smooth + z_k B`` with ``z_k = (A cos phi,
-A sin phi)``: the same sample as the march, to rounding. Two tracks
(:func:`bvi_nb.roughness.sample_tracks`) add right-track harmonics, with coefficients
``A (rho cos phi + sqrt(1 - rho^2) cos psi)`` and the same for ``sin``.

Cost: ``2 K`` single-sample marches for the basis (``4 K`` with two tracks), ``K`` the
number of series terms inside the PSD band, then one product of ``2 K`` coefficients with
``B`` per sample (BLAS ``gemm`` in blocks of :data:`BLOCK` samples). Blocks are aligned on
the absolute sample index and padded with zero rows, so a sample's numbers never depend on
``n_samples`` or ``chunk_size``.
"""

from __future__ import annotations

import numpy as np

from . import validation
from .moments import harmonic_responses, track_coherence
from .roughness import _phases, _phases_extra, amplitudes, default_n_terms, frequencies, sample

__all__ = ["BLOCK", "basis", "samples"]

#: Samples per coefficient-times-basis product (fixed: the numbers depend on it).
BLOCK = 64


def _two_tracks(coherence) -> bool:
    return coherence is not None and not (isinstance(coherence, str)
                                          and coherence == "identical")


def basis(bridge, vehicle, psd, *, crossing_kwargs: dict, smooth, path_length: float,
          dx: float, n_terms: int | None, coherence=None, track: float | None = None):
    """Basis responses of every series term of :func:`bvi_nb.roughness.sample`.

    Returns
    -------
    dict
        ``B`` (n_basis, nt * (n_outputs + n_wheels)) [m or N per m of roughness],
        ``f`` (K,) [cycle/m], ``amp`` (K,) [m], ``keep`` (K,) term indices, ``n_terms``,
        ``rho`` (K,) or ``None``, ``base`` (nt, n_outputs + n_wheels) smooth response.
    """
    n_terms = default_n_terms(psd, path_length, dx) if n_terms is None else int(n_terms)
    x = sample(psd, length=path_length, dx=dx, n_samples=1, seed=0, n_terms=n_terms).x
    amp_all = amplitudes(psd, n_terms, dx)
    keep = np.flatnonzero(amp_all > 0)
    f = frequencies(n_terms, dx)[keep]
    two = _two_tracks(coherence)
    base = np.concatenate([smooth.displacement[0], smooth.tyre_force[0]], axis=1)
    n_basis = (4 if two else 2) * keep.size
    validation.check_memory(
        f"a superposition basis of {n_basis} harmonic responses x {base.size} values",
        8.0 * n_basis * base.size * 1.5,
        hint="use method='march', fewer outputs, a shorter n_terms or a coarser dt")
    sides = ("left", "right") if two else (None,)
    parts = [harmonic_responses(bridge, vehicle, crossing_kwargs, smooth, f, x, psd.f_max,
                                side).reshape(2 * keep.size, base.size) for side in sides]
    rho = track_coherence(psd, coherence, f, track) if two else None
    return {"B": np.vstack(parts) if two else parts[0], "f": f, "amp": amp_all[keep],
            "keep": keep, "n_terms": n_terms, "rho": rho, "base": base}


def _coefficients(b: dict, seed: int, start: int, count: int) -> np.ndarray:
    """Coefficients ``z`` (BLOCK, n_basis) of samples ``start .. start+count-1`` (padded)."""
    amp, keep, n_terms = b["amp"], b["keep"], b["n_terms"]
    phi = _phases(seed, start, count, n_terms)[:, keep]
    parts = [amp * np.cos(phi), -amp * np.sin(phi)]
    if b["rho"] is not None:
        psi = _phases_extra(seed, start, count, n_terms)[:, keep]
        rho = b["rho"]
        other = np.sqrt(1.0 - rho**2)
        parts += [amp * (rho * np.cos(phi) + other * np.cos(psi)),
                  -amp * (rho * np.sin(phi) + other * np.sin(psi))]
    z = np.zeros((BLOCK, b["B"].shape[0]))
    z[:count] = np.hstack(parts)
    return z


def samples(b: dict, *, seed: int, first: int, count: int, n_outputs: int):
    """Yield ``(start, displacement, tyre_force)`` per block of samples ``first..``.

    ``displacement`` is (m, nt, n_outputs) [m], ``tyre_force`` (m, nt, n_wheels) [N].
    ``first`` must be a multiple of :data:`BLOCK`.
    """
    if first % BLOCK:
        raise ValueError(f"first must be a multiple of BLOCK={BLOCK}, got {first}")
    nt = b["base"].shape[0]
    for start in range(first, first + count, BLOCK):
        m = min(BLOCK, first + count - start)
        values = _coefficients(b, seed, start, m) @ b["B"]
        values = values[:m].reshape(m, nt, -1) + b["base"]
        yield start, values[:, :, :n_outputs], values[:, :, n_outputs:]
