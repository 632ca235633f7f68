"""The seed paper's study: Song, Biondini & Bergman -- bridge, vehicles, pavements, Table 1.

The bridge
----------
The paper refers to Wang, Huang & Shahawy (1992) for the bridge's dimensions and
properties, which we could not consult; the model below is a documented reconstruction
consistent with everything the paper states (Fig. 2: a 10 x 6 mesh of Kirchhoff
rectangular plates, 50 Euler beam elements along x and 6 along y; lane at
``y_v = 3.201 m``; Rayleigh damping with ``xi_1 = xi_2 = 0.02``; fundamental frequency
3.45 Hz):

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

Node numbering follows Fig. 2 (across the width first, 1-based, ``k = 7 i + j + 1``), so
the paper's output nodes 10, 38 and 59 lie on the vehicle path ``y = 3.2004 m`` at
``x = 0.1 L``, ``0.5 L`` and ``0.8 L``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.optimize

from .bridges import BeamSection, Bridge, GirderProfile, slab_girder
from .calibration import fit_roughness_level, reference_responses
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
#: modes at which the damping ratios are imposed (1-based)
DAMPING_MODES = (1, 2)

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


def bridge(length: float | None = None) -> Bridge:
    """The paper's slab-girder bridge (see the module docstring).

    Parameters
    ----------
    length : float, optional
        Span [m]; defaults to the calibrated :data:`SPAN`.

    Returns
    -------
    Bridge
        ``kind="slab_girder"``, Rayleigh damping with 2 % in modes 1 and 2.
    """
    return slab_girder(
        length=SPAN if length is None else length,
        width=WIDTH,
        n_x=N_X,
        n_y=N_Y,
        slab_thickness=SLAB_THICKNESS,
        youngs_modulus=YOUNGS_MODULUS,
        poisson_ratio=POISSON_RATIO,
        density=DENSITY,
        girder_lines=GIRDER_LINES,
        girder_section=GIRDER,
        cross_beam_lines=CROSS_BEAM_LINES,
        cross_beam_section=DIAPHRAGM,
        damping_ratios=DAMPING_RATIOS,
        damping_modes=DAMPING_MODES,
    )


_paper_bridge = bridge  # for functions whose ``bridge`` argument shadows the name


def calibrate_span(target_hz: float = FIRST_FREQUENCY_HZ) -> float:
    """Span [m] at which the bridge's first natural frequency is ``target_hz`` [Hz].

    Root of ``f_1(L) - target_hz`` by :func:`scipy.optimize.brentq` on 10–60 m.
    """
    if not target_hz > 0:
        raise ValueError(f"target_hz must be positive, got {target_hz!r}")

    def residual(length: float) -> float:
        return float(bridge(length).frequencies(1)[0]) - target_hz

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
#: Calibrated roughness coefficients ``a`` of ``G = a f^-b`` [m^3/cycle at 1 cycle/m]:
#: 1-D least squares of our Table 1 to the paper's six entries of each pavement on the
#: ``log(DAF - 1)`` scale (:func:`calibrate_pavements`: 1000 samples, seed :data:`SEED`,
#: full FE model, default dt), rounded to 4 significant digits. Rerun with
#: ``calibrate_pavements()``; ``notebooks/08_reproduction.ipynb`` shows the fit.
CALIBRATED_A = {"normal": 2.143e-6, "damaged": 6.104e-6}


def pavement(name: str, preset: str | None = None) -> HondaPSD | ISO8608PSD:
    """Roughness PSD of the paper's ``"normal"`` or ``"damaged"`` pavement [m^3/cycle].

    Parameters
    ----------
    name : {"normal", "damaged"}
    preset : str, optional
        ``None`` or ``"calibrated"`` (default): the calibrated level
        :data:`CALIBRATED_A` with ``b = 1.94`` and cut-offs 0.05-3.3 cycle/m.
        ``"honda"``: the uncalibrated mapping of :func:`bvi_nb.roughness.honda` ("normal" =
        "ordinary" = ISO C, "damaged" = ISO D). Any Honda condition ("very good", "good",
        "ordinary", "damaged") or ISO 8608 class letter ("A".."H") selects that preset.
    """
    if name not in PAVEMENTS:
        raise ValueError(f"unknown paper pavement {name!r}; choose one of {PAVEMENTS}")
    key = None if preset is None else str(preset).strip().lower()
    if key is None or key == "calibrated":
        return HondaPSD(a=CALIBRATED_A[name], b=CALIBRATION_B, f_min=CALIBRATION_F_MIN,
                        f_max=CALIBRATION_F_MAX)
    if key == "honda":
        return honda(name)
    if key.upper() in ISO8608_CLASSES:
        return iso8608(key)
    if key.replace("_", " ") in HONDA_CONDITIONS or key in ("normal",):
        return honda(key)
    raise ValueError(
        f"unknown pavement preset {preset!r}; choose one of 'calibrated', 'honda', a Honda "
        f"condition {list(HONDA_CONDITIONS)} or an ISO 8608 class {list(ISO8608_CLASSES)} "
        "(case-insensitive)")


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
        As for :func:`bvi_nb.montecarlo.run` (seed default :data:`SEED`).
    bridge : Bridge, optional
        Default :func:`bridge`.
    """
    bridge = _paper_bridge() if bridge is None else bridge
    seed = SEED if seed is None else seed
    reference = HondaPSD(a=honda("ordinary").a, b=CALIBRATION_B, f_min=CALIBRATION_F_MIN,
                         f_max=CALIBRATION_F_MAX)
    responses = {
        name: reference_responses(bridge, vehicle, reference, n_samples=n_samples, seed=seed,
                                  speed=SPEED, lane_y=LANE_Y, nodes=OUTPUT_NODES, dt=dt,
                                  n_modes=n_modes, executor=executor)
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
