"""Monte Carlo over roughness samples: response statistics and DAF per sample.

Each chunk of samples is one batched time march (:func:`bvi_nb.simulate.crossing`).

Determinism
-----------
Sample ``k`` of a study with root ``seed`` always has the same profile -- the ``k``-th
child of ``numpy.random.SeedSequence(seed)`` (see :mod:`bvi_nb.roughness`) -- and the
solver's per-sample arithmetic does not depend on the batch, so every chunk size, every
executor and any number of workers give bitwise the same DAF. The mean and standard
deviation histories are accumulated sample by sample in sample order (Welford's update),
never in completion order, so they are bitwise identical too.

Resuming
--------
With ``checkpoint=path`` the accumulated state is written after every chunk; a run
interrupted and restarted with the same arguments resumes after the last saved chunk and
ends with the same numbers as an uninterrupted run. A checkpoint made with other inputs is
refused, and :meth:`MonteCarloResult.save` refuses to overwrite an existing file unless
``overwrite=True``.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import os
import sys
import threading
import time
import uuid
import warnings
import zipfile
from collections.abc import Iterator, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import numpy.typing as npt

from . import __version__, march, validation
from .coupling import placements as _placements
from .roughness import _check_psd, sample, sample_tracks
from .simulate import TensileContactWarning, crossing, default_dt, path_length
from .vehicles import MULTI_DOF, Placement

__all__ = ["MonteCarloResult", "run", "load", "describe", "fingerprint", "StaleCheckpointError",
           "exit_with_parent", "executor_scope"]


class StaleCheckpointError(ValueError):
    """A checkpoint file was made with other inputs (its fingerprint differs)."""

_ARRAYS = ("t", "mean", "std", "daf", "smooth", "smooth_daf", "static")


@dataclass(frozen=True, eq=False)
class MonteCarloResult:
    """Statistics of a Monte Carlo crossing study (SI units, displacement upward positive).

    Attributes
    ----------
    t : ndarray (nt,)
        Time [s].
    mean, std : ndarray (nt, n_outputs)
        Ensemble mean and standard deviation (``ddof=1``) of the displacement [m].
    daf : ndarray (n_samples, n_outputs)
        Dynamic amplification factor of every sample at every output.
    smooth : ndarray (nt, n_outputs)
        Displacement history for the smooth surface [m] (deterministic).
    smooth_daf : ndarray (n_outputs,)
        DAF for the smooth surface.
    static : ndarray (nt, n_outputs)
        Quasi-static displacement (the DAF denominator) [m].
    output_labels : tuple of str
    inputs : dict
        JSON-serialisable description of everything that produced the result.
    lift_off : ndarray (n_samples, n_wheels) or None
        Per sample the fraction of time each wheel was off the surface
        (``contact="unilateral"``) or had a tensile tyre force (``"linear"``); see
        :attr:`bvi_nb.simulate.Crossing.lift_off`.
    """

    t: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    daf: np.ndarray
    smooth: np.ndarray
    smooth_daf: np.ndarray
    static: np.ndarray
    output_labels: tuple[str, ...]
    inputs: dict = field(default_factory=dict)
    lift_off: np.ndarray | None = None

    @property
    def n_samples(self) -> int:
        """Number of roughness samples."""
        return self.daf.shape[0]

    def lift_off_fraction(self) -> float:
        """Fraction of the samples in which any wheel lifted off (or pulled, if linear)."""
        if self.lift_off is None:
            raise ValueError("this result has no lift-off record")
        return float(np.mean(np.any(self.lift_off > 0, axis=1)))

    def daf_mean(self) -> np.ndarray:
        """Mean DAF per output, shape (n_outputs,)."""
        return self.daf.mean(axis=0)

    def daf_fractiles(self, probabilities=None, **options):
        """DAF fractiles per output with bootstrap intervals and the fitted double
        log-normal's fractiles (:func:`bvi_nb.fractiles.daf_fractiles`; default the
        50/90/95/99/99.9 % fractiles)."""
        from .fractiles import FRACTILES, daf_fractiles

        return daf_fractiles(self, FRACTILES if probabilities is None else probabilities,
                             **options)

    def save(self, path: str | os.PathLike, *, overwrite: bool = False) -> Path:
        """Write to ``path`` (``.npz``, no pickles; JSON metadata inside) and return it.

        Refuses to overwrite an existing file unless ``overwrite=True``. ``.npz`` is
        appended to a name that does not end in it (``run.v1`` -> ``run.v1.npz``), so
        ``run.v1`` and ``run.v2`` stay distinct. The file is written to a unique temporary
        name beside it and renamed into place, with fixed zip timestamps: the same result
        always gives the same bytes.
        """
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_name(path.name + ".npz")
        if path.exists() and not overwrite:
            raise FileExistsError(f"{path} exists; pass overwrite=True to replace it")
        meta = {"output_labels": list(self.output_labels), "inputs": self.inputs,
                "format": "bvi_nb.montecarlo/1"}
        extra = {} if self.lift_off is None else {"lift_off": self.lift_off}
        _write_npz(path, {"metadata": np.array(json.dumps(meta)),
                          **{name: getattr(self, name) for name in _ARRAYS}, **extra})
        return path


def _write_npz(path: Path, arrays: dict) -> None:
    """Write ``arrays`` as an uncompressed ``.npz`` to a unique temporary file beside
    ``path`` and rename it into place; zip entries carry a fixed date (reproducible bytes)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}-{uuid.uuid4().hex[:12]}.tmp")
    try:
        with open(tmp, "xb") as handle, zipfile.ZipFile(handle, "w") as archive:
            for name, value in arrays.items():
                info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
                with archive.open(info, "w", force_zip64=True) as entry:
                    np.lib.format.write_array(entry, np.asanyarray(value), allow_pickle=False)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _read_npz(path: Path, names: tuple[str, ...]) -> dict:
    """Arrays ``names`` of an ``.npz``; a missing, truncated or foreign file is a
    ``ValueError`` naming it."""
    try:
        with np.load(path, allow_pickle=False) as data:
            missing = [n for n in names if n not in data.files]
            if missing:
                raise ValueError(f"{path} is not a bvi_nb file: it lacks {missing}")
            return {n: data[n] for n in names}
    except FileNotFoundError:
        raise
    except (OSError, EOFError, zipfile.BadZipFile, KeyError) as err:
        raise ValueError(f"{path} cannot be read (truncated or not an .npz written by "
                         f"bvi_nb?): {err}") from None


