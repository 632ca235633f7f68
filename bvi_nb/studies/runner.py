"""Check, plan and run a study file to a results folder (``bvi-nb check`` / ``run``).

:func:`check_study` validates the file and builds every case's objects (nothing is
written); :func:`plan_study` adds each case's cost estimate and memory; :func:`run_study`
runs the cases and publishes the folder with the guarantees of :mod:`bvi_nb.folders`
(locked, staged, atomic, resumable: a Monte Carlo case resumes from its checkpoint, a
finished case is kept in the work folder under its fingerprint). The folder holds
``results.nc`` and ``summary.csv`` (:mod:`.results`), ``study.toml`` (the file, copied)
and ``study.json`` (the validated study, its cases, their fingerprints and the versions).

All cases share the study's seed (common random numbers, as the seed paper's four cases):
sample ``k`` of every case has the same random phases (so has pass ``k`` of a drive-by
case, :mod:`.drive_by`). The numbers do not depend on the executor or the chunking
(:func:`bvi_nb.montecarlo.run`).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import platform
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy
import xarray as xr

from .. import __version__, folders, moments, montecarlo, validation
from ..montecarlo import StaleCheckpointError, open_executor, read_npz, write_npz
from ..roughness import default_n_terms, profile_bytes
from ..simulate import (
    DEFAULT_FEATURE_SPACING,
    bridge_features,
    check_wheels_on_deck,
    checked_dt,
    crossing,
    crossing_bytes,
    default_dt,
    feature_spacing,
    path_length,
    placements,
)
from . import drive_by
from .cases import CaseInputs, expand, realise
from .results import (
    DATASET,
    SUMMARY,
    build_dataset,
    summary_rows,
    write_dataset,
    write_summary,
)
from .schema import Study, StudyError, read_study_file

__all__ = ["DX", "StudyPlan", "case_dt", "case_dx", "case_key", "check_study", "default_out",
           "plan_study", "run_study"]

#: Profile grid spacing of every study [m] (:func:`bvi_nb.montecarlo.run`'s default).
DX = 0.05
_OUTCOME = ("t", "mean", "std", "smooth", "static", "smooth_daf", "dt", "daf", "metadata",
            "pass_speed", "frequency", "frequency_damaged", "detection_probability")
_META = ("fingerprint", "output_labels", "outputs")


@dataclass(frozen=True)
class StudyPlan:
    """A checked study: the file, its text, the study, its cases' inputs and estimates."""

    path: Path
    text: str
    study: Study
    inputs: list[CaseInputs]
    estimates: list[dict]

    def format(self) -> str:
        """The cases with their steps, work and memory, as text (``--dry-run``)."""
        lines = [f"study {self.study.name!r}: {len(self.inputs)} case(s), method "
                 f"{self.study.method.kind}, seed {self.study.seed}"]
        for ci, e in zip(self.inputs, self.estimates, strict=True):
            if "passes" in e:  # a drive-by case: passes x the slowest pass's steps
                lines.append(f"  {ci.case.name}: {ci.case.label()}: {e['passes']} passes x "
                             f"{e['steps']} steps (the slowest; dt {e['dt_s']:.3g} s), "
                             f"{e['modes']} modes, {e['work']:.3g} steps, "
                             f"{_mib(e['memory_bytes'])} MiB")
                continue
            lines.append(f"  {ci.case.name}: {ci.case.label()}: dt {e['dt_s']:.3g} s, "
                         f"{e['steps']} steps, {e['modes']} modes, {e['marches']} "
                         f"march(es) of {e['samples_per_march']} sample(s), "
                         f"{e['work']:.3g} sample-steps, {_mib(e['memory_bytes'])} MiB")
        total = sum(e["work"] for e in self.estimates)
        lines.append(f"total: {total:.3g} sample-steps; largest case "
                     f"{_mib(max(e['memory_bytes'] for e in self.estimates))} MiB; dataset "
                     f"{_mib(sum(e['dataset_bytes'] for e in self.estimates))} MiB")
        return "\n".join(lines)


def _mib(n: float) -> str:
    return f"{n / 2**20:.1f}"


