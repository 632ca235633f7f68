"""Command line: ``bvi-nb paper`` reproduces the seed paper's study to files and figures."""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from . import __version__

OUTPUT_FILES = ("table1.csv", "summary.json")


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line on stderr (exit code 2)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


@contextmanager
def _executor(kind: str, workers: int):
    """Yield a concurrent.futures.Executor (or None) for ``--executor``."""
    if kind == "none":
        yield None
    elif kind == "processes":
        from concurrent.futures import ProcessPoolExecutor

        from .montecarlo import exit_with_parent

        with ProcessPoolExecutor(max_workers=workers, initializer=exit_with_parent) as pool:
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


class _InputError(ValueError):
    """A bad option or input: reported on one line of stderr, exit code 2."""


def _check_paper_options(args: argparse.Namespace) -> None:
    """Validate every ``paper`` option that needs no bridge (before anything is created)."""
    from . import paper

    _check_counts(args)
    for name, preset in _pavement_presets(args).items():
        try:
            paper.pavement(name, preset)
        except ValueError as err:
            raise _InputError(f"--{name} {preset!r}: {err}") from None
    if args.executor == "dask-local":
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise _InputError("--executor dask-local needs dask.distributed: "
                              "python -m pip install -e \".[parallel]\"") from None
    if args.backend == "compiled":
        from .march import numba_available
        if not numba_available():
            raise _InputError("--backend compiled needs numba: python -m pip install -e "
                              "\".[fast]\" (or --backend numpy / auto)")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise _InputError(f"--out {out} exists and is not a folder")


def _pavement_presets(args: argparse.Namespace) -> dict:
    """The roughness preset of each paper pavement: ``--normal``/``--damaged`` or
    ``--preset``'s."""
    return {"normal": args.normal or args.preset, "damaged": args.damaged or args.preset}


def _check_counts(args: argparse.Namespace) -> None:
    """``--samples >= 2``, ``--seed >= 0`` and counts ``>= 1`` (any sub-command)."""
    if args.samples < 2:
        raise _InputError(f"--samples must be >= 2 (a standard deviation needs two samples), "
                          f"got {args.samples}")
    if args.seed < 0:
        raise _InputError(f"--seed must be >= 0, got {args.seed}")
    for option in ("workers", "chunk_size", "n_modes"):
        value = getattr(args, option, None)
        if value is not None and value < 1:
            raise _InputError(f"--{option.replace('_', '-')} must be >= 1, got {value}")


@contextmanager
def _locked(out: Path):
    """Hold ``.<out>.lock`` beside ``out`` (an exclusive ``flock``, released even if the
    process is killed); a second run into the same ``--out`` is refused."""
    out.parent.mkdir(parents=True, exist_ok=True)
    lock_path = out.parent / f".{out.name}.lock"
    handle = lock_path.open("a+")
    try:
        try:
            import fcntl

            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except ImportError:  # pragma: no cover - not POSIX: no lock
            pass
        except OSError:
            handle.seek(0)
            owner = handle.read().strip() or "?"
            raise _InputError(f"another bvi-nb run (pid {owner}) is writing to {out}; wait "
                              "for it to finish or choose another --out") from None
        handle.seek(0)
        handle.truncate()
        handle.write(f"{os.getpid()}\n")
        handle.flush()
        yield
    finally:
        handle.close()


def _siblings(out: Path, kind: str) -> list[Path]:
    return sorted(out.parent.glob(f".{out.name}.{kind}-*"))


def _prepare_out(out: Path, overwrite: bool) -> Path:
    """Under the lock: recover from an interrupted swap, drop stale staging folders, refuse
    to replace earlier results without ``--overwrite``; return the work folder that keeps
    the per-case checkpoints between interrupted runs."""
    old = _siblings(out, "old")
    if old and not out.exists():  # killed between the two renames of _publish
        os.replace(old[-1], out)
    for stale in _siblings(out, "staging") + _siblings(out, "old"):
        shutil.rmtree(stale, ignore_errors=True)
    if out.is_dir() and any(out.iterdir()) and not overwrite:
        first = next(iter(sorted(out.iterdir())))
        raise _InputError(f"{first} exists from an earlier run; pass --overwrite to replace "
                          f"the results in {out}/ or choose another --out")
    work = out.parent / f".{out.name}.partial"
    (work / "cases").mkdir(parents=True, exist_ok=True)
    return work


@contextmanager
def _signals_deferred():
    """Hold SIGINT and SIGTERM (main thread, POSIX) until the block is done."""
    import signal

    held = {signal.SIGINT, signal.SIGTERM}
    try:
        previous = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    except (AttributeError, ValueError, OSError):  # not POSIX or not the main thread
        previous = None
    try:
        yield
    finally:
        if previous is not None:
            signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def _publish(stage: Path, out: Path) -> None:
    """Put the finished ``stage`` folder in place of ``out`` by renames (never mixed);
    Ctrl-C is held during the swap, a killed run is recovered by :func:`_prepare_out`."""
    with _signals_deferred():
        _swap(stage, out)


