"""What a crossing records, and where: the output spec.

An :class:`Output` names a quantity and one location. Every path --
:func:`bvi_nb.simulate.crossing`, :func:`bvi_nb.montecarlo.run` (march and superposition)
and :func:`bvi_nb.moments.response_statistics` -- records a list of them in the order
given.

Quantities (:data:`QUANTITIES`) and their locations:

* ``"displacement"`` [m], ``"velocity"`` [m/s], ``"acceleration"`` [m/s^2] of the deck,
  upward positive: at a paper-style ``node``, a ``point=(x, y)`` [m] of the deck, or ``x``
  [m] along a beam bridge;
* ``"moment"`` [N m] (sagging positive) and ``"shear"`` [N] (``V = dM/dx``) of a member:
  ``x`` on a beam bridge, ``line=j, x=...`` on the girder of 1-based mesh line ``j`` of a
  slab-girder deck, ``cross_beam=i, y=...`` on the cross-beam of 1-based mesh line ``i``;
* ``"reaction"`` [N] (upward positive, inertia included): ``support=i`` for support line
  ``Bridge.supports[i]`` (0-based), or ``node=k`` for one support node;
* ``"strain"`` [-] and ``"stress"`` [Pa] (tension positive) of a girder: ``line=j,
  x=..., fibre="bottom" | "top" | y`` (``y`` [m] above the soffit);
* ``"m_x"``, ``"m_y"``, ``"m_xy"`` [N m/m]: plate moments per unit width at a ``point``.

The sign conventions are those of :mod:`bvi_nb.bridges.effects`. :func:`resolve` turns a
list of outputs into rows over the bridge's free dofs: each output is a sum of terms
``weights @ U[dofs]`` of the displacement, velocity or acceleration (a reaction has all
three), plus, for a reaction, the loads applied straight to its support nodes. A new
quantity is one entry of :data:`QUANTITIES`.

The DAF of a displacement is the paper's ``max |w| / max |w_static|``; that of a load
effect has the sign of its static extreme (``max (s R) / max (s R_static)`` with ``s`` the
sign of the largest static value), so that a hogging moment over a support works.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import KW_ONLY, dataclass
from functools import partial

import numpy as np

from . import validation
from .bridges import effects

__all__ = ["LOCATIONS", "QUANTITIES", "Output", "OutputRows", "Quantity", "ResolvedOutputs",
           "Term", "as_outputs", "default_outputs", "resolve", "span_load_effects"]

#: The location keywords of an :class:`Output`.
LOCATIONS = ("node", "point", "x", "line", "cross_beam", "y", "support", "fibre")


@dataclass(frozen=True)
class Term:
    """One term of an output: ``weights @ U[dofs]`` of the ``derivative``-th time
    derivative of the free-dof vector (``modal``: weights of ``U`` whose modal row is
    then scaled by each retained mode's ``2 xi omega``, for a non-Rayleigh damping force)."""

    derivative: int
    dofs: np.ndarray
    weights: np.ndarray
    modal: bool = False


@dataclass(frozen=True)
class OutputRows:
    """What an output reads: its terms, the support nodes whose direct loads it sums
    (``support_weights``, a reaction's; ``None`` otherwise), and what a unit downward force
    at ``x`` [m] adds beyond the terms (``in_element(x)`` -> (n,), per N: a beam section's
    fixed-fixed element solution under a wheel inside its element; ``None``: nothing)."""

    terms: tuple[Term, ...]
    support_weights: np.ndarray | None = None
    in_element: Callable | None = None


@dataclass(frozen=True)
class Quantity:
    """One kind of output (an entry of :data:`QUANTITIES`).

    Attributes
    ----------
    name, unit : str
    locations : tuple of frozenset
        The allowed sets of location keywords.
    static : bool
        Whether it has a quasi-static counterpart (then a static response and a DAF).
    signed : bool
        Whether its DAF takes the sign of the static extreme (load effects) rather than
        absolute values (the paper's displacement DAF).
    load_effect : bool
        Whether the static correction applies to it by default (a force or a strain,
        which modes converge to slowly).
    kinematic : bool
        Whether it reads the deck's velocity or acceleration (the march then records
        them).
    rows : callable
        ``rows(bridge, output) -> OutputRows``.
    """

    name: str
    unit: str
    locations: tuple
    static: bool
    signed: bool
    load_effect: bool
    kinematic: bool
    rows: Callable


def _deck_rows(bridge, output: Output, derivative: int) -> OutputRows:
    """The deck's vertical displacement ``w`` (or its time derivative) at a location."""
    width = bridge.shape_rows(np.zeros(1), np.zeros(1))[0].shape[1]
    if output.node is not None:
        dofs, values = np.zeros(width, dtype=np.int64), np.zeros(width)
        dofs[0], values[0] = bridge.w_dof(output.node), 1.0
    else:
        x, y = output.location(bridge)
        dofs, values, _, _ = bridge.shape_rows(np.array([x]), np.array([y]))
        dofs, values = dofs[0], values[0]
    return OutputRows((Term(derivative, dofs, values),))


def _member_of(bridge, output: Output):
    if output.cross_beam is not None:
        return effects.member(bridge, axis="y", line=output.cross_beam), output.y
    if bridge.kind != "beam" and output.line is None:
        raise ValueError(f"a {output.quantity} on a {bridge.kind} deck needs line= (a "
                         f"girder's mesh line) or cross_beam=")
    return effects.member(bridge, axis="x", line=output.line), output.x


def _bending(order: int):
    def rows(bridge, output: Output) -> OutputRows:
        m, position = _member_of(bridge, output)
        local = None
        if bridge.kind == "beam" and output.x is not None:  # the wheel inside the element
            local = partial(effects.in_element_value, bridge, float(output.x),
                            quantity="moment" if order == 2 else "shear")
        return OutputRows((Term(0, *effects.moment_rows(bridge, m, position, order)),),
                          in_element=local)
    return rows


def _fibre(stress: bool):
    def rows(bridge, output: Output) -> OutputRows:
        m, x = _member_of(bridge, output)
        dofs, weights = effects.strain_rows(bridge, m, x, output.fibre)
        if stress:
            weights = m.youngs_modulus * weights
        return OutputRows((Term(0, dofs, weights),))
    return rows


def _plate(component: str):
    def rows(bridge, output: Output) -> OutputRows:
        x, y = output.point
        return OutputRows((Term(0, *effects.plate_moment_rows(bridge, x, y, component)),))
    return rows


def _reaction(bridge, output: Output) -> OutputRows:
    parts = effects.reaction_terms(bridge, support=output.support, node=output.node)
    kind, damping = parts["damping"]
    return OutputRows((Term(0, *parts["stiffness"]), Term(1, *damping, modal=kind == "modal"),
                       Term(2, *parts["mass"])), parts["support_weights"])


_DECK = (frozenset({"node"}), frozenset({"point"}), frozenset({"x"}))
_MEMBER = (frozenset({"x"}), frozenset({"line", "x"}), frozenset({"cross_beam", "y"}))

#: The quantities an :class:`Output` may name.
QUANTITIES: dict[str, Quantity] = {
    "displacement": Quantity("displacement", "m", _DECK, True, False, False, False,
                             lambda b, o: _deck_rows(b, o, 0)),
    "velocity": Quantity("velocity", "m/s", _DECK, False, False, False, True,
                         lambda b, o: _deck_rows(b, o, 1)),
    "acceleration": Quantity("acceleration", "m/s^2", _DECK, False, False, False, True,
                             lambda b, o: _deck_rows(b, o, 2)),
    "moment": Quantity("moment", "N m", _MEMBER, True, True, True, False, _bending(2)),
    "shear": Quantity("shear", "N", _MEMBER, True, True, True, False, _bending(3)),
    "reaction": Quantity("reaction", "N", (frozenset({"support"}), frozenset({"node"})),
                         True, True, True, True, _reaction),
    "strain": Quantity("strain", "-", (frozenset({"line", "x", "fibre"}),), True, True, True,
                       False, _fibre(stress=False)),
    "stress": Quantity("stress", "Pa", (frozenset({"line", "x", "fibre"}),), True, True,
                       True, False, _fibre(stress=True)),
    **{name: Quantity(name, "N m/m", (frozenset({"point"}),), True, True, True, False,
                      _plate(name)) for name in ("m_x", "m_y", "m_xy")},
}


@dataclass(frozen=True)
class Output:
    """One recorded quantity at one location (see the module docstring for the quantities
    and the locations each accepts).

    Parameters
    ----------
    quantity : str
        A name of :data:`QUANTITIES`.
    node : int, optional
        Paper-style 1-based node number.
    point : (float, float), optional
        ``(x, y)`` on the deck [m] (``y`` is ignored on a beam bridge).
    x : float, optional
        Position along a beam bridge or a girder [m].
    line : int, optional
        1-based mesh line (across the width) of a girder.
    cross_beam : int, optional
        1-based mesh line (along x) of a cross-beam.
    y : float, optional
        Position along a cross-beam [m].
    support : int, optional
        Index of a support line in ``Bridge.supports`` (0-based).
    fibre : {"bottom", "top"} or float, optional
        Fibre of a girder section: its soffit, the top of the slab, or a height above the
        soffit [m].
    """

    quantity: str
    _: KW_ONLY  # the location is named: Output("displacement", node=38), never (.., 38)
    node: int | None = None
    point: tuple[float, float] | None = None
    x: float | None = None
    line: int | None = None
    cross_beam: int | None = None
    y: float | None = None
    support: int | None = None
    fibre: str | float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.quantity, str) or self.quantity not in QUANTITIES:
            raise ValueError(f"Output quantity must be one of {tuple(QUANTITIES)}, got "
                             f"{self.quantity!r}")
        given = frozenset(name for name in LOCATIONS if getattr(self, name) is not None)
        allowed = self.spec.locations
        if given not in allowed:
            forms = " or ".join("+".join(sorted(a)) + "=" for a in allowed)
            what = "exactly one location" if self.quantity in ("displacement", "velocity",
                                                                 "acceleration") else "a location"
            raise ValueError(f"an Output of {self.quantity} needs {what}: {forms}; got "
                             f"{sorted(given) or 'none'}")
        self._normalise()

    def _normalise(self) -> None:
        set_ = object.__setattr__
        for name in ("node", "line", "cross_beam"):
            if getattr(self, name) is not None:
                set_(self, name, validation.count(f"Output {name}", getattr(self, name)))
        if self.support is not None:
            set_(self, "support", validation.count("Output support", self.support, minimum=0))
        for name in ("x", "y"):
            if getattr(self, name) is not None:
                set_(self, name, validation.real(f"Output {name}", getattr(self, name), "m"))
        if self.point is not None:
            point = self.point
            if isinstance(point, str) or np.ndim(point) != 1 or len(point) != 2:
                raise ValueError(f"Output point must be (x, y) in m, got {point!r}")
            set_(self, "point", tuple(validation.real(f"Output point {axis}", value, "m")
                                      for axis, value in zip("xy", point, strict=True)))
        if self.fibre is not None and not isinstance(self.fibre, str):
            set_(self, "fibre", validation.real("Output fibre", self.fibre, "m"))

    @property
    def spec(self) -> Quantity:
        """The :class:`Quantity` this output records."""
        return QUANTITIES[self.quantity]

    def location(self, bridge) -> tuple[float, float]:
        """``(x, y)`` of the output on ``bridge`` [m]."""
        if self.node is not None:
            return bridge.node_xy(self.node)
        if self.point is not None:
            return self.point
        if self.support is not None:
            return bridge.supports[self.support].x, 0.5 * bridge.width
        if self.cross_beam is not None:
            return float(bridge.x_nodes[self.cross_beam - 1]), self.y
        if self.line is not None:
            return self.x, float(bridge.y_nodes[self.line - 1])
        if bridge.kind != "beam":
            raise ValueError(f"Output x={self.x} m is for beam bridges; on a {bridge.kind} "
                             f"deck give point=(x, y) (or line= for a girder)")
        return self.x, 0.0

    def label(self) -> str:
        """``"node 38"``, ``"x=13.15 y=3.20"``, ``"moment line 3 x=13.15"``, ... (the
        quantity first unless it is a displacement)."""
        parts = []
        if self.node is not None:
            parts.append(f"node {self.node}")
        if self.support is not None:
            parts.append(f"support {self.support}")
        if self.line is not None:
            parts.append(f"line {self.line}")
        if self.cross_beam is not None:
            parts.append(f"cross-beam {self.cross_beam}")
        if self.x is not None:
            parts.append(f"x={self.x:.2f}")
        if self.y is not None:
            parts.append(f"y={self.y:.2f}")
        if self.point is not None:
            parts.append(f"x={self.point[0]:.2f} y={self.point[1]:.2f}")
        if self.fibre is not None:
            parts.append(self.fibre if isinstance(self.fibre, str) else f"y={self.fibre:g}")
        where = " ".join(parts)
        return where if self.quantity == "displacement" else f"{self.quantity} {where}"

    def to_dict(self) -> dict:
        """A JSON-friendly record of the output."""
        out = {"quantity": self.quantity}
        for name in LOCATIONS:
            value = getattr(self, name)
            if value is not None:
                out[name] = list(value) if name == "point" else value
        return out


