"""Each claim of the seed paper checked against our results, with the numbers behind it.

:func:`check_claims` takes the four cases of the study (``{(pavement, vehicle):
MonteCarloResult}``, e.g. from :meth:`bvi_nb.paper.Calibration.results` or
:func:`bvi_nb.study.run_study`) and returns one row per claim: the claim, the numbers, and
whether it holds. The quantitative readings of qualitative claims are stated in each row.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import savgol_filter

from . import fitting, paper

__all__ = ["check_claims", "format_claims", "oscillation_index", "convergence"]


def oscillation_index(t: np.ndarray, history: np.ndarray, scale: float,
                      window: float = 0.25) -> float:
    """How wiggly a history is: RMS deviation from its local quadratic trend, over ``scale``.

    The trend is a Savitzky-Golay fit (:func:`scipy.signal.savgol_filter`, order 2) over
    ``window`` seconds, so slow rises and falls do not count, oscillations faster than about
    the window do.

    Parameters
    ----------
    t : ndarray (nt,)
        Time [s], uniform.
    history : ndarray (nt,)
        E.g. the SD of a displacement [m].
    scale : float
        Normaliser in the units of ``history`` (e.g. its peak over the crossing).
    window : float
        Trend window [s].
    """
    dt = t[1] - t[0]
    width = max(5, int(round(window / dt)) | 1)
    trend = savgol_filter(history, width, 2, mode="interp")
    return float(np.sqrt(np.mean((history - trend) ** 2)) / scale)


def _thirds(res, o):
    n = res.t.size
    peak = float(np.max(res.std[:, o]))
    first = slice(0, n // 3)
    last = slice(2 * n // 3, n)
    return (oscillation_index(res.t[first], res.std[first, o], peak),
            oscillation_index(res.t[last], res.std[last, o], peak))


def check_claims(results: dict, first_frequency_hz: float | None = None) -> list[dict]:
    """Check every claim of the paper on the four cases.

    Parameters
    ----------
    results : dict
        ``{(pavement, vehicle): MonteCarloResult}`` for pavements "normal", "damaged" and
        vehicles "I", "II", outputs at nodes 10, 38, 59.
    first_frequency_hz : float, optional
        Our bridge's first natural frequency [Hz] (default: the paper bridge's).

    Returns
    -------
    list of dict
        Keys ``claim``, ``reading`` (how we quantified it), ``numbers`` (text), ``holds``.
    """
    rows = []
    nodes = paper.OUTPUT_NODES

    def row(claim, reading, numbers, holds):
        rows.append({"claim": claim, "reading": reading, "numbers": numbers,
                     "holds": bool(holds)})

    # 1. SD larger on damaged pavement
    ratios = {v: [results[("damaged", v)].std[:, o].max() / results[("normal", v)].std[:, o].max()
                  for o in range(3)] for v in paper.VEHICLES}
    row("SD of displacement larger for damaged than normal pavement (Figs 3-4)",
        "peak SD damaged / normal > 1 at every node, both vehicles",
        "; ".join(f"V{v}: " + ", ".join(f"{r:.2f}" for r in ratios[v]) for v in ratios),
        all(r > 1 for v in ratios for r in ratios[v]))

    # 2. Vehicle I SD oscillatory at first, smoother later; Vehicle II smooth and lower
    early_late = {v: [_thirds(results[("damaged", v)], o) for o in range(3)]
                  for v in paper.VEHICLES}
    text = "; ".join(f"V{v} " + ", ".join(f"{a:.3f}->{b:.3f}" for a, b in early_late[v])
                     for v in early_late)
    v1_calmer_later = all(a > b for a, b in early_late["I"])
    row("Vehicle I: SD histories oscillatory at first, smoother later",
        "oscillation index of the damaged-pavement SD (RMS deviation from a 0.25 s "
        "quadratic trend / peak SD), first third -> last third of the crossing; holds if "
        "it falls at every node. Monte Carlo noise alone gives about 1/sqrt(2n) = "
        f"{1 / np.sqrt(2 * len(results[('damaged', 'I')].daf)):.3f}",
        text.split("; ")[0], v1_calmer_later)
    v2_smoother = all(early_late["II"][o][0] < early_late["I"][o][0] for o in range(3))
    v2_lower = all(results[(p, "II")].std[:, o].max() < results[(p, "I")].std[:, o].max()
                   for p in paper.PAVEMENTS for o in range(3))
    row("Vehicle II: SD histories smooth from the start and lower than Vehicle I's",
        "early oscillation index of Vehicle II below Vehicle I's at every node, and peak SD "
        "below Vehicle I's for both pavements",
        text.split("; ")[1], v2_smoother and v2_lower)

    # 3. DAF more widely distributed on damaged pavement
    spread = {v: [np.subtract(*np.percentile(results[("damaged", v)].daf[:, o], [95, 5]))
                  / np.subtract(*np.percentile(results[("normal", v)].daf[:, o], [95, 5]))
                  for o in range(3)] for v in paper.VEHICLES}
    row("DAF more widely distributed for damaged than normal pavement (Figs 5-6)",
        "5-95 % range of DAF damaged / normal > 1 at every node, both vehicles",
        "; ".join(f"V{v}: " + ", ".join(f"{r:.2f}" for r in spread[v]) for v in spread),
        all(r > 1 for v in spread for r in spread[v]))

    # 4. double log-normal describes the DAF well, better than a single log-normal
    better_aic, better_ks, ks_values = 0, 0, []
    total = 0
    for res in results.values():
        for o in range(3):
            daf = res.daf[:, o]
            double = fitting.fit_double_lognormal(daf)
            single = fitting.fit_lognormal(daf)
            total += 1
            better_aic += double.aic < single.aic
            better_ks += double.ks < single.ks
            ks_values.append(double.ks)
    n = len(next(iter(results.values())).daf)
    ks_critical = 1.36 / np.sqrt(n)
    row("A double log-normal describes the DAF distributions well",
        f"KS statistic below the 5 % critical value 1.36/sqrt(n) = {ks_critical:.3f} "
        "in all 12 case-node pairs",
        f"KS {min(ks_values):.3f}..{max(ks_values):.3f}",
        max(ks_values) < ks_critical)
    row("... and better than a single log-normal",
        "lower AIC and lower KS than a single log-normal at every node, vehicle, pavement",
        f"AIC better in {better_aic}/{total}, KS better in {better_ks}/{total}",
        better_aic == total and better_ks == total)

    # 5. Vehicle II means < 1.25, nearly equal along the bridge; Vehicle I ends >> midspan
    v2 = {p: results[(p, "II")].daf.mean(axis=0) for p in paper.PAVEMENTS}
    row("Vehicle II: mean DAF below 1.25",
        "all six Vehicle II means < 1.25",
        "; ".join(f"{p}: " + ", ".join(f"{m:.3f}" for m in v2[p]) for p in v2),
        all(np.all(v2[p] < 1.25) for p in v2))
    row("Vehicle II: mean DAF almost the same everywhere on the bridge",
        "max - min of the three node means < 0.05 for each pavement",
        "; ".join(f"{p}: spread {np.ptp(v2[p]):.3f}" for p in v2),
        all(np.ptp(v2[p]) < 0.05 for p in v2))
    v1 = {p: results[(p, "I")].daf.mean(axis=0) for p in paper.PAVEMENTS}
    ratio = {p: min(v1[p][0], v1[p][2]) / v1[p][1] for p in v1}
    paper_ratio = {p: min(paper.TABLE1[(p, "I")][0], paper.TABLE1[(p, "I")][2])
                   / paper.TABLE1[(p, "I")][1] for p in v1}
    row("Vehicle I: mean DAF much larger near the ends than at midspan",
        f"min(node {nodes[0]}, node {nodes[2]}) / node {nodes[1]} > 1.5 (paper: "
        + ", ".join(f"{paper_ratio[p]:.2f}" for p in paper_ratio) + ")",
        "; ".join(f"{p}: ratio {ratio[p]:.2f}" for p in ratio),
        all(r > 1.5 for r in ratio.values()))

    # 6. mean DAF with roughness vs smooth DAF (the paper says they should be equal)
    diffs = {(p, v): res.daf.mean(axis=0) - res.smooth_daf for (p, v), res in results.items()}
    mean_of_max_vs_max_of_mean = {
        case: float(np.max(np.abs(res.mean[:, 1])) / np.max(np.abs(res.static[:, 1])))
        for case, res in results.items()}
    row("Mean DAF with roughness equals the smooth-surface DAF (paper's statement)",
        "mean over samples of max|w| vs max|w| of the smooth run; the mean *history* "
        "does tend to the smooth one (linear system), but the maximum is not linear",
        "; ".join(f"{p}/V{v}: +{d.min():.2f}..+{d.max():.2f}" for (p, v), d in diffs.items())
        + " (DAF of the mean history at node 38: "
        + ", ".join(f"{m:.2f}" for m in mean_of_max_vs_max_of_mean.values()) + ")",
        all(np.all(np.abs(d) < 0.01) for d in diffs.values()))

    # 7. fundamental frequency and the design-code DAF range
    f1 = first_frequency_hz if first_frequency_hz is not None else float(
        paper.bridge().frequencies(1)[0])
    row("Fundamental frequency of the bridge 3.45 Hz",
        "our reconstructed bridge's first frequency (span calibrated to it)",
        f"{f1:.3f} Hz", abs(f1 / paper.FIRST_FREQUENCY_HZ - 1) < 0.005)
    v2_all = np.concatenate([v2[p] for p in v2])
    row("Design codes give DAF 1.08-1.8 for this bridge; the moving oscillator agrees",
        "Vehicle II mean DAFs within [1.08, 1.8]; Vehicle I means outside it",
        f"Vehicle II {v2_all.min():.3f}..{v2_all.max():.3f}; Vehicle I "
        f"{min(v.min() for v in v1.values()):.2f}..{max(v.max() for v in v1.values()):.2f}",
        bool(np.all((v2_all >= 1.08) & (v2_all <= 1.8))))
    return rows


def format_claims(rows: list[dict], width: int = 72) -> str:
    """The claims table as text: verdict, claim, reading and numbers."""
    lines = []
    for i, r in enumerate(rows, 1):
        verdict = "holds" if r["holds"] else "DOES NOT HOLD"
        lines.append(f"{i:2d}. [{verdict}] {r['claim']}")
        lines.append(f"      test: {r['reading']}")
        lines.append(f"      ours: {r['numbers']}")
    return "\n".join(lines)


def convergence(base: dict, variant: dict) -> float:
    """Largest relative change of a mean DAF between two Table 1s ``{case: (3,) means}``."""
    return float(max(np.max(np.abs(np.asarray(variant[c]) / np.asarray(base[c]) - 1))
                     for c in base))
