"""The seed paper's bridge and pavements (Song, Biondini & Bergman), built from :mod:`.data`.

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

import numpy as np
import scipy.optimize

from .. import validation
from ..bridges import (
    BeamSection,
    Bridge,
    GirderProfile,
    RayleighDamping,
    rayleigh_at_modes,
    rayleigh_ratios,
    slab_girder,
)
from ..roughness import HONDA_CONDITIONS, ISO8608_CLASSES, ISO8608PSD, HondaPSD, honda, iso8608
from .data import (
    CALIBRATION_B,
    CALIBRATION_F_MAX,
    CALIBRATION_F_MIN,
    DAMPING_MODES,
    DAMPING_RATIO,
    DAMPING_RATIOS,
    DENSITY,
    DIAPHRAGM,
    FIRST_FREQUENCY_HZ,
    GIRDER,
    GIRDER_LINES,
    N_X,
    N_Y,
    PAPER_PAVEMENTS,
    PAVEMENTS,
    POISSON_RATIO,
    PRESETS,
    SLAB_THICKNESS,
    SPAN,
    WIDTH,
    YOUNGS_MODULUS,
)

__all__ = ["bridge", "calibrate_span", "damping", "deck", "pavement", "with_damping"]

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
    validation.bridge("model", model)
    if isinstance(damping, str):
        if damping not in PRESETS:
            raise ValueError(f"damping must be one of {tuple(PRESETS)} or a frequency f2 "
                             f"[Hz], got {damping!r}")
        damping = PRESETS[damping]["f2_hz"]
    if damping is None:  # the literal reading: Rayleigh pinned at modes 1 and 2
        return rayleigh_at_modes(model, DAMPING_RATIOS, DAMPING_MODES)
    if isinstance(damping, bool) or not isinstance(damping, int | float | np.floating):
        raise ValueError(f"damping must be a preset name or a frequency f2 [Hz], got {damping!r}")
    if not float(damping) > FIRST_FREQUENCY_HZ:  # NaN too
        raise ValueError(f"damping, a second frequency f2 [Hz], must exceed the first "
                         f"{FIRST_FREQUENCY_HZ} Hz (inf: mass-proportional), got {damping!r}")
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
    r = validation.count("refinement", refinement)
    if not isinstance(diaphragm, BeamSection):
        raise ValueError(f"diaphragm must be a BeamSection, got {diaphragm!r}")
    if not isinstance(girder, GirderProfile | BeamSection):
        raise ValueError(f"girder must be a GirderProfile or a BeamSection, got {girder!r}")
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


def calibrate_span(target_hz: float = FIRST_FREQUENCY_HZ, **deck_options) -> float:
    """Span [m] at which the bridge's first natural frequency is ``target_hz`` [Hz].

    Root of ``f_1(L) - target_hz`` by :func:`scipy.optimize.brentq` on 10–60 m;
    ``deck_options`` go to :func:`deck` (e.g. another diaphragm). A target outside the
    frequencies the bracket reaches (``f_1(60 m) .. f_1(10 m)``) is refused with that range.
    """
    target_hz = validation.positive("target_hz", target_hz, "Hz")
    low, high = _SPAN_BRACKET
    first: dict[float, float] = {}  # f_1 at each span tried; brentq starts at both ends

    def frequency(length: float) -> float:
        if length not in first:
            first[length] = float(deck(length, **deck_options).frequencies(1)[0])
        return first[length]

    f_long, f_short = frequency(high), frequency(low)
    if not min(f_long, f_short) <= target_hz <= max(f_long, f_short):
        raise ValueError(
            f"target_hz = {target_hz:g} Hz is outside the range the {low:g}-{high:g} m span "
            f"bracket reaches: f_1 = {min(f_long, f_short):.4g} Hz ({high:g} m) to "
            f"{max(f_long, f_short):.4g} Hz ({low:g} m) for this deck")
    return float(scipy.optimize.brentq(lambda length: frequency(length) - target_hz, low, high,
                                       xtol=1e-6))


#: Spans [m] between which :func:`calibrate_span` looks for the root.
_SPAN_BRACKET = (10.0, 60.0)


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
        return honda(PAPER_PAVEMENTS[name])
    if key.upper() in ISO8608_CLASSES:
        return iso8608(key)
    if key.replace("_", " ") in HONDA_CONDITIONS or key in PAPER_PAVEMENTS:
        return honda(PAPER_PAVEMENTS.get(key, key))
    raise ValueError(
        f"unknown pavement preset {preset!r}; choose one of "
        + ", ".join(repr(k) for k in PRESETS)
        + f", 'honda', a Honda condition {list(HONDA_CONDITIONS)} or an ISO 8608 class "
        f"{list(ISO8608_CLASSES)} (case-insensitive)")