def _swap(stage: Path, out: Path) -> None:
    if out.exists():
        old = out.parent / f".{out.name}.old-{os.getpid()}"
        os.replace(out, old)
        os.replace(stage, out)
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.replace(stage, out)


def _run_cases(args, bridge, presets: dict, work: Path) -> dict:
    """Run the four cases with checkpoints in ``work``; finished cases are reused."""
    from . import study
    from .montecarlo import StaleCheckpointError

    results = {}
    workers = args.workers or os.cpu_count() or 1
    with _executor(args.executor, workers) as executor:
        chunk = args.chunk_size
        if chunk is None and executor is not None:
            chunk = max(1, -(-args.samples // (2 * workers)))
        for pavement, vehicle in study.CASES:
            name = f"{pavement}_vehicle_{vehicle}"
            if not args.quiet:
                print(f"case {name}: {args.samples} samples", flush=True)
            checkpoint = work / "cases" / f"{name}.checkpoint.npz"
            options = dict(n_samples=args.samples, seed=args.seed, n_modes=args.n_modes,
                           chunk_size=chunk, executor=executor, progress=not args.quiet,
                           bridge=bridge, checkpoint=checkpoint, preset=presets[pavement],
                           contact=args.contact, backend=args.backend)
            try:
                res = study.run_case(pavement, vehicle, **options)
            except StaleCheckpointError as err:
                if not args.overwrite:
                    raise _InputError(f"{err}; pass --overwrite to discard it") from None
                checkpoint.unlink()  # --overwrite clears stale checkpoints
                res = study.run_case(pavement, vehicle, **options)
            results[(pavement, vehicle)] = res
    return results


def _paper(args: argparse.Namespace) -> int:
    from . import paper

    _check_paper_options(args)
    out = Path(args.out)
    started = time.perf_counter()
    presets = _pavement_presets(args)
    with _locked(out):
        bridge = paper.bridge(damping=args.preset)
        if args.n_modes is not None and args.n_modes > bridge.n_dof:
            raise _InputError(f"--n-modes must be <= {bridge.n_dof} (the bridge's dofs), "
                              f"got {args.n_modes}")
        work = _prepare_out(out, args.overwrite)
        results = _run_cases(args, bridge, presets, work)
        stage = out.parent / f".{out.name}.staging-{os.getpid()}"
        stage.mkdir()
        try:
            rows = _write_outputs(args, bridge, presets, results, stage, started)
            _publish(stage, out)
        except BaseException:
            shutil.rmtree(stage, ignore_errors=True)
            raise
        shutil.rmtree(work, ignore_errors=True)
    if not args.quiet:
        from . import study

        print(study.format_table1(rows))
        print(f"wrote {out}/table1.csv, summary.json, figures and cases/*.npz in "
              f"{time.perf_counter() - started:.1f} s")
    return 0


def _json_safe(value):
    """``value`` with NaN and infinities replaced by ``None`` (strict JSON)."""
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_safe(v) for v in value]
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def _write_outputs(args, bridge, presets: dict, results: dict, stage: Path,
                   started: float) -> list[dict]:
    """Write the case files, table, figures and summary into ``stage``; return Table 1."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import scipy

    from . import fitting, paper, plots, study
    from .montecarlo import describe

    cases = []
    for (pavement, vehicle), res in results.items():
        cases.append(res.save(stage / "cases" / f"{pavement}_vehicle_{vehicle}.npz").name)
    exact = _exact_statistics(args, bridge, presets, results, stage)
    fractiles = {case: res.daf_fractiles(seed=args.seed,
                                         fit=res.n_samples >= fitting.MIN_SAMPLES_MIXTURE)
                 for case, res in results.items()}
    rows = study.table1(results, fractiles=fractiles,
                        exact={case: e["statistics"] for case, e in exact.items()})
    study.write_table1_csv(rows, stage / "table1.csv")
    figures = []

    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    plots.plot_psd({f"{p} ({presets[p]}, ISO {paper.pavement(p, presets[p]).iso_class()})":
                    paper.pavement(p, presets[p]) for p in paper.PAVEMENTS}, ax=ax)
    ax.set_title("Roughness PSDs of the paper's pavements")
    figures.append(_save(fig, stage / "fig_roughness_psd.png"))
    fig, ax = plt.subplots(figsize=(8, 4), constrained_layout=True)
    plots.plot_mesh(bridge, ax=ax, lane_y=paper.LANE_Y, nodes=paper.OUTPUT_NODES)
    figures.append(_save(fig, stage / "fig2_mesh.png"))
    for number, vehicle in ((3, "I"), (4, "II")):
        by_pavement = {p: results[(p, vehicle)] for p in paper.PAVEMENTS}
        axes = plots.plot_statistics(
            by_pavement, title=f"Fig. {number}: Vehicle {vehicle}",
            exact={p: exact[(p, vehicle)]["statistics"] for p in paper.PAVEMENTS
                   if (p, vehicle) in exact})
        figures.append(_save(axes[0, 0].figure, stage / f"fig{number}_vehicle_{vehicle}.png"))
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
                             stage / f"fig{number}_daf_vehicle_{vehicle}.png"))

    workers = args.workers or os.cpu_count() or 1
    summary = {
        "first_frequency_hz": float(bridge.frequencies(1)[0]),
        "preset": args.preset,
        "contact": args.contact,
        "backend": next(iter(results.values())).inputs["backend"],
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
        "daf_fractiles": {f"{p}/vehicle {v}": f.rows() for (p, v), f in fractiles.items()},
        "exact_statistics": {f"{p}/vehicle {v}": {k: e[k] for k in ("file", "marches",
                                                                      "seconds", "std_peak_m")}
                             for (p, v), e in exact.items()},
        "cases": [f"cases/{name}" for name in cases],
        "figures": [f.name for f in figures],
        "versions": {"bvi_nb": __version__, "python": platform.python_version(),
                     "numpy": np.__version__, "scipy": scipy.__version__},
    }
    text = json.dumps(_json_safe(summary), indent=2, allow_nan=False) + "\n"
    (stage / "summary.json").write_text(text)
    return rows


def _exact_statistics(args, bridge, presets: dict, results: dict, stage: Path) -> dict:
    """Exact SD histories of the cases (linear contact, unless ``--no-exact``) to
    ``exact/<case>.npz`` on each case's Monte Carlo time grid."""
    from . import moments, paper
    from .montecarlo import _write_npz

    if not args.exact or args.contact != "linear":
        return {}
    out = {}
    for (pavement, vehicle), res in results.items():
        start = time.perf_counter()
        st = moments.response_statistics(
            bridge, paper.VEHICLES[vehicle], paper.pavement(pavement, presets[pavement]),
            speed=paper.SPEED, lane_y=paper.LANE_Y, nodes=paper.OUTPUT_NODES,
            n_modes=args.n_modes, dt=res.inputs["dt"])
        name = f"{pavement}_vehicle_{vehicle}.npz"
        _write_npz(stage / "exact" / name, {
            "t": st.t, "mean": st.mean, "std": st.std, "tyre_force_mean": st.tyre_force_mean,
            "tyre_force_std": st.tyre_force_std, "frequencies": st.frequencies,
            "output_labels": np.array(st.output_labels)})
        out[(pavement, vehicle)] = {
            "statistics": st, "file": f"exact/{name}", "marches": st.n_marches,
            "seconds": round(time.perf_counter() - start, 2),
            "std_peak_m": dict(zip(st.output_labels, st.std_peak().tolist(), strict=True))}
    return out


def _record_path(args: argparse.Namespace) -> Path:
    """The ``--out`` JSON file of a record command, refused if it exists without --overwrite."""
    _check_counts(args)
    out = Path(args.out)
    if out.exists() and not args.overwrite:
        raise _InputError(f"{out} exists; pass --overwrite to replace it")
    return out


def _write_record(out: Path, record: dict) -> None:
    """Write ``record`` as JSON to ``out`` atomically (a unique temporary file, renamed)."""
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + f".{os.getpid()}.tmp")
    tmp.write_text(json.dumps(_json_safe(record), indent=1, allow_nan=False) + "\n")
    os.replace(tmp, out)


