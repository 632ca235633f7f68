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
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from . import montecarlo, paper, validation
from .bridges import Bridge
from .calibration import reference_responses
from .roughness import HondaPSD
from .simulate import default_dt

__all__ = ["CASES", "run_case", "run_study", "table1", "format_table1", "write_table1_csv",
           "TABLE1_COLUMNS", "Variant", "sensitivity", "sensitivity_variants",
           "format_sensitivity"]

#: (pavement, vehicle) pairs in the order of the paper's Table 1.
CASES: tuple[tuple[str, str], ...] = tuple(
    (pavement, vehicle) for pavement in paper.PAVEMENTS for vehicle in paper.VEHICLES)
#: Columns of ``table1.csv``.
TABLE1_COLUMNS = ("pavement", "vehicle", "node", "daf_mean", "daf_std", "paper_daf_mean",
                  "rel_diff", "daf_p95", "daf_p95_low", "daf_p95_high", "daf_p99",
                  "daf_p99_low", "daf_p99_high", "exact_sd_peak_m")
#: The fractile columns of ``table1.csv``: (column, probability, field of the fractiles).
_FRACTILE_COLUMNS = tuple((f"daf_p{p}{suffix}", p / 100, field) for p in (95, 99)
                          for suffix, field in (("", "value"), ("_low", "low"),
                                                ("_high", "high")))


def run_case(
    pavement: str,
    vehicle: str,
    *,
    n_samples: int = paper.N_SAMPLES,
    seed: int = paper.SEED,
    n_modes: int | None = None,
    dt: float | None = None,
    chunk_size: int | None = None,
    executor: Executor | str | None = None,
    progress: bool = True,
    bridge=None,
    psd=None,
    checkpoint: str | os.PathLike | None = None,
    preset: str | None = None,
    contact: str = "linear",
    backend: str = "auto",
) -> montecarlo.MonteCarloResult:
    """One case of the study.

    Parameters
    ----------
    pavement : {"normal", "damaged"}
    vehicle : {"I", "II"}
    n_samples, seed, n_modes, dt, chunk_size, executor, progress, checkpoint
        As for :func:`bvi_nb.montecarlo.run` (``n_modes=None``: full FE model).
    bridge : Bridge, optional
        Default :func:`bvi_nb.paper.bridge` with the preset's damping (the calibrated one
        unless ``preset="literal"``).
    psd : optional
        Roughness PSD [m^3/cycle] replacing the pavement (for sensitivity studies); default
        ``paper.pavement(pavement, preset)``.
    preset : str, optional
        Preset for :func:`bvi_nb.paper.pavement` (default: calibrated); a name of
        :data:`bvi_nb.paper.PRESETS` also selects that preset's bridge damping.
    contact : {"linear", "unilateral"}
        Tyre contact (:func:`bvi_nb.simulate.crossing`): the paper's linear model, or wheels
        that lift off instead of pulling the deck down.
    backend : {"auto", "numpy", "compiled"}
        The march (:func:`bvi_nb.simulate.crossing`); the results agree to rounding.
    """
    if vehicle not in paper.VEHICLES:
        raise ValueError(f"unknown vehicle {vehicle!r}; choose one of {list(paper.VEHICLES)}")
    if bridge is None:
        bridge = paper.bridge(damping=_damping_of(preset))
    return montecarlo.run(
        bridge,
        paper.VEHICLES[vehicle],
        paper.pavement(pavement, preset) if psd is None else psd,
        n_samples=n_samples, seed=seed, speed=paper.SPEED, lane_y=paper.LANE_Y,
        nodes=paper.OUTPUT_NODES, dt=dt, n_modes=n_modes, chunk_size=chunk_size,
        executor=executor, progress=progress, checkpoint=checkpoint, contact=contact,
        backend=backend,
    )