def load(path: str | os.PathLike) -> MonteCarloResult:
    """Read a result written by :meth:`MonteCarloResult.save` (``allow_pickle=False``).

    The arrays' shapes are checked against each other and the metadata (a file whose
    shapes contradict it raises ``ValueError`` naming the file).
    """
    path = Path(path)
    arrays = _read_npz(path, ("metadata",) + _ARRAYS)
    try:
        meta = json.loads(str(arrays.pop("metadata")))
        labels, inputs = tuple(meta["output_labels"]), meta["inputs"]
    except (ValueError, KeyError, TypeError) as err:
        raise ValueError(f"{path}: unreadable metadata ({err})") from None
    _check_shapes(path, arrays, len(labels), inputs)
    lift_off = _read_lift_off(path, arrays["daf"].shape[0])
    return MonteCarloResult(output_labels=labels, inputs=inputs, lift_off=lift_off, **arrays)


def _read_lift_off(path: Path, n_samples: int) -> np.ndarray | None:
    """The optional per-sample wheel lift-off fractions of a saved result."""
    with np.load(path, allow_pickle=False) as data:
        if "lift_off" not in data.files:
            return None
        lift_off = data["lift_off"]
    if lift_off.ndim != 2 or lift_off.shape[0] != n_samples:
        raise ValueError(f"{path}: array 'lift_off' has shape {lift_off.shape}, but the file "
                         f"holds {n_samples} samples")
    return lift_off


def _check_shapes(path: Path, arrays: dict, n_out: int, inputs: dict) -> None:
    nt = arrays["t"].shape[0] if arrays["t"].ndim == 1 else -1
    n_samples = inputs.get("n_samples") if isinstance(inputs, dict) else None
    expected = {"t": (nt,), "mean": (nt, n_out), "std": (nt, n_out), "smooth": (nt, n_out),
                "static": (nt, n_out), "smooth_daf": (n_out,),
                "daf": (arrays["daf"].shape[0] if n_samples is None else n_samples, n_out)}
    for name, shape in expected.items():
        if arrays[name].shape != shape or arrays[name].dtype.kind != "f":
            raise ValueError(
                f"{path}: array {name!r} has shape {arrays[name].shape} ({arrays[name].dtype})"
                f", but the metadata ({n_out} outputs, {n_samples} samples, {nt} steps) "
                f"needs {shape} floats")


def describe(obj) -> dict:
    """A JSON-friendly description of a vehicle, PSD or bridge (type and parameters)."""
    if isinstance(obj, Placement):
        return {"vehicle": describe(obj.vehicle), "lane_y": obj.lane_y, "entry_x": obj.entry_x}
    if isinstance(obj, list | tuple):
        return {"vehicles": [describe(_as_placement(o)) for o in obj]}
    if hasattr(obj, "n_dof") and hasattr(obj, "frequencies"):
        return {"type": type(obj).__name__, "kind": getattr(obj, "kind", None),
                "length": float(obj.length), "width": float(obj.width),
                "n_dof": int(obj.n_dof), "first_frequency_hz": float(obj.frequencies(1)[0]),
                "damping": _describe_damping(obj)}
    if dataclasses.is_dataclass(obj):
        params = {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}
        params = {k: ([describe(a) for a in v] if isinstance(v, tuple) else v)
                  for k, v in params.items()}
        params = {k: v for k, v in params.items()
                  if v is None or np.isscalar(v) or isinstance(v, list)}
        return {"type": type(obj).__name__, **_jsonable(params)}
    return {"type": type(obj).__name__, "repr": repr(obj)}


