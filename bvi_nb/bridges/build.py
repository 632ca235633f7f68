"""Builders of the bridge models: a beam, a plain plate and the slab-girder deck.

Each assembles its elements (:mod:`bvi_nb.bridges.elements`) on a structured mesh
(:mod:`bvi_nb.bridges.mesh`), constrains its supports and returns a
:class:`~bvi_nb.bridges.Bridge` with Rayleigh damping fitted to two modal ratios.
SI units: m, kg, N, Pa.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike

from .. import validation
from .damping import (
    UNDAMPED,
    RayleighDamping,
    _check_rayleigh_signs,
    _clamped,
    _damping_ratio,
    rayleigh_coefficients,
)
from .elements import beam as beam_element
from .elements import plate as plate_element
from .layout import Layout, span_layout
from .mesh import assemble, free_dof_map, uniform_lines
from .model import DENSE_EIGEN_LIMIT, Assembly, Bridge, Member
from .sections import BeamSection, GirderProfile

__all__ = ["beam", "plate", "rayleigh_at_modes", "slab_girder"]


def _positive(name: str, value: float) -> float:
    return validation.positive(name, value)


def _count(name: str, value: int) -> int:
    return validation.count(name, value)


def _check_mesh(n_elements: int, dofs_per_element: int, n_dof: int) -> None:
    """Refuse a mesh whose assembly (COO triplets of M and K) or dense eigenproblem
    (``n_dof <= DENSE_EIGEN_LIMIT``) would exceed the memory limit."""
    assembly = 2 * 24.0 * n_elements * dofs_per_element**2
    eigen = 3 * 8.0 * n_dof**2 if n_dof <= DENSE_EIGEN_LIMIT else 0.0
    validation.check_memory(f"a mesh of {n_elements} elements ({n_dof} dofs)",
                            assembly + eigen, hint="use fewer elements")


def _poisson(value: float) -> float:
    return validation.interval("poisson_ratio", value, -1.0, 0.5, closed=(False, False))


def _damping_inputs(ratios: tuple[float, float], modes: tuple[int, int]
                    ) -> tuple[tuple[float, float], tuple[int, int]]:
    """``damping_ratios`` (two ratios in [0, 1)) and ``damping_modes`` (two different
    1-based mode numbers), checked before any assembly."""
    validation.reals("damping_ratios", ratios, length=2)
    r1, r2 = (_damping_ratio(f"damping_ratios[{i}]", r) for i, r in enumerate(ratios))
    m1, m2 = validation.integers("damping_modes", modes, length=2, minimum=1)
    if m1 == m2:
        raise ValueError(f"damping_modes must be two different mode numbers, got {modes!r}")
    return (r1, r2), (m1, m2)


def _distinct_modes(model: Bridge, ratios: tuple[float, float], m1: int, m2: int,
                    frequencies: np.ndarray) -> tuple[int, int, np.ndarray]:
    """The two modes to fit: a chain of equal simple spans repeats each frequency, so with
    one ratio at both modes the upper one moves up to the next distinct frequency."""
    def same(a: float, b: float) -> bool:
        return abs(a - b) <= 1e-8 * max(a, b)
    lo, hi = sorted((m1, m2))
    if not same(frequencies[lo - 1], frequencies[hi - 1]):
        return m1, m2, frequencies
    if ratios[0] != ratios[1]:
        raise ValueError(f"damping_modes {m1} and {m2} have the same frequency "
                         f"({frequencies[m1 - 1]:.6g} Hz): two different damping_ratios "
                         f"cannot both hold there")
    n = min(model.n_dof, hi + 20)
    frequencies = model.frequencies(n)
    later = [k for k in range(hi + 1, n + 1) if not same(frequencies[k - 1],
                                                          frequencies[lo - 1])]
    if not later:
        raise ValueError("the model has no second distinct frequency to fit Rayleigh "
                         "damping to")
    return lo, later[0], frequencies


def rayleigh_at_modes(model: Bridge, ratios: tuple[float, float], modes: tuple[int, int]
                      ) -> Bridge:
    """Copy of ``model`` with Rayleigh damping fitted to two modal ratios [-] at two
    1-based mode numbers (no damping if both ratios are 0).

    Parameters
    ----------
    model : Bridge
    ratios : tuple of float
        ``damping_ratios``: the two ratios, each in [0, 1).
    modes : tuple of int
        ``damping_modes``: two different mode numbers, ``1 .. model.n_dof``. If both have
        the same frequency (a chain of equal spans) and the same ratio, the upper one
        moves up to the next distinct frequency.
    """
    validation.bridge("model", model)
    (r1, r2), (m1, m2) = _damping_inputs(ratios, modes)
    if max(m1, m2) > model.n_dof:
        raise ValueError(
            f"damping_modes={tuple(modes)!r}: mode {max(m1, m2)} does not exist; the model "
            f"has {model.n_dof} modes (one per free dof), so damping_modes must lie in "
            f"1..{model.n_dof}")
    if r1 == 0.0 and r2 == 0.0:
        return model
    frequencies = model.frequencies(max(m1, m2))
    m1, m2, frequencies = _distinct_modes(model, (r1, r2), m1, m2, frequencies)
    _check_rayleigh_signs((r1, r2), (float(frequencies[m1 - 1]), float(frequencies[m2 - 1])),
                          ("damping_ratios[0]", "damping_ratios[1]", f"f(mode {m1})",
                           f"f(mode {m2})"))
    omega = 2.0 * np.pi * frequencies
    alpha, beta = rayleigh_coefficients(omega[m1 - 1], omega[m2 - 1], r1, r2)
    return model.with_damping(RayleighDamping(*_clamped(alpha, beta)))


def _reduce(matrix: sp.csr_matrix, free: np.ndarray) -> sp.csr_matrix:
    return matrix[free][:, free].tocsr()


def _support_rows(k_full, m_full, support_nodes: np.ndarray, free: np.ndarray,
                  dofs_per_node: int, springs: np.ndarray) -> dict:
    """The ``w`` dofs of the support nodes and their rows of ``K`` and ``M`` over the free
    dofs, for the support reactions: a hard node's rows of the assembled matrices; an
    elastic bearing's (free ``w``) the row ``k e_w`` of its spring alone, no mass row."""
    dofs = np.asarray(support_nodes, dtype=np.int64) * dofs_per_node
    bearing = springs.ravel()[dofs] > 0
    hard = sp.diags((~bearing).astype(float))
    k_rows = hard @ k_full.tocsr()[dofs] + sp.csr_matrix(
        (-springs.ravel()[dofs][bearing], (np.flatnonzero(bearing), dofs[bearing])),
        shape=(dofs.size, k_full.shape[1]))
    m_rows = hard @ m_full.tocsr()[dofs]
    return {"support_dofs": dofs, "support_stiffness": k_rows.tocsr()[:, free].tocsr(),
            "support_mass": m_rows.tocsr()[:, free].tocsr()}