@dataclass(frozen=True, eq=False)
class ResolvedOutputs:
    """Outputs resolved on a bridge (see :func:`resolve`).

    Attributes
    ----------
    outputs : tuple of Output
    labels : tuple of str
    xy : ndarray (n, 2)
        Locations [m].
    term_dofs, term_values : ndarray (n_terms, k)
        Every term's free-dof indices and weights (padded with weight 0).
    term_derivative : ndarray (n_terms,) of int
        Time derivative each term reads (0, 1 or 2).
    term_owner : ndarray (n_terms,) of int
        The output each term belongs to.
    term_modal : ndarray (n_terms,) of bool
        Terms whose modal row is scaled by ``2 xi omega`` (a non-Rayleigh damping force).
    static_dofs, static_values : ndarray (n, k)
        Each output's displacement-level part (its static row), zero if it has none.
    support_weights : ndarray (n, n_support) or None
        The support nodes' direct loads each output sums (reactions).
    static, signed, load_effect : ndarray (n,) of bool
        Per output, as :class:`Quantity`.
    in_element : tuple of callable or None
        Per output, :attr:`OutputRows.in_element`.
    """

    outputs: tuple
    labels: tuple
    xy: np.ndarray
    term_dofs: np.ndarray
    term_values: np.ndarray
    term_derivative: np.ndarray
    term_owner: np.ndarray
    term_modal: np.ndarray
    static_dofs: np.ndarray
    static_values: np.ndarray
    support_weights: np.ndarray | None
    static: np.ndarray
    signed: np.ndarray
    load_effect: np.ndarray
    in_element: tuple = ()

    def __len__(self) -> int:
        return len(self.outputs)

    @property
    def simple(self) -> bool:
        """Whether every output is one displacement-level term without direct loads (the
        march's recorded values are then the response itself)."""
        return (self.term_owner.size == len(self.outputs)
                and np.array_equal(self.term_owner, np.arange(len(self.outputs)))
                and not np.any(self.term_modal) and self.support_weights is None)