def _calibrate(args: argparse.Namespace) -> int:
    """``bvi-nb calibrate``: rerun the joint fit behind ``paper.PRESETS`` to a JSON record."""
    from . import paper

    out = _record_path(args)
    started = time.perf_counter()
    with _executor(args.executor, args.workers or os.cpu_count() or 1) as executor:
        result = paper.calibrate(n_samples=args.samples, seed=args.seed, n_modes=args.n_modes,
                                 executor=executor)
    record = result.to_dict()
    record["n_modes"] = "full FE" if args.n_modes is None else args.n_modes
    record["seconds_elapsed"] = round(time.perf_counter() - started, 1)
    record["command"] = (f"bvi-nb calibrate --samples {args.samples} --seed {args.seed}"
                         + ("" if args.n_modes is None else f" --n-modes {args.n_modes}"))
    _write_record(out, record)
    if not args.quiet:
        print(f"f2 = {result.f2_hz:.4g} Hz, a = {result.a}; wrote {out} in "
              f"{record['seconds_elapsed']} s")
    return 0


def _sensitivity(args: argparse.Namespace) -> int:
    """``bvi-nb sensitivity``: the documented one-change variants of the paper preset."""
    from . import study

    out = _record_path(args)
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
    _write_record(out, record)
    if not args.quiet:
        print(study.format_sensitivity(rows))
    return 0