def run_study(
    *,
    n_samples: int = paper.N_SAMPLES,
    seed: int = paper.SEED,
    cases: tuple[tuple[str, str], ...] = CASES,
    **options,
) -> dict[tuple[str, str], montecarlo.MonteCarloResult]:
    """Run every case; ``options`` go to :func:`run_case`. Keys are (pavement, vehicle).

    ``executor="processes"`` opens one process pool that serves every case.
    """
    bridge = options.pop("bridge", None) or paper.bridge(
        damping=_damping_of(options.get("preset")))
    with montecarlo.executor_scope(options.pop("executor", None)) as pool:
        return {case: run_case(*case, n_samples=n_samples, seed=seed, bridge=bridge,
                               executor=pool, **options)
                for case in cases}


def _damping_of(preset: str | None) -> str:
    """The bridge damping preset that goes with a pavement preset."""
    return preset if preset in paper.PRESETS else "calibrated"


def table1(results: dict[tuple[str, str], montecarlo.MonteCarloResult], *,
           fractiles: dict | None = None, exact: dict | None = None) -> list[dict]:
    """Rows of Table 1: mean and SD of the DAF per (pavement, vehicle, node), with the
    paper's value, the smooth-surface DAF and the standard error of our mean.

    ``fractiles`` (case -> :class:`bvi_nb.fractiles.DAFFractiles`, with the 95 and 99 %
    fractiles) adds ``daf_p95``, ``daf_p95_low``/``_high`` (bootstrap interval) and the same
    for 99 %; ``exact`` (case -> :class:`bvi_nb.moments.ResponseStatistics`) adds the peak of
    the exact displacement SD ``exact_sd_peak_m`` [m].
    """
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
            frac = (fractiles or {}).get((pavement, vehicle))
            for column, p, attr in _FRACTILE_COLUMNS if frac is not None else ():
                i = int(np.flatnonzero(np.isclose(frac.probabilities, p))[0])
                rows[-1][column] = float(getattr(frac, attr)[i, o])
            if exact is not None and (pavement, vehicle) in exact:
                rows[-1]["exact_sd_peak_m"] = float(exact[(pavement, vehicle)].std_peak()[o])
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
    """Write ``table1.csv`` with :data:`TABLE1_COLUMNS` (DAF rounded to 4 decimals; the
    fractile and exact-SD columns empty where the rows lack them).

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
                             else f"{r['daf_mean'] / paper_value - 1:.4f}",
                             *(f"{r[c]:.4f}" if c in r else "" for c, _, _ in _FRACTILE_COLUMNS),
                             f"{r['exact_sd_peak_m']:.6e}" if "exact_sd_peak_m" in r else ""])
    return path


# --------------------------------------------------------------------------- sensitivity


@dataclass(frozen=True, eq=False)
class Variant:
    """One documented change from the paper preset, for a row of :func:`sensitivity`.

    Parameters
    ----------
    bridge : Bridge, optional
        The bridge (default :func:`bvi_nb.paper.bridge` with the preset's damping).
    lane_y : float
        Vehicle path [m].
    approach : float
        Rough approach length before the bridge [m].
    f_min, f_max : float
        Roughness cut-offs [cycle/m] (the level ``a`` stays the preset's).
    n_modes : int, optional
        Bridge modes (None: full FE model).
    dt_factor : float
        Time step as a multiple of the default step.
    n_samples : int, optional
        Samples (default: the ``n_samples`` of :func:`sensitivity`).
    """

    bridge: Bridge | None = None
    lane_y: float = paper.LANE_Y
    approach: float = 0.0
    f_min: float = paper.CALIBRATION_F_MIN
    f_max: float = paper.CALIBRATION_F_MAX
    n_modes: int | None = None
    dt_factor: float = 1.0
    n_samples: int | None = None


def _output_nodes(bridge: Bridge, reference: Bridge) -> list[int]:
    """The paper's output nodes located by position (x / L, y) on another mesh."""
    nodes = []
    for k in paper.OUTPUT_NODES:
        x, y = reference.node_xy(k)
        nodes.append(bridge.node_at(x / reference.length * bridge.length, y, tol=1e-6))
    return nodes


def sensitivity(
    variants: dict[str, Variant],
    *,
    n_samples: int = paper.N_SAMPLES,
    seed: int = paper.SEED,
    preset: str = "calibrated",
    executor: Executor | str | None = None,
) -> list[dict]:
    """Table 1 and Vehicle I's contrast for each variant of the paper preset.

    Each variant costs one Monte Carlo run per vehicle at the preset's roughness shape; both
    pavements then follow by exact rescaling in ``a`` (:mod:`bvi_nb.calibration`). All rows
    use the same seed (common random numbers), so differences between rows are much more
    precise than each row's Monte Carlo error.

    Returns
    -------
    list of dict
        Per variant: ``name``, ``f1_hz``, ``means`` ({(pavement, vehicle): (3,) mean DAF at
        nodes 10/38/59}), ``contrast`` ({pavement: Vehicle I node 10 / node 38}),
        ``worst_rel_diff`` (largest ``|ours / paper - 1|``) and ``max_change`` (largest
        relative change of a mean from the first row).

    ``executor`` is ``None``, ``"processes"`` (one pool for every variant) or an executor;
    the numbers do not depend on it.
    """
    with montecarlo.executor_scope(executor) as pool:  # one named pool for every variant
        reference_bridge = paper.bridge(damping=preset)
        rows = []
        for name, var in variants.items():
            rows.append(_sensitivity_row(name, var, reference_bridge, rows[:1], n_samples=n_samples,
                                         seed=seed, preset=preset, executor=pool))
    return rows


def _sensitivity_row(name: str, var: Variant, reference_bridge: Bridge, first: list[dict], *,
                     n_samples: int, seed: int, preset: str, executor) -> dict:
    """One row of :func:`sensitivity`; ``first`` holds the first row (empty for the first)."""
    model = reference_bridge if var.bridge is None else var.bridge
    psd = HondaPSD(a=paper.PRESETS[preset]["a"]["normal"], b=paper.CALIBRATION_B,
                   f_min=var.f_min, f_max=var.f_max)
    nodes = _output_nodes(model, reference_bridge)
    responses = {}
    for vehicle_name, vehicle in paper.VEHICLES.items():
        dt = default_dt(model, vehicle, speed=paper.SPEED, lane_y=var.lane_y,
                        f_road=psd.f_max, approach=var.approach) * var.dt_factor
        responses[vehicle_name] = reference_responses(
            model, vehicle, psd, n_samples=var.n_samples or n_samples, seed=seed,
            speed=paper.SPEED, lane_y=var.lane_y, nodes=nodes, dt=dt,
            n_modes=var.n_modes, executor=executor, approach=var.approach)
    means = {(p, v): responses[v].daf(paper.PRESETS[preset]["a"][p]).mean(axis=0)
             for p in paper.PAVEMENTS for v in paper.VEHICLES}
    return {
        "name": name, "f1_hz": float(model.frequencies(1)[0]), "means": means,
        "contrast": vehicle_i_contrast(means),
        "worst_rel_diff": max(abs(d["rel_diff"]) for d in table1_deviations(means)),
        "max_change": 0.0 if not first else float(max(
            np.max(np.abs(means[c] / first[0]["means"][c] - 1)) for c in means)),
    }


def sensitivity_variants(preset: str = "calibrated") -> dict[str, Variant]:
    """The documented (not fitted) one-change-at-a-time variants of the paper preset.

    Approach length, midspan diaphragm stiffness (span re-found for 3.45 Hz), lane over or
    between girders, roughness cut-offs, the girders' torsional mass about their own
    centroid (the preset) or the deck mid-plane (parallel axis), mesh refinement, and the
    convergence rows (dt halved, modal truncation, samples). The first row is the preset.
    """
    import dataclasses

    damping = paper.PRESETS[preset]["f2_hz"]

    def damped(model: Bridge) -> Bridge:
        return paper.with_damping(model, damping)

    def diaphragm(scale: float) -> Bridge:
        section = dataclasses.replace(paper.DIAPHRAGM, inertia=paper.DIAPHRAGM.inertia * scale,
                                      torsion_constant=paper.DIAPHRAGM.torsion_constant * scale)
        span = paper.calibrate_span(diaphragm=section)
        return damped(paper.deck(span, diaphragm=section))

    girder = paper.GIRDER
    lever = girder.depth - girder.centroid_height + 0.5 * paper.SLAB_THICKNESS
    mid_plane = dataclasses.replace(
        girder, polar_inertia=girder.polar_inertia + girder.area * lever**2)
    between = paper.LANE_Y + 0.5 * paper.GIRDER_SPACING
    return {
        "preset": Variant(),
        "approach 20 m": Variant(approach=20.0),
        "approach 50 m": Variant(approach=50.0),
        "diaphragm stiffness x0.1": Variant(bridge=diaphragm(0.1)),
        "diaphragm stiffness x10": Variant(bridge=diaphragm(10.0)),
        f"lane between girders (y={between:.3f} m)": Variant(lane_y=between),
        "upper cut-off 2 cycle/m": Variant(f_max=2.0),
        "upper cut-off 5 cycle/m": Variant(f_max=5.0),
        "upper cut-off 10 cycle/m": Variant(f_max=10.0),
        "lower cut-off 0.01 cycle/m": Variant(f_min=0.01),
        "girder torsional mass, mid-plane": Variant(bridge=damped(paper.deck(girder=mid_plane))),
        "mesh 20 x 12": Variant(bridge=damped(paper.deck(refinement=2))),
        "mesh 40 x 24": Variant(bridge=damped(paper.deck(refinement=4))),
        "dt / 2": Variant(dt_factor=0.5),
        "40 modes": Variant(n_modes=40),
        "80 modes": Variant(n_modes=80),
        "4000 samples": Variant(n_samples=4000),
    }


def sensitivity_record(rows: list[dict]) -> list[dict]:
    """JSON-friendly rows of :func:`sensitivity` (case keys as "pavement/vehicle")."""
    return [{**r, "means": {f"{p}/{v}": [float(m) for m in r["means"][(p, v)]]
                            for p, v in r["means"]}} for r in rows]


def stored_sensitivity() -> list[dict]:
    """The sensitivity table behind notebook 08 (``bvi_nb/data/sensitivity.json``, written by
    ``bvi-nb sensitivity``), with case keys back as (pavement, vehicle) tuples."""
    import json
    from importlib import resources

    record = json.loads(resources.files("bvi_nb").joinpath("data/sensitivity.json").read_text())
    return [{**r, "means": {tuple(k.split("/")): np.array(v) for k, v in r["means"].items()}}
            for r in record["rows"]]


def format_sensitivity(rows: list[dict]) -> str:
    """The sensitivity table as fixed-width text (mean DAF at nodes 10/38/59 per case)."""
    cases = [(p, v) for p in paper.PAVEMENTS for v in paper.VEHICLES]
    head = f"{'variant':<34} {'f1 Hz':>6} " + " ".join(
        f"{p[:3]}/{v:<2} 10/38/59   " for p, v in cases) + " contrast n/d  worst  change"
    lines = [head]
    for r in rows:
        cells = " ".join("/".join(f"{m:.2f}" for m in r["means"][c]) + " " for c in cases)
        lines.append(f"{r['name']:<34} {r['f1_hz']:6.3f} {cells} "
                     f"{r['contrast']['normal']:.2f}/{r['contrast']['damaged']:.2f}"
                     f"  {100 * r['worst_rel_diff']:4.1f}%  {100 * r['max_change']:5.1f}%")
    return "\n".join(lines)


def compare_meshes(
    refinements: tuple[int, ...] = (1, 2),
    *,
    vehicle: str = "I",
    pavement: str = "damaged",
    n_samples: int = 100,
    seed: int = paper.SEED,
    preset: str = "calibrated",
    executor: Executor | str | None = None,
) -> dict[int, montecarlo.MonteCarloResult]:
    """The same Monte Carlo case on refined meshes of the paper's deck (``10 r x 6 r``).

    Outputs at the positions of the paper's nodes 10, 38 and 59; full FE model, the preset's
    damping and pavement; keyed by the refinement factor ``r``. ``executor="processes"``
    opens one pool for every mesh.
    """
    reference = paper.bridge(damping=preset)
    out = {}
    with montecarlo.executor_scope(executor) as pool:  # one named pool for every mesh
        for r in refinements:
            model = paper.with_damping(paper.deck(refinement=r), paper.PRESETS[preset]["f2_hz"])
            out[r] = montecarlo.run(
                model, paper.VEHICLES[vehicle], paper.pavement(pavement, preset),
                n_samples=n_samples, seed=seed, speed=paper.SPEED, lane_y=paper.LANE_Y,
                nodes=_output_nodes(model, reference), executor=pool,
                chunk_size=max(1, -(-n_samples // 2)), progress=False)
    return out


# --- chapter 08 ---

__all__ += ["Table", "damping_profile_table", "profile_summary", "pavement_levels_table",
            "vehicle_i_contrast", "table1_deviations", "deviation_table", "claims_table",
            "edge_difference"]


@dataclass(frozen=True, repr=False)
class Table:
    """A small table of formatted cells: HTML in a notebook, fixed-width text elsewhere.

    Parameters
    ----------
    columns : tuple of str
        Column headings.
    rows : tuple of tuple of str
        Cells, already formatted (units in the headings), one tuple per row.
    caption : str
        Shown above the table.
    """

    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    caption: str = ""

    def __post_init__(self) -> None:
        for k, row in enumerate(self.rows):
            if len(row) != len(self.columns):
                raise ValueError(f"rows[{k}] has {len(row)} cells for {len(self.columns)} "
                                 "columns")

    def __str__(self) -> str:
        cells = [self.columns, *self.rows]
        widths = [max(len(str(r[j])) for r in cells) for j in range(len(self.columns))]
        lines = [self.caption] if self.caption else []
        for r in cells:
            lines.append("  ".join(str(c).ljust(w) if j == 0 else str(c).rjust(w)
                                   for j, (c, w) in enumerate(zip(r, widths, strict=True))))
        return "\n".join(line.rstrip() for line in lines)

    __repr__ = __str__

    def _repr_html_(self) -> str:
        import html

        def tr(cells, tag):
            return "<tr>" + "".join(f"<{tag}>{html.escape(str(c))}</{tag}>" for c in cells) \
                + "</tr>"
        caption = f"<caption>{html.escape(self.caption)}</caption>" if self.caption else ""
        return (f"<table>{caption}<thead>{tr(self.columns, 'th')}</thead><tbody>"
                + "".join(tr(r, "td") for r in self.rows) + "</tbody></table>")


def damping_profile_table(profile: list[dict]) -> Table:
    """The profile of the joint fit over the second Rayleigh frequency, one row per point.

    ``profile`` is :attr:`bvi_nb.paper.DampingCalibration.profile` or the ``"profile"`` of
    :func:`bvi_nb.paper.stored_calibration`. Columns: reading, ``f2`` [Hz], the fitted
    levels ``a`` [m^3/cycle], the objective ``J`` and its excess over the minimum with the
    bootstrap SE, admitted (excess <= 2 SE), the largest ``|ours / paper - 1|`` and Vehicle
    I's contrast node 10 / node 38 (normal/damaged).
    """
    rows = tuple((r["reading"], f"{r['f2_hz']:.1f}", f"{r['a_normal']:.3e}",
                  f"{r['a_damaged']:.3e}", f"{r['objective']:.4f}",
                  f"{r['objective_excess']:.4f}", f"{r['excess_se']:.4f}",
                  "yes" if r["admitted"] else "no", f"{100 * r['worst_rel_diff']:.1f} %",
                  f"{r['contrast_normal']:.2f}/{r['contrast_damaged']:.2f}")
                 for r in profile)
    return Table(("reading", "f2 [Hz]", "a normal [m³/cycle]", "a damaged [m³/cycle]", "J",
                  "J − J_min", "± SE", "admitted", "worst |diff|", "contrast n/d"), rows)


def profile_summary(profile: list[dict]) -> dict:
    """What the damping profile decides: the best ``f2`` [Hz], the lowest admitted ``f2``
    [Hz], whether mass-proportional damping (``f2 = inf``) and the literal reading are
    admitted, and the literal reading's objective excess in bootstrap SEs."""
    best = min(profile, key=lambda r: r["objective"])
    admitted = [r["f2_hz"] for r in profile if r["admitted"] and r["reading"] == "family"]
    literal = next((r for r in profile if r["reading"] == "literal"), None)
    if literal is None or not profile:
        raise ValueError("profile must hold the literal reading's row (reading='literal'), "
                         "as paper.calibrate's profile does")
    return {"best_f2_hz": float(best["f2_hz"]),
            "lowest_admitted_f2_hz": float(min(admitted)) if admitted else None,
            "mass_proportional_admitted": any(np.isinf(f) for f in admitted),
            "literal_admitted": bool(literal["admitted"]),
            "literal_excess_in_se": float(literal["objective_excess"] / literal["excess_se"])}


def pavement_levels_table(calibration: paper.Calibration, preset: str = "calibrated"
                          ) -> Table:
    """The pavement levels of a :class:`bvi_nb.paper.Calibration` beside a preset's.

    Per pavement: the refitted ``a`` and the preset's [m^3/cycle at 1 cycle/m],
    ``G_d(0.1 cycle/m)`` [1e-6 m^3], its ISO 8608 class and nearest Honda condition, and the
    ISO class of the uncalibrated Honda mapping (``paper.pavement(name, "honda")``).
    """
    if preset not in paper.PRESETS:
        raise ValueError(f"preset must be one of {sorted(paper.PRESETS)}, got {preset!r}")
    levels = paper.PRESETS[preset]["a"]
    rows = tuple((r["pavement"], f"{r['a']:.4g}", f"{levels[r['pavement']]:.4g}",
                  f"{1e6 * r['gd0']:.0f}", r["iso_class"], r["honda_condition"],
                  paper.pavement(r["pavement"], "honda").iso_class())
                 for r in calibration.summary())
    return Table(("pavement", "a refitted [m³/cycle]", f"a preset ({preset}) [m³/cycle]",
                  "Gd(0.1) [1e-6 m³]", "ISO class", "nearest Honda",
                  "ISO class, Honda mapping"), rows)


def vehicle_i_contrast(means: dict) -> dict[str, float]:
    """Vehicle I's end-to-midspan contrast, mean DAF at node 10 over node 38, per pavement.

    ``means`` maps (pavement, vehicle) to the three node means (ours, or
    :data:`bvi_nb.paper.TABLE1`).
    """
    return {p: float(means[(p, "I")][0] / means[(p, "I")][1]) for p in paper.PAVEMENTS}


def table1_deviations(means: dict) -> list[dict]:
    """Per case of Table 1, the entry farthest from the paper's.

    ``means`` maps (pavement, vehicle) to the mean DAF at nodes 10/38/59 (e.g.
    :meth:`bvi_nb.paper.Calibration.mean_daf`). Returns one dict per case in the paper's
    order: ``pavement``, ``vehicle``, ``node``, ``ours``, ``paper`` and ``rel_diff``
    (``ours / paper - 1`` at that node, the largest in magnitude of the three).
    """
    rows = []
    for case, target in paper.TABLE1.items():
        rel = np.asarray(means[case], dtype=float) / np.asarray(target) - 1.0
        o = int(np.argmax(np.abs(rel)))
        rows.append({"pavement": case[0], "vehicle": case[1], "node": paper.OUTPUT_NODES[o],
                     "ours": float(means[case][o]), "paper": float(target[o]),
                     "rel_diff": float(rel[o])})
    return rows


def deviation_table(presets: dict[str, dict]) -> Table:
    """Each preset's worst Table 1 entry per case, side by side (not a full Table 1).

    ``presets`` maps a preset name to its ``means`` (as for :func:`table1_deviations`).
    Per case and preset: the node farthest from the paper, ours against the paper's value,
    and the relative difference [%].
    """
    columns = ["pavement / vehicle"]
    for name in presets:
        columns += [f"{name}: node", f"{name}: ours / paper", f"{name}: diff"]
    per_preset = [table1_deviations(means) for means in presets.values()]
    rows = []
    for k, case in enumerate(paper.TABLE1):
        row = [f"{case[0]} / {case[1]}"]
        for devs in per_preset:
            d = devs[k]
            row += [str(d["node"]), f"{d['ours']:.2f} / {d['paper']:.2f}",
                    f"{100 * d['rel_diff']:+.1f} %"]
        rows.append(tuple(row))
    return Table(tuple(columns), tuple(rows))


def claims_table(rows: list[dict]) -> Table:
    """The decided claims (:func:`bvi_nb.reproduction.check_claims`) as a table: the
    claim, its test, our numbers, the margin (statistic minus threshold) with its standard
    error, and the verdict."""
    return Table(("#", "claim", "test", "ours", "margin", "± SE", "verdict"),
                 tuple((str(k), r["claim"], r["reading"], r["numbers"],
                        f"{r['statistic'] - r['threshold']:+.3f}", f"{r['se']:.3f}",
                        r["verdict"]) for k, r in enumerate(rows, 1)))


def edge_difference(coarse: montecarlo.MonteCarloResult, fine: montecarlo.MonteCarloResult,
                    edges: npt.ArrayLike, speed: float = paper.SPEED,
                    within: float = 0.5) -> tuple[float, float]:
    """Largest SD difference between two meshes near element edges and elsewhere.

    Parameters
    ----------
    coarse, fine : MonteCarloResult
        The same case on two meshes (same times, same outputs).
    edges : array_like
        Element-edge positions ``x`` [m] along the span of the coarse mesh.
    speed : float
        Vehicle speed [m/s]; the vehicle is at ``x = speed t``.
    within : float
        Distance from an edge [m] that counts as "near".

    Returns
    -------
    near, elsewhere : float
        Largest ``|SD_fine - SD_coarse|`` over the outputs, as a fraction of the coarse
        mesh's peak SD, at times when the vehicle is within ``within`` of an edge and at
        the other times.
    """
    within = validation.positive("within", within, "m")
    speed = validation.positive("speed", speed, "m/s")
    if np.shape(coarse.std) != np.shape(fine.std) or not np.array_equal(coarse.t, fine.t):
        raise ValueError("coarse and fine must be the same case on the same time grid "
                         f"(SD shapes {np.shape(coarse.std)} and {np.shape(fine.std)})")
    edges = np.asarray(edges, dtype=float).ravel()
    if edges.size == 0:
        raise ValueError("edges must hold at least one element-edge position [m]")
    x = speed * np.asarray(coarse.t)
    difference = np.max(np.abs(fine.std - coarse.std), axis=1) / coarse.std.max()
    near = np.min(np.abs(x[:, None] - edges[None, :]), axis=1) < within
    if near.all() or not near.any():
        raise ValueError(f"within = {within} m puts {'every' if near.all() else 'no'} time "
                         "step near an edge; nothing to compare")
    return float(difference[near].max()), float(difference[~near].max())