def check_study(path: str | Path) -> tuple[Study, str, list[CaseInputs]]:
    """Validate the study file ``path`` and build its cases' objects; a
    :class:`~.schema.StudyError` names the file, the key path and the reason."""
    path = Path(path)
    study, text = read_study_file(path)
    inputs = realise(study, expand(study), path)
    for ci in inputs:  # every wheel on the deck, as the crossing will check
        try:
            check_wheels_on_deck(ci.bridge, placements(ci.vehicle, ci.lane_y, ci.bridge))
        except ValueError as err:
            raise StudyError(path, "convoy" if study.convoy is not None else "lane_y",
                             f"{ci.case.name}: {err}") from None
        if study.run.dt is not None and study.method.kind != "drive-by":
            try:  # the step the crossing will refuse, refused here
                case_dt(study, ci)
            except ValueError as err:
                raise StudyError(path, "run.dt", f"{ci.case.name}: {err}") from None
    if study.run.n_modes is not None:
        n_dof = inputs[0].bridge.n_dof
        if study.run.n_modes > n_dof:
            raise StudyError(path, "run.n_modes", f"must be <= {n_dof} (the bridge's dofs), "
                             f"got {study.run.n_modes}")
    if study.run.executor in ("dask-local", "dask"):
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise StudyError(path, "run.executor", f"{study.run.executor!r} needs "
                             "dask.distributed: python -m pip install -e \".[parallel]\"") \
                from None
    return study, text, inputs


