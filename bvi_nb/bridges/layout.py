"""Spans, support lines and expansion joints of a bridge, and the mesh lines along x that
fit them.

A bridge is one or several spans along x. Over an interior support the deck is
**continuous** unless a :class:`Joint` is there: then the deck is cut (each span bends on
its own, a chain of simple spans) and the joint is a road feature -- a gap and/or a step
under every wheel (the crossing adds them to the road). Each span end rests on a support
line, hard or an elastic bearing (:class:`~bvi_nb.bridges.Support`). SI units: m, N/m.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .. import validation
from .model import Joint, Support

__all__ = ["Layout", "span_layout"]


@dataclass(frozen=True)
class Layout:
    """Where the mesh lines, supports and joints of a bridge are.

    Attributes
    ----------
    x_nodes : ndarray
        Node lines along x [m]; at a joint the line ``x_j`` appears twice (the end of one
        span and the start of the next, not connected).
    spans : tuple of float
        Span lengths [m]: the distances between consecutive support lines (an overhang
        beyond the last support is not a span).
    supports : tuple of Support
        The support lines, in ascending x (two at a joint, one per span end).
    support_lines : tuple of int
        The node-line index of each support.
    joints : tuple of (float, Joint)
        ``x`` [m] and the joint at each cut.
    cuts : tuple of int
        Indices ``i`` of the zero-length intervals ``x_nodes[i] == x_nodes[i + 1]`` (no
        element there).
    sizes : ndarray
        Length of each interval [m]: its segment's length over its element count (0 at a
        cut).
    """

    x_nodes: np.ndarray
    spans: tuple[float, ...]
    supports: tuple[Support, ...]
    support_lines: tuple[int, ...]
    joints: tuple[tuple[float, Joint], ...]
    cuts: tuple[int, ...]
    sizes: np.ndarray


def _elements_per_span(n_elements, spans: tuple[float, ...]) -> list[int]:
    if isinstance(n_elements, Sequence) and not isinstance(n_elements, str):
        counts = [validation.count("n_elements", n) for n in n_elements]
        if len(counts) != len(spans):
            raise ValueError(f"n_elements must give one count per span ({len(spans)}), "
                             f"got {len(counts)}")
        return counts
    return [validation.count("n_elements", n_elements)] * len(spans)


def _spans(spans) -> tuple[float, ...]:
    if isinstance(spans, str) or not isinstance(spans, Sequence | np.ndarray) or (
            len(spans) == 0):
        raise ValueError(f"spans must be a non-empty sequence of span lengths [m], got "
                         f"{spans!r}")
    return tuple(validation.positive("span length", s, "m") for s in spans)


def _joints(joints, n_interior: int) -> list[Joint | None]:
    """One entry per interior support: a Joint (the deck cut there) or None (continuous)."""
    if joints is None:
        return [None] * n_interior
    if isinstance(joints, Joint):
        return [joints] * n_interior
    if isinstance(joints, str | bytes) or not isinstance(joints, Sequence | np.ndarray):
        raise ValueError(f"joints must be a Joint (at every interior support) or a sequence of "
                         f"one Joint or None per interior support ({n_interior}), got "
                         f"{joints!r} ({type(joints).__name__})")
    joints = list(joints)
    if len(joints) != n_interior or not all(j is None or isinstance(j, Joint) for j in joints):
        raise ValueError(f"joints must be a Joint (at every interior support) or one Joint or "
                         f"None per interior support ({n_interior}), got {joints!r}")
    return joints


def _supports(supports) -> list[Support]:
    if isinstance(supports, str) or not isinstance(supports, Sequence | np.ndarray):
        raise ValueError(f"supports must be a sequence of bridges.Support (or x positions "
                         f"[m]), got {supports!r}")
    out = [s if isinstance(s, Support) else Support(validation.real("support x", s, "m"))
           for s in supports]
    if len(out) < 1:
        raise ValueError("supports is empty: a bridge needs its support lines")
    return out


def _check_held(x_nodes: np.ndarray, cuts: list[int], supports: list[Support],
                lines: list[int]) -> None:
    """Refuse a mechanism: every part of the deck between cuts needs two support lines,
    or one with a rotational stiffness (a cantilever)."""
    bounds = [0, *[c + 1 for c in cuts], len(x_nodes)]
    for start, stop in zip(bounds[:-1], bounds[1:], strict=True):
        held = [s for s, i in zip(supports, lines, strict=True) if start <= i < stop]
        if len(held) < 2 and not any(s.rotational_stiffness for s in held):
            raise ValueError(
                f"the part of the deck from x = {x_nodes[start]:g} to {x_nodes[stop - 1]:g} m "
                f"rests on {len(held)} support line(s): it would move as a rigid body; give "
                f"it two supports, or one with a rotational_stiffness")


def span_layout(*, length=None, spans=None, n_elements, supports=None, joints=None) -> Layout:
    """The mesh lines along x, the supports and the joints of a bridge.

    Parameters
    ----------
    length : float, optional
        Total length [m] (one span unless ``supports`` says otherwise); with ``spans`` it
        must equal their sum.
    spans : sequence of float, optional
        Span lengths [m]; the mesh fits each span with ``n_elements`` elements (a count,
        or one per span).
    n_elements : int or sequence of int
        Elements per span with ``spans``; in all without (then split over the segments
        between supports in proportion to their lengths).
    supports : sequence of Support or float, optional
        The support lines (default: hard at every span end). Without ``spans`` their
        positions define the mesh's breaks (overhangs allowed). At a joint a support holds
        both span ends.
    joints : Joint or sequence of (Joint or None), optional
        Cuts over the interior supports (default: a continuous deck).
    """
    if spans is not None:
        spans = _spans(spans)
        total = float(sum(spans))
        if length is not None and not np.isclose(validation.positive("length", length, "m"),
                                                 total, rtol=1e-12, atol=0.0):
            raise ValueError(f"length = {length} m differs from the sum of the spans, "
                             f"{total} m")
        ends = np.concatenate([[0.0], np.cumsum(spans)])
        counts = _elements_per_span(n_elements, spans)
    else:
        total = validation.positive("length", length, "m")
        ends = np.array([0.0, total])
        if supports is not None:
            xs = sorted({s.x for s in _supports(supports)} | {0.0, total})
            ends = np.array(xs)
        n_total = validation.count("n_elements", n_elements)
        counts = [max(1, round(n_total * (b - a) / total)) for a, b in zip(ends[:-1], ends[1:],
                                                                          strict=True)]
    cuts_at = _joints(joints, len(ends) - 2)  # checked whenever given, even on one span
    if spans is None and any(cut is not None for cut in cuts_at):
        raise ValueError("joints cut the deck over the interior supports of spans=(L1, L2, "
                         "...); with length= and supports= they would be ignored: give the "
                         "spans instead")
    lines, cuts, sizes = [0.0], [], []
    for k, (a, b, n) in enumerate(zip(ends[:-1], ends[1:], counts, strict=True)):
        if k > 0 and cuts_at[k - 1] is not None:
            cuts.append(len(lines) - 1)
            lines.append(float(a))
            sizes.append(0.0)
        lines.extend(np.linspace(a, b, n + 1)[1:].tolist())
        sizes.extend([(b - a) / n] * n)
    x_nodes = np.array(lines)
    if supports is None:
        support_list = [Support(x) for x in ends]
    else:
        support_list = _supports(supports)
    placed, lines_of = [], []
    for s in support_list:
        if not -1e-9 * total <= s.x <= total * (1 + 1e-9):
            raise ValueError(f"support at x = {s.x} m is off the bridge (0..{total:g} m)")
        at = [i for i, x in enumerate(x_nodes) if abs(x - s.x) <= 1e-9 * total]
        if not at:
            raise ValueError(f"support at x = {s.x} m is not at a span end; give spans= "
                             f"that end there")
        for i in (at if len(at) > 1 else at[:1]):
            placed.append(Support(float(x_nodes[i]), s.stiffness, s.rotational_stiffness))
            lines_of.append(i)
    order = np.argsort(lines_of, kind="stable")
    distinct = np.unique([s.x for s in placed])
    if distinct.size < 2:
        raise ValueError(f"a bridge needs at least two support lines at different x, got "
                         f"{[s.x for s in placed]} m")
    _check_held(x_nodes, cuts, placed, lines_of)
    joint_list = tuple((float(ends[k + 1]), j) for k, j in enumerate(cuts_at) if j is not None)
    return Layout(x_nodes=x_nodes, spans=tuple(float(d) for d in np.diff(distinct)),
                  supports=tuple(placed[i] for i in order),
                  support_lines=tuple(lines_of[i] for i in order), joints=joint_list,
                  cuts=tuple(cuts), sizes=np.array(sizes))