def default_outputs(bridge, lane_y: float) -> list[Output]:
    """The default: the displacement at the middle of every span, on the lane ``y`` [m]."""
    validation.bridge("bridge", bridge)
    return [Output("displacement", point=(x, lane_y)) for x in bridge.span_midpoints()]


def span_load_effects(bridge, line: int | None = None) -> list[Output]:
    """The default load effects of a bridge: the sagging moment at the middle of every
    span, then the hogging moment over every interior support the deck is continuous over
    (:meth:`Bridge.continuous_supports <bvi_nb.bridges.Bridge.continuous_supports>`).

    Parameters
    ----------
    bridge : Bridge
    line : int, optional
        1-based mesh line of the girder on a deck (required there; ignored on a beam).

    Returns
    -------
    list of Output
        ``Output("moment", x=...)`` [N m] (with ``line=`` on a deck): the DAF of each has
        the sign of its static extreme (sagging +, hogging -).
    """
    validation.bridge("bridge", bridge)
    if bridge.kind == "beam":
        where = {}
    elif line is None:
        raise ValueError(f"span_load_effects on a {bridge.kind} deck needs line= (a girder's "
                         f"1-based mesh line; the girders are on "
                         f"{[j + 1 for j in bridge.girder_lines]})")
    else:
        where = {"line": validation.count("line", line)}
    xs = list(bridge.span_midpoints()) + [bridge.supports[k].x
                                          for k in bridge.continuous_supports()]
    return [Output("moment", x=float(x), **where) for x in xs]


