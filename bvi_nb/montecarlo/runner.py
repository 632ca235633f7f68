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

import os
from collections.abc import Sequence
from concurrent.futures import Executor
from pathlib import Path

import numpy as np

from .. import __version__, validation
from ..outputs import Output
from ..roughness import check_psd, default_n_terms, profile_bytes
from ..simulate import (
    CrossingOptions,
    CrossingPlan,
    bridge_features,
    crossing_bytes,
    crossing_options,
    march,
    plan_crossing,
    widest_track,
)
from ..simulate.speed import SpeedProfile, speed_record
from .checkpoint import resume, save_checkpoint
from .chunks import chunk_tasks, per_sample, run_chunk, warn_tensile
from .execution import check_executor, progress_bar, run_in_order
from .provenance import describe, fingerprint
from .result import MonteCarloResult, Welford
from .superposition import basis, samples

__all__ = ["run"]

def run(
    bridge,
    vehicle,
    psd,
    *,
    n_samples: int,
    seed: int,
    speed: float | SpeedProfile | None = None,
    lane_y: float | None = None,
    nodes: Sequence[int] | None = None,
    points: Sequence[tuple[float, float]] | None = None,
    outputs: Sequence[Output] | None = None,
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
    static_correction: bool | None = None,
    envelopment=None,
    options: CrossingOptions | None = None,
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
    speed : float or SpeedProfile
        Vehicle speed [m/s], or a speed that varies (:class:`bvi_nb.simulate.SpeedProfile`,
        as for :func:`bvi_nb.simulate.crossing`).
    lane_y, nodes, points, outputs, dt, n_modes, approach
        As for :func:`bvi_nb.simulate.crossing`; ``dt`` defaults to
        :func:`bvi_nb.simulate.default_dt` for the PSD's upper cut-off and is shared by
        every chunk and the smooth-surface run. The statistics are of each output's
        quantity (:mod:`bvi_nb.outputs`).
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
        responses (:mod:`bvi_nb.montecarlo.superposition`): the same samples as the march, to
        rounding, for ``2 M`` marches (``4 M`` with two tracks; ``M`` profile grid points)
        plus one product per sample. In this process only (no ``executor`` or
        ``checkpoint``); ``chunk_size`` is not used.
    static_correction : bool, optional
        As for :func:`bvi_nb.simulate.crossing` (default: on for load effects when modes
        are truncated).
    envelopment : float, Envelopment or sequence, optional
        The tyres' contact patch, as for :func:`bvi_nb.simulate.crossing`: every sample (and
        the smooth-surface run, with the bridge's road features) is read through it, so
        the input PSD is ``|H(n)|^2 G(n)``. Recorded in ``inputs`` when given.
    options : CrossingOptions, optional
        The crossing's options as one value (then ``speed``, ``lane_y``, ``nodes``,
        ``points``, ``outputs``, ``dt``, ``n_modes``, ``approach``, ``contact``,
        ``backend``, ``static_correction`` and ``envelopment`` stay at their defaults).

    Returns
    -------
    MonteCarloResult
    """
    validation.bridge("bridge", bridge)
    n_samples = validation.count("n_samples", n_samples)
    chunk_size = min(n_samples, 500) if chunk_size is None else validation.count(
        "chunk_size", chunk_size)
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"seed must be a non-negative int, got {seed!r}")
    dx = _checked_grid(bridge, validation.positive("dx", dx, "m"))
    if n_terms is not None:
        n_terms = validation.count("n_terms", n_terms, minimum=2)
    check_psd(psd)
    opts = crossing_options(options, speed=speed, lane_y=lane_y, dt=dt, n_modes=n_modes,
                            nodes=nodes, points=points, outputs=outputs, approach=approach,
                            contact=contact, backend=backend,
                            static_correction=static_correction, envelopment=envelopment)
    march.resolve_backend(opts.backend)
    _check_method(method, opts.contact, executor, checkpoint)
    check_executor(executor)  # before any work; a named pool opens only to submit chunks
    if executor == "none":
        executor = None
    track = None
    if coherence is not None:
        track = widest_track(vehicle, opts.lane_y, bridge)
        if track is None:
            raise ValueError("coherence needs a vehicle with a wheel track (Axle(track=...))")
    plan = plan_crossing(bridge, vehicle, psd, opts, dx=dx)
    inputs = _inputs(bridge, plan, psd, n_samples=n_samples, seed=seed, dx=dx,
                     n_terms=n_terms, coherence=coherence, method=method,
                     legacy=options is None and outputs is None)
    _check_run_memory(n_samples, chunk_size, plan, dx, n_terms, psd)
    state = _State(plan.smooth, n_samples, inputs,
                   None if checkpoint is None else Path(checkpoint))
    bar = progress_bar(n_samples, progress, "Monte Carlo")
    if bar is not None and state.done:
        bar.update(state.done)
    try:
        if method == "superposition":
            _superpose(bridge, plan, psd, dx, n_terms, seed, n_samples, coherence, track,
                       state.consume, bar)
        else:
            tasks = chunk_tasks(bridge, plan.vehicle, psd, first=state.done,
                                n_samples=n_samples, chunk_size=chunk_size, seed=seed,
                                path_length=plan.path_length, dx=dx, n_terms=n_terms,
                                options=plan.options, coherence=coherence, track=track,
                                serial=executor is not None)
            run_in_order(executor, run_chunk, tasks, state.consume, bar)
    finally:
        if bar is not None:
            bar.close()
    if opts.contact == "linear":
        warn_tensile(state.samples["lift_off"], stacklevel=3)
    smooth = plan.smooth
    return MonteCarloResult(
        t=smooth.t, mean=state.acc.mean.copy(), std=state.acc.std(),
        daf=state.samples["daf"], smooth=smooth.response[0], smooth_daf=smooth.daf()[0],
        static=smooth.static_response, output_labels=smooth.output_labels, inputs=inputs,
        lift_off=state.samples["lift_off"], concurrent=state.samples.get("concurrent"),
    )


class _State:
    """The accumulated statistics of a run (resumed from and saved to its checkpoint)."""

    def __init__(self, smooth, n_samples: int, inputs: dict, checkpoint: Path | None):
        self.acc = Welford(smooth.response.shape[1:])
        first = per_sample(smooth.response, smooth.static_response, smooth.outputs,
                           smooth.output_labels, smooth.lift_off)
        self.samples = {name: np.full((n_samples,) + value.shape[1:], np.nan)
                        for name, value in first.items()}
        self.inputs, self.checkpoint, self.done = inputs, checkpoint, 0
        if checkpoint is not None and checkpoint.exists():
            self.done = resume(checkpoint, inputs, self.acc, self.samples)

    def consume(self, start: int, histories: np.ndarray, chunk: dict) -> None:
        self.acc.add(histories)
        count = len(histories)
        for name, value in chunk.items():
            self.samples[name][start:start + count] = value
        self.done = start + count
        if self.checkpoint is not None:
            save_checkpoint(self.checkpoint, self.inputs, self.acc, self.samples, self.done)


def _checked_grid(bridge, dx: float) -> float:
    """``dx`` [m], refused (naming it) when it is coarser than a cell that holds the
    bridge's smallest joint or road feature (:mod:`bvi_nb.roughness.defects`)."""
    sizes = [(f.smallest_feature(), f) for f in bridge_features(bridge)
             if f.smallest_feature() > 0]
    if sizes:
        need, feature = min(sizes, key=lambda item: item[0])
        if dx > need * (1 + 1e-9):
            raise ValueError(f"dx = {dx:g} m is coarser than the bridge's {feature!r} allows: "
                             f"pass dx <= {need:g} m")
    return dx