def _describe_damping(bridge) -> dict:
    """The damping law's type and parameters, and the ratios of the first modes."""
    law = bridge.damping_law
    out = {"law": type(law).__name__}
    if bridge.rayleigh is not None:
        out["rayleigh"] = [float(v) for v in bridge.rayleigh]
    n = min(bridge.n_dof, 20)
    out["ratios_first_modes"] = [float(r) for r in bridge.damping_ratios(n)]
    return out


def _modal_damping(bridge, n_modes: int | None) -> np.ndarray:
    """Damping ratios [-] of the retained modes (all for ``None``), for any damping model."""
    ratios = getattr(bridge, "damping_ratios", None)
    if callable(ratios):
        return np.asarray(ratios(n_modes), dtype=float)
    alpha, beta = bridge.rayleigh
    omega = 2.0 * np.pi * bridge.frequencies(n_modes)
    return alpha / (2.0 * omega) + beta * omega / 2.0


def _canonical(obj) -> str:
    """A text that changes with every number of ``obj`` (dataclasses, arrays, sequences)."""
    if isinstance(obj, np.ndarray):
        digest = hashlib.sha256(np.ascontiguousarray(obj).tobytes()).hexdigest()
        return f"array({obj.dtype.str},{obj.shape},{digest})"
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        fields = ",".join(f"{f.name}={_canonical(getattr(obj, f.name))}"
                          for f in dataclasses.fields(obj) if not f.name.startswith("_"))
        return f"{type(obj).__name__}({fields})"
    if isinstance(obj, list | tuple):
        return "[" + ",".join(_canonical(o) for o in obj) + "]"
    if isinstance(obj, dict):
        return "{" + ",".join(f"{k!r}:{_canonical(v)}" for k, v in sorted(obj.items())) + "}"
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float | int | str | bool) or obj is None:
        return repr(obj)
    if callable(obj):  # a function: its name (its numbers enter through the damping ratios)
        return f"callable:{getattr(obj, '__module__', '')}.{getattr(obj, '__qualname__', '')}"
    return f"{type(obj).__name__}:{obj!r}"


def fingerprint(bridge, vehicle, psd, inputs: dict, n_modes: int | None = None) -> str:
    """SHA-256 (hex) of everything that changes a number of a Monte Carlo run.

    Hashes the bridge's mass and stiffness matrices (CSR data, indices and index pointers),
    the damping ratios of the retained modes (rounded to 12 significant digits so that
    eigensolver rounding does not matter) and the Rayleigh coefficients if any, the mesh
    (node lines, dof map, girder and cross-beam lines), every parameter of the vehicle and
    of the PSD, and the run's ``inputs`` (seed, speed, dt, outputs, versions ...). Two
    bridges with the same frequencies but other matrices (``EI`` and mass both x4) differ.
    """
    h = hashlib.sha256()

    def add(tag: str, data: bytes) -> None:
        h.update(tag.encode() + b"\0" + len(data).to_bytes(8, "little") + data)

    for name in ("mass", "stiffness"):
        matrix = getattr(bridge, name).tocsr(copy=True)
        matrix.sum_duplicates()
        matrix.sort_indices()
        add(f"{name}.shape", np.asarray(matrix.shape, dtype=np.int64).tobytes())
        add(f"{name}.data", np.asarray(matrix.data, dtype=np.float64).tobytes())
        add(f"{name}.indices", np.asarray(matrix.indices, dtype=np.int64).tobytes())
        add(f"{name}.indptr", np.asarray(matrix.indptr, dtype=np.int64).tobytes())
    ratios = _modal_damping(bridge, n_modes)
    add("damping_ratios", " ".join(f"{r:.12e}" for r in ratios).encode())
    add("rayleigh", repr(getattr(bridge, "rayleigh", None)).encode())
    add("damping_law", _canonical(getattr(bridge, "damping_law", None)).encode())
    for name in ("kind", "length", "width", "x_nodes", "y_nodes", "dof_map", "girder_lines",
                 "cross_beam_lines"):
        add(f"bridge.{name}", _canonical(getattr(bridge, name, None)).encode())
    add("vehicle", _canonical(vehicle).encode())
    add("psd", _canonical(psd).encode())
    add("inputs", json.dumps(inputs, sort_keys=True).encode())
    return h.hexdigest()


def _jsonable(d: dict) -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, np.generic):
            v = v.item()
        out[k] = v
    return out


def _as_placement(item):
    if isinstance(item, Placement):
        return item
    return Placement(item[0], float(item[1]), float(item[2]) if len(item) == 3 else 0.0)


# --------------------------------------------------------------------------- workers