def _element_count(n_elements, spans, name: str) -> int:
    """The number of elements along x ``n_elements`` asks for (before any mesh is made)."""
    if isinstance(n_elements, str) or np.ndim(n_elements) > 1:
        raise ValueError(f"{name} must be a count, or one count per span, got {n_elements!r}")
    counts = [validation.count(name, n) for n in np.atleast_1d(np.asarray(n_elements,
                                                                            dtype=object))]
    if np.ndim(n_elements) == 0 and spans is not None and not isinstance(spans, str):
        return counts[0] * max(len(spans), 1) if hasattr(spans, "__len__") else counts[0]
    return sum(counts)


def _layout(length, spans, supports, joints, n_elements, name: str,
            n_y: int | None = None) -> Layout:
    """The checked span layout; ``n_elements`` per span with ``spans``, in all without.
    The mesh's memory is checked first (a beam, or a deck of ``n_y`` elements across)."""
    if length is None and spans is None:
        raise ValueError("give the bridge's length [m] or its spans=(L1, L2, ...) [m]")
    n_x = _element_count(n_elements, spans, name)
    if n_y is None:
        _check_mesh(n_x, 4, 2 * (n_x + 1))
    else:
        _check_mesh(n_x * n_y, 12, 3 * (n_x + 1) * (n_y + 1))
    try:
        return span_layout(length=length, spans=spans, n_elements=n_elements,
                           supports=supports, joints=joints)
    except ValueError as error:
        if "n_elements" in str(error) and name != "n_elements":
            raise ValueError(str(error).replace("n_elements", name)) from None
        raise