def _inputs(bridge, plan: CrossingPlan, psd, *, n_samples, seed, dx, n_terms, coherence,
            method, legacy: bool) -> dict:
    """The JSON record of a run and its fingerprint (``legacy``: outputs given as
    ``nodes=`` / ``points=`` or by default, recorded as such)."""
    opts, smooth = plan.options, plan.smooth
    outputs = opts.outputs or ()
    nodes = [o.node for o in outputs if o.node is not None]
    points = [list(o.point) for o in outputs if o.point is not None]
    inputs = {
        "bridge": describe(bridge), "vehicle": describe(plan.vehicle), "psd": describe(psd),
        "n_samples": n_samples, "seed": int(seed), "speed": speed_record(opts.speed),
        "lane_y": opts.lane_y,
        "nodes": nodes or None, "points": points or None,
    }
    if not legacy:
        inputs["outputs"] = [o.to_dict() for o in outputs] or None
    inputs.update({
        "dt": float(smooth.dt), "n_modes": smooth.n_modes, "approach": opts.approach,
        "dx": float(dx), "n_terms": n_terms, "contact": opts.contact,
        "backend": opts.backend,
        "coherence": coherence if coherence is None or isinstance(coherence, str)
        else repr(coherence),
        "bvi_nb_version": __version__, "numpy_version": np.__version__,
    })
    if method != "march":  # march runs keep their fingerprints and checkpoints
        inputs["method"] = method
    if opts.envelopment is not None:  # so do runs without envelopment
        inputs["envelopment"] = opts.envelopment_record()
    inputs["fingerprint"] = fingerprint(bridge, plan.vehicle, psd, inputs, smooth.n_modes
                                        if opts.n_modes is not None else None)
    return inputs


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


def _superpose(bridge, plan: CrossingPlan, psd, dx, n_terms, seed, n_samples, coherence,
               track, consume, bar) -> None:
    """Feed ``consume`` the samples of :mod:`bvi_nb.montecarlo.superposition`, by blocks."""
    smooth = plan.smooth
    b = basis(bridge, plan.vehicle, psd, options=plan.options, smooth=smooth,
              path_length=plan.path_length, dx=dx, n_terms=n_terms, coherence=coherence,
              track=track)
    n_out = smooth.response.shape[2]
    for start, values, tyre in samples(b, seed=int(seed), first=0, count=n_samples,
                                       n_outputs=n_out):
        consume(start, values, per_sample(values, smooth.static_response, smooth.outputs,
                                          smooth.output_labels, np.mean(tyre < 0, axis=1)))
        if bar is not None:
            bar.update(len(values))


def _check_run_memory(n_samples, chunk_size, plan: CrossingPlan, dx, n_terms, psd) -> None:
    """Refuse a run whose DAF array, accumulators, checkpoint and one chunk's profiles and
    crossing would not fit in the memory limit."""
    smooth, path_length = plan.smooth, plan.path_length
    nt, n_out = smooth.response.shape[1:]
    n_contacts = smooth.tyre_force.shape[2]
    n_vehicle_dofs = sum(dofs.shape[2] for dofs in smooth.vehicle_dofs)
    n_points = int(path_length / dx) + 2
    terms = default_n_terms(psd, path_length, dx) if n_terms is None else n_terms
    state = 8.0 * (n_samples * n_out + 2 * nt * n_out)  # daf + Welford mean, m2
    chunk = (profile_bytes(chunk_size, n_points, terms)
             + crossing_bytes(nt, chunk_size, n_contacts, smooth.n_modes, n_out,
                              n_vehicle_dofs=n_vehicle_dofs))
    validation.check_memory(
        f"a Monte Carlo run of {n_samples} samples in chunks of {chunk_size} "
        f"({nt} steps, {smooth.n_modes} modes)", 2 * state + chunk,
        hint="use a smaller chunk_size or fewer samples")