@dataclass(frozen=True)
class _Task:
    """One chunk: everything a worker needs (distinct per chunk: ``start`` differs)."""

    bridge: object
    vehicle: object
    psd: object
    start: int
    count: int
    seed: int
    path_length: float
    dx: float
    n_terms: int | None
    crossing_kwargs: dict
    coherence: object = None
    track: float | None = None
    serial: bool = False  # march on the worker's own thread (an executor's worker)


def _plan(bridge, vehicle, psd, *, speed, lane_y, nodes, points, dt, n_modes, approach,
          contact="linear", backend="auto"):
    """Set-up shared by every chunk: time step, crossing arguments, path length, smooth run.

    Returns ``(vehicle, crossing_kwargs, path_length, smooth)``; ``dt`` defaults to
    :func:`bvi_nb.simulate.default_dt` for the PSD's upper cut-off, so all chunks and the
    smooth-surface run share one time grid.
    """
    if dt is None:
        dt = default_dt(bridge, vehicle, speed=speed, lane_y=lane_y, f_road=psd.f_max,
                        approach=approach)
    if isinstance(vehicle, Placement):
        vehicle = [vehicle]
    crossing_kwargs = dict(speed=float(speed), lane_y=lane_y, dt=float(dt), n_modes=n_modes,
                           nodes=None if nodes is None else [int(k) for k in nodes],
                           points=None if points is None else [tuple(map(float, p))
                                                                for p in points],
                           approach=float(approach), backend=march.resolve_backend(backend))
    if contact != "linear":
        crossing_kwargs["contact"] = contact
    smooth = crossing(bridge, vehicle, **crossing_kwargs)
    return (vehicle, crossing_kwargs,
            path_length(bridge, vehicle, lane_y=lane_y, approach=approach), smooth)


def _chunk_tasks(bridge, vehicle, psd, *, first, n_samples, chunk_size, seed, path_length,
                 dx, n_terms, crossing_kwargs, coherence=None, track=None,
                 serial=False) -> list[_Task]:
    """Chunks ``first .. n_samples-1`` of ``chunk_size`` samples (the last may be shorter)."""
    return [_Task(bridge, vehicle, psd, s, min(chunk_size, n_samples - s), int(seed),
                  float(path_length), float(dx), n_terms, crossing_kwargs, coherence, track,
                  serial)
            for s in range(first, n_samples, chunk_size)]


def _run_chunk(task: _Task) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """Sample the chunk's profiles and march them together; return histories, DAF, lift-off."""
    kwargs = dict(length=task.path_length, dx=task.dx, n_samples=task.count, seed=task.seed,
                  n_terms=task.n_terms, start=task.start)
    if task.coherence is None:
        profiles = sample(task.psd, **kwargs)
    else:
        profiles = sample_tracks(task.psd, track=task.track, coherence=task.coherence,
                                 **kwargs)
    # a tensile tyre is reported once by the caller (``run``), not from inside a worker
    # whose stderr may or may not reach the user
    with warnings.catch_warnings(), (march.serial() if task.serial
                                     else contextlib.nullcontext()):
        warnings.simplefilter("ignore", TensileContactWarning)
        res = crossing(task.bridge, task.vehicle, profile=profiles, **task.crossing_kwargs)
    return task.start, res.displacement, res.daf(), res.lift_off


def _warn_tensile(lift_off: np.ndarray, stacklevel: int) -> None:
    """One warning in the caller's process if any sample's tyre went tensile (linear contact)."""
    if np.any(lift_off > 0):
        warnings.warn(
            f"a tyre force went tensile in {np.mean(np.any(lift_off > 0, axis=1)):.0%} of the "
            "samples with contact='linear' (the wheel pulls the deck down; the DAF is that of "
            "a model that cannot exist); contact='unilateral' lets wheels lift off",
            TensileContactWarning, stacklevel=stacklevel)


def _widest_track(vehicle, lane_y, bridge) -> float | None:
    tracks = [2 * abs(w.lateral) for p in _placements(vehicle, lane_y, bridge)
              if isinstance(p.vehicle, MULTI_DOF) for w in p.vehicle.wheels if w.lateral]
    return max(tracks) if tracks else None


class _Welford:
    """Sequential mean / variance of histories, one sample at a time (order-exact)."""

    def __init__(self, shape: tuple[int, ...]):
        self.count = 0
        self.mean = np.zeros(shape)
        self.m2 = np.zeros(shape)

    def add(self, histories: np.ndarray) -> None:
        for h in histories:
            self.count += 1
            delta = h - self.mean
            self.mean += delta / self.count
            self.m2 += delta * (h - self.mean)

    def std(self) -> np.ndarray:
        if self.count < 2:
            return np.zeros_like(self.mean)
        return np.sqrt(self.m2 / (self.count - 1))


def _progress_bar(total: int, enabled: bool, desc: str):
    if not enabled:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:  # tqdm is an optional extra: run without a bar
        return None
    return tqdm(total=total, desc=desc, unit="sample")


# --------------------------------------------------------------------------- run