def _bearings(layout: Layout, n_y1: int, dofs_per_node: int, slope: int):
    """Constrained-dof mask and spring diagonal of the support lines: a hard support
    holds ``w`` (and on a deck the slope along its line, ``theta_x``); a bearing adds its
    vertical stiffness on ``w``; a rotational stiffness goes on the slope ``slope``."""
    n_nodes = len(layout.x_nodes) * n_y1
    constrained = np.zeros((n_nodes, dofs_per_node), dtype=bool)
    springs = np.zeros((n_nodes, dofs_per_node))
    nodes = []
    for support, line in zip(layout.supports, layout.support_lines, strict=True):
        on_line = line * n_y1 + np.arange(n_y1)
        nodes.append(on_line)
        if support.hard:
            constrained[on_line, 0] = True
            if dofs_per_node == 3:
                constrained[on_line, 1] = True
        else:
            springs[on_line, 0] += support.stiffness
        if support.rotational_stiffness is not None:
            springs[on_line, slope] += support.rotational_stiffness
    return constrained, springs, np.concatenate(nodes)


def _with_springs(k_full: sp.csr_matrix, springs: np.ndarray) -> sp.csr_matrix:
    return (k_full + sp.diags(springs.ravel())).tocsr() if springs.any() else k_full


def _require(**values) -> None:
    for name, value in values.items():
        if value is None:
            raise ValueError(f"{name} must be given (a required argument)")