def _save(fig, path: Path) -> Path:
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _record_options(parser: argparse.ArgumentParser, default_out: str) -> None:
    """Options shared by the commands that write one JSON record (calibrate, sensitivity)."""
    parser.add_argument("--samples", type=int, default=1000,
                        help="samples per run (default 1000)")
    parser.add_argument("--seed", type=int, default=None, help="root seed (default paper.SEED)")
    parser.add_argument("--executor", choices=("processes", "none"), default="processes",
                        help="a local process pool (default) or this process")
    parser.add_argument("--workers", type=int, default=None,
                        help="worker processes (default: CPUs)")
    parser.add_argument("--out", default=default_out, help="output JSON file")
    parser.add_argument("--overwrite", action="store_true", help="replace an existing --out")


def build_parser() -> argparse.ArgumentParser:
    """The ``bvi-nb`` argument parser."""
    parser = _Parser(
        prog="bvi-nb", description="Bridge-vehicle interaction random vibration (bvi_nb).")
    parser.add_argument("--version", action="version", version=f"bvi_nb {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    p = sub.add_parser(
        "paper", help="reproduce the seed paper's study (Table 1, Figs 2-6) to files",
        description="Run the Monte Carlo study of Song, Biondini & Bergman for Vehicles I "
                    "and II on normal and damaged pavement and write table1.csv, "
                    "summary.json, PNG figures and per-case .npz results.")
    p.add_argument("--samples", type=int, default=1000,
                   help="roughness samples per case, >= 2 (default: 1000, as the paper)")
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
    p.add_argument("--backend", choices=("auto", "numpy", "compiled"), default="auto",
                   help="time march: 'compiled' (numba, pip install 'bvi-nb[fast]'), 'numpy' "
                        "(the reference) or 'auto' (compiled when numba is installed); the "
                        "results agree to rounding")
    p.add_argument("--contact", choices=("linear", "unilateral"), default="linear",
                   help="tyre contact: 'linear' (default, the paper's model; a tyre may pull "
                        "the deck down) or 'unilateral' (wheels lift off and land again)")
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
    p.add_argument("--no-exact", dest="exact", action="store_false",
                   help="skip the exact response SD (bvi_nb.moments, linear contact only; "
                        "written as exact/*.npz and in table1.csv)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace results of an earlier run in --out (they stay intact until "
                        "the new ones are complete) and discard checkpoints of an "
                        "interrupted run with other inputs")
    p.add_argument("--quiet", action="store_true", help="no progress bars or table")

    c = sub.add_parser(
        "calibrate", help="refit the paper's unknowns (damping f2, pavement levels) to Table 1",
        description="Joint least-squares fit of the second Rayleigh frequency f2 and the two "
                    "pavements' roughness coefficients to the paper's Table 1 "
                    "(bvi_nb.paper.calibrate); writes the profile over f2 as JSON.")
    _record_options(c, "calibration.json")
    c.add_argument("--n-modes", type=int, default=None, help="modes (default: full FE model)")
    c.add_argument("--quiet", action="store_true", help="no summary line")

    v = sub.add_parser(
        "sensitivity", help="Table 1 under one-change variants of the paper preset",
        description="Approach, diaphragm, lane, cut-offs, torsional mass, mesh and convergence "
                    "variants of the calibrated preset (bvi_nb.study.sensitivity_variants); "
                    "writes the rows as JSON and prints the table.")
    _record_options(v, "sensitivity.json")
    v.add_argument("--preset", choices=("calibrated", "literal"), default="calibrated")
    v.add_argument("--quiet", action="store_true", help="do not print the table")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``bvi-nb`` command."""
    args = build_parser().parse_args(argv)
    commands = {"paper": _paper, "calibrate": _calibrate, "sensitivity": _sensitivity}
    try:
        if args.command in commands:
            from . import paper

            if args.seed is None:
                args.seed = paper.SEED
            return commands[args.command](args)
    except (ValueError, OSError) as err:  # bad input or unusable --out: one line
        print(f"error: {_one_line(err)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted: rerun the same command to resume from the checkpoints",
              file=sys.stderr)
        return 130
    return 2  # pragma: no cover


def _one_line(err: BaseException) -> str:
    return " ".join(str(err).split())


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