def run(
    bridge,
    vehicle,
    psd,
    *,
    n_samples: int,
    seed: int,
    speed: float,
    lane_y: float | None = None,
    nodes: Sequence[int] | None = None,
    points: Sequence[tuple[float, float]] | None = None,
    dt: float | None = None,
    n_modes: int | None = None,
    chunk_size: int | None = None,
    executor: Executor | None = None,
    progress: bool = True,
    approach: float = 0.0,
    dx: float = 0.05,
    n_terms: int | None = None,
    checkpoint: str | os.PathLike | None = None,
    contact: str = "linear",
    coherence=None,
    backend: str = "auto",
    method: str = "march",
) -> MonteCarloResult:
    """Monte Carlo of a crossing over ``n_samples`` random roughness profiles.

    Parameters
    ----------
    bridge : Bridge
        From :mod:`bvi_nb.bridges` or :func:`bvi_nb.paper.bridge`.
    vehicle : vehicle or list of (vehicle, lane_y, entry_x)
        Any vehicle of :mod:`bvi_nb.vehicles`, as for :func:`bvi_nb.simulate.crossing`.
    psd : HondaPSD or ISO8608PSD
        Roughness PSD [m^3/cycle]; profiles of length ``approach + span (+ offsets)`` [m]
        on a grid ``dx`` [m] by :func:`bvi_nb.roughness.sample`.
    n_samples : int
        Number of roughness samples (the paper: 1000).
    seed : int
        Root seed; sample ``k`` uses ``SeedSequence(seed)``'s child ``k``.
    speed : float
        Vehicle speed [m/s].
    lane_y, nodes, points, dt, n_modes, approach
        As for :func:`bvi_nb.simulate.crossing`; ``dt`` defaults to
        :func:`bvi_nb.simulate.default_dt` for the PSD's upper cut-off and is shared by
        every chunk and the smooth-surface run.
    chunk_size : int, optional
        Samples per batched march (default ``min(n_samples, 500)``); results do not depend
        on it.
    executor : concurrent.futures.Executor, optional
        Runs chunks elsewhere (a ``ProcessPoolExecutor``, dask's
        ``Client.get_executor()``); ``None`` runs in this process. Results are gathered in
        sample order.
    progress : bool
        Show a tqdm progress bar (a widget in JupyterLab, text in a terminal).
    dx : float
        Profile grid spacing [m].
    n_terms : int, optional
        Number of terms of the spectral series (default from the PSD, see
        :func:`bvi_nb.roughness.default_n_terms`).
    checkpoint : path, optional
        File to save progress to after every chunk and to resume from.
    contact : {"linear", "unilateral"}
        Tyre contact model, as for :func:`bvi_nb.simulate.crossing`.
    coherence : str or callable, optional
        ``None``: one profile per sample read by every wheel. Otherwise left and right
        tracks by :func:`bvi_nb.roughness.sample_tracks` with this coherence, for the
        widest wheel track of the vehicles (the left track is the same profile as with
        ``None``).
    backend : {"auto", "numpy", "compiled"}
        The march, as for :func:`bvi_nb.simulate.crossing` (recorded in ``inputs``: a
        checkpoint resumes only with the same backend). In this process the compiled
        march spreads each chunk over numba's threads; in an executor's workers it runs
        one thread per worker.
    method : {"march", "superposition"}
        ``"march"``: every sample is marched. ``"superposition"`` (linear contact only):
        the response to every unit grid value (elevation and slope) of the profile grid is
        marched once and each sample is its own profile's grid values times these
        responses (:mod:`bvi_nb.superposition`): the same samples as the march, to
        rounding, for ``2 M`` marches (``4 M`` with two tracks; ``M`` profile grid points)
        plus one product per sample. In this process only (no ``executor`` or
        ``checkpoint``); ``chunk_size`` is not used.

    Returns
    -------
    MonteCarloResult
    """
    n_samples = validation.count("n_samples", n_samples)
    backend = march.resolve_backend(backend)
    chunk_size = min(n_samples, 500) if chunk_size is None else validation.count(
        "chunk_size", chunk_size)
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"seed must be a non-negative int, got {seed!r}")
    speed = validation.positive("speed", speed, "m/s")
    dx = validation.positive("dx", dx, "m")
    approach = validation.non_negative("approach", approach, "m")
    if n_terms is not None:
        n_terms = validation.count("n_terms", n_terms, minimum=2)
    _check_psd(psd)
    _check_method(method, contact, executor, checkpoint)
    _check_executor(executor)  # before any work; a named pool opens only to submit chunks
    if executor == "none":
        executor = None
    track = None
    if coherence is not None:
        track = _widest_track(vehicle, lane_y, bridge)
        if track is None:
            raise ValueError("coherence needs a vehicle with a wheel track (Axle(track=...))")
    vehicle, crossing_kwargs, path_length, smooth = _plan(
        bridge, vehicle, psd, speed=speed, lane_y=lane_y, nodes=nodes, points=points, dt=dt,
        n_modes=n_modes, approach=approach, contact=contact, backend=backend)
    inputs = {
        "bridge": describe(bridge),
        "vehicle": describe(vehicle),
        "psd": describe(psd),
        "n_samples": n_samples,
        "seed": int(seed),
        "speed": float(speed),
        "lane_y": None if lane_y is None else float(lane_y),
        "nodes": crossing_kwargs["nodes"],
        "points": None if points is None else [list(p) for p in crossing_kwargs["points"]],
        "dt": float(smooth.dt),
        "n_modes": smooth.n_modes,
        "approach": float(approach),
        "dx": float(dx),
        "n_terms": n_terms,
        "contact": contact,
        "backend": crossing_kwargs["backend"],
        "coherence": coherence if coherence is None or isinstance(coherence, str)
        else repr(coherence),
        "bvi_nb_version": __version__,
        "numpy_version": np.__version__,
    }
    if method != "march":  # march runs keep their fingerprints and checkpoints
        inputs["method"] = method
    inputs["fingerprint"] = fingerprint(bridge, vehicle, psd, inputs, smooth.n_modes
                                        if n_modes is not None else None)
    _check_run_memory(n_samples, chunk_size, smooth, path_length, dx, n_terms, psd, vehicle)

    n_out = smooth.displacement.shape[2]
    acc = _Welford(smooth.displacement.shape[1:])
    daf = np.full((n_samples, n_out), np.nan)
    lift_off = np.full((n_samples, smooth.tyre_force.shape[2]), np.nan)
    done = 0
    ckpt = None if checkpoint is None else Path(checkpoint)
    if ckpt is not None and ckpt.exists():
        done = _resume(ckpt, inputs, acc, daf, lift_off)

    tasks = _chunk_tasks(bridge, vehicle, psd, first=done, n_samples=n_samples,
                         chunk_size=chunk_size, seed=seed, path_length=path_length, dx=dx,
                         n_terms=n_terms, crossing_kwargs=crossing_kwargs,
                         coherence=coherence, track=track, serial=executor is not None)
    bar = _progress_bar(n_samples, progress, "Monte Carlo")
    if bar is not None and done:
        bar.update(done)

    def consume(start: int, histories: np.ndarray, chunk_daf: np.ndarray,
                chunk_lift_off: np.ndarray) -> None:
        nonlocal done
        acc.add(histories)
        daf[start:start + len(chunk_daf)] = chunk_daf
        lift_off[start:start + len(chunk_daf)] = chunk_lift_off
        done = start + len(chunk_daf)
        if ckpt is not None:
            _save_checkpoint(ckpt, inputs, acc, daf, done, lift_off)

    try:
        if method == "superposition":
            _superpose(bridge, vehicle, psd, smooth, crossing_kwargs, path_length, dx,
                       n_terms, seed, n_samples, coherence, track, consume, bar)
        elif executor is None:
            for task in tasks:
                consume(*_run_chunk(task))
                if bar is not None:
                    bar.update(task.count)
        else:
            with executor_scope(executor) as pool:
                _consume_in_order(pool, tasks, consume, bar)
    finally:
        if bar is not None:
            bar.close()

    if contact == "linear":
        _warn_tensile(lift_off, stacklevel=3)
    return MonteCarloResult(
        t=smooth.t, mean=acc.mean.copy(), std=acc.std(), daf=daf,
        smooth=smooth.displacement[0], smooth_daf=smooth.daf()[0], static=smooth.static,
        output_labels=smooth.output_labels, inputs=inputs, lift_off=lift_off,
    )