# ---------------------------------------------------------------------- beam bridge
def beam(
    length: float | None = None,
    EI: float | None = None,  # noqa: N803  (the customary name of the flexural rigidity)
    mass_per_length: float | None = None,
    n_elements: int | None = None,
    damping_ratio: float = 0.0,
    *,
    spans=None,
    supports=None,
    joints=None,
) -> Bridge:
    """Euler–Bernoulli beam bridge: one simple span, or continuous over several spans.

    Hermite cubic elements with consistent mass; ``w = 0`` on each hard support, rotations
    free (unless a support has a rotational stiffness). Nodes ``1..n_x + 1`` along x.
    ``beam(length, EI, mass_per_length, n_elements)`` is one simply supported span.

    Parameters
    ----------
    length : float, optional
        Span ``L`` [m]; with ``spans`` their sum (may be omitted).
    EI : float
        Flexural rigidity [N m^2].
    mass_per_length : float
        ``rho A`` [kg/m].
    n_elements : int or sequence of int
        Elements per span with ``spans`` (one count, or one per span); in all without.
    damping_ratio : float
        Rayleigh damping ratio at modes 1 and 2 (``alpha = 2 xi w1 w2/(w1 + w2)``,
        ``beta = 2 xi/(w1 + w2)``); 0 gives no damping.
    spans : sequence of float, optional
        Span lengths ``(L1, L2, ...)`` [m]: a beam continuous over the interior supports
        (unless ``joints`` cut it there).
    supports : sequence of Support or float, optional
        The support lines, overriding the default hard supports at the span ends: a
        :class:`~bvi_nb.bridges.Support` (hard, or an elastic bearing of ``stiffness``
        [N/m]) or an ``x`` [m]. Without ``spans`` their positions break the mesh
        (overhangs allowed).
    joints : Joint or sequence of (Joint or None), optional
        Expansion joints over the interior supports: the beam is cut there (a chain of
        simple spans) and the joint's gap or step is added to the road of every crossing.

    Returns
    -------
    Bridge
        ``kind="beam"``, dofs ``(w, theta = dw/dx)`` per node.
    """
    _require(EI=EI, mass_per_length=mass_per_length, n_elements=n_elements)
    ei = _positive("EI", EI)
    m = _positive("mass_per_length", mass_per_length)
    xi = _damping_ratio("damping_ratio", damping_ratio)
    layout = _layout(length, spans, supports, joints, n_elements, "n_elements")
    n_nodes = len(layout.x_nodes)
    elements = [i for i, h in enumerate(layout.sizes) if h > 0]
    k_list, m_list, dofs, cache = [], [], [], {}
    for i in elements:
        h = float(layout.sizes[i])
        if h not in cache:
            cache[h] = (beam_element.stiffness(h, ei), beam_element.consistent_mass(h, m))
        dofs.append(np.arange(2 * i, 2 * i + 4))
        k_list.append(cache[h][0])
        m_list.append(cache[h][1])
    constrained, springs, line_nodes = _bearings(layout, 1, 2, 1)
    support_nodes = np.unique(line_nodes)
    k_full = _with_springs(assemble(2 * n_nodes, dofs, k_list), springs)
    m_full = assemble(2 * n_nodes, dofs, m_list)
    dof_map, free = free_dof_map(n_nodes, 2, constrained.ravel())
    if free.size == 0:
        raise ValueError("the supports hold every degree of freedom: use more elements")
    middles = np.array([layout.x_nodes[i] + 0.5 * layout.sizes[i] for i in elements])
    assembly = Assembly(2 * n_nodes, free, tuple(dofs), tuple(k_list),
                        np.zeros(len(elements), dtype=int), middles, np.zeros(len(elements)),
                        np.full(len(elements), -1), np.ones(len(elements)))
    model = Bridge(
        length=float(layout.x_nodes[-1]),
        width=0.0,
        mass=_reduce(m_full, free),
        stiffness=_reduce(k_full, free),
        damping_law=UNDAMPED,
        kind="beam",
        x_nodes=layout.x_nodes,
        y_nodes=np.zeros(1),
        dof_map=dof_map,
        supports=layout.supports,
        support_lines=layout.support_lines,
        joints=layout.joints,
        members=(Member("x", 0, ei, mass_per_length=m),),
        assembly=assembly,
        **_support_rows(k_full, m_full, support_nodes, free, 2, springs),
    )
    return rayleigh_at_modes(model, (xi, xi), (1, 2))


# ---------------------------------------------------------------------- decks
def _deck_elements(layout: Layout, y_nodes: np.ndarray, rigidity: np.ndarray,
                   mass_per_area: float, girders: tuple[Member, ...],
                   cross_beams: tuple[Member, ...]) -> tuple[list, list, list, list]:
    """Nodal dofs, stiffness, mass and ``(kind, x, y, line)`` of every element of a deck:
    the ACM plates, then the girders' and the cross-beams' grillage elements."""
    x_nodes = layout.x_nodes
    nx, ny = len(x_nodes) - 1, len(y_nodes) - 1
    ny1 = ny + 1
    cut = set(layout.cuts)
    dofs, k_list, m_list, where = [], [], [], []
    cache: dict[tuple[float, float], tuple[np.ndarray, np.ndarray]] = {}
    for i in range(nx):
        if i in cut:
            continue
        a = float(x_nodes[i + 1] - x_nodes[i])
        for j in range(ny):
            b = float(y_nodes[j + 1] - y_nodes[j])
            key = (round(a, 12), round(b, 12))
            if key not in cache:
                cache[key] = (
                    plate_element.acm_stiffness(a, b, rigidity),
                    plate_element.acm_mass(a, b, mass_per_area),
                )
            n0 = i * ny1 + j
            nodes = np.array([n0, n0 + ny1, n0 + ny1 + 1, n0 + 1])
            dofs.append((3 * nodes[:, None] + np.arange(3)).ravel())
            k_list.append(cache[key][0])
            m_list.append(cache[key][1])
            where.append((0, x_nodes[i] + 0.5 * a, y_nodes[j] + 0.5 * b, -1))
    for g in girders:
        for i in range(nx):
            if i in cut:
                continue
            h = float(x_nodes[i + 1] - x_nodes[i])
            nodes = np.array([i * ny1 + g.line, (i + 1) * ny1 + g.line])
            dofs.append((3 * nodes[:, None] + np.arange(3)).ravel())
            k_list.append(
                beam_element.grillage_stiffness(
                    h, g.bending_stiffness, g.torsional_stiffness, axis="x"
                )
            )
            m_list.append(
                beam_element.grillage_mass(h, g.mass_per_length, g.polar_mass_per_length, "x")
            )
            where.append((1, x_nodes[i] + 0.5 * h, y_nodes[g.line], g.line))
    for c in cross_beams:
        for j in range(ny):
            h = float(y_nodes[j + 1] - y_nodes[j])
            nodes = np.array([c.line * ny1 + j, c.line * ny1 + j + 1])
            dofs.append((3 * nodes[:, None] + np.arange(3)).ravel())
            k_list.append(
                beam_element.grillage_stiffness(
                    h, c.bending_stiffness, c.torsional_stiffness, axis="y"
                )
            )
            m_list.append(
                beam_element.grillage_mass(h, c.mass_per_length, c.polar_mass_per_length, "y")
            )
            where.append((2, x_nodes[c.line], y_nodes[j] + 0.5 * h, c.line))
    return dofs, k_list, m_list, where


