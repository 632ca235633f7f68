"""Fractiles (characteristic values) of the DAF with bootstrap confidence intervals.

Design codes work with characteristic values -- the DAF exceeded with a small
probability -- rather than the mean. :func:`daf_fractiles` gives the empirical fractiles of
a Monte Carlo's DAF samples at each output, their bootstrap percentile confidence
intervals, and the same fractiles of the fitted double log-normal
(:func:`bvi_nb.fitting.fit_double_lognormal`), whose tail is what a user extrapolating from
the fit would use.

Empirical fractile: ``numpy.quantile``'s default (linear interpolation between order
statistics, Hyndman & Fan type 7). Bootstrap (Efron & Tibshirani 1993, ch. 13): resample
the ``n`` DAFs with replacement ``n_bootstrap`` times from
``numpy.random.default_rng(SeedSequence(seed))``, take the same fractile of each resample
and report the ``(1 - confidence)/2`` and ``(1 + confidence)/2`` percentiles of these, and
their standard deviation as the fractile's standard error. The
percentile interval of the ``p``-fractile is only meaningful when the tail beyond it holds
enough samples: :attr:`DAFFractiles.n_tail` gives ``n (1 - p)``; below ~10 the interval is
too narrow (it cannot reach beyond the largest sample).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from . import validation
from .fitting import MIN_SAMPLES_MIXTURE, fit_double_lognormal

__all__ = ["FRACTILES", "DAFFractiles", "bootstrap_bytes", "daf_fractiles"]

#: The fractiles reported by default (probabilities of non-exceedance).
FRACTILES = (0.5, 0.9, 0.95, 0.99, 0.999)
#: Bootstrap replicates resampled at once (bounds the memory).
_BLOCK_BYTES = 32 * 2**20


@dataclass(frozen=True, eq=False)
class DAFFractiles:
    """Fractiles of the DAF (dimensionless) per output, shape (n_probabilities, n_outputs).

    Attributes
    ----------
    probabilities : ndarray (n_p,)
        Non-exceedance probabilities ``p``.
    value : ndarray (n_p, n_outputs)
        Empirical fractiles.
    low, high : ndarray (n_p, n_outputs)
        Bootstrap percentile confidence interval.
    standard_error : ndarray (n_p, n_outputs)
        Bootstrap standard error of each fractile: the standard deviation (``ddof=1``) of the
        ``n_bootstrap`` resampled fractiles (Efron & Tibshirani 1993, ch. 6).
    fitted : ndarray (n_p, n_outputs) or None
        Fractiles of the double log-normal fitted to each output's DAFs.
    confidence : float
    n_samples, n_bootstrap : int
    output_labels : tuple of str
    """

    probabilities: np.ndarray
    value: np.ndarray
    low: np.ndarray
    high: np.ndarray
    fitted: np.ndarray | None
    confidence: float
    n_samples: int
    n_bootstrap: int
    output_labels: tuple[str, ...]
    standard_error: np.ndarray | None = None

    @property
    def n_tail(self) -> np.ndarray:
        """Expected number of samples above each fractile, ``n (1 - p)``."""
        return self.n_samples * (1.0 - self.probabilities)

    def rows(self) -> list[dict]:
        """One JSON-ready record per output and probability."""
        out = []
        for o, label in enumerate(self.output_labels):
            for i, p in enumerate(self.probabilities):
                row = {"output": label, "p": float(p), "daf": float(self.value[i, o]),
                       "low": float(self.low[i, o]), "high": float(self.high[i, o]),
                       "confidence": self.confidence}
                if self.fitted is not None:
                    row["double_lognormal"] = float(self.fitted[i, o])
                out.append(row)
        return out


def bootstrap_bytes(n_samples: int, n_probabilities: int, n_bootstrap: int) -> int:
    """Bytes :func:`daf_fractiles` allocates for one output's bootstrap: the
    ``(n_probabilities, n_bootstrap)`` fractiles of the resamples and the copy that
    ``numpy.quantile`` sorts, plus one block of resamples (indices and values, at most
    ``_BLOCK_BYTES``) and its sorted copy."""
    block = max(1, min(n_bootstrap, _BLOCK_BYTES // (16 * n_samples)))
    return int(2 * 8 * n_probabilities * n_bootstrap + 3 * 8 * block * n_samples)


def _bootstrap(x: np.ndarray, p: np.ndarray, n_bootstrap: int, rng) -> np.ndarray:
    """Fractiles ``p`` of ``n_bootstrap`` resamples of ``x``: (n_p, n_bootstrap)."""
    n = x.size
    block = max(1, min(n_bootstrap, _BLOCK_BYTES // (16 * n)))
    out = np.empty((p.size, n_bootstrap))
    for b0 in range(0, n_bootstrap, block):
        m = min(block, n_bootstrap - b0)
        resample = x[rng.integers(0, n, size=(m, n))]
        out[:, b0:b0 + m] = np.quantile(resample, p, axis=1)
    return out


def daf_fractiles(
    daf,
    probabilities: Sequence[float] = FRACTILES,
    *,
    n_bootstrap: int = 1000,
    confidence: float = 0.95,
    seed: int = 0,
    fit: bool = True,
    output_labels: Sequence[str] | None = None,
) -> DAFFractiles:
    """Empirical DAF fractiles with bootstrap confidence intervals, and the fit's fractiles.

    Parameters
    ----------
    daf : ndarray (n_samples, n_outputs) or MonteCarloResult
        DAF samples (dimensionless, > 0); a result's ``daf`` and labels are used.
    probabilities : sequence of float
        Non-exceedance probabilities in (0, 1).
    n_bootstrap : int
        Bootstrap resamples, >= 2; their memory (:func:`bootstrap_bytes`) is checked against
        :func:`bvi_nb.validation.check_memory` before anything is allocated.
    confidence : float
        Confidence level of the intervals, in (0, 1).
    seed : int
        Root seed of the bootstrap (``SeedSequence(seed)``; one stream per output), >= 0.
    fit : bool
        Also fit the double log-normal to each output and give its fractiles.
    output_labels : sequence of str, optional
        Labels (default ``"output 0"``, ... or the result's).

    Returns
    -------
    DAFFractiles
    """
    labels = getattr(daf, "output_labels", None) if output_labels is None else output_labels
    daf = validation.array("daf", getattr(daf, "daf", daf))
    if daf.ndim == 1:
        daf = daf[:, None]
    if daf.ndim != 2 or daf.shape[0] < 2 or not np.all(np.isfinite(daf)) or np.any(daf <= 0):
        raise ValueError(f"daf must be finite positive values of shape (n_samples >= 2, "
                         f"n_outputs), got shape {daf.shape}")
    p = validation.array("probabilities", probabilities).ravel()
    if p.size == 0 or np.any(~np.isfinite(p)) or np.any(p <= 0) or np.any(p >= 1):
        raise ValueError(f"probabilities must lie in (0, 1), got {probabilities!r}")
    n_bootstrap = validation.count("n_bootstrap", n_bootstrap, minimum=2)
    confidence = validation.probability("confidence", confidence)
    seed = validation.seed("seed", seed)
    fit = validation.boolean("fit", fit)
    if labels is not None:
        validation.labels("output_labels", labels)
    if fit and daf.shape[0] < MIN_SAMPLES_MIXTURE:
        raise ValueError(f"fit=True fits a double log-normal, which needs at least "
                         f"{MIN_SAMPLES_MIXTURE} samples; daf has {daf.shape[0]} (pass "
                         "fit=False for the empirical fractiles alone)")
    labels = tuple(labels) if labels is not None else tuple(
        f"output {o}" for o in range(daf.shape[1]))
    if len(labels) != daf.shape[1]:
        raise ValueError(f"{len(labels)} output_labels for {daf.shape[1]} outputs")
    validation.check_memory(
        f"daf_fractiles with n_bootstrap={n_bootstrap} ({p.size} probabilities, "
        f"{daf.shape[0]} samples)", bootstrap_bytes(daf.shape[0], p.size, n_bootstrap),
        hint="use fewer bootstrap resamples (1000 to 10000 give the percentile interval to "
             "about 1 %)")
    streams = np.random.SeedSequence(seed).spawn(daf.shape[1])
    value = np.quantile(daf, p, axis=0)
    low, high, se = np.empty_like(value), np.empty_like(value), np.empty_like(value)
    alpha = 0.5 * (1.0 - confidence)
    for o in range(daf.shape[1]):
        boot = _bootstrap(daf[:, o], p, n_bootstrap, np.random.default_rng(streams[o]))
        low[:, o], high[:, o] = np.quantile(boot, [alpha, 1.0 - alpha], axis=1)
        se[:, o] = boot.std(axis=1, ddof=1)
    fitted = None
    if fit:
        fitted = np.stack([np.asarray(fit_double_lognormal(daf[:, o]).ppf(p), dtype=float)
                           for o in range(daf.shape[1])], axis=1)
    return DAFFractiles(probabilities=p, value=value, low=low, high=high, fitted=fitted,
                        confidence=float(confidence), n_samples=int(daf.shape[0]),
                        n_bootstrap=int(n_bootstrap), output_labels=labels,
                        standard_error=se)