def _consume_in_order(executor: Executor, tasks: list, consume, bar) -> None:
    """Submit every chunk to ``executor`` and ``consume`` the results in sample order."""
    futures = [executor.submit(_run_chunk, task) for task in tasks]
    index = {id(f): i for i, f in enumerate(futures)}
    ready: dict[int, tuple] = {}
    next_i = 0
    for fut in as_completed(futures):
        i = index.pop(id(fut))
        ready[i] = fut.result()
        futures[i] = None  # drop the future (and an executor's copy) once read
        if bar is not None:
            bar.update(tasks[i].count)
        while next_i in ready:  # accumulate in sample order only
            consume(*ready.pop(next_i))
            next_i += 1


def _check_method(method: str, contact: str, executor, checkpoint) -> None:
    if method not in ("march", "superposition"):
        raise ValueError(f"method must be 'march' or 'superposition', got {method!r}")
    if method == "superposition":
        if contact != "linear":
            raise ValueError(f"method='superposition' needs contact='linear' (a model linear "
                             f"in the roughness), got contact={contact!r}")
        if checkpoint is not None or executor not in (None, "none"):
            raise ValueError("method='superposition' runs in this process: pass neither "
                             "executor nor checkpoint")


def _superpose(bridge, vehicle, psd, smooth, crossing_kwargs, path_length, dx, n_terms,
               seed, n_samples, coherence, track, consume, bar) -> None:
    """Feed ``consume`` the samples of :mod:`bvi_nb.superposition`, block by block."""
    from .superposition import basis, samples

    b = basis(bridge, vehicle, psd, crossing_kwargs=crossing_kwargs, smooth=smooth,
              path_length=path_length, dx=dx, n_terms=n_terms, coherence=coherence,
              track=track)
    static_peak = np.max(np.abs(smooth.static), axis=0)
    n_out = smooth.displacement.shape[2]
    for start, disp, tyre in samples(b, seed=int(seed), first=0, count=n_samples,
                                     n_outputs=n_out):
        consume(start, disp, np.max(np.abs(disp), axis=1) / static_peak,
                np.mean(tyre < 0, axis=1))
        if bar is not None:
            bar.update(len(disp))