def _deck(
    kind: str,
    layout: Layout,
    y_nodes: np.ndarray,
    rigidity: np.ndarray,
    mass_per_area: float,
    sides: bool,
    girders: tuple[Member, ...] = (),
    cross_beams: tuple[Member, ...] = (),
) -> Bridge:
    """Assemble a rectilinear ACM plate mesh with optional beam members (no element over a
    cut); ``sides``: also hold the side edges ``y = 0, width``."""
    x_nodes = layout.x_nodes
    nx, ny = len(x_nodes) - 1, len(y_nodes) - 1
    ny1 = ny + 1
    n_nodes = (nx + 1) * ny1
    n_total = 3 * n_nodes
    dofs, k_list, m_list, where = _deck_elements(layout, y_nodes, rigidity, mass_per_area,
                                                 girders, cross_beams)
    constrained, springs, line_nodes = _bearings(layout, ny1, 3, 2)
    k_full = _with_springs(assemble(n_total, dofs, k_list), springs)
    m_full = assemble(n_total, dofs, m_list)
    if sides:
        edges = np.r_[np.arange(nx + 1) * ny1, np.arange(nx + 1) * ny1 + ny]
        constrained[edges, 0] = True
        constrained[edges, 2] = True  # theta_y = -dw/dx, tangential along y = 0, W
    support_nodes = np.union1d(line_nodes, np.flatnonzero(constrained[:, 0]))
    dof_map, free = free_dof_map(n_nodes, 3, constrained.ravel())
    if free.size == 0:
        held = "supports='all'" if sides else "these supports"
        raise ValueError(f"a mesh of n_x={nx} by n_y={ny} elements with {held} has no free "
                         "degree of freedom: use more elements (n_x or n_y >= 2)")
    where = np.array(where, dtype=float)
    assembly = Assembly(n_total, free, tuple(dofs), tuple(k_list), where[:, 0].astype(int),
                        where[:, 1], where[:, 2], where[:, 3].astype(int),
                        np.ones(len(where)))
    model = Bridge(
        length=float(x_nodes[-1]),
        width=float(y_nodes[-1]),
        mass=_reduce(m_full, free),
        stiffness=_reduce(k_full, free),
        damping_law=UNDAMPED,
        kind=kind,
        x_nodes=np.asarray(x_nodes, dtype=float),
        y_nodes=np.asarray(y_nodes, dtype=float),
        dof_map=dof_map,
        girder_lines=tuple(g.line for g in girders),
        cross_beam_lines=tuple(c.line for c in cross_beams),
        supports=layout.supports,
        support_lines=layout.support_lines,
        joints=layout.joints,
        members=tuple(girders) + tuple(cross_beams),
        rigidity=np.array(rigidity, dtype=float),
        assembly=assembly,
        **_support_rows(k_full, m_full, support_nodes, free, 3, springs),
    )
    return model


