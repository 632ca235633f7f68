"""The seed paper's study: Song, Biondini & Bergman -- bridge, vehicles, pavements, Table 1.

The bridge
----------
The paper refers to Wang, Huang & Shahawy (1992) for the bridge's dimensions and
properties, which we could not consult; the model below is a documented reconstruction
consistent with everything the paper states (Fig. 2: a 10 x 6 mesh of Kirchhoff
rectangular plates, 50 Euler beam elements along x and 6 along y; lane at
``y_v = 3.201 m``; Rayleigh damping, "first two modal damping ratios 0.02"; fundamental
frequency 3.45 Hz):

* deck: 10 x 6 ACM plate elements, width 9.6012 m (6 x 1.6002 m = 31.5 ft), concrete slab
  0.1905 m (7.5 in);
* 5 girders along the mesh lines 2–6 of 7 (1-based; ``y = 1.6002 .. 8.0010 m``), spacing
  1.6002 m (5.25 ft) and 1.6002 m overhangs, so the lane ``y = 3.201 m`` runs over the
  second girder (mesh line 3, ``y = 3.2004 m``); 5 x 10 = 50 girder beam elements;
* AASHTO Type III prestressed girders: ``A = 0.3610 m^2``, ``I = 0.05219 m^4``,
  ``J = 0.006965 m^4``, depth 1.143 m, centroid 0.515 m above the soffit, acting
  compositely with a 1.6002 m slab strip (see
  :meth:`bvi_nb.bridges.GirderProfile.beam_section`); polar inertia for the torsional
  mass ``I_x + I_y = 0.05219 + 0.005085 m^4`` (``I_y`` of the Type III section, 12,217 in^4);
* one diaphragm (cross-beam) line of 6 elements at midspan over the whole width: a
  0.2 m x 0.9 m concrete rectangle (``A = 0.18 m^2``, ``I = 0.2 x 0.9^3 / 12``, ``J`` by
  Roark's formula for a rectangle, ``I_p = A (0.2^2 + 0.9^2) / 12``), our assumption;
* concrete ``E = 30 GPa``, ``nu = 0.2``, ``rho = 2400 kg/m^3`` throughout;
* span ``L`` calibrated so that the first natural frequency is the paper's 3.45 Hz
  (:func:`calibrate_span`; the result is stored in :data:`SPAN`).

Damping: a calibrated unknown
-----------------------------
"Rayleigh damping with the first two modal damping ratios 0.02" does not say at which two
frequencies the ratios are pinned. Read literally (modes 1 and 2 of this model: bending at
3.45 Hz and torsion at 3.71 Hz, nearly the same frequency) the Rayleigh curve rises to
3.2-7.0 % over the modes of 10-25 Hz (3.9 % from 13 Hz up), where the stiff Vehicle I
(15.9 Hz) excites the deck (``bridge(damping="literal").damping_ratios()``; notebook 08).
We therefore treat the second frequency as an unknown of the same standing as the roughness levels:
the family is Rayleigh damping with ``xi = 0.02`` at 3.45 Hz and at ``f2`` in
``[f_mode2, inf)`` (``f2 = inf``: mass-proportional damping), and ``f2`` is fitted
jointly with the two pavements' ``a`` to the paper's Table 1 (:func:`calibrate`). Two named
presets (:data:`PRESETS`): ``"calibrated"`` (the default everywhere) and ``"literal"``
(modes 1 and 2, with its own fitted pavements).

Node numbering follows Fig. 2 (across the width first, 1-based, ``k = 7 i + j + 1``), so
the paper's output nodes 10, 38 and 59 lie on the vehicle path ``y = 3.2004 m`` at
``x = 0.1 L``, ``0.5 L`` and ``0.8 L``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.optimize

from .bridges import (
    BeamSection,
    Bridge,
    GirderProfile,
    RayleighDamping,
    _with_rayleigh,
    rayleigh_ratios,
    slab_girder,
)
from .calibration import fit_roughness_level, reference_responses
from .montecarlo import executor_scope
from .roughness import (
    HONDA_CONDITIONS,
    ISO8608_CLASSES,
    ISO8608PSD,
    HondaPSD,
    honda,
    iso8608,
)
from .vehicles import Oscillator

#: fundamental frequency of the paper's bridge [Hz]
FIRST_FREQUENCY_HZ = 3.45
#: transverse position of the vehicle path [m]
LANE_Y = 3.201
#: the paper's output nodes (Fig. 2 numbering)
OUTPUT_NODES = (10, 38, 59)
#: modal damping ratios of the first two modes (Rayleigh damping)
DAMPING_RATIOS = (0.02, 0.02)
#: modes at which the damping ratios are imposed in the literal reading (1-based)
DAMPING_MODES = (1, 2)
#: damping ratio of the calibrated family at 3.45 Hz and at the second frequency f2 [-]
DAMPING_RATIO = 0.02

#: plate elements along x and across the width
N_X, N_Y = 10, 6
#: girder spacing = overhang = plate element width [m] (5.25 ft)
GIRDER_SPACING = 1.6002
#: deck width [m]
WIDTH = N_Y * GIRDER_SPACING
#: 1-based mesh lines across the width carrying girders
GIRDER_LINES = (2, 3, 4, 5, 6)
#: 1-based mesh line along x carrying the midspan diaphragm
CROSS_BEAM_LINES = (N_X // 2 + 1,)
#: slab thickness [m] (7.5 in)
SLAB_THICKNESS = 0.1905
#: concrete Young's modulus [Pa], Poisson ratio [-], density [kg/m^3]
YOUNGS_MODULUS = 30.0e9
POISSON_RATIO = 0.2
DENSITY = 2400.0

#: AASHTO Type III girder (composite action with the slab is added by ``slab_girder``)
GIRDER = GirderProfile(
    area=0.3610,
    inertia=0.05219,
    torsion_constant=0.006965,
    depth=1.143,
    centroid_height=0.515,
    polar_inertia=0.05219 + 0.005085,
)

_DIAPHRAGM_B, _DIAPHRAGM_H = 0.2, 0.9  # [m]
_RATIO = _DIAPHRAGM_B / _DIAPHRAGM_H
#: midspan diaphragm, a 0.2 m x 0.9 m concrete rectangle (our assumption)
DIAPHRAGM = BeamSection(
    area=_DIAPHRAGM_B * _DIAPHRAGM_H,
    inertia=_DIAPHRAGM_B * _DIAPHRAGM_H**3 / 12.0,
    # Roark: J = a b^3 (16/3 - 3.36 (b/a)(1 - b^4/(12 a^4))) with half-sides a >= b
    torsion_constant=(_DIAPHRAGM_H / 2)
    * (_DIAPHRAGM_B / 2) ** 3
    * (16.0 / 3.0 - 3.36 * _RATIO * (1.0 - _RATIO**4 / 12.0)),
    polar_inertia=_DIAPHRAGM_B * _DIAPHRAGM_H * (_DIAPHRAGM_B**2 + _DIAPHRAGM_H**2) / 12.0,
)

#: span [m]: ``calibrate_span(3.45)`` (brentq on the first frequency of :func:`bridge`)
#: gave 26.29013 m; rounded to mm (f_1 = 3.4500 Hz at this span)
SPAN = 26.290


def damping(f2_hz: float) -> RayleighDamping:
    """The calibrated damping family: Rayleigh, 2 % at 3.45 Hz and at ``f2_hz`` [Hz].

    ``f2_hz = inf`` is mass-proportional damping (``xi(f) = 0.02 * 3.45 / f``).
    """
    return rayleigh_ratios(FIRST_FREQUENCY_HZ, f2_hz, DAMPING_RATIO, DAMPING_RATIO)


def bridge(length: float | None = None, damping: str | float = "calibrated") -> Bridge:
    """The paper's slab-girder bridge (see the module docstring).

    Parameters
    ----------
    length : float, optional
        Span [m]; defaults to the calibrated :data:`SPAN`.
    damping : {"calibrated", "literal"} or float
        ``"calibrated"`` (default): the fitted second frequency of :data:`PRESETS`;
        ``"literal"``: Rayleigh with 2 % in modes 1 and 2 of the model; a number: the
        second frequency ``f2`` [Hz] of :func:`damping` (``inf`` = mass-proportional).

    Returns
    -------
    Bridge
        ``kind="slab_girder"``.
    """
    return with_damping(deck(length), damping)


def with_damping(model: Bridge, damping: str | float | None = "calibrated") -> Bridge:
    """``model`` with one of the paper's damping readings (see :func:`bridge`).

    ``None`` or ``"literal"`` pins Rayleigh damping at the model's own modes 1 and 2.
    """
    if isinstance(damping, str):
        if damping not in PRESETS:
            raise ValueError(f"damping must be one of {tuple(PRESETS)} or a frequency f2 "
                             f"[Hz], got {damping!r}")
        damping = PRESETS[damping]["f2_hz"]
    if damping is None:  # the literal reading: Rayleigh pinned at modes 1 and 2
        return _with_rayleigh(model, DAMPING_RATIOS, DAMPING_MODES)
    if isinstance(damping, bool) or not isinstance(damping, int | float | np.floating):
        raise ValueError(f"damping must be a preset name or a frequency f2 [Hz], got {damping!r}")
    return model.with_damping(_paper_damping(float(damping)))


_paper_damping = damping  # for functions whose ``damping`` argument shadows the name


def deck(
    length: float | None = None,
    *,
    refinement: int = 1,
    diaphragm: BeamSection = DIAPHRAGM,
    girder: GirderProfile = GIRDER,
) -> Bridge:
    """The paper's slab-girder deck, undamped, with the variants of a sensitivity study.

    Parameters
    ----------
    length : float, optional
        Span [m]; default :data:`SPAN`.
    refinement : int
        Mesh refinement factor ``r``: ``10 r x 6 r`` plates (``r = 1`` is the paper's mesh);
        girders stay on the lines ``y = 1.6002 k`` m and the diaphragm at midspan.
    diaphragm : BeamSection
        Midspan cross-beam section (default :data:`DIAPHRAGM`).
    girder : GirderProfile
        Girder profile (default :data:`GIRDER`).

    Returns
    -------
    Bridge
        ``kind="slab_girder"``, no damping (apply it with :func:`with_damping`).
    """
    if isinstance(refinement, bool) or int(refinement) != refinement or refinement < 1:
        raise ValueError(f"refinement must be a positive integer, got {refinement!r}")
    r = int(refinement)
    return slab_girder(
        length=SPAN if length is None else length,
        width=WIDTH,
        n_x=N_X * r,
        n_y=N_Y * r,
        slab_thickness=SLAB_THICKNESS,
        youngs_modulus=YOUNGS_MODULUS,
        poisson_ratio=POISSON_RATIO,
        density=DENSITY,
        girder_lines=tuple(r * (line - 1) + 1 for line in GIRDER_LINES),
        girder_section=girder,
        cross_beam_lines=(N_X * r // 2 + 1,),
        cross_beam_section=diaphragm,
        damping_ratios=(0.0, 0.0),
    )



_paper_bridge = bridge  # for functions whose ``bridge`` argument shadows the name


def calibrate_span(target_hz: float = FIRST_FREQUENCY_HZ, **deck_options) -> float:
    """Span [m] at which the bridge's first natural frequency is ``target_hz`` [Hz].

    Root of ``f_1(L) - target_hz`` by :func:`scipy.optimize.brentq` on 10–60 m;
    ``deck_options`` go to :func:`deck` (e.g. another diaphragm).
    """
    if not target_hz > 0:
        raise ValueError(f"target_hz must be positive, got {target_hz!r}")

    def residual(length: float) -> float:
        return float(deck(length, **deck_options).frequencies(1)[0]) - target_hz

    return float(scipy.optimize.brentq(residual, 10.0, 60.0, xtol=1e-6))


# --------------------------------------------------------------------------- vehicles

#: Vehicle I of the paper: a stiff oscillator (sqrt(k/m) = 100 rad/s) standing in for the
#: "moving mass" problem. Mass [kg], damping [kg/s], stiffness [N/m].
VEHICLE_I = Oscillator(mass=1.0e4, damping=4.0e4, stiffness=1.0e8)
#: Vehicle II of the paper: the "moving oscillator" (sqrt(k/m) = 6.28 rad/s = 1.0 Hz).
VEHICLE_II = Oscillator(mass=1.0e4, damping=3.768e4, stiffness=3.944e5)
#: Vehicles by the paper's names.
VEHICLES = {"I": VEHICLE_I, "II": VEHICLE_II}
#: Vehicle speed [m/s].
SPEED = 10.0

# --------------------------------------------------------------------------- pavements

#: The paper's two pavements.
PAVEMENTS = ("normal", "damaged")
#: Exponent and cut-offs [cycle/m] of the calibrated pavements (fixed; only ``a`` is fitted).
CALIBRATION_B, CALIBRATION_F_MIN, CALIBRATION_F_MAX = 1.94, 0.05, 3.3
#: The named presets of the paper's unknowns: the second Rayleigh frequency ``f2_hz`` [Hz]
#: of :func:`damping` (``None``: modes 1 and 2, the literal reading; ``inf``:
#: mass-proportional) and the roughness coefficient ``a`` of each pavement
#: [m^3/cycle at 1 cycle/m] (``G = a f^-1.94`` on 0.05-3.3 cycle/m). Both fitted to the
#: paper's Table 1 on the ``log(DAF - 1)`` scale by :func:`calibrate` (1000 samples, seed
#: :data:`SEED`, full FE model, default dt; ``a`` rounded to 4 significant digits). The
#: "literal" pavements are the 1-D fits at the literal damping. The full record of the fit
#: (profile over ``f2``, residuals) is ``bvi_nb/data/calibration.json``
#: (:func:`stored_calibration`); ``bvi-nb calibrate`` reruns it.
PRESETS: dict[str, dict] = {
    "calibrated": {"f2_hz": 253.3, "a": {"normal": 1.222e-6, "damaged": 3.507e-6}},
    "literal": {"f2_hz": None, "a": {"normal": 2.143e-6, "damaged": 6.104e-6}},
}
#: The calibrated roughness coefficients (the default pavements).
CALIBRATED_A = PRESETS["calibrated"]["a"]
#: The calibrated second Rayleigh frequency [Hz] (the default damping).
CALIBRATED_F2_HZ = PRESETS["calibrated"]["f2_hz"]


def pavement(name: str, preset: str | None = None) -> HondaPSD | ISO8608PSD:
    """Roughness PSD of the paper's ``"normal"`` or ``"damaged"`` pavement [m^3/cycle].

    Parameters
    ----------
    name : {"normal", "damaged"}
    preset : str, optional
        ``None`` or ``"calibrated"`` (default): the calibrated level
        :data:`CALIBRATED_A` with ``b = 1.94`` and cut-offs 0.05-3.3 cycle/m;
        ``"literal"``: the level fitted with the literal damping reading (:data:`PRESETS`).
        ``"honda"``: the uncalibrated mapping of :func:`bvi_nb.roughness.honda` ("normal" =
        "ordinary" = ISO C, "damaged" = ISO D). Any Honda condition ("very good", "good",
        "ordinary", "damaged") or ISO 8608 class letter ("A".."H") selects that preset.
    """
    if name not in PAVEMENTS:
        raise ValueError(f"unknown paper pavement {name!r}; choose one of {PAVEMENTS}")
    key = "calibrated" if preset is None else str(preset).strip().lower()
    if key in PRESETS:
        return HondaPSD(a=PRESETS[key]["a"][name], b=CALIBRATION_B, f_min=CALIBRATION_F_MIN,
                        f_max=CALIBRATION_F_MAX)
    if key == "honda":
        return honda(name)
    if key.upper() in ISO8608_CLASSES:
        return iso8608(key)
    if key.replace("_", " ") in HONDA_CONDITIONS or key in ("normal",):
        return honda(key)
    raise ValueError(
        f"unknown pavement preset {preset!r}; choose one of "
        + ", ".join(repr(k) for k in PRESETS)
        + f", 'honda', a Honda condition {list(HONDA_CONDITIONS)} or an ISO 8608 class "
        f"{list(ISO8608_CLASSES)} (case-insensitive)")


def calibrate_pavements(
    *,
    n_samples: int = 1000,
    seed: int | None = None,
    n_modes: int | None = None,
    dt: float | None = None,
    executor=None,
    bridge: Bridge | None = None,
) -> Calibration:
    """Rerun the calibration of :data:`CALIBRATED_A` (seeded, deterministic).

    One Monte Carlo run per vehicle at a reference level (the "ordinary" Honda preset)
    keeps every response history; the DAF at any other ``a`` follows exactly by rescaling
    (:mod:`bvi_nb.calibration`), so each pavement's ``a`` is a cheap 1-D least-squares fit
    of our mean DAFs to the paper's Table 1 entries of that pavement (both vehicles,
    nodes 10/38/59) on the ``log(DAF - 1)`` scale, which weights the small Vehicle II
    excesses like the large Vehicle I ones.

    Parameters
    ----------
    n_samples, seed, n_modes, dt, executor
        As for :func:`bvi_nb.montecarlo.run` (seed default :data:`SEED`); ``executor`` may
        be ``"processes"`` (one pool for both vehicles' runs), the numbers do not depend on it.
    bridge : Bridge, optional
        Default :func:`bridge`.
    """
    bridge = _paper_bridge() if bridge is None else bridge
    seed = SEED if seed is None else seed
    reference = HondaPSD(a=honda("ordinary").a, b=CALIBRATION_B, f_min=CALIBRATION_F_MIN,
                         f_max=CALIBRATION_F_MAX)
    with executor_scope(executor) as pool:  # one named pool serves both vehicles
        responses = {
            name: reference_responses(bridge, vehicle, reference, n_samples=n_samples,
                                      seed=seed, speed=SPEED, lane_y=LANE_Y,
                                      nodes=OUTPUT_NODES, dt=dt, n_modes=n_modes,
                                      executor=pool)
            for name, vehicle in VEHICLES.items()}
    fitted, residuals = {}, {}
    for name in PAVEMENTS:
        a, res = fit_roughness_level([responses[v] for v in VEHICLES],
                                     [TABLE1[(name, v)] for v in VEHICLES])
        fitted[name], residuals[name] = a, res
    return Calibration(a=fitted, residuals=residuals, responses=responses,
                       n_samples=n_samples, seed=seed)


@dataclass(frozen=True, eq=False)
class Calibration:
    """Result of :func:`calibrate_pavements`.

    Attributes
    ----------
    a : dict
        Fitted ``a`` per pavement [m^3/cycle at 1 cycle/m].
    residuals : dict
        Per pavement, ``log(ours - 1) - log(paper - 1)`` as (vehicle, node) arrays.
    responses : dict
        :class:`~bvi_nb.calibration.ScalableResponses` per vehicle ("I", "II").
    """

    a: dict
    residuals: dict
    responses: dict
    n_samples: int
    seed: int

    def psd(self, pavement_name: str) -> HondaPSD:
        """The calibrated PSD of a pavement."""
        return HondaPSD(a=self.a[pavement_name], b=CALIBRATION_B, f_min=CALIBRATION_F_MIN,
                        f_max=CALIBRATION_F_MAX)

    def daf(self, pavement_name: str, vehicle: str) -> np.ndarray:
        """DAF samples (n_samples, 3) of a case at the fitted level."""
        return self.responses[vehicle].daf(self.a[pavement_name])

    def result(self, pavement_name: str, vehicle: str):
        """The case as a :class:`~bvi_nb.montecarlo.MonteCarloResult` (for tables, plots)."""
        return self.responses[vehicle].result(self.a[pavement_name])

    def mean_daf(self, a: dict | None = None) -> dict:
        """Mean DAF at nodes 10/38/59 per (pavement, vehicle), shape (3,) each.

        ``a`` maps pavement to roughness coefficient; default this calibration's fit (pass
        another calibration's ``a`` to compare runs at the same levels).
        """
        a = self.a if a is None else a
        return {(p, v): self.responses[v].daf(a[p]).mean(axis=0)
                for p in PAVEMENTS for v in VEHICLES}

    def results(self) -> dict:
        """All four cases, keyed (pavement, vehicle) like :func:`bvi_nb.study.run_study`."""
        return {(p, v): self.result(p, v) for p in PAVEMENTS for v in VEHICLES}

    def summary(self) -> list[dict]:
        """Per pavement: fitted ``a``, ``Gd(0.1 cycle/m)``, ISO class, nearest Honda condition."""
        rows = []
        for name, a in self.a.items():
            psd = self.psd(name)
            gd0 = psd.gd0()
            nearest = min(HONDA_CONDITIONS, key=lambda c: abs(
                np.log(gd0 / ISO8608_CLASSES[HONDA_CONDITIONS[c]])))
            rows.append({"pavement": name, "a": a, "gd0": gd0, "iso_class": psd.iso_class(),
                         "honda_condition": nearest,
                         "worst_residual": float(np.max(np.abs(self.residuals[name])))})
        return rows


#: Second Rayleigh frequencies [Hz] of the damping profile in :func:`calibrate`: ``None``
#: is the literal reading (modes 1 and 2), ``inf`` mass-proportional damping.
CALIBRATION_F2_GRID: tuple[float | None, ...] = (
    None, 5.0, 7.0, 10.0, 15.0, 25.0, 50.0, 100.0, 200.0, float("inf"))


def calibrate(
    *,
    n_samples: int = 1000,
    seed: int | None = None,
    n_modes: int | None = None,
    dt: float | None = None,
    executor=None,
    f2_grid: tuple[float | None, ...] = CALIBRATION_F2_GRID,
    refine: bool = True,
    n_bootstrap: int = 200,
) -> DampingCalibration:
    """Fit the paper's three unknowns jointly: ``a_normal``, ``a_damaged`` and ``f2``.

    Least squares over all 12 Table 1 entries on the ``log(DAF - 1)`` scale. For each
    damping (Rayleigh, 2 % at 3.45 Hz and at ``f2``: :func:`damping`) one Monte Carlo run per
    vehicle at a reference roughness gives, by exact rescaling, the DAF of every sample at
    any ``a``, so the two levels are 1-D fits (:func:`calibrate_pavements`) and the profile
    of the objective over ``f2`` costs two runs per point. With ``refine`` the optimum is
    then refined by bounded Brent search on ``beta`` (the stiffness coefficient [s], 0 for
    ``f2 = inf``) between the grid neighbours of the best grid point.

    The Monte Carlo error of the profile is a paired bootstrap over samples
    (``n_bootstrap`` resamples of the per-sample DAFs at each point's fitted levels; every
    point uses the same seed, hence the same phases): a point whose objective exceeds the
    minimum by less than 2 bootstrap standard errors of the difference is *admitted*.

    Parameters
    ----------
    n_samples, seed, n_modes, dt, executor
        As for :func:`bvi_nb.montecarlo.run` (seed default :data:`SEED`).
    f2_grid : tuple
        Second frequencies [Hz] of the profile (``None`` = literal reading, ``inf`` allowed).
    refine : bool
        Refine the optimum between grid points.
    n_bootstrap : int
        Bootstrap resamples for the profile's Monte Carlo error.

    Returns
    -------
    DampingCalibration
        Cost: ``2 * (len(f2_grid) + ~10 refinement steps)`` Monte Carlo runs.
    """
    seed = SEED if seed is None else seed
    if isinstance(executor, str):  # one named pool for every point of the profile
        with executor_scope(executor) as pool:
            return calibrate(n_samples=n_samples, seed=seed, n_modes=n_modes, dt=dt,
                             executor=pool, f2_grid=f2_grid, refine=refine,
                             n_bootstrap=n_bootstrap)
    base = deck()
    f_mode2 = float(base.frequencies(2)[1])

    def fit(f2):
        # one deck for every damping: with_damping shares its modes (no reassembly, no eigh)
        model = with_damping(base, "literal" if f2 is None else f2)
        cal = calibrate_pavements(n_samples=n_samples, seed=seed, n_modes=n_modes, dt=dt,
                                  executor=executor, bridge=model)
        objective = float(sum(np.sum(r**2) for r in cal.residuals.values()))
        return cal, objective

    points = []
    for f2 in f2_grid:
        cal, objective = fit(f2)
        points.append(_profile_point(f2, f_mode2, cal, objective))
    grid_best = min(range(len(points)), key=lambda i: points[i]["objective"])
    if refine:
        betas = [p["beta"] for p in points]
        lo = min(betas[max(grid_best - 1, 0)], betas[min(grid_best + 1, len(points) - 1)],
                 betas[grid_best])
        hi = max(betas[max(grid_best - 1, 0)], betas[min(grid_best + 1, len(points) - 1)],
                 betas[grid_best])
        omega1 = 2 * np.pi * FIRST_FREQUENCY_HZ

        def f2_of_beta(beta: float) -> float:
            # beta = 2 xi / (w1 + w2)  =>  w2 = 2 xi / beta - w1
            if beta <= 0:
                return float("inf")
            return float((2 * DAMPING_RATIO / beta - omega1) / (2 * np.pi))

        cache = {}

        def objective_of(beta: float) -> float:
            cal, objective = fit(f2_of_beta(beta))
            cache[beta] = _profile_point(f2_of_beta(beta), f_mode2, cal, objective)
            return objective

        if hi > lo:
            scipy.optimize.minimize_scalar(objective_of, bounds=(lo, hi), method="bounded",
                                           options={"xatol": 1e-3 * hi, "maxiter": 10})
            points.extend(cache.values())
    points.sort(key=lambda p: -p["beta"])
    _bootstrap_profile(points, n_bootstrap, seed)
    best = min(points, key=lambda p: p["objective"])
    literal = next((p for p in points if p["reading"] == "literal"), None)
    return DampingCalibration(profile=[{k: v for k, v in p.items() if k != "_cal"}
                                       for p in points],
                              best=best["_cal"], f2_hz=best["f2_hz"],
                              literal=None if literal is None else literal["_cal"],
                              n_samples=n_samples, seed=seed)


def _profile_point(f2, f_mode2: float, cal: Calibration, objective: float) -> dict:
    """One row of the damping profile (the Calibration kept under ``_cal``)."""
    f2_hz = f_mode2 if f2 is None else float(f2)
    law = damping(f2_hz) if f2 is not None else None
    beta = (2 * DAMPING_RATIO / (2 * np.pi * (FIRST_FREQUENCY_HZ + f2_hz))
            if np.isfinite(f2_hz) else 0.0)
    if law is not None:
        beta = law.beta
    means = cal.mean_daf()
    contrast = {p: float(means[(p, "I")][0] / means[(p, "I")][1]) for p in PAVEMENTS}
    worst = max(abs(means[c][o] / TABLE1[c][o] - 1) for c in TABLE1 for o in range(3))
    return {"reading": "literal" if f2 is None else "family", "f2_hz": f2_hz, "beta": beta,
            "a_normal": cal.a["normal"], "a_damaged": cal.a["damaged"],
            "objective": objective, "worst_rel_diff": float(worst),
            "contrast_normal": contrast["normal"], "contrast_damaged": contrast["damaged"],
            "_cal": cal}


def _bootstrap_profile(points: list[dict], n_bootstrap: int, seed: int) -> None:
    """Add ``objective_excess`` and its paired-bootstrap SE ``excess_se`` to each point."""
    n = points[0]["_cal"].responses["I"].n_samples
    rng = np.random.default_rng(np.random.SeedSequence([seed, 7]))
    index = rng.integers(0, n, size=(n_bootstrap, n))
    boot = []
    for p in points:
        cal = p["_cal"]
        total = np.zeros(n_bootstrap)
        for (pav, veh), target in TABLE1.items():
            daf = cal.daf(pav, veh)  # (n, 3) at this point's fitted level
            means = daf[index].mean(axis=1)  # (n_bootstrap, 3)
            excess = np.maximum(means - 1.0, 1e-12)
            total += np.sum((np.log(excess) - np.log(np.asarray(target) - 1.0)) ** 2, axis=1)
        boot.append(total)
    best = int(np.argmin([p["objective"] for p in points]))
    for p, b in zip(points, boot, strict=True):
        p["objective_excess"] = p["objective"] - points[best]["objective"]
        p["excess_se"] = float(np.std(b - boot[best], ddof=1))
        p["admitted"] = bool(p["objective_excess"] <= 2 * p["excess_se"])


@dataclass(frozen=True, eq=False)
class DampingCalibration:
    """Result of :func:`calibrate`: the joint fit of ``a_normal``, ``a_damaged`` and ``f2``.

    Attributes
    ----------
    profile : list of dict
        One row per damping evaluated (descending ``beta``, i.e. ascending ``f2``): keys
        ``reading`` ("literal" or "family"), ``f2_hz`` [Hz], ``beta`` [s], ``a_normal``,
        ``a_damaged`` [m^3/cycle], ``objective`` (sum of squared log residuals),
        ``objective_excess`` over the minimum and its bootstrap SE ``excess_se``,
        ``admitted`` (within 2 SE of the minimum), ``worst_rel_diff``, ``contrast_normal``,
        ``contrast_damaged`` (Vehicle I node 10 / node 38).
    best : Calibration
        The levels and responses at the optimum.
    f2_hz : float
        Fitted second frequency [Hz] (``inf``: mass-proportional).
    literal : Calibration or None
        The 1-D level fits at the literal damping reading.
    """

    profile: list
    best: Calibration
    f2_hz: float
    literal: Calibration | None
    n_samples: int
    seed: int

    @property
    def a(self) -> dict:
        """Fitted roughness coefficients per pavement [m^3/cycle at 1 cycle/m]."""
        return self.best.a

    def to_dict(self) -> dict:
        """A JSON-friendly record (``inf`` written as the string "inf")."""
        def clean(value):
            if isinstance(value, float) and not np.isfinite(value):
                return "inf"
            return value
        return {"f2_hz": clean(self.f2_hz), "a": dict(self.a),
                "literal_a": None if self.literal is None else dict(self.literal.a),
                "n_samples": self.n_samples, "seed": self.seed,
                "residuals": {p: self.best.residuals[p].tolist() for p in PAVEMENTS},
                "mean_daf": {f"{p}/{v}": list(map(float, m))
                             for (p, v), m in self.best.mean_daf().items()},
                "literal_mean_daf": None if self.literal is None else {
                    f"{p}/{v}": list(map(float, m))
                    for (p, v), m in self.literal.mean_daf().items()},
                "profile": [{k: clean(v) for k, v in row.items()} for row in self.profile]}


def stored_calibration() -> dict:
    """The record of the calibration behind :data:`PRESETS` (``bvi_nb/data/calibration.json``).

    Written by ``bvi-nb calibrate`` (:meth:`DampingCalibration.to_dict`); ``"inf"`` strings
    are returned as ``float("inf")``.
    """
    import json
    from importlib import resources

    text = resources.files("bvi_nb").joinpath("data/calibration.json").read_text()

    def parse(obj):
        if isinstance(obj, dict):
            return {k: parse(v) for k, v in obj.items()}
        if isinstance(obj, list):
            return [parse(v) for v in obj]
        return float("inf") if obj == "inf" else obj

    return parse(json.loads(text))


# --------------------------------------------------------------------------- Table 1

#: The paper's Table 1: means of DAF at nodes 10, 38 and 59, keyed (pavement, vehicle).
TABLE1: dict[tuple[str, str], tuple[float, float, float]] = {
    ("normal", "I"): (4.25, 1.78, 3.58),
    ("normal", "II"): (1.12, 1.10, 1.13),
    ("damaged", "I"): (6.93, 2.42, 5.72),
    ("damaged", "II"): (1.19, 1.19, 1.22),
}
#: Number of roughness samples in the paper.
N_SAMPLES = 1000
#: Our root seed for the reproduction (any value works; results depend on it only through
#: Monte Carlo sampling error).
SEED = 20021