def _save_checkpoint(path: Path, inputs: dict, acc: _Welford, daf: np.ndarray,
                     done: int, lift_off: np.ndarray) -> None:
    _write_npz(path, {"inputs": np.array(json.dumps(inputs, sort_keys=True)),
                      "done": np.array(done), "count": np.array(acc.count), "mean": acc.mean,
                      "m2": acc.m2, "daf": daf, "lift_off": lift_off})


def _resume(path: Path, inputs: dict, acc: _Welford, daf: np.ndarray,
            lift_off: np.ndarray) -> int:
    data = _read_npz(path, ("inputs", "done", "count", "mean", "m2", "daf", "lift_off"))
    try:
        saved = json.loads(str(data["inputs"]))
    except ValueError:
        raise ValueError(f"checkpoint {path} has unreadable inputs; remove it") from None
    if saved != json.loads(json.dumps(inputs, sort_keys=True)):
        raise StaleCheckpointError(
            f"checkpoint {path} was made with other inputs; remove it or choose another "
            "path (it is never overwritten silently)")
    done, count = int(data["done"]), int(data["count"])
    shapes_ok = (data["mean"].shape == acc.mean.shape and data["m2"].shape == acc.m2.shape
                 and data["daf"].shape == daf.shape and data["lift_off"].shape == lift_off.shape
                 and count == done
                 and 0 <= done <= daf.shape[0])
    if not shapes_ok:
        raise ValueError(f"checkpoint {path} is inconsistent with its inputs (array shapes "
                         f"or sample counts); remove it")
    acc.count = count
    acc.mean[...] = data["mean"]
    acc.m2[...] = data["m2"]
    daf[...] = data["daf"]
    lift_off[...] = data["lift_off"]
    return done


def _check_run_memory(n_samples, chunk_size, smooth, path_length, dx, n_terms, psd,
                      vehicle) -> None:
    """Refuse a run whose DAF array, accumulators, checkpoint and one chunk's profiles and
    crossing would not fit in the memory limit."""
    from .roughness import default_n_terms, profile_bytes
    from .simulate import crossing_bytes

    nt, n_out = smooth.displacement.shape[1:]
    n_veh = smooth.contact_force.shape[2]
    n_points = int(path_length / dx) + 2
    terms = default_n_terms(psd, path_length, dx) if n_terms is None else n_terms
    state = 8.0 * (n_samples * n_out + 2 * nt * n_out)  # daf + Welford mean, m2
    chunk = (profile_bytes(chunk_size, n_points, terms)
             + crossing_bytes(nt, chunk_size, n_veh, smooth.n_modes, n_out))
    validation.check_memory(
        f"a Monte Carlo run of {n_samples} samples in chunks of {chunk_size} "
        f"({nt} steps, {smooth.n_modes} modes)", 2 * state + chunk,
        hint="use a smaller chunk_size or fewer samples")


def _check_executor(executor) -> None:
    """Refuse an ``executor`` that is not ``None``, ``"processes"``, ``"none"`` or an object
    with a ``submit`` method, naming the argument."""
    if isinstance(executor, str):
        if executor not in ("processes", "none"):
            raise ValueError(f"executor {executor!r} unknown; pass 'processes', 'none', None "
                             "or a concurrent.futures.Executor")
    elif executor is not None and not callable(getattr(executor, "submit", None)):
        raise ValueError(f"executor must be a concurrent.futures.Executor, 'processes', "
                         f"'none' or None, got {executor!r}")


def exit_with_parent(poll_seconds: float = 1.0) -> None:
    """Pool-worker initializer: make this process exit when its parent dies.

    On Linux ``prctl(PR_SET_PDEATHSIG, SIGKILL)`` has the kernel kill the worker when its
    parent process goes; everywhere a daemon thread also polls ``os.getppid()`` every
    ``poll_seconds`` [s] and exits when the parent has changed (re-parented to init).
    """
    parent = os.getppid()
    if sys.platform.startswith("linux"):
        with contextlib.suppress(Exception):
            import ctypes
            import signal

            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL))  # PR_SET_PDEATHSIG
    if os.getppid() != parent or parent == 1:  # the parent died before prctl took effect
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(poll_seconds)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, daemon=True, name="bvi_nb-parent-watchdog").start()