def _deck_layout(length, spans, supports, joints, n_x, n_y: int) -> tuple[Layout, bool]:
    """The span layout of a deck and whether its side edges are held too (``"all"``)."""
    sides = False
    if isinstance(supports, str):
        validation.one_of("supports", supports, ("all", "ends"))
        sides, supports = supports == "all", None
    return _layout(length, spans, supports, joints, n_x, "n_x", n_y), sides


def plate(
    length: float | None = None,
    width: float | None = None,
    n_x: int | None = None,
    n_y: int | None = None,
    thickness: float | None = None,
    youngs_modulus: float | None = None,
    poisson_ratio: float | None = None,
    density: float | None = None,
    supports="all",
    damping_ratios: tuple[float, float] = (0.0, 0.0),
    damping_modes: tuple[int, int] = (1, 2),
    *,
    spans=None,
    joints=None,
) -> Bridge:
    """Plain isotropic Kirchhoff plate of ACM elements on a structured mesh.

    Parameters
    ----------
    length, width : float
        Plate sides ``a`` (along x) and ``b`` (along y) [m]; ``length`` may be omitted
        with ``spans`` (their sum).
    n_x, n_y : int
        Number of elements along x (per span with ``spans``: one count or one per span)
        and across the width.
    thickness : float
        ``t`` [m].
    youngs_modulus : float
        ``E`` [Pa].
    poisson_ratio : float
        ``nu`` in (-1, 0.5).
    density : float
        ``rho`` [kg/m^3].
    supports : {"all", "ends"} or sequence of Support or float
        ``"all"``: hard simple support on the span ends and on the side edges ``y = 0,
        width`` (Navier's problem for one span); ``"ends"``: only the support lines at the
        span ends (a one-way slab bridge); a sequence: these support lines (hard, or
        elastic bearings of ``stiffness`` [N/m] per node), side edges free.
    damping_ratios, damping_modes
        Rayleigh damping fitted to these ratios at these 1-based mode numbers.
    spans : sequence of float, optional
        Span lengths ``(L1, L2, ...)`` [m] of a plate continuous over its interior
        supports.
    joints : Joint or sequence of (Joint or None), optional
        Expansion joints over interior supports (the plate is cut there).

    Returns
    -------
    Bridge
        ``kind="plate"``.
    """
    _require(width=width, n_x=n_x, n_y=n_y, thickness=thickness,
             youngs_modulus=youngs_modulus, poisson_ratio=poisson_ratio, density=density)
    width = _positive("width", width)
    ny = _count("n_y", n_y)
    _positive("thickness", thickness)
    _positive("youngs_modulus", youngs_modulus)
    _damping_inputs(damping_ratios, damping_modes)
    rigidity = plate_element.isotropic_rigidity(youngs_modulus, _poisson(poisson_ratio), thickness)
    mu = _positive("density", density) * _positive("thickness", thickness)
    layout, sides = _deck_layout(length, spans, supports, joints, n_x, ny)
    model = _deck("plate", layout, uniform_lines(width, ny, "width"), rigidity, mu, sides)
    return rayleigh_at_modes(model, damping_ratios, damping_modes)


def _lines(name: str, lines, n_lines: int) -> tuple[int, ...]:
    """Validate 1-based mesh line numbers; return 0-based indices."""
    out = []
    for line in validation.integers(name, lines):
        if not (1 <= line <= n_lines):
            raise ValueError(
                f"{name}: mesh line {line!r} does not exist (lines are numbered 1..{n_lines})"
            )
        out.append(int(line) - 1)
    if len(set(out)) != len(out):
        raise ValueError(f"{name}: repeated mesh line in {tuple(lines)!r}")
    return tuple(sorted(out))


