"""The seed paper's Monte Carlo study (Figs 3-6, Table 1) as a few functions.

Four cases -- the paper's Vehicles I and II (:data:`bvi_nb.paper.VEHICLES`) on its
"normal" and "damaged" pavements (:func:`bvi_nb.paper.pavement`: calibrated to the paper's
Table 1 by default, or a named Honda/ISO preset) -- crossing the paper
bridge (:func:`bvi_nb.paper.bridge`) at 10 m/s on the lane ``y = 3.201 m``, outputs at the
paper's nodes 10, 38 and 59. All four cases use the same root seed: the two pavements then
share their random phases (common random numbers), which sharpens the normal-versus-damaged
comparison without biasing either.
"""

from __future__ import annotations

import csv
import os
from concurrent.futures import Executor
from pathlib import Path

import numpy as np

from . import montecarlo, paper

__all__ = ["CASES", "run_case", "run_study", "table1", "format_table1", "write_table1_csv",
           "TABLE1_COLUMNS"]

#: (pavement, vehicle) pairs in the order of the paper's Table 1.
CASES: tuple[tuple[str, str], ...] = tuple(
    (pavement, vehicle) for pavement in paper.PAVEMENTS for vehicle in paper.VEHICLES)
#: Columns of ``table1.csv``.
TABLE1_COLUMNS = ("pavement", "vehicle", "node", "daf_mean", "daf_std", "paper_daf_mean",
                  "rel_diff")


def run_case(
    pavement: str,
    vehicle: str,
    *,
    n_samples: int = paper.N_SAMPLES,
    seed: int = paper.SEED,
    n_modes: int | None = None,
    dt: float | None = None,
    chunk_size: int | None = None,
    executor: Executor | None = None,
    progress: bool = True,
    bridge=None,
    psd=None,
    checkpoint: str | os.PathLike | None = None,
    preset: str | None = None,
) -> montecarlo.MonteCarloResult:
    """One case of the study.

    Parameters
    ----------
    pavement : {"normal", "damaged"}
    vehicle : {"I", "II"}
    n_samples, seed, n_modes, dt, chunk_size, executor, progress, checkpoint
        As for :func:`bvi_nb.montecarlo.run` (``n_modes=None``: full FE model).
    bridge : Bridge, optional
        Default :func:`bvi_nb.paper.bridge`.
    psd : optional
        Roughness PSD [m^3/cycle] replacing the pavement (for sensitivity studies); default
        ``paper.pavement(pavement, preset)``.
    preset : str, optional
        Pavement preset for :func:`bvi_nb.paper.pavement` (default: calibrated).
    """
    if vehicle not in paper.VEHICLES:
        raise ValueError(f"unknown vehicle {vehicle!r}; choose one of {list(paper.VEHICLES)}")
    return montecarlo.run(
        paper.bridge() if bridge is None else bridge,
        paper.VEHICLES[vehicle],
        paper.pavement(pavement, preset) if psd is None else psd,
        n_samples=n_samples, seed=seed, speed=paper.SPEED, lane_y=paper.LANE_Y,
        nodes=paper.OUTPUT_NODES, dt=dt, n_modes=n_modes, chunk_size=chunk_size,
        executor=executor, progress=progress, checkpoint=checkpoint,
    )


def run_study(
    *,
    n_samples: int = paper.N_SAMPLES,
    seed: int = paper.SEED,
    cases: tuple[tuple[str, str], ...] = CASES,
    **options,
) -> dict[tuple[str, str], montecarlo.MonteCarloResult]:
    """Run every case; ``options`` go to :func:`run_case`. Keys are (pavement, vehicle)."""
    bridge = options.pop("bridge", None) or paper.bridge()
    return {case: run_case(*case, n_samples=n_samples, seed=seed, bridge=bridge, **options)
            for case in cases}


def table1(results: dict[tuple[str, str], montecarlo.MonteCarloResult]) -> list[dict]:
    """Rows of Table 1: mean and SD of the DAF per (pavement, vehicle, node), with the
    paper's value, the smooth-surface DAF and the standard error of our mean."""
    rows = []
    for (pavement, vehicle), res in results.items():
        paper_values = paper.TABLE1.get((pavement, vehicle))
        for o, label in enumerate(res.output_labels):
            node = int(label.split()[-1]) if label.startswith("node") else label
            daf = res.daf[:, o]
            paper_value = None
            if paper_values is not None and node in paper.OUTPUT_NODES:
                paper_value = paper_values[paper.OUTPUT_NODES.index(node)]
            rows.append({
                "pavement": pavement, "vehicle": vehicle, "node": node,
                "daf_mean": float(daf.mean()), "daf_std": float(daf.std(ddof=1)),
                "paper_daf_mean": paper_value,
                "daf_se": float(daf.std(ddof=1) / np.sqrt(daf.size)),
                "smooth_daf": float(res.smooth_daf[o]),
            })
    return rows


def format_table1(rows: list[dict]) -> str:
    """Table 1 as fixed-width text: ours, the paper's and the relative difference."""
    lines = [f"{'pavement':<9} {'vehicle':<7} {'node':>4} {'ours':>6} {'+-SE':>6} "
             f"{'paper':>6} {'diff %':>7} {'smooth':>7}"]
    for r in rows:
        paper_value = r["paper_daf_mean"]
        diff = "" if paper_value is None else f"{100 * (r['daf_mean'] / paper_value - 1):7.1f}"
        paper_text = "" if paper_value is None else f"{paper_value:6.2f}"
        lines.append(f"{r['pavement']:<9} {r['vehicle']:<7} {r['node']:>4} "
                     f"{r['daf_mean']:6.2f} {r['daf_se']:6.2f} {paper_text:>6} {diff:>7} "
                     f"{r['smooth_daf']:7.2f}")
    return "\n".join(lines)


def write_table1_csv(rows: list[dict], path: str | os.PathLike) -> Path:
    """Write ``table1.csv`` with :data:`TABLE1_COLUMNS` (DAF rounded to 4 decimals).

    ``rel_diff`` is ``ours / paper - 1`` (empty where the paper gives no value).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(TABLE1_COLUMNS)
        for r in rows:
            paper_value = r["paper_daf_mean"]
            writer.writerow([r["pavement"], r["vehicle"], r["node"], f"{r['daf_mean']:.4f}",
                             f"{r['daf_std']:.4f}", "" if paper_value is None else paper_value,
                             "" if paper_value is None
                             else f"{r['daf_mean'] / paper_value - 1:.4f}"])
    return path