def _node_numbers(nodes) -> list[int]:
    """``nodes`` as a non-empty list of integer node numbers."""
    if isinstance(nodes, str) or np.ndim(nodes) > 1:
        raise ValueError(f"nodes must be a sequence of integer node numbers, got {nodes!r}")
    values = [nodes] if np.ndim(nodes) == 0 else list(np.asarray(nodes, dtype=object))
    if not values:
        raise ValueError("nodes is empty: give node numbers, or None for the default output")
    return [validation.count("nodes: node number", k) for k in values]


def _points(points) -> list[tuple[float, float]]:
    """``points`` as a non-empty list of ``(x, y)`` [m] (``(x,)`` means ``y = 0``)."""
    if isinstance(points, str):
        raise ValueError(f"points must be a sequence of (x, y) in m, got {points!r}")
    rows = list(points) if np.ndim(points) > 0 else [points]
    if not rows:
        raise ValueError("points is empty: give (x, y) pairs in m, or None for the default "
                         "output")
    out = []
    for point in rows:
        coords = [point] if np.ndim(point) == 0 else list(np.asarray(point, dtype=object))
        if not 1 <= len(coords) <= 2:
            raise ValueError(f"each output point must be (x, y) in m, got {point!r}")
        coords = [validation.real("points: output point coordinate", c, "m") for c in coords]
        out.append((coords[0], coords[1] if len(coords) == 2 else 0.0))
    return out