def _y_lines(width, n_y, y_nodes) -> np.ndarray:
    """The node lines across a deck: ``n_y`` equal elements over ``width`` [m], or the
    explicit ``y_nodes`` [m] (increasing from 0; ``width`` and ``n_y``, if given, must
    agree with them)."""
    if y_nodes is None:
        _require(width=width, n_y=n_y)
        return uniform_lines(_positive("width", width), _count("n_y", n_y), "width")
    lines = validation.reals("y_nodes", y_nodes, min_length=2, unit="m")
    if lines[0] != 0.0 or not np.all(np.diff(lines) > 0):
        raise ValueError(f"y_nodes must increase strictly from 0 (the deck edge y = 0) to the "
                         f"width [m], got {y_nodes!r}")
    if width is not None and not np.isclose(_positive("width", width), lines[-1],
                                            rtol=1e-12, atol=0.0):
        raise ValueError(f"width = {width} m differs from the last of y_nodes, "
                         f"{lines[-1]!r} m")
    if n_y is not None and _count("n_y", n_y) != lines.size - 1:
        raise ValueError(f"n_y = {n_y} differs from the {lines.size - 1} elements y_nodes "
                         f"give")
    return lines


def slab_girder(
    length: float | None = None,
    width: float | None = None,
    n_x: int | None = None,
    n_y: int | None = None,
    slab_thickness: float | None = None,
    youngs_modulus: float | None = None,
    poisson_ratio: float | None = None,
    density: float | None = None,
    girder_lines: tuple[int, ...] = (),
    girder_section: BeamSection | GirderProfile | None = None,
    cross_beam_lines: tuple[int, ...] = (),
    cross_beam_section: BeamSection | None = None,
    damping_ratios: tuple[float, float] = (0.02, 0.02),
    damping_modes: tuple[int, int] = (1, 2),
    rigidity: ArrayLike | None = None,
    *,
    spans=None,
    supports=None,
    joints=None,
    y_nodes: ArrayLike | None = None,
) -> Bridge:
    """Slab-girder deck: ACM plates plus girders along x and cross-beams along y.

    A structured ``n_x x n_y`` mesh of 12-dof ACM plate elements models the slab; Euler beam
    elements with St Venant torsion
    (:func:`bvi_nb.bridges.elements.beam.grillage_stiffness`) on the slab
    mid-plane model the girders (along mesh lines ``y = const``) and the cross-beams
    (along ``x = const``), all with consistent mass. By default the span ends are hard
    simple supports (``w = 0`` and ``theta_x = dw/dy = 0`` on the line); with ``spans``
    the deck is continuous over its interior supports unless ``joints`` cut it.

    Parameters
    ----------
    length, width : float
        Length ``L`` and deck width [m]; ``length`` may be omitted with ``spans`` (their
        sum).
    n_x, n_y : int
        Plate elements along x (per span with ``spans``: one count, or one per span) and
        across the width (equal ones; or unequal ones from ``y_nodes``).
    slab_thickness : float
        ``t`` [m].
    youngs_modulus : float
        ``E`` [Pa] (slab, girders and cross-beams).
    poisson_ratio : float
        ``nu`` in (-1, 0.5); the shear modulus is ``G = E / (2 (1 + nu))``.
    density : float
        ``rho`` [kg/m^3].
    girder_lines : tuple of int
        **1-based** mesh line numbers across the width (``j + 1``, ``1..n_y + 1``) that
        carry a girder; the paper's bridge uses lines 2–6 of 7.
    girder_section : BeamSection or GirderProfile
        A :class:`BeamSection` is used as given. A :class:`GirderProfile` is made
        composite with a tributary slab of width equal to the girder spacing (the
        smallest distance between girder lines, the deck width for a single girder): the
        beam's bending inertia is the composite section's about its neutral axis minus
        the slab strip's own ``b t^3/12`` (already in the plates); its mass is only the
        girder's ``rho A`` (see :meth:`GirderProfile.beam_section`).
    cross_beam_lines : tuple of int
        **1-based** mesh line numbers along x (``i + 1``, ``1..n_x + 1``) carrying a
        cross-beam over the whole width (midspan of a 10-element span is line 6).
    cross_beam_section : BeamSection
        Section of the cross-beams (used as given, no composite action).
    damping_ratios : tuple of float
        Modal damping ratios at the two ``damping_modes`` (1-based) for Rayleigh damping.
    rigidity : array_like, optional
        (3, 3) slab rigidity ``D`` [N m] overriding the isotropic one (orthotropic decks).
    spans : sequence of float, optional
        Span lengths ``(L1, L2, ...)`` [m].
    supports : sequence of Support or float, optional
        The support lines, overriding the hard ones at the span ends: hard, or elastic
        bearings with a vertical ``stiffness`` [N/m] (and a ``rotational_stiffness``
        [N m/rad]) per support node.
    joints : Joint or sequence of (Joint or None), optional
        Expansion joints over interior supports: the slab and the girders are cut there;
        the joint's gap or step is added to the road of every crossing.
    y_nodes : array_like, optional
        Explicit node lines across the width [m], strictly increasing from 0 to the width
        (unequal elements, e.g. lines on girders whose spacing the overhangs do not
        divide); then ``width`` and ``n_y`` may be omitted (if given, they must agree).

    Returns
    -------
    Bridge
        ``kind="slab_girder"``.
    """
    _require(n_x=n_x, slab_thickness=slab_thickness, youngs_modulus=youngs_modulus,
             poisson_ratio=poisson_ratio, density=density)
    y_nodes = _y_lines(width, n_y, y_nodes)
    width, ny = float(y_nodes[-1]), y_nodes.size - 1
    layout = _layout(length, spans, supports, joints, n_x, "n_x", ny)
    t = _positive("slab_thickness", slab_thickness)
    e = _positive("youngs_modulus", youngs_modulus)
    nu = _poisson(poisson_ratio)
    rho = _positive("density", density)
    _damping_inputs(damping_ratios, damping_modes)
    if rigidity is None:
        rigidity = plate_element.isotropic_rigidity(e, nu, t)
    else:
        validation.spd_matrix("rigidity", rigidity, (3, 3), "N m")
    rigidity = np.asarray(rigidity, dtype=float)
    shear = e / (2.0 * (1.0 + nu))

    if girder_section is not None and not isinstance(girder_section, BeamSection | GirderProfile):
        raise ValueError("girder_section must be a BeamSection or a GirderProfile, got "
                         f"{girder_section!r} ({type(girder_section).__name__})")
    if cross_beam_section is not None and not isinstance(cross_beam_section, BeamSection):
        raise ValueError("cross_beam_section must be a BeamSection, got "
                         f"{cross_beam_section!r} ({type(cross_beam_section).__name__})")
    girder_idx = _lines("girder_lines", girder_lines, ny + 1)
    girders: tuple[Member, ...] = ()
    if girder_idx:
        if girder_section is None:
            raise ValueError("girder_section is required when girder_lines are given")
        neutral_axis = depth = None
        if isinstance(girder_section, GirderProfile):
            y_g = y_nodes[list(girder_idx)]
            spacing = float(np.min(np.diff(y_g))) if len(y_g) > 1 else width
            section = girder_section.beam_section(t, spacing)
            neutral_axis = girder_section.neutral_axis(t, spacing)
            depth = girder_section.depth + t
        else:
            section = girder_section
        girders = tuple(
            Member("x", j, e * section.inertia, shear * section.torsion_constant,
                   rho * section.area, rho * section.polar_inertia, e, neutral_axis, depth)
            for j in girder_idx
        )
    cross_idx = _lines("cross_beam_lines", cross_beam_lines, len(layout.x_nodes))
    cross: tuple[Member, ...] = ()
    if cross_idx:
        if not isinstance(cross_beam_section, BeamSection):
            raise ValueError("cross_beam_section (a BeamSection) is required with cross_beam_lines"
                             f", got {cross_beam_section!r}")
        s = cross_beam_section
        cross = tuple(
            Member("y", i, e * s.inertia, shear * s.torsion_constant, rho * s.area,
                   rho * s.polar_inertia, e)
            for i in cross_idx
        )
    model = _deck("slab_girder", layout, y_nodes, rigidity, rho * t, False, girders, cross)
    return rayleigh_at_modes(model, damping_ratios, damping_modes)