def _estimate(study: Study, ci: CaseInputs, path) -> dict:
    """Steps, marches, sample-steps and peak memory [bytes] of one case (estimates: the
    march's arrays and one chunk's profiles, as :func:`bvi_nb.montecarlo.run` checks)."""
    run, method = study.run, study.method
    if method.kind == "drive-by":
        return drive_by.estimate(study, ci, path)
    places = placements(ci.vehicle, ci.lane_y, ci.bridge)
    dt = case_dt(study, ci)  # a refused run.dt was refused by check_study
    length = path_length(ci.bridge, ci.vehicle, lane_y=ci.lane_y, approach=run.approach)
    # the march ends when the rearmost wheel reaches the far abutment (the road it reads
    # goes on beyond, ``length``, but takes no steps): the crossing's own step count
    rear = min(p.entry_x + c.offset for p in places for c in p.vehicle.contact_points())
    travel = float(ci.bridge.length) - (rear - run.approach)
    steps = int(np.ceil(travel / ci.speed / dt - 1e-9)) + 1
    modes = run.n_modes or ci.bridge.n_dof
    n_out, n_contacts = len(ci.outputs), sum(len(p.vehicle.contact_points()) for p in places)
    dx = case_dx(ci)
    n_points = int(length / dx) + 2
    if method.kind == "measured":
        marches, samples = 2, ci.psd.n_samples
        per_march = samples
        if ci.psd.x[-1] - ci.psd.x[0] < length:
            raise StudyError(path, "road.file", f"the profile is "
                             f"{ci.psd.x[-1] - ci.psd.x[0]:.6g} m long; {ci.case.name} reads "
                             f"{length:.6g} m")
    elif method.kind == "exact":
        marches, per_march, samples = None, 2, 0
    elif method.kind == "superposition":
        marches, per_march, samples = 2 * n_points, 1, method.n_samples
    else:
        samples = method.n_samples
        per_march = method.chunk_size or min(samples, 500)
        marches = -(-samples // per_march)
    if marches is None:  # the exact method refines its frequency grid: at least 65
        marches = 65
    chunk = crossing_bytes(steps, per_march, n_contacts, modes, n_out,
                           n_vehicle_dofs=sum(p.vehicle.n_dof for p in places))
    if method.kind in ("monte-carlo", "superposition"):
        chunk += profile_bytes(per_march, n_points, default_n_terms(ci.psd, length, dx))
    dataset = 8.0 * (samples * n_out + 5 * steps * n_out)
    return {"dt_s": dt, "steps": steps, "modes": modes, "marches": marches,
            "samples_per_march": per_march, "work": float(marches * per_march * steps),
            "memory_bytes": chunk + dataset, "dataset_bytes": dataset}


def case_dx(ci: CaseInputs) -> float:
    """The grid of a case's sampled profiles [m]: :data:`DX`, or finer when the bridge's
    joints and road features need it (half the largest cell that holds the smallest of
    them, as :func:`bvi_nb.simulate.crossing` reads them on a smooth road)."""
    return feature_spacing(ci.bridge, DX)


def case_dt(study: Study, ci: CaseInputs) -> float:
    """The time step of a case [s]: ``run.dt`` or :func:`bvi_nb.simulate.default_dt` for
    the road's highest frequency (a measured profile's ``highest_frequency``), raised for a
    sampled road over a bridge with features to ``1/dx`` of their finest grid, as
    :func:`bvi_nb.simulate.plan_crossing` does for the Monte Carlo run."""
    f_road = getattr(ci.psd, "highest_frequency", None) or ci.psd.f_max
    if study.method.kind in ("monte-carlo", "superposition") and bridge_features(ci.bridge):
        f_road = max(f_road, 1.0 / min(DEFAULT_FEATURE_SPACING, case_dx(ci)))
    if study.run.dt is not None:  # the step the crossing takes, or its refusal
        return checked_dt(ci.bridge, ci.vehicle, study.run.dt, speed=ci.speed,
                          lane_y=ci.lane_y, f_road=f_road, approach=study.run.approach,
                          n_modes=study.run.n_modes)
    return default_dt(ci.bridge, ci.vehicle, speed=ci.speed, lane_y=ci.lane_y,
                      f_road=f_road, approach=study.run.approach)

def plan_study(path: str | Path) -> StudyPlan:
    """:func:`check_study` and each case's estimates (``bvi-nb run --dry-run``); the whole
    dataset's memory is checked against :func:`bvi_nb.validation.check_memory`."""
    study, text, inputs = check_study(path)
    estimates = []
    for ci in inputs:
        try:
            estimates.append(_estimate(study, ci, path))
        except StudyError:
            raise
        except ValueError as err:
            raise StudyError(path, ci.case.name, " ".join(str(err).split())) from None
    try:
        validation.check_memory(
            f"a study of {len(inputs)} cases",
            sum(e["dataset_bytes"] for e in estimates)
            + max(e["memory_bytes"] for e in estimates), hint="use fewer cases or samples")
    except ValueError as err:
        raise StudyError(path, "method", " ".join(str(err).split())) from None
    return StudyPlan(Path(path), text, study, inputs, estimates)


@contextlib.contextmanager
def _executor(study: Study, executor: str | None, scheduler: str | None
              ) -> Iterator[tuple[object, int]]:
    """The executor of the run (``executor``/``scheduler`` override the file's) and its
    number of workers."""
    kind = executor or study.run.executor
    address = scheduler or study.run.scheduler
    workers = study.run.workers or os.cpu_count() or 1
    if kind == "dask":
        from distributed import Client

        with Client(address) as client:
            yield client.get_executor(), max(1, len(client.scheduler_info()["workers"]))
        return
    with open_executor(kind, workers) as pool:
        yield pool, workers


def case_key(study: Study, ci: CaseInputs) -> str:
    """The fingerprint of a case's inputs (the validated study without where it runs,
    the case's values and the package version): a finished case is reused only under it."""
    where = {"executor": True, "scheduler": True, "workers": True}
    record = study.model_dump(mode="json", exclude={"run": where, "name": True,
                                                    "description": True})
    record.update(case=ci.case.values, version=__version__)
    text = json.dumps(record, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _run_case(study: Study, ci: CaseInputs, pool, workers: int, work: Path,
              overwrite: bool, quiet: bool) -> dict:
    """Run one case (or reuse its finished outcome in ``work``) and return its outcome."""
    key = case_key(study, ci)
    done = work / "cases" / f"{ci.case.name}-{key}.npz"
    if done.exists():
        return _read_outcome(done)
    run, method = study.run, study.method
    if method.kind == "drive-by":
        outcome = drive_by.run_case(study, ci, key, progress=not quiet, executor=pool)
        _write_outcome(done, outcome)
        return outcome
    common = dict(speed=ci.speed, lane_y=ci.lane_y, outputs=ci.outputs, dt=run.dt,
                  n_modes=run.n_modes, approach=run.approach)
    if method.kind == "measured":
        outcome = _measured(study, ci, key)
    elif method.kind == "exact":
        st = moments.response_statistics(ci.bridge, ci.vehicle, ci.psd, **common)
        outcome = {"t": st.t, "mean": st.mean, "std": st.std, "smooth": st.mean,
                   "static": st.static, "smooth_daf": _smooth_daf(st),
                   "dt": float(st.t[1] - st.t[0]), "fingerprint": key,
                   "output_labels": tuple(st.output_labels),
                   "outputs": [o.to_dict() for o in ci.outputs]}
    else:
        chunk = getattr(method, "chunk_size", None)
        if chunk is None and pool is not None:
            chunk = max(1, -(-method.n_samples // (2 * workers)))
        checkpoint = None if method.kind == "superposition" else (
            work / "cases" / f"{ci.case.name}.checkpoint.npz")
        options = dict(n_samples=method.n_samples, seed=study.seed, chunk_size=chunk,
                       executor=pool, progress=not quiet, checkpoint=checkpoint,
                       contact=run.contact, backend=run.backend, dx=case_dx(ci),
                       method="superposition" if method.kind == "superposition" else "march",
                       **common)
        try:
            res = montecarlo.run(ci.bridge, ci.vehicle, ci.psd, **options)
        except StaleCheckpointError as err:
            if not overwrite:
                raise ValueError(f"{err}; pass --overwrite to discard it") from None
            checkpoint.unlink()
            res = montecarlo.run(ci.bridge, ci.vehicle, ci.psd, **options)
        outcome = {"t": res.t, "mean": res.mean, "std": res.std, "smooth": res.smooth,
                   "static": res.static, "smooth_daf": res.smooth_daf, "daf": res.daf,
                   "dt": float(res.inputs["dt"]), "fingerprint": res.inputs["fingerprint"],
                   "output_labels": tuple(res.output_labels),
                   "outputs": res.inputs["outputs"]}
    _write_outcome(done, outcome)
    return outcome


def _measured(study: Study, ci: CaseInputs, key: str) -> dict:
    """One batched crossing over the measured profiles and one over the smooth surface,
    on the same time grid."""
    run = study.run
    options = dict(speed=ci.speed, lane_y=ci.lane_y, outputs=ci.outputs,
                   dt=case_dt(study, ci), n_modes=run.n_modes, approach=run.approach,
                   contact=run.contact, backend=run.backend)
    rough = crossing(ci.bridge, ci.vehicle, profile=ci.psd, **options)
    smooth = crossing(ci.bridge, ci.vehicle, **options)
    response = rough.response
    std = (response.std(axis=0, ddof=1) if len(response) > 1
           else np.full(response.shape[1:], np.nan))
    return {"t": rough.t, "mean": response.mean(axis=0), "std": std,
            "smooth": smooth.response[0], "static": smooth.static_response,
            "smooth_daf": smooth.daf()[0], "daf": rough.daf(),
            "dt": float(options["dt"]), "fingerprint": key,
            "output_labels": tuple(rough.output_labels),
            "outputs": [o.to_dict() for o in ci.outputs]}


def _smooth_daf(st) -> np.ndarray:
    """The smooth-surface DAF of exact statistics: max |mean| / max |static| per output."""
    return np.max(np.abs(st.mean), axis=0) / np.max(np.abs(st.static), axis=0)


def _write_outcome(path: Path, outcome: dict) -> None:
    meta = {k: outcome[k] for k in _META if k in outcome}
    arrays = {k: v for k, v in outcome.items() if k in _OUTCOME}
    write_npz(path, {**arrays, "metadata": np.array(json.dumps(meta))})


def _read_outcome(path: Path) -> dict:
    with np.load(path, allow_pickle=False) as f:
        names = tuple(n for n in _OUTCOME if n in f.files)
    arrays = read_npz(path, names, "bvi_nb study case")
    meta = json.loads(str(arrays.pop("metadata")))
    if "dt" in arrays:
        arrays["dt"] = float(arrays["dt"])
    if "output_labels" in meta:
        meta["output_labels"] = tuple(meta["output_labels"])
    return {**arrays, **meta}


def _attrs(plan: StudyPlan) -> dict:
    study = plan.study
    method = study.method
    extra = {}
    if method.kind == "drive-by":  # netCDF3 attributes: numbers, strings, number arrays
        extra = {"n_passes": method.n_passes, "band_hz": np.array(method.band, float),
                 "signal": method.signal, "speed_spread": float(method.speed_spread),
                 "detect": int(method.detect), "false_alarm": float(method.false_alarm),
                 "resolution_hz": float("nan") if method.resolution_hz is None
                 else float(method.resolution_hz)}
    return {**extra, "title": study.name, "description": study.description,
            "method": study.method.kind, "seed": study.seed,
            "n_samples": getattr(study.method, "n_samples", 0),
            "bvi_nb_version": __version__, "study_file": plan.path.name,
            "Conventions": "CF-1.8", "source": "bvi_nb studies (bvi-nb run)"}


def _record(plan: StudyPlan, dataset: xr.Dataset) -> dict:
    return {"study": plan.study.model_dump(mode="json"),
            "cases": [{"case": ci.case.index, **ci.case.values,
                       "fingerprint": str(dataset["fingerprint"].values[ci.case.index])}
                      for ci in plan.inputs],
            "versions": {"bvi_nb": __version__, "python": platform.python_version(),
                         "numpy": np.__version__, "scipy": scipy.__version__,
                         "xarray": xr.__version__}}


def _results(plan: StudyPlan, outcomes: list[dict]) -> tuple[xr.Dataset, list[dict]]:
    """The dataset and the summary rows of the finished cases."""
    cases, method = [ci.case for ci in plan.inputs], plan.study.method
    if method.kind == "drive-by":
        dataset = drive_by.build_dataset(cases, outcomes, _attrs(plan),
                                         method.passes_per_decision)
        return dataset, drive_by.summary_rows(dataset)
    dataset = build_dataset(cases, outcomes, _attrs(plan))
    return dataset, summary_rows(dataset, seed=plan.study.seed)


def default_out(path: str | Path) -> Path:
    """The results folder of a study file without ``--out``: ``<stem>/`` beside it."""
    path = Path(path)
    return path.with_name(path.stem)


def run_study(path: str | Path, out: str | Path | None = None, *, overwrite: bool = False,
              executor: str | None = None, scheduler: str | None = None,
              quiet: bool = False) -> Path:
    """Run the study file ``path`` into the folder ``out`` (default :func:`default_out`)
    and return the folder.

    ``executor`` (``"none"``, ``"processes"``, ``"dask-local"``, ``"dask"``) and
    ``scheduler`` (a dask scheduler address) override the file's ``run`` table. Every
    input is checked (:func:`plan_study`) before the folder or its lock exists.
    """
    plan = plan_study(path)
    out = default_out(path) if out is None else Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out} exists and is not a folder")
    if (executor or plan.study.run.executor) == "dask" and not (
            scheduler or plan.study.run.scheduler):
        raise ValueError("--executor dask needs --scheduler tcp://host:port")
    with folders.locked(out):
        work = folders.prepare(out, overwrite)
        with _executor(plan.study, executor, scheduler) as (pool, workers):
            outcomes = []
            for ci in plan.inputs:
                if not quiet:
                    print(f"{ci.case.name}: {ci.case.label()}", flush=True)
                outcomes.append(_run_case(plan.study, ci, pool, workers, work, overwrite,
                                          quiet))
        dataset, rows = _results(plan, outcomes)
        with folders.staged(out, work) as stage:
            write_dataset(dataset, stage / DATASET)
            write_summary(rows, stage / SUMMARY)
            (stage / "study.toml").write_text(plan.text, encoding="utf-8")
            (stage / "study.json").write_text(
                json.dumps(_record(plan, dataset), indent=1, sort_keys=True) + "\n")
    if not quiet:
        print(f"wrote {out}/{DATASET}, {SUMMARY}, study.toml and study.json")
    return out
