"""Command line: ``bvi-nb paper`` reproduces the seed paper's study to files and figures."""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from . import __version__

OUTPUT_FILES = ("table1.csv", "summary.json")


@contextmanager
def _executor(kind: str, workers: int):
    """Yield a concurrent.futures.Executor (or None) for ``--executor``."""
    if kind == "none":
        yield None
    elif kind == "processes":
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=workers) as pool:
            yield pool
    elif kind == "dask-local":
        try:
            from distributed import Client, LocalCluster
        except ImportError as err:  # pragma: no cover - optional extra
            raise SystemExit(
                "--executor dask-local needs dask.distributed: "
                "python -m pip install -e \".[parallel]\"") from err
        import dask

        # dask's workers default to MALLOC_TRIM_THRESHOLD_=65536, which slows the solver's
        # per-step allocations by ~40 % (measured); leave malloc at its default
        with dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_":
                              None}):
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   host="127.0.0.1", dashboard_address=None)
        with cluster, Client(cluster) as client:
            yield client.get_executor()
    else:  # pragma: no cover - argparse restricts choices
        raise SystemExit(f"unknown executor {kind!r}")


def _paper(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import fitting, paper, plots, study
    from .montecarlo import describe

    out = Path(args.out)
    existing = [out / name for name in OUTPUT_FILES if (out / name).exists()]
    if existing and not args.overwrite:
        print(f"error: {existing[0]} exists from an earlier run; pass --overwrite to replace "
              f"the results in {out}/ or choose another --out", file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    cases_dir = out / "cases"
    cases_dir.mkdir(exist_ok=True)
    workers = args.workers or os.cpu_count() or 1
    presets = {"normal": args.normal or args.preset, "damaged": args.damaged or args.preset}
    for name, preset in presets.items():
        try:
            paper.pavement(name, preset)
        except ValueError as err:
            print(f"error: --{name} {preset!r}: {err}", file=sys.stderr)
            return 2
    started = time.perf_counter()
    bridge = paper.bridge(damping=args.preset)
    results = {}
    with _executor(args.executor, workers) as executor:
        chunk = args.chunk_size
        if chunk is None and executor is not None:
            chunk = max(1, -(-args.samples // (2 * workers)))
        for pavement, vehicle in study.CASES:
            name = f"{pavement}_vehicle_{vehicle}"
            if not args.quiet:
                print(f"case {name}: {args.samples} samples", flush=True)
            checkpoint = cases_dir / f"{name}.checkpoint.npz"
            res = study.run_case(pavement, vehicle, n_samples=args.samples, seed=args.seed,
                                 n_modes=args.n_modes, chunk_size=chunk, executor=executor,
                                 progress=not args.quiet, bridge=bridge,
                                 checkpoint=checkpoint, preset=presets[pavement])
            res.save(cases_dir / f"{name}.npz", overwrite=True)
            checkpoint.unlink(missing_ok=True)
            results[(pavement, vehicle)] = res

    rows = study.table1(results)
    study.write_table1_csv(rows, out / "table1.csv")
    figures = []

    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    plots.plot_psd({f"{p} ({presets[p]}, ISO {paper.pavement(p, presets[p]).iso_class()})":
                    paper.pavement(p, presets[p]) for p in paper.PAVEMENTS}, ax=ax)
    ax.set_title("Roughness PSDs of the paper's pavements")
    figures.append(_save(fig, out / "fig_roughness_psd.png"))
    fig, ax = plt.subplots(figsize=(8, 4), constrained_layout=True)
    plots.plot_mesh(bridge, ax=ax, lane_y=paper.LANE_Y, nodes=paper.OUTPUT_NODES)
    figures.append(_save(fig, out / "fig2_mesh.png"))
    for number, vehicle in ((3, "I"), (4, "II")):
        by_pavement = {p: results[(p, vehicle)] for p in paper.PAVEMENTS}
        axes = plots.plot_statistics(by_pavement, title=f"Fig. {number}: Vehicle {vehicle}")
        figures.append(_save(axes[0, 0].figure, out / f"fig{number}_vehicle_{vehicle}.png"))
    fits_summary = {}
    for number, vehicle in ((5, "I"), (6, "II")):
        by_pavement = {p: results[(p, vehicle)] for p in paper.PAVEMENTS}
        fits = {}
        for p, res in by_pavement.items():
            if res.n_samples < fitting.MIN_SAMPLES_MIXTURE:
                continue  # too few samples for a mixture fit: histograms only
            for o, label in enumerate(res.output_labels):
                fit = fitting.fit_double_lognormal(res.daf[:, o])
                fits[(p, o)] = fit
                fits_summary[f"{p}/vehicle {vehicle}/{label}"] = {
                    "weight": fit.weight.tolist(), "mu": fit.mu.tolist(),
                    "sigma": fit.sigma.tolist(), "ks": fit.ks, "aic": fit.aic}
        axes = plots.plot_daf_histograms(by_pavement, fits,
                                         title=f"Fig. {number}: DAF, Vehicle {vehicle}")
        figures.append(_save(axes[0, 0].figure,
                             out / f"fig{number}_daf_vehicle_{vehicle}.png"))

    import scipy

    summary = {
        "first_frequency_hz": float(bridge.frequencies(1)[0]),
        "preset": args.preset,
        "bridge": describe(bridge),
        "span_m": float(bridge.length),
        "samples": args.samples,
        "seed": args.seed,
        "pavements": {p: {"preset": presets[p], **describe(paper.pavement(p, presets[p]))}
                      for p in paper.PAVEMENTS},
        "n_modes": "full FE" if args.n_modes is None else args.n_modes,
        "executor": args.executor,
        "workers": workers if args.executor != "none" else 1,
        "seconds_elapsed": round(time.perf_counter() - started, 2),
        "dt_s": {f"{p}/{v}": r.inputs["dt"] for (p, v), r in results.items()},
        "table1": rows,
        "double_lognormal_fits": fits_summary,
        "figures": [f.name for f in figures],
        "versions": {"bvi_nb": __version__, "python": platform.python_version(),
                     "numpy": np.__version__, "scipy": scipy.__version__},
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    if not args.quiet:
        print(study.format_table1(rows))
        print(f"wrote {out}/table1.csv, summary.json, {len(figures)} figures and "
              f"cases/*.npz in {summary['seconds_elapsed']:.1f} s")
    return 0


def _calibrate(args: argparse.Namespace) -> int:
    """``bvi-nb calibrate``: rerun the joint fit behind ``paper.PRESETS`` to a JSON record."""
    from . import paper

    out = Path(args.out)
    if out.exists() and not args.overwrite:
        print(f"error: {out} exists; pass --overwrite to replace it", file=sys.stderr)
        return 2
    started = time.perf_counter()
    with _executor(args.executor, args.workers or os.cpu_count() or 1) as executor:
        result = paper.calibrate(n_samples=args.samples, seed=args.seed, n_modes=args.n_modes,
                                 executor=executor)
    record = result.to_dict()
    record["n_modes"] = "full FE" if args.n_modes is None else args.n_modes
    record["seconds_elapsed"] = round(time.perf_counter() - started, 1)
    record["command"] = (f"bvi-nb calibrate --samples {args.samples} --seed {args.seed}"
                         + ("" if args.n_modes is None else f" --n-modes {args.n_modes}"))
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + f".{os.getpid()}.tmp")
    tmp.write_text(json.dumps(record, indent=1) + "\n")
    os.replace(tmp, out)
    if not args.quiet:
        print(f"f2 = {result.f2_hz:.4g} Hz, a = {result.a}; wrote {out} in "
              f"{record['seconds_elapsed']} s")
    return 0


def _sensitivity(args: argparse.Namespace) -> int:
    """``bvi-nb sensitivity``: the documented one-change variants of the paper preset."""
    from . import study

    out = Path(args.out)
    if out.exists() and not args.overwrite:
        print(f"error: {out} exists; pass --overwrite to replace it", file=sys.stderr)
        return 2
    started = time.perf_counter()
    variants = study.sensitivity_variants(args.preset)
    with _executor(args.executor, args.workers or os.cpu_count() or 1) as executor:
        rows = study.sensitivity(variants, n_samples=args.samples, seed=args.seed,
                                 preset=args.preset, executor=executor)
    record = {"preset": args.preset, "n_samples": args.samples, "seed": args.seed,
              "seconds_elapsed": round(time.perf_counter() - started, 1),
              "command": f"bvi-nb sensitivity --samples {args.samples} --seed {args.seed} "
                         f"--preset {args.preset}",
              "rows": study.sensitivity_record(rows)}
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + f".{os.getpid()}.tmp")
    tmp.write_text(json.dumps(record, indent=1) + "\n")
    os.replace(tmp, out)
    if not args.quiet:
        print(study.format_sensitivity(rows))
    return 0


def _save(fig, path: Path) -> Path:
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def build_parser() -> argparse.ArgumentParser:
    """The ``bvi-nb`` argument parser."""
    parser = argparse.ArgumentParser(
        prog="bvi-nb", description="Bridge-vehicle interaction random vibration (bvi_nb).")
    parser.add_argument("--version", action="version", version=f"bvi_nb {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser(
        "paper", help="reproduce the seed paper's study (Table 1, Figs 2-6) to files",
        description="Run the Monte Carlo study of Song, Biondini & Bergman for Vehicles I "
                    "and II on normal and damaged pavement and write table1.csv, "
                    "summary.json, PNG figures and per-case .npz results.")
    p.add_argument("--samples", type=int, default=1000,
                   help="roughness samples per case (default: 1000, as the paper)")
    p.add_argument("--seed", type=int, default=None,
                   help="root seed; sample k uses SeedSequence(seed) child k "
                        "(default: bvi_nb.paper.SEED)")
    p.add_argument("--out", default="results", help="output folder (default: results/)")
    p.add_argument("--executor", choices=("processes", "dask-local", "none"),
                   default="processes",
                   help="where chunks run: a local process pool (default), a dask "
                        "LocalCluster (needs the 'parallel' extra) or this process; the "
                        "numbers are identical for all three")
    p.add_argument("--workers", type=int, default=None,
                   help="worker processes (default: number of CPUs)")
    p.add_argument("--chunk-size", type=int, default=None,
                   help="samples per batched time march (default: spread over workers)")
    p.add_argument("--n-modes", type=int, default=None,
                   help="bridge modes retained (default: all, the full FE model)")
    p.add_argument("--preset", choices=("calibrated", "literal"), default="calibrated",
                   help="the paper's unknowns (bridge damping and pavement levels): "
                        "'calibrated' (default: Rayleigh 2%% at 3.45 Hz and the fitted f2, "
                        "pavements fitted jointly) or 'literal' (Rayleigh 2%% in modes 1 and "
                        "2, pavements fitted at that damping); see bvi_nb.paper.PRESETS")
    for name, honda_name in (("normal", "ordinary"), ("damaged", "damaged")):
        p.add_argument(f"--{name}", default=None, metavar="PRESET",
                       help=f"roughness of the paper's {name} pavement (default: --preset's): "
                            "'calibrated' or 'literal' (fitted to the paper's Table 1), "
                            "'honda' (uncalibrated Honda "
                            f"'{honda_name}'), a Honda condition ('very good', 'good', "
                            "'ordinary', 'damaged') or an ISO 8608 class A-H")
    p.add_argument("--overwrite", action="store_true",
                   help="replace results of an earlier run in --out")
    p.add_argument("--quiet", action="store_true", help="no progress bars or table")

    c = sub.add_parser(
        "calibrate", help="refit the paper's unknowns (damping f2, pavement levels) to Table 1",
        description="Joint least-squares fit of the second Rayleigh frequency f2 and the two "
                    "pavements' roughness coefficients to the paper's Table 1 "
                    "(bvi_nb.paper.calibrate); writes the profile over f2 as JSON.")
    c.add_argument("--samples", type=int, default=1000, help="samples per run (default 1000)")
    c.add_argument("--seed", type=int, default=None, help="root seed (default paper.SEED)")
    c.add_argument("--n-modes", type=int, default=None, help="modes (default: full FE model)")
    c.add_argument("--executor", choices=("processes", "none"), default="processes",
                   help="a local process pool (default) or this process")
    c.add_argument("--workers", type=int, default=None, help="worker processes (default: CPUs)")
    c.add_argument("--out", default="calibration.json", help="output JSON file")
    c.add_argument("--overwrite", action="store_true", help="replace an existing --out")
    c.add_argument("--quiet", action="store_true", help="no summary line")

    v = sub.add_parser(
        "sensitivity", help="Table 1 under one-change variants of the paper preset",
        description="Approach, diaphragm, lane, cut-offs, torsional mass, mesh and convergence "
                    "variants of the calibrated preset (bvi_nb.study.sensitivity_variants); "
                    "writes the rows as JSON and prints the table.")
    v.add_argument("--samples", type=int, default=1000, help="samples per run (default 1000)")
    v.add_argument("--seed", type=int, default=None, help="root seed (default paper.SEED)")
    v.add_argument("--preset", choices=("calibrated", "literal"), default="calibrated")
    v.add_argument("--executor", choices=("processes", "none"), default="processes")
    v.add_argument("--workers", type=int, default=None, help="worker processes (default: CPUs)")
    v.add_argument("--out", default="sensitivity.json", help="output JSON file")
    v.add_argument("--overwrite", action="store_true", help="replace an existing --out")
    v.add_argument("--quiet", action="store_true", help="do not print the table")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``bvi-nb`` command."""
    args = build_parser().parse_args(argv)
    if args.command == "paper":
        from . import paper

        if args.seed is None:
            args.seed = paper.SEED
        if args.samples < 1:
            print("error: --samples must be >= 1", file=sys.stderr)
            return 2
        return _paper(args)
    if args.command == "calibrate":
        from . import paper

        if args.seed is None:
            args.seed = paper.SEED
        if args.samples < 2:
            print("error: --samples must be >= 2", file=sys.stderr)
            return 2
        return _calibrate(args)
    if args.command == "sensitivity":
        from . import paper

        if args.seed is None:
            args.seed = paper.SEED
        if args.samples < 2:
            print("error: --samples must be >= 2", file=sys.stderr)
            return 2
        return _sensitivity(args)
    return 2  # pragma: no cover


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