# --- chapter 08 ---


@contextlib.contextmanager
def executor_scope(executor: Executor | str | None) -> Iterator[Executor | None]:
    """The executor to submit work to, for the duration of a ``with`` block.

    ``"processes"`` opens a process pool (one worker per core, workers exit with this
    process) and shuts it down at the end of the block; ``"none"`` and ``None`` yield
    ``None`` (run in this process); an object with a ``submit`` method (a
    :class:`concurrent.futures.Executor`, a dask ``Client.get_executor()``) is yielded
    unchanged and left open. Functions that submit several runs (e.g.
    :func:`bvi_nb.paper.calibrate_pavements`) use it so that one named pool serves them all.
    The results do not depend on the choice: the samples and their arithmetic are the same.
    """
    _check_executor(executor)
    if executor != "processes":
        yield None if executor == "none" else executor
        return
    pool = ProcessPoolExecutor(initializer=exit_with_parent)
    try:
        yield pool
    except BaseException:  # an error or an interrupt: drop the chunks not yet started
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


# --- chapter 04/07 ---

__all__ += ["running_mean", "mean_deviation", "mean_deviation_rows"]


def running_mean(values: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Running mean of samples taken in order, and its standard error.

    Parameters
    ----------
    values : array_like (n,) or (n, m)
        Samples along axis 0, in the order they were drawn (e.g. the DAF [-] of each
        sample, per output); any unit.

    Returns
    -------
    mean, se : ndarray, the shape of ``values``
        ``mean[k]`` is the mean of the first ``k + 1`` samples and ``se[k] = s_k /
        sqrt(k + 1)`` its standard error, with ``s_k`` their sample standard deviation
        (``ddof=1``), in the unit of ``values``; ``se[0]`` is NaN (one sample has no spread).
        Sums run over the deviations from the first sample, so a large common offset does
        not cancel digits.

    Raises
    ------
    ValueError
        If ``values`` is empty, has more than two dimensions or is not finite.
    """
    x = np.asarray(values, dtype=float)
    if x.ndim not in (1, 2) or x.shape[0] == 0:
        raise ValueError(f"values must have shape (n,) or (n, m) with n >= 1, got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError("values must be finite")
    d = x - x[0]
    n = np.arange(1, x.shape[0] + 1).reshape((-1,) + (1,) * (x.ndim - 1))
    s1, s2 = np.cumsum(d, axis=0), np.cumsum(d * d, axis=0)
    mean = x[0] + s1 / n
    with np.errstate(invalid="ignore", divide="ignore"):
        var = np.maximum(s2 - s1 * s1 / n, 0.0) / (n - 1)
    se = np.sqrt(var / n)
    se[0] = np.nan
    return mean, se


def mean_deviation(result: MonteCarloResult) -> np.ndarray:
    """Standardised deviation of the ensemble mean from the smooth-surface history.

    ``z(t) = (mean(t) - smooth(t)) / (std(t) / sqrt(n_s))`` per output: the difference of
    the Monte Carlo mean displacement [m] and the smooth-surface displacement [m] in units
    of the mean's standard error [m]. For a model linear in a zero-mean roughness the
    expected mean is the smooth history, so ``z`` is sampling noise of unit variance.

    Parameters
    ----------
    result : MonteCarloResult
        With at least two samples.

    Returns
    -------
    ndarray (nt, n_outputs)
        ``z`` [-]; NaN where the SD is zero (at rest, e.g. ``t = 0``).
    """
    if result.n_samples < 2:
        raise ValueError(f"result must hold at least 2 samples, got {result.n_samples}")
    se = result.std / np.sqrt(result.n_samples)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(se > 0, (result.mean - result.smooth) / se, np.nan)


def mean_deviation_rows(results: dict) -> list[dict]:
    """:func:`mean_deviation` summarised per case and output.

    Parameters
    ----------
    results : dict
        ``{case: MonteCarloResult}``, e.g. from :func:`bvi_nb.study.run_study`.

    Returns
    -------
    list of dict
        One row per case and output with keys ``case``, ``output`` (its label),
        ``max_abs_diff`` (largest ``|mean - smooth|`` over time [m]), ``rms_z`` and
        ``max_abs_z`` (RMS and largest ``|z|`` over the steps where ``z`` is defined [-];
        NaN when it is defined nowhere, e.g. a moving force, whose samples do not differ).
    """
    rows = []
    for case, res in results.items():
        z = mean_deviation(res)
        diff = np.max(np.abs(res.mean - res.smooth), axis=0)
        for o, label in enumerate(res.output_labels):
            zo = z[np.isfinite(z[:, o]), o]  # empty when the SD is zero at every step
            rows.append({"case": case, "output": label, "max_abs_diff": float(diff[o]),
                         "rms_z": float(np.sqrt(np.mean(zo**2))) if zo.size else np.nan,
                         "max_abs_z": float(np.max(np.abs(zo))) if zo.size else np.nan})
    return rows
