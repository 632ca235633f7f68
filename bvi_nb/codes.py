r"""Dynamic allowances of bridge design codes, and how often a Monte Carlo DAF exceeds them.

A design code covers the dynamic effect of moving traffic with one number added to the
static load effect: AASHTO's impact ``IM`` (or ``I``), CSA S6's dynamic load allowance
``DLA``, JTG D60's impact coefficient :math:`\mu`, EN 1991-2's fatigue factor
:math:`\varphi_{fat}`. :func:`dynamic_allowance` returns that number as a fraction (0.33 for
33 %), so that the design value of a load effect is ``(1 + allowance) * static``, the code's
counterpart of a DAF (dimensionless). :func:`exceedance` then gives, per output of a Monte
Carlo study, the probability that the simulated DAF exceeds ``1 + allowance``: from the
samples (a binomial proportion with its Clopper-Pearson interval) and from the double
log-normal fitted to them (:func:`bvi_nb.fitting.fit_double_lognormal`).

Codes (the ``code`` argument), each checked against at least two public sources (named in
:data:`CODES` and in :func:`dynamic_allowance`):

========================  ===============================================================
``"aashto-lrfd"``         AASHTO LRFD Table 3.6.2.1-1: IM = 0.33, 0.15 for fatigue and
                          fracture, 0.75 for deck joints.
``"aashto-standard"``     AASHTO Standard Specifications 3.8.2.1, Eq. (3-1):
                          I = 50 / (L + 125) <= 0.30 with L in ft (``span`` in m).
``"csa-s6"``              CAN/CSA S6 3.8.4.5.3 (b)-(d): DLA = 0.40 (one axle), 0.30 (two
                          axles, or CL-W axles 1 to 3), 0.25 (three or more axles).
``"jtg-d60"``             JTG D60-2015 4.3.2: mu = 0.05 (f < 1.5 Hz),
                          0.1767 ln f - 0.0157 (1.5 <= f <= 14 Hz), 0.45 (f > 14 Hz).
``"en1991-2-fatigue"``    phi_fat = 1.2 (good) or 1.4 (medium roughness), the damage
                          equivalent impact factor of (EN)V 1991-3 Annex B as quoted by
                          EN 1992-2 Annex NN.2.1(101), times Delta phi_fat =
                          1.30 (1 - D/26) >= 1 within D of an expansion joint
                          (EN 1991-2 4.6.1(6), Eq. 4.7); allowance phi_fat Delta phi_fat - 1.
========================  ===============================================================

What is left out, because no two public sources could be found for it: CSA S6's deck-joint
allowance (3.8.4.5.3 (a)) and its reductions for buried structures; JTG D60's local
coefficient for deck cantilevers; and the span-dependent curves of EN 1991-2 Annex B
(Figure B.1, :math:`\varphi_{fat}` against the span for good and medium roughness), which
are given as a figure without a formula. ``span`` therefore has no effect on
``"en1991-2-fatigue"``.

Arguments that a code does not use (``span`` for AASHTO LRFD, say) are checked when given
and otherwise ignored, so one set of bridge data can be passed to every code.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats
from scipy.special import ndtr

from . import validation
from .fitting import DoubleLogNormal, fit_double_lognormal

__all__ = [
    "CODES",
    "FOOT",
    "ROUGHNESS",
    "DesignCode",
    "Exceedance",
    "dynamic_allowance",
    "exceedance",
    "joint_factor",
]

#: One international foot [m] (the AASHTO Standard formula takes the span in ft).
FOOT = 0.3048

#: Pavement roughness classes of the EN 1991-2 fatigue factor and their phi_fat [-].
ROUGHNESS = {"good": 1.2, "medium": 1.4}


@dataclass(frozen=True)
class DesignCode:
    """What a code's dynamic allowance needs, where it comes from, and how it was checked.

    Attributes
    ----------
    name : str
        The ``code`` argument of :func:`dynamic_allowance`.
    title : str
        The code and clause.
    needs : tuple of str
        The arguments the allowance depends on (``"frequency"`` [Hz], ``"span"`` [m],
        ``"n_axles"``, ``"roughness"``).
    limit_states : tuple of str
        The accepted ``limit_state`` names.
    sources : tuple of str
        The public sources the values were checked against.
    """

    name: str
    title: str
    needs: tuple[str, ...]
    limit_states: tuple[str, ...]
    sources: tuple[str, ...]


#: The implemented codes by name, each with its clause, needs, limit states and sources.
CODES: dict[str, DesignCode] = {code.name: code for code in (
    DesignCode(
        "aashto-lrfd", "AASHTO LRFD Bridge Design Specifications, 3.6.2.1, Table 3.6.2.1-1",
        (), ("strength", "fatigue", "deck-joints"),
        ("Ethiopian Roads Authority, Bridge Design Manual 2013, Part 1, 3.6.2 (adopting "
         "AASHTO LRFD), as tabulated in a public GitHub bridge-loading note (Table EBL.4: "
         "deck joints 75 %, fatigue and fracture 15 %, all other limit states 33 %)",
         "open-source TypeScript bridge engine (BridgeDynamicForcesEngine, 'AASHTO LRFD "
         "Table 3.6.2.1-1': 0.33, 0.15 fatigue, 0.75 deck joint)",
         "open-source Rust validation test 'validation_impact_factor' quoting Table "
         "3.6.2.1-1 (deck joints 75 %, fatigue and fracture 15 %, all other 33 %)")),
    DesignCode(
        "aashto-standard", "AASHTO Standard Specifications for Highway Bridges, 3.8.2.1, "
        "Eq. (3-1)", ("span",), ("strength",),
        ("published AASHTO Standard worked example of a BT-72 prestressed girder (Spanish, "
         "'STD Eq. 3-1', 'STD A. 3.8.2.1'): L = 36.6 m gives I = 0.204",
         "open-source LFR load-rating code: I = min(50/(L + 125), 0.30), L in ft",
         "open-source moving-load tool: 'AASHTO Std. Spec. 17th Ed. 3.8.2.1: "
         "I = 50/(L+125) <= 0.30; L per 3.8.2.2'",
         "open-source Rust test: L = 30 m = 98.4 ft gives I = 0.2238")),
    DesignCode(
        "csa-s6", "CAN/CSA S6 Canadian Highway Bridge Design Code, 3.8.4.5.3 (b)-(d)",
        ("n_axles",), ("strength",),
        ("open-source CHBDC abutment-reaction script (Prolog): 'Clause 3.8.4.5.3 (b,c,d): "
         "one axle 0.40; two axles, or exactly axles 1 to 3 0.30; three axles other than "
         "1-3, or more than three 0.25'",
         "open-source PyCBA-based continuous-beam tool: 'CAN/CSA S6-25, 3.8.4.5.3: truck "
         "factors 1.40 for one axle; 1.30 for two axles or original axles 1-2-3; 1.25 for "
         "other 3+ groups'",
         "open-source TypeScript beam-analysis app: DLA 0.40 / 0.30 / 0.25 for one, two, "
         "three or more axles on the span")),
    DesignCode(
        "jtg-d60", "JTG D60-2015 General Specifications for Design of Highway Bridges and "
        "Culverts, 4.3.2", ("frequency",), ("strength",),
        ("exam solution citing JTG D60-2015 4.3.2 item 5, "
         "https://tihaiku.com/jzgc/1081040.html: mu = 0.1767 ln f - 0.0157 for "
         "1.5 <= f <= 14 Hz; f = 4.5 Hz gives 0.25",
         "impact-coefficient spreadsheet, https://m.777doc.com/doc-1236648.html: 0.05 for "
         "f < 1.5 Hz, 0.1767 ln f - 0.0157 for 1.5-14 Hz, 0.45 for f > 14 Hz; "
         "f1 = 6.50 Hz gives 0.315",
         "open-source Python pier-reaction script: mu = 0.05 below 1.5 Hz, 0.45 above "
         "14 Hz")),
    DesignCode(
        "en1991-2-fatigue", "EN 1991-2 fatigue: phi_fat of (EN)V 1991-3 Annex B as quoted "
        "by EN 1992-2 Annex NN.2.1(101); Delta phi_fat of EN 1991-2 4.6.1(6), Eq. (4.7)",
        ("roughness",), ("fatigue",),
        ("Belgian notes on NBN EN 1992-2 Annex NN (PTR CE01, public GitHub markdown): "
         "lambda_s = phi_fat lambda_s1 ... lambda_s4, phi_fat = 1.2 for good and 1.4 for "
         "medium roughness",
         "ENV 1992-2 A106.2(108), https://www.eurocode.us/concrete-bridges-eurocode-2/"
         "s-mvq.html: phi_fat = 1.2 for a surface of good roughness (ENV 1991-3 Annex B; "
         "the copy is garbled at the medium value); an additional factor within 6.0 m of "
         "an expansion joint",
         "xcfem/xc, python_modules/actions/roadway_traffic/EC1_load_models.py: "
         "max(1.3 (1 - D/26), 1), 'expression 4.7 of clause 4.6.1 (6)', with its test "
         "values 1.3, 1.25, ..., 1.0 for D = 0 ... 6 m",
         "open-source French Eurocode tool (TypeScript 'fatigue-routiere'): EN 1991-2:2003 "
         "4.6.1(6) (4.7) Delta phi_fat = 1.30 (1 - D/26) >= 1, and EN 1991-2:2023 6.6.2 "
         "(6.7) 1 + 0.3 (1 - D/6) >= 1, the same line")),
)}

_AASHTO_LRFD_IM = {"strength": 0.33, "fatigue": 0.15, "deck-joints": 0.75}
#: JTG D60-2015 4.3.2: band edges [Hz] and the constant values outside them [-].
_JTG_LOW, _JTG_HIGH, _JTG_MU_LOW, _JTG_MU_HIGH = 1.5, 14.0, 0.05, 0.45


# --------------------------------------------------------------------------- allowances


def _code(code: object) -> DesignCode:
    if not isinstance(code, str):
        raise ValueError(f"code must be a string, one of {sorted(CODES)}, got {code!r} "
                         f"({type(code).__name__})")
    key = code.strip().lower()
    if key not in CODES:
        raise ValueError(f"code must be one of {sorted(CODES)}, got {code!r}")
    return CODES[key]


def _limit_state(spec: DesignCode, limit_state: object) -> str:
    if limit_state == "strength" and spec.limit_states == ("fatigue",):
        return "fatigue"  # the default, for a code that is a fatigue factor by name
    if not isinstance(limit_state, str) or limit_state not in spec.limit_states:
        hint = (" (the EN 1991-2 factor is a fatigue factor: pass limit_state='fatigue')"
                if spec.name == "en1991-2-fatigue" else "")
        raise ValueError(f"limit_state for code {spec.name!r} must be one of "
                         f"{list(spec.limit_states)}, got {limit_state!r}{hint}")
    return limit_state


def _required(spec: DesignCode, name: str, value: object, what: str) -> None:
    if value is None:
        raise ValueError(f"code {spec.name!r} needs {name} ({what}); got {name}=None")


def _aashto_standard(span: float) -> float:
    """``I = 50 / (L + 125) <= 0.30`` with ``L = span / FOOT`` in ft (3.8.2.1, Eq. 3-1)."""
    return min(50.0 / (span / FOOT + 125.0), 0.30)


def _csa_s6(n_axles: int, axles_1_to_3: bool) -> float:
    """CSA S6 3.8.4.5.3 (b) one axle 0.40, (c) two axles or axles 1-3 0.30, (d) else 0.25."""
    if n_axles == 1:
        return 0.40
    if n_axles == 2 or (n_axles == 3 and axles_1_to_3):
        return 0.30
    return 0.25


def _jtg_d60(frequency: float) -> float:
    """JTG D60-2015 4.3.2: 0.05 below 1.5 Hz, ``0.1767 ln f - 0.0157`` up to 14 Hz, 0.45."""
    if frequency < _JTG_LOW:
        return _JTG_MU_LOW
    if frequency > _JTG_HIGH:
        return _JTG_MU_HIGH
    return 0.1767 * math.log(frequency) - 0.0157


def joint_factor(distance_to_joint: float) -> float:
    r"""EN 1991-2 4.6.1(6), Eq. (4.7): :math:`\Delta\varphi_{fat} = 1.30\,(1 - D/26) \ge 1`.

    The additional amplification factor of the fatigue load models for a cross-section
    within 6 m of an expansion joint (it reaches 1 at ``D = 6 m``). EN 1991-2:2023, 6.6.2,
    Eq. (6.7) writes the same line as ``1 + 0.3 (1 - D/6) >= 1``.

    Sources: xcfem/xc ``EC1_load_models.getAdditionalAmplificationFactor`` and its test
    values; an open-source French Eurocode tool (2003 and 2023 editions); ENV 1992-2
    A106.2 (the factor applies within 6.0 m of an expansion joint). See
    ``CODES["en1991-2-fatigue"].sources``.

    Parameters
    ----------
    distance_to_joint : float
        Distance ``D`` of the cross-section from the expansion joint [m], >= 0.

    Returns
    -------
    float
        :math:`\Delta\varphi_{fat}` [-], between 1 and 1.3.
    """
    d = validation.non_negative("distance_to_joint", distance_to_joint, "m")
    return max(1.30 * (1.0 - d / 26.0), 1.0)


def _checked_inputs(frequency, span, n_axles, roughness, distance_to_joint, axles_1_to_3):
    """Every given argument checked, whichever code uses it (None stays None)."""
    out = {
        "frequency": None if frequency is None else validation.positive(
            "frequency", frequency, "Hz"),
        "span": None if span is None else validation.positive("span", span, "m"),
        "n_axles": None if n_axles is None else validation.count("n_axles", n_axles, 1),
        "distance_to_joint": None if distance_to_joint is None else validation.non_negative(
            "distance_to_joint", distance_to_joint, "m"),
    }
    if roughness is not None and (not isinstance(roughness, str) or roughness not in ROUGHNESS):
        raise ValueError(f"roughness must be one of {list(ROUGHNESS)}, got {roughness!r}")
    out["roughness"] = roughness
    if not isinstance(axles_1_to_3, bool | np.bool_):
        raise ValueError(f"axles_1_to_3 must be True or False, got {axles_1_to_3!r}")
    if axles_1_to_3 and out["n_axles"] not in (None, 3):
        raise ValueError(f"axles_1_to_3=True describes a group of three axles (CL-W axles "
                         f"1 to 3), but n_axles={out['n_axles']}")
    out["axles_1_to_3"] = bool(axles_1_to_3)
    return out


def dynamic_allowance(code: str, *, frequency: float | None = None,
                      span: float | None = None, n_axles: int | None = None,
                      limit_state: str = "strength", roughness: str | None = None,
                      distance_to_joint: float | None = None,
                      axles_1_to_3: bool = False) -> float:
    r"""The dynamic allowance of a design code, as a fraction (0.33 for 33 %).

    The code's design value of a load effect is ``(1 + allowance)`` times the static one,
    so ``1 + allowance`` is the code's DAF (dimensionless).

    * ``"aashto-lrfd"`` -- AASHTO LRFD 3.6.2.1, Table 3.6.2.1-1: IM = 0.75 for deck joints
      (``limit_state="deck-joints"``), 0.15 for the fatigue and fracture limit state
      (``"fatigue"``), 0.33 for all other limit states (``"strength"``, also service).
    * ``"aashto-standard"`` -- AASHTO Standard Specifications 3.8.2.1, Eq. (3-1):
      :math:`I = 50/(L + 125) \le 0.30`, L the loaded length of 3.8.2.2 in ft, here
      ``span`` in m converted with :data:`FOOT`; the cap governs below L = 41.7 ft
      (12.7 m).
    * ``"csa-s6"`` -- CAN/CSA S6 3.8.4.5.3 (b)-(d): DLA = 0.40 when one axle of the CL-W
      truck is used, 0.30 for two axles or axles 1 to 3 (``axles_1_to_3=True``), 0.25 for
      three axles other than 1 to 3 or more than three axles (``n_axles``).
    * ``"jtg-d60"`` -- JTG D60-2015 4.3.2, from the fundamental frequency f [Hz]:
      :math:`\mu = 0.05` for f < 1.5 Hz, :math:`0.1767\ln f - 0.0157` for
      1.5 <= f <= 14 Hz, 0.45 for f > 14 Hz. The code's bands do not meet exactly: at
      1.5 Hz the formula gives 0.0559 (0.006 above 0.05), at 14 Hz 0.4506.
    * ``"en1991-2-fatigue"`` (a fatigue factor by name: ``limit_state`` may stay at its
      default or be ``"fatigue"``) -- :math:`\varphi_{fat}` = 1.2
      for good and 1.4 for medium pavement roughness (``roughness``), the damage
      equivalent impact factor of (EN)V 1991-3 Annex B as quoted in EN 1992-2 Annex
      NN.2.1(101), times :math:`\Delta\varphi_{fat}` of EN 1991-2 4.6.1(6)
      (:func:`joint_factor`) when ``distance_to_joint`` is given; the allowance is
      :math:`\varphi_{fat}\Delta\varphi_{fat} - 1`. The span-dependent curves of
      EN 1991-2 Annex B (Figure B.1) are not implemented (no formula, no second source).

    The sources each value was checked against are in ``CODES[code].sources``.

    Parameters
    ----------
    code : str
        One of :data:`CODES`.
    frequency : float, optional
        Fundamental frequency of the bridge [Hz], > 0 (``"jtg-d60"``).
    span : float, optional
        Span, or loaded length [m], > 0 (``"aashto-standard"``).
    n_axles : int, optional
        Number of truck axles in the loading, >= 1 (``"csa-s6"``).
    limit_state : str
        One of ``CODES[code].limit_states``.
    roughness : {"good", "medium"}, optional
        Pavement roughness (``"en1991-2-fatigue"``).
    distance_to_joint : float, optional
        Distance of the section from an expansion joint [m], >= 0
        (``"en1991-2-fatigue"``; None: away from joints).
    axles_1_to_3 : bool
        The three axles are axles 1 to 3 of the CL-W truck (``"csa-s6"``, ``n_axles=3``).

    Returns
    -------
    float
        The allowance [-] (IM, I, DLA, mu or phi_fat Delta phi_fat - 1).

    Raises
    ------
    ValueError
        For an unknown code or limit state, a missing or invalid argument the code needs,
        or any invalid argument given (each message names it).
    """
    spec = _code(code)
    limit_state = _limit_state(spec, limit_state)
    a = _checked_inputs(frequency, span, n_axles, roughness, distance_to_joint, axles_1_to_3)
    if spec.name == "aashto-lrfd":
        return _AASHTO_LRFD_IM[limit_state]
    if spec.name == "aashto-standard":
        _required(spec, "span", a["span"], "the span or loaded length in m")
        return _aashto_standard(a["span"])
    if spec.name == "csa-s6":
        _required(spec, "n_axles", a["n_axles"], "the number of CL-W truck axles used")
        return _csa_s6(a["n_axles"], a["axles_1_to_3"])
    if spec.name == "jtg-d60":
        _required(spec, "frequency", a["frequency"], "the fundamental frequency in Hz")
        return _jtg_d60(a["frequency"])
    _required(spec, "roughness", a["roughness"], f"one of {list(ROUGHNESS)}")
    delta = 1.0 if a["distance_to_joint"] is None else joint_factor(a["distance_to_joint"])
    return ROUGHNESS[a["roughness"]] * delta - 1.0


# --------------------------------------------------------------------------- exceedance


@dataclass(frozen=True, eq=False)
class Exceedance:
    """P(DAF > 1 + allowance) per output of a Monte Carlo result.

    Attributes
    ----------
    code : str
    allowance : float
        The code's allowance [-] (:func:`dynamic_allowance`).
    threshold : float
        ``1 + allowance``, the code's DAF [-].
    arguments : dict
        The arguments the allowance was computed from.
    output_labels : tuple of str
    n_samples : int
    n_exceed : ndarray of int (n_outputs,)
        Samples with DAF strictly above ``threshold``.
    probability : ndarray (n_outputs,)
        ``n_exceed / n_samples``.
    low, high : ndarray (n_outputs,)
        Clopper-Pearson (exact binomial) confidence interval of the probability.
    confidence : float
    fitted : ndarray (n_outputs,) or None
        ``1 - F(threshold)`` of the double log-normal fitted to each output's DAFs.
    fits : tuple of DoubleLogNormal or None
        The fitted laws.
    """

    code: str
    allowance: float
    threshold: float
    arguments: dict
    output_labels: tuple[str, ...]
    n_samples: int
    n_exceed: np.ndarray
    probability: np.ndarray
    low: np.ndarray
    high: np.ndarray
    confidence: float
    fitted: np.ndarray | None
    fits: tuple[DoubleLogNormal, ...] | None

    def rows(self) -> list[dict]:
        """One JSON-ready record per output."""
        out = []
        for o, label in enumerate(self.output_labels):
            row = {"output": label, "code": self.code, "allowance": self.allowance,
                   "threshold": self.threshold, "n_samples": self.n_samples,
                   "n_exceed": int(self.n_exceed[o]), "p": float(self.probability[o]),
                   "low": float(self.low[o]), "high": float(self.high[o]),
                   "confidence": self.confidence}
            if self.fitted is not None:
                row["double_lognormal"] = float(self.fitted[o])
            out.append(row)
        return out

    def __iter__(self) -> Iterator[dict]:
        return iter(self.rows())

    def __len__(self) -> int:
        return len(self.output_labels)

    def to_text(self) -> str:
        """Fixed-width table: one line per output."""
        pct = f"{100 * self.confidence:g} %"
        head = (f"P(DAF > {self.threshold:.4g}), {self.code}, allowance "
                f"{self.allowance:.4g}, {self.n_samples} samples, {pct} Clopper-Pearson")
        cols = f"{'output':<24}{'exceed':>8}{'p':>10}{'low':>10}{'high':>10}"
        cols += f"{'fitted':>12}" if self.fitted is not None else ""
        lines = [head, cols, "-" * len(cols)]
        for r in self.rows():
            line = (f"{r['output'][:23]:<24}{r['n_exceed']:>8d}{r['p']:>10.4f}"
                    f"{r['low']:>10.4f}{r['high']:>10.4f}")
            if "double_lognormal" in r:
                line += f"{r['double_lognormal']:>12.4g}"
            lines.append(line)
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.to_text()

    def __repr__(self) -> str:
        return self.to_text()


def _daf_samples(result: object, output_labels: Sequence[str] | None):
    """The DAF samples (n_samples, n_outputs) and labels of a result, checked."""
    labels = getattr(result, "output_labels", None) if output_labels is None else output_labels
    if labels is not None:
        validation.labels("output_labels", labels)
    raw = getattr(result, "daf", result)
    try:
        daf = np.asarray(raw, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"result must be a Monte Carlo result (with .daf) or an array of "
                         f"DAF samples, got {type(result).__name__}") from None
    if daf.ndim == 1:
        daf = daf[:, None]
    if daf.ndim != 2 or daf.shape[0] == 0 or daf.shape[1] == 0:
        raise ValueError(f"result has no DAF samples: result.daf must have shape "
                         f"(n_samples >= 1, n_outputs >= 1), got {daf.shape}")
    bad = ~np.isfinite(daf)
    if bad.any():
        raise ValueError(f"result.daf holds {int(bad.sum())} non-finite value(s) (NaN or "
                         f"inf) in outputs {sorted(set(np.nonzero(bad)[1].tolist()))}")
    labels = (tuple(f"output {o}" for o in range(daf.shape[1])) if labels is None
              else tuple(str(s) for s in labels))
    if len(labels) != daf.shape[1]:
        raise ValueError(f"output_labels has {len(labels)} labels for {daf.shape[1]} "
                         f"outputs of result.daf")
    return daf, labels


def _clopper_pearson(k: np.ndarray, n: int, confidence: float):
    """Exact binomial interval of each proportion ``k/n`` (scipy's ``binomtest``)."""
    low, high = np.empty(k.size), np.empty(k.size)
    for o, ko in enumerate(k):
        ci = stats.binomtest(int(ko), n).proportion_ci(confidence_level=confidence,
                                                        method="exact")
        low[o], high[o] = ci.low, ci.high
    return low, high


def _survival(dist: DoubleLogNormal, x: float) -> float:
    """``1 - F(x)`` of a double log-normal, summed from the upper tails (no cancellation)."""
    if x <= 0:
        return 1.0
    y = math.log(x)
    return float(np.sum(dist.weight * ndtr((dist.mu - y) / dist.sigma)))


def _fit_tails(daf: np.ndarray, labels: tuple[str, ...], threshold: float):
    fits = []
    for o, label in enumerate(labels):
        try:
            fits.append(fit_double_lognormal(daf[:, o]))
        except ValueError as err:
            raise ValueError(f"result: the double log-normal cannot be fitted to output "
                             f"{label!r} ({err}); pass fit=False for the sample estimate "
                             f"only") from None
    return np.array([_survival(f, threshold) for f in fits]), tuple(fits)


def exceedance(result, code: str, *, frequency: float | None = None,
               span: float | None = None, n_axles: int | None = None,
               limit_state: str = "strength", roughness: str | None = None,
               distance_to_joint: float | None = None, axles_1_to_3: bool = False,
               confidence: float = 0.95, fit: bool = True,
               output_labels: Sequence[str] | None = None) -> Exceedance:
    r"""P(DAF > 1 + allowance) per output, from the samples and from the fitted DAF law.

    The sample estimate is the binomial proportion :math:`\hat p = k/n` of the ``n``
    samples whose DAF is strictly above ``1 + allowance``, with the Clopper-Pearson
    (exact) interval at ``confidence`` (``scipy.stats.binomtest(k, n).proportion_ci``),
    which keeps its coverage for ``k = 0`` and small ``n``. The fitted estimate is
    :math:`1 - F(1 + \text{allowance})` of the double log-normal of
    :func:`bvi_nb.fitting.fit_double_lognormal` fitted to each output, summed from the
    components' upper tails, the extrapolation one would use beyond the samples.

    Parameters
    ----------
    result : MonteCarloResult or array_like
        A result with ``daf`` (n_samples, n_outputs) and ``output_labels``
        (:class:`bvi_nb.montecarlo.MonteCarloResult`), or the DAF samples themselves.
    code : str
        One of :data:`CODES`.
    frequency, span, n_axles, limit_state, roughness, distance_to_joint, axles_1_to_3
        As for :func:`dynamic_allowance` (Hz, m, count, name, class, m, flag).
    confidence : float
        Level of the interval, in (0, 1).
    fit : bool
        Also fit the double log-normal (needs >= 10 positive, not all equal samples per
        output).
    output_labels : sequence of str, optional
        Labels (default the result's, or ``"output 0"``, ...).

    Returns
    -------
    Exceedance
        Per-output counts, probabilities, intervals and fitted tail probabilities
        (``rows()``, ``str()`` gives a table).
    """
    allowance = dynamic_allowance(code, frequency=frequency, span=span, n_axles=n_axles,
                                  limit_state=limit_state, roughness=roughness,
                                  distance_to_joint=distance_to_joint,
                                  axles_1_to_3=axles_1_to_3)
    confidence = validation.positive("confidence", confidence)
    if confidence >= 1:
        raise ValueError(f"confidence must lie in (0, 1), got {confidence}")
    if not isinstance(fit, bool | np.bool_):
        raise ValueError(f"fit must be True or False, got {fit!r}")
    daf, labels = _daf_samples(result, output_labels)
    threshold = 1.0 + allowance
    n = daf.shape[0]
    k = np.count_nonzero(daf > threshold, axis=0)
    low, high = _clopper_pearson(k, n, confidence)
    fitted, fits = _fit_tails(daf, labels, threshold) if fit else (None, None)
    arguments = {"frequency": frequency, "span": span, "n_axles": n_axles,
                 "limit_state": limit_state, "roughness": roughness,
                 "distance_to_joint": distance_to_joint, "axles_1_to_3": axles_1_to_3}
    return Exceedance(code=_code(code).name, allowance=allowance, threshold=threshold,
                      arguments={key: v for key, v in arguments.items() if v is not None},
                      output_labels=labels, n_samples=int(n), n_exceed=k.astype(int),
                      probability=k / n, low=low, high=high, confidence=float(confidence),
                      fitted=fitted, fits=fits)
