"""The static placement of a design truck that governs a load effect.

An axle train (loads ``P_k`` [N] at offsets ``o_k`` [m] from a reference axle) with its
reference axle at ``p`` [m] gives the static value ``sum_k P_k IL(p + o_k)`` of a load
effect whose influence line ``IL`` (the effect of a unit downward force, zero off the deck)
is known at sample points ``x``. Between the samples ``IL`` is interpolated linearly, so
the sum is piecewise linear in ``p`` and its extremes lie where some axle stands on a
sample point, or just off an end of the deck: :func:`train_extreme` evaluates exactly
those placements, so its extreme is exact for the interpolated line (no position step to
choose).

:func:`governing_rear_spacing` does this for the AASHTO HS20-44 / HL-93 design truck
(:func:`bvi_nb.vehicles.hs20_truck`) at each rear axle spacing from 4.27 to 9.14 m (AASHTO:
the spacing "between 14 and 30 ft that produces the extreme force effect"), on a bridge
model through :func:`bvi_nb.simulate.influence_line`; :func:`governing_rear_spacing_of_line`
on an influence line given as numbers. The extreme has the sign of the larger-magnitude
static value (a hogging moment over a support is negative), as the DAFs of load effects
do (:mod:`bvi_nb.outputs`), or the sign asked for.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import validation
from .bridges import Bridge
from .outputs import QUANTITIES, Output
from .simulate import influence_line
from .vehicles import HS20_AXLE_LOADS, HS20_REAR_SPACING_RANGE, HS20_SPACINGS

__all__ = ["DEFAULT_SPACINGS", "TIE", "ExtremePlacement", "GoverningSpacing",
           "governing_rear_spacing", "governing_rear_spacing_of_line", "train_extreme"]

#: The rear spacings tried by default [m]: 4.27 to 9.14 m in 0.01 m steps.
DEFAULT_SPACINGS = np.round(np.arange(427, 915) / 100.0, 2)
#: Spacings whose extreme lies within this fraction of the best count as tied (the
#: smallest of them is returned).
TIE = 1e-9
_MAX_SAMPLES = 200_000


class ExtremePlacement(NamedTuple):
    """The extreme static value of an axle train and where it occurs.

    Attributes
    ----------
    value : float
        The extreme [the load effect's unit per N times N: N m for a moment, N for a
        reaction or shear, m for a displacement].
    position : float
        Position of the train's reference axle (offset 0, the front axle of a forward
        truck) for that value [m].
    """

    value: float
    position: float


class GoverningSpacing(NamedTuple):
    """The rear axle spacing that governs a load effect, and the extreme it gives.

    Attributes
    ----------
    spacing : float
        HS20's middle-to-rear axle spacing [m], in [4.27, 9.14].
    value : float
        The extreme static value of the load effect at that spacing (its unit: N m, N, m).
    """

    spacing: float
    value: float


def _sign(sign) -> int | None:
    if sign is None:
        return None
    value = validation.real("sign", sign)
    if value not in (1.0, -1.0):
        raise ValueError(f"sign must be None, +1 or -1, got {sign!r}")
    return int(value)


def _flag(name: str, value: object) -> bool:
    if not isinstance(value, bool | np.bool_):
        raise ValueError(f"{name} must be True or False, got {value!r} ({type(value).__name__})")
    return bool(value)


def _vector(name: str, values, unit: str, *, size: int | None = None) -> np.ndarray:
    """``values`` as a finite 1-D float array (of ``size`` entries when given)."""
    try:
        if np.iscomplexobj(values) or np.asarray(values).dtype.kind not in "iuf":
            raise TypeError
        out = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a sequence of real numbers in {unit}, got "
                         f"{values!r}") from None
    if out.ndim != 1 or out.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D sequence of real numbers in {unit}, "
                         f"got shape {out.shape}")
    if size is not None and out.size != size:
        raise ValueError(f"{name} must have {size} entries (one per axle or sample), got "
                         f"{out.size}")
    if not np.all(np.isfinite(out)):
        raise ValueError(f"{name} must be finite, got {values!r}")
    return out


def _line(x, influence) -> tuple[np.ndarray, np.ndarray]:
    x = _vector("x", x, "m")
    if x.size < 2 or np.any(np.diff(x) <= 0):
        raise ValueError("x must hold at least two strictly increasing positions [m]")
    if x.size > _MAX_SAMPLES:
        raise ValueError(f"x must hold at most {_MAX_SAMPLES} positions, got {x.size}")
    return x, _vector("influence", influence, "the load effect's unit per N", size=x.size)


def _extremes(x, influence, loads, offsets) -> tuple[float, float, float, float]:
    """``(max, its position, min, its position)`` of ``sum_k P_k IL(p + o_k)`` over the
    reference positions ``p`` where an axle stands on a sample, or just off an end."""
    delta = 1e-9 * (x[-1] - x[0])
    spots = np.concatenate([x, [x[0] - delta, x[-1] + delta]])
    total = np.zeros((offsets.size, spots.size))  # row i: axle i on each spot
    for load, offset in zip(loads, offsets, strict=True):
        # this axle at spot + (its offset - axle i's): exactly on the spot for axle i
        total += load * np.interp(spots[None, :] + (offset - offsets)[:, None], x,
                                  influence, left=0.0, right=0.0)
    hi, lo = np.unravel_index(np.argmax(total), total.shape), np.unravel_index(
        np.argmin(total), total.shape)
    return (float(total[hi]), float(spots[hi[1]] - offsets[hi[0]]),
            float(total[lo]), float(spots[lo[1]] - offsets[lo[0]]))


def _choose(hi: float, lo: float, sign: int | None) -> int:
    """The sign of the extreme: the asked one, else that of the larger magnitude."""
    if sign is not None:
        return sign
    return 1 if hi >= -lo else -1


def train_extreme(x, influence, loads, offsets, *, sign: int | None = None
                  ) -> ExtremePlacement:
    """The extreme static value of an axle train moved over an influence line.

    Parameters
    ----------
    x : array_like (n,)
        Strictly increasing sample positions of the influence line [m] (the deck, from
        one end to the other; the line is zero outside ``[x[0], x[-1]]``).
    influence : array_like (n,)
        The load effect under a unit downward force [1 N] at ``x`` (its unit per N),
        interpolated linearly between the samples.
    loads : array_like (n_axles,)
        Axle loads [N], > 0.
    offsets : array_like (n_axles,)
        Axle positions relative to the reference axle [m] (``<= 0`` behind a front axle;
        negate them for the train driving the other way).
    sign : {None, 1, -1}
        The extreme sought: the largest value (1), the most negative (-1), or (None) the
        one of larger magnitude.

    Returns
    -------
    ExtremePlacement
        ``(value, position)``: the extreme and the reference axle's position [m].
    """
    x, influence = _line(x, influence)
    loads = _vector("loads", loads, "N")
    if np.any(loads <= 0):
        raise ValueError(f"loads must be > 0 N, got {loads.tolist()}")
    offsets = _vector("offsets", offsets, "m", size=loads.size)
    hi, at_hi, lo, at_lo = _extremes(x, influence, loads, offsets)
    if _choose(hi, lo, _sign(sign)) > 0:
        return ExtremePlacement(hi, at_hi)
    return ExtremePlacement(lo, at_lo)


def _spacings(spacings) -> np.ndarray:
    if spacings is None:
        return DEFAULT_SPACINGS.copy()
    out = np.unique(_vector("spacings", spacings, "m"))
    low, high = HS20_REAR_SPACING_RANGE
    bad = out[(out < low) | (out > high)]
    if bad.size:
        raise ValueError(f"spacings must lie between {low} and {high} m (AASHTO's 14 to 30 "
                         f"ft), got {bad.tolist()}")
    return out


def governing_rear_spacing_of_line(x, influence, *, spacings=None, sign: int | None = None,
                                   both_directions: bool = False) -> GoverningSpacing:
    """The HS20 rear axle spacing that governs an influence line given as numbers.

    The HS20-44 axle loads (35.6 / 142.3 / 142.3 kN, :data:`bvi_nb.vehicles.HS20_AXLE_LOADS`)
    with 4.27 m to the middle axle and each rear spacing of ``spacings`` are moved over
    the line (:func:`train_extreme`); the spacing whose extreme is largest in magnitude,
    with the extreme's sign, governs. Where several spacings tie (within :data:`TIE`, as
    on a span too short for the rear axle), the smallest is returned.

    Parameters
    ----------
    x, influence : array_like (n,)
        The influence line, as for :func:`train_extreme`.
    spacings : array_like, optional
        Rear spacings to try [m], each in [4.27, 9.14]; default :data:`DEFAULT_SPACINGS`.
    sign : {None, 1, -1}
        The extreme sought (None: the sign of the larger-magnitude extreme over all
        spacings).
    both_directions : bool
        False (the default): the truck drives towards ``+x``, front axle first, as in
        :func:`bvi_nb.simulate.crossing`; True: either way.

    Returns
    -------
    GoverningSpacing
        ``(spacing, value)`` [m, the load effect's unit].
    """
    x, influence = _line(x, influence)
    tried = _spacings(spacings)
    sign = _sign(sign)
    loads = np.asarray(HS20_AXLE_LOADS)
    directions = (1.0, -1.0) if _flag("both_directions", both_directions) else (1.0,)
    hi = np.full(tried.size, -np.inf)
    lo = np.full(tried.size, np.inf)
    for n, rear in enumerate(tried):
        behind = -np.array([0.0, HS20_SPACINGS[0], HS20_SPACINGS[0] + rear])
        for direction in directions:
            top, _, bottom, _ = _extremes(x, influence, loads, direction * behind)
            hi[n], lo[n] = max(hi[n], top), min(lo[n], bottom)
    chosen = _choose(hi.max(), lo.min(), sign)
    best = hi if chosen > 0 else -lo
    tied = np.flatnonzero(best >= best.max() - TIE * abs(best.max()))[0]
    return GoverningSpacing(float(tried[tied]), float(chosen * best[tied]))


def _samples(bridge: Bridge, points_per_element: int) -> np.ndarray:
    nodes = np.asarray(bridge.x_nodes, dtype=float)
    fractions = np.arange(points_per_element) / points_per_element
    inner = (nodes[:-1, None] + np.diff(nodes)[:, None] * fractions[None, :]).ravel()
    return np.concatenate([inner, nodes[-1:]])


def _lanes(bridge: Bridge, lane_y, track) -> list[float | None]:
    """The load lines: the lane line, or its two wheel lines with a ``track``."""
    if lane_y is not None:
        lane_y = validation.real("lane_y", lane_y, "m")
    if track is None:
        lines = [lane_y]
    else:
        track = validation.positive("track", track, "m")
        centre = 0.5 * bridge.width if lane_y is None else lane_y
        lines = [centre - 0.5 * track, centre + 0.5 * track]
    if bridge.kind != "beam":
        for y in lines:
            if y is not None and not 0.0 <= y <= bridge.width:
                raise ValueError(f"lane_y {lane_y} m with track {track} m puts a wheel line at "
                                 f"y = {y:g} m, off the deck (0 <= y <= {bridge.width:g} m)")
    return lines


def governing_rear_spacing(bridge: Bridge, output: Output, *, lane_y: float | None = None,
                           spacings=None, sign: int | None = None,
                           both_directions: bool = False, track: float | None = None,
                           points_per_element: int = 1) -> GoverningSpacing:
    """The HS20 rear axle spacing that governs ``output`` on ``bridge``, statically.

    The output's static influence line (:func:`bvi_nb.simulate.influence_line`, the full
    FE stiffness) is sampled along the lane at the mesh's nodes (``points_per_element``
    points per element) and the HS20 axles are moved over it
    (:func:`governing_rear_spacing_of_line`). At the nodes the FE line is exact for a
    uniform beam, and a beam's moment, shear and reaction lines are linear between
    nodes away from the section, so the default sampling gives beam theory's extremes; a
    finer sampling reads the element's own interpolation near the section, whose
    moment overshoots there (:mod:`bvi_nb.bridges.effects`).

    Parameters
    ----------
    bridge : Bridge
    output : bvi_nb.outputs.Output
        A quantity with a static counterpart: ``Output("moment", x=...)`` or
        ``Output("shear", x=...)`` on a beam, ``Output("moment", line=j, x=...)`` on a
        slab-girder deck, ``Output("reaction", support=i)``, a displacement, ...
    lane_y : float, optional
        The truck's lane line [m] (default the deck's centre line; ignored on a beam).
    spacings, sign, both_directions
        As for :func:`governing_rear_spacing_of_line`.
    track : float, optional
        Wheel gauge [m] (``hs20_truck(roll=True)``'s is 1.83): half of each axle on
        each of the lines ``lane_y +- track / 2``. Default: one wheel on the lane line,
        as ``hs20_truck()``.
    points_per_element : int
        Samples of the influence line per element along ``x``, 1 to 100.

    Returns
    -------
    GoverningSpacing
        ``(spacing, value)``: the spacing [m] and the extreme static value (N m for a
        moment, N for a shear or reaction, m for a displacement).
    """
    validation.bridge("bridge", bridge)
    if not isinstance(output, Output):
        raise ValueError(f"output must be a bvi_nb.outputs.Output, got "
                         f"{type(output).__name__}")
    if not QUANTITIES[output.quantity].static:
        raise ValueError(f"output must have a static influence line (a displacement or a "
                         f"load effect), got {output.quantity!r}")
    per = validation.count("points_per_element", points_per_element, 1, 100)
    lines = _lanes(bridge, lane_y, track)
    tried, sign = _spacings(spacings), _sign(sign)
    _flag("both_directions", both_directions)
    x = _samples(bridge, per)
    influence = np.mean([influence_line(bridge, output, x, lane_y=y) for y in lines], axis=0)
    return governing_rear_spacing_of_line(x, influence, spacings=tried, sign=sign,
                                          both_directions=both_directions)