def as_outputs(outputs=None, *, nodes=None, points=None) -> list[Output] | None:
    """The output list of a call: ``outputs``, or the displacement at ``nodes`` then at
    ``points`` (the older keywords); ``None`` when none is given (the default outputs)."""
    if outputs is not None:
        if nodes is not None or points is not None:
            raise ValueError("give either outputs= or nodes=/points=, not both")
        if isinstance(outputs, Output):
            outputs = [outputs]
        if isinstance(outputs, str) or not isinstance(outputs, Sequence) or not outputs:
            raise ValueError(f"outputs must be a non-empty sequence of bvi_nb.outputs.Output, "
                             f"got {outputs!r}")
        for item in outputs:
            if not isinstance(item, Output):
                raise ValueError(f"outputs must hold bvi_nb.outputs.Output values, got "
                                 f"{item!r}")
        return list(outputs)
    out = []
    if nodes is not None:
        out += [Output("displacement", node=k) for k in _node_numbers(nodes)]
    if points is not None:
        out += [Output("displacement", point=p) for p in _points(points)]
    return out or None


def _padded(rows: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    width = max([1] + [d.size for d, _ in rows])
    dofs = np.zeros((len(rows), width), dtype=np.int64)
    values = np.zeros((len(rows), width))
    for i, (d, v) in enumerate(rows):
        dofs[i, :d.size], values[i, :v.size] = d, v
    return dofs, values


def _static_row(rows: OutputRows) -> tuple[np.ndarray, np.ndarray]:
    """The sum of an output's displacement-level terms as one row."""
    terms = [t for t in rows.terms if t.derivative == 0 and not t.modal]
    if len(terms) == 1:
        return terms[0].dofs, terms[0].weights
    if not terms:
        return np.zeros(0, dtype=np.int64), np.zeros(0)
    dofs = np.concatenate([t.dofs for t in terms])
    return dofs, np.concatenate([t.weights for t in terms])


def resolve(bridge, outputs: Sequence[Output]) -> ResolvedOutputs:
    """Rows of ``outputs`` over the free dofs of ``bridge``.

    Raises
    ------
    ValueError
        For a node that does not exist or is a support node (of a displacement), a point
        off the deck, a member or support the bridge does not have, ``x=`` on a deck.
    """
    rows = [output.spec.rows(bridge, output) for output in outputs]
    terms = [(i, t) for i, r in enumerate(rows) for t in r.terms]
    term_dofs, term_values = _padded([(t.dofs, t.weights) for _, t in terms])
    static_dofs, static_values = _padded([_static_row(r) for r in rows])
    direct = None
    if any(r.support_weights is not None for r in rows):
        direct = np.zeros((len(rows), bridge.support_dofs.size))
        for i, r in enumerate(rows):
            if r.support_weights is not None:
                direct[i] = r.support_weights
    specs = [o.spec for o in outputs]
    return ResolvedOutputs(
        outputs=tuple(outputs), labels=tuple(o.label() for o in outputs),
        xy=np.array([o.location(bridge) for o in outputs], dtype=float).reshape(-1, 2),
        term_dofs=term_dofs, term_values=term_values,
        term_derivative=np.array([t.derivative for _, t in terms], dtype=int),
        term_owner=np.array([i for i, _ in terms], dtype=int),
        term_modal=np.array([t.modal for _, t in terms], dtype=bool),
        static_dofs=static_dofs, static_values=static_values, support_weights=direct,
        static=np.array([s.static for s in specs], dtype=bool),
        signed=np.array([s.signed for s in specs], dtype=bool),
        load_effect=np.array([s.load_effect for s in specs], dtype=bool),
        in_element=tuple(r.in_element for r in rows))
