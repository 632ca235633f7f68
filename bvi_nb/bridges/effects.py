"""Load effects of a bridge model as rows over its free dofs.

Every function returns the weights of a linear functional of the free-dof vector ``U``
(``value = weights @ U[dofs]``), so the time march records it like a displacement and the
static solver gives its influence line.

Sign conventions (displacements upward positive, ``x`` along the traffic):

* bending moment ``M = EI w''`` [N m] of a member: **sagging positive** (tension in the
  bottom fibre), from the member element's own interpolation (the Hermite cubic of its end
  dofs: ``M`` linear and the shear constant within an element; exact at the nodes for
  nodal loads, since the Euler element's nodal displacements are then exact). On an
  interior node of a plate deck's girder or cross-beam, the mean of the two elements' end
  values: the slab passes a couple and a force to the member at each node, so they differ
  there (by a few per cent on the paper's deck) and the mean is the member's value as the
  mesh is refined (:func:`moment_rows`). A wheel
  *inside* the element of a beam bridge's section adds that element's fixed-fixed
  solution under the wheel (:func:`in_element_lines`), so the static moment and shear are
  exact for any wheel position;
* shear ``V = dM/ds = EI w'''`` [N], the beam convention: positive on the left part of a
  simply supported span under a downward load (``V = +R_left``);
* plate moments per unit width [N m/m] from the ACM element's curvatures, ``(m_x, m_y) =
  D[:2] (w_xx, w_yy, 2 w_xy)`` (sagging positive) and the twisting moment ``m_xy = -D[2]
  (w_xx, w_yy, 2 w_xy)`` (``= -D (1 - nu) w_xy`` for an isotropic plate: Timoshenko &
  Woinowsky-Krieger's ``M_xy`` with their ``w`` downward);
* strain at a fibre of a girder ``eps = w'' (y_NA - y)`` [-], tension positive, with
  ``y`` the fibre's height above the soffit and ``y_NA`` the composite neutral axis's;
  stress ``sigma = E eps`` [Pa];
* support reaction [N], upward positive: ``K_cf U + C_cf U' + M_cf U''`` plus the loads
  applied straight to the support node (:func:`reaction_terms`).
"""

from __future__ import annotations

import numpy as np

from .damping import RayleighDamping
from .elements import beam as beam_element
from .elements import plate as plate_element
from .mesh import locate
from .model import Bridge, Member

__all__ = ["FIBRES", "bending_rows", "in_element_lines", "in_element_value", "member",
           "member_rigidity", "moment_rows", "plate_moment_rows", "reaction_terms",
           "strain_rows", "support_nodes", "support_shape_rows"]

#: Named fibres of a girder section: the soffit and the top of the slab.
FIBRES = ("bottom", "top")


def member(bridge: Bridge, *, axis: str, line: int | None = None) -> Member:
    """The member of ``bridge`` along ``axis`` on 1-based mesh ``line`` (the only member
    along ``axis`` of a beam bridge when ``line`` is None)."""
    candidates = [m for m in bridge.members if m.axis == axis]
    if line is None:
        if len(candidates) != 1:
            raise ValueError(f"give the member's mesh line: this {bridge.kind} has "
                             f"{len(candidates)} members along {axis}")
        return candidates[0]
    found = [m for m in candidates if m.line == line - 1]
    if not found:
        lines = sorted(m.line + 1 for m in candidates)
        what = "girder" if axis == "x" else "cross-beam"
        raise ValueError(f"there is no {what} on mesh line {line} (the {what}s are on lines "
                         f"{lines or 'none'})")
    return found[0]


def _member_dofs(bridge: Bridge, m: Member, element: int) -> tuple[np.ndarray, np.ndarray]:
    """Free-dof indices and signs of ``(w1, slope1, w2, slope2)`` of element ``element`` of
    member ``m`` (slope ``dw/ds`` along the member; -1 in a dof index: constrained)."""
    ny1 = len(bridge.y_nodes)
    if m.axis == "x":
        nodes = (element * ny1 + m.line, (element + 1) * ny1 + m.line)
    else:
        nodes = (m.line * ny1 + element, m.line * ny1 + element + 1)
    if bridge.kind == "beam":
        slope, sign = 1, 1.0
    else:
        slope, sign = (2, -1.0) if m.axis == "x" else (1, 1.0)  # dw/dx = -theta_y
    dofs = np.array([bridge.dof_map[nodes[0], 0], bridge.dof_map[nodes[0], slope],
                     bridge.dof_map[nodes[1], 0], bridge.dof_map[nodes[1], slope]])
    return dofs, np.array([1.0, sign, 1.0, sign])


def _element_rows(bridge: Bridge, m: Member, element: int, offset: float, size: float,
                  order: int) -> tuple[np.ndarray, np.ndarray]:
    """``(dofs, weights)`` of ``d^order w / ds^order`` in one element of member ``m``
    (constrained dofs included, as -1)."""
    if order == 2:
        n = beam_element.shape_functions(np.array([offset]), np.array([size]))[2][0]
    elif order == 3:
        n = beam_element.shape_third_derivative(np.array([size]))[0]
    else:  # pragma: no cover - internal
        raise ValueError(f"order must be 2 or 3, got {order}")
    dofs, signs = _member_dofs(bridge, m, element)
    return dofs, n * signs


def _sides(bridge: Bridge, lines: np.ndarray, position: float, axis: str) -> list:
    """The elements ``(element, offset, size)`` that give a member's value at ``position``:
    the one that holds it, or on an interior node of a plate deck's member both elements
    that meet there (the slab passes a couple and a force to the girder at its nodes, so
    the two elements' end values differ; on a beam bridge they agree)."""
    element, offset, size = locate(lines, np.array([position]), axis)
    e, off, h = int(element[0]), float(offset[0]), float(size[0])
    if bridge.kind == "beam" or h <= 0.0:
        return [(e, off, h)]
    tol = 1e-9 * h
    if off <= tol and e > 0 and lines[e] - lines[e - 1] > 0.0:
        before = float(lines[e] - lines[e - 1])
        return [(e - 1, before, before), (e, 0.0, h)]
    if off >= h - tol and e + 2 < len(lines) and lines[e + 2] - lines[e + 1] > 0.0:
        return [(e, h, h), (e + 1, 0.0, float(lines[e + 2] - lines[e + 1]))]
    return [(e, off, h)]


def _merged(parts: list) -> tuple[np.ndarray, np.ndarray]:
    """The free dofs and summed weights of several ``(dofs, weights)`` rows."""
    dofs = np.concatenate([d for d, _ in parts])
    weights = np.concatenate([w for _, w in parts])
    free = dofs >= 0
    if len(parts) == 1:
        return dofs[free].astype(np.int64), weights[free]
    unique, where = np.unique(dofs[free], return_inverse=True)
    summed = np.zeros(unique.size)
    np.add.at(summed, where, weights[free])
    return unique.astype(np.int64), summed


def bending_rows(bridge: Bridge, m: Member, position: float, order: int
                 ) -> tuple[np.ndarray, np.ndarray]:
    """``(dofs, weights)`` of ``d^order w / ds^order`` of member ``m`` at ``position`` [m]
    along it (``x`` for a member along x, ``y`` along y); ``order`` 2 (curvature [1/m]) or
    3 [1/m^2]. A position on a node of a beam bridge belongs to the element on its positive
    side; on an interior node of a plate deck's member it is the mean of the two elements'
    end values (they differ by the couple or force the slab passes to the member there)."""
    lines = bridge.x_nodes if m.axis == "x" else bridge.y_nodes
    sides = _sides(bridge, lines, position, "x" if m.axis == "x" else "y")
    return _merged([(d, w / len(sides)) for d, w in
                    (_element_rows(bridge, m, e, off, h, order) for e, off, h in sides)])


def moment_rows(bridge: Bridge, m: Member, position: float, order: int
                ) -> tuple[np.ndarray, np.ndarray]:
    """``(dofs, weights)`` of the bending moment ``EI d2w/ds2`` [N m] (``order`` 2) or the
    shear ``EI d3w/ds3`` [N] (``order`` 3) of member ``m`` at ``position`` [m], read as
    :func:`bending_rows` reads it, each element with its own (damaged) rigidity."""
    lines = bridge.x_nodes if m.axis == "x" else bridge.y_nodes
    sides = _sides(bridge, lines, position, "x" if m.axis == "x" else "y")
    parts = []
    for e, off, h in sides:
        dofs, weights = _element_rows(bridge, m, e, off, h, order)
        where = position if len(sides) == 1 else float(lines[e]) + 0.5 * h
        parts.append((dofs, member_rigidity(bridge, m, where) * weights / len(sides)))
    return _merged(parts)


def member_rigidity(bridge: Bridge, m: Member, position: float) -> float:
    """``EI`` [N m^2] of member ``m`` at ``position`` [m] along it: its own times the
    damage factor there (:meth:`Bridge.with_damage`)."""
    if bridge.kind == "beam":
        factor = bridge.stiffness_factor(0, position)
    elif m.axis == "x":
        factor = bridge.stiffness_factor(1, position, float(bridge.y_nodes[m.line]), m.line)
    else:
        factor = bridge.stiffness_factor(2, float(bridge.x_nodes[m.line]), position, m.line)
    return m.bending_stiffness * factor


def strain_rows(bridge: Bridge, m: Member, x: float, fibre) -> tuple[np.ndarray, np.ndarray]:
    """``(dofs, weights)`` of the strain ``w'' (y_NA - y)`` [-] at fibre ``fibre`` of girder
    ``m`` at ``x`` [m]: ``"bottom"`` (the soffit), ``"top"`` (the top of the slab) or a
    height above the soffit [m]."""
    if m.neutral_axis is None or m.depth is None:
        raise ValueError("a strain needs the girder's section geometry: build the deck "
                         "with a GirderProfile (BeamSection members have none)")
    if isinstance(fibre, str):
        if fibre not in FIBRES:
            raise ValueError(f"fibre must be one of {FIBRES} or a height above the soffit "
                             f"[m], got {fibre!r}")
        y = 0.0 if fibre == "bottom" else m.depth
    else:
        y = float(fibre)
        if not 0.0 <= y <= m.depth:
            raise ValueError(f"fibre height {y!r} m is outside the section (0 <= y <= "
                             f"{m.depth:g} m above the soffit)")
    dofs, weights = bending_rows(bridge, m, x, 2)
    return dofs, weights * (m.neutral_axis - y)


_PLATE_COMPONENTS = {"m_x": (0, 1.0), "m_y": (1, 1.0), "m_xy": (2, -1.0)}


def plate_moment_rows(bridge: Bridge, x: float, y: float, component: str
                      ) -> tuple[np.ndarray, np.ndarray]:
    """``(dofs, weights)`` of the plate moment ``component`` (``"m_x"``, ``"m_y"``,
    ``"m_xy"``) [N m/m] at ``(x, y)`` [m], from the ACM element's curvatures."""
    if bridge.rigidity is None:
        raise ValueError(f"plate moments need a plate deck, got a {bridge.kind} bridge")
    ex, sx, hx = locate(bridge.x_nodes, np.array([x]), "x")
    ey, sy, hy = locate(bridge.y_nodes, np.array([y]), "y")
    ny1 = len(bridge.y_nodes)
    n0 = int(ex[0]) * ny1 + int(ey[0])
    nodes = np.array([n0, n0 + ny1, n0 + ny1 + 1, n0 + 1])
    kappa = plate_element.acm_curvatures(sx, sy, hx, hy)[0]  # (3, 12)
    row, sign = _PLATE_COMPONENTS[component]
    weights = sign * bridge.stiffness_factor(0, x, y) * (bridge.rigidity[row] @ kappa)
    dofs = bridge.dof_map[nodes].ravel()
    free = dofs >= 0
    return dofs[free].astype(np.int64), weights[free]


# --------------------------------------------------------------------------- reactions


def support_nodes(bridge: Bridge, *, support: int | None = None, node: int | None = None
                  ) -> np.ndarray:
    """Indices into :attr:`Bridge.support_dofs` of support line ``support`` (0-based, as
    :attr:`Bridge.supports`) or of the support node ``node`` (1-based, paper numbering)."""
    if bridge.support_dofs is None:
        raise ValueError("this bridge model records no support reactions")
    nodes = bridge.support_dofs // bridge.dofs_per_node
    if node is not None:
        hit = np.flatnonzero(nodes == node - 1)
        if hit.size == 0:
            raise ValueError(f"node {node} is not a support node (w is free there)")
        return hit
    if not 0 <= support < len(bridge.supports):
        raise ValueError(f"support must be an index of Bridge.supports, 0..."
                         f"{len(bridge.supports) - 1}, got {support!r}")
    line = bridge.support_lines[support]
    hit = np.flatnonzero(nodes // len(bridge.y_nodes) == line)
    if hit.size == 0:
        raise ValueError(f"support line {support} at x = {bridge.supports[support].x:g} m "
                         f"holds no node")
    return hit


def _damping_rows(bridge: Bridge):
    """``C_cf`` of the support rows: ``alpha M_cf + beta K_cf`` for Rayleigh damping; for
    any other law the modal form ``M_cf Phi diag(2 xi w) Phi^T M_ff`` (a function of the
    retained modes, returned as ``("modal", M_cf)``)."""
    law = bridge.damping_law
    k_cf, m_cf = bridge.support_stiffness, bridge.support_mass
    if isinstance(law, RayleighDamping):
        return "physical", (law.alpha * m_cf + law.beta * k_cf).tocsr()
    return "modal", m_cf


def reaction_terms(bridge: Bridge, *, support: int | None = None,
                   node: int | None = None) -> dict:
    """The terms of a support reaction [N] (upward positive) of support line ``support``
    or support node ``node``.

    Returns
    -------
    dict
        ``stiffness`` and ``mass``: ``(dofs, weights)`` of ``K_cf`` and ``M_cf`` summed over
        the support's nodes (acting on ``U`` and ``U''``); ``damping``: ``("physical",
        (dofs, weights))`` of ``C_cf`` on ``U'``, or ``("modal", (dofs, weights))`` of
        ``M_cf`` for a non-Rayleigh law (then the term is ``M_cf Phi diag(2 xi w) q'``);
        ``support_weights`` (n_support,): which support nodes' direct loads are summed.
    """
    rows = support_nodes(bridge, support=support, node=node)
    weights = np.zeros(bridge.support_dofs.size)
    weights[rows] = 1.0

    def summed(matrix):
        row = np.asarray(matrix[rows].sum(axis=0)).ravel()
        dofs = np.flatnonzero(row)
        return dofs.astype(np.int64), row[dofs]

    kind, damping = _damping_rows(bridge)
    return {"stiffness": summed(bridge.support_stiffness), "mass": summed(bridge.support_mass),
            "damping": (kind, summed(damping)), "support_weights": weights}


def in_element_lines(bridge: Bridge, outputs, x: np.ndarray) -> np.ndarray:
    """The moment [N m per N] and shear [N per N] that a unit downward force at ``x`` [m]
    (n,) makes at each beam-bridge section of ``outputs`` beyond its element's nodal
    interpolation, shape (n, n_outputs): zero unless the force is strictly inside the
    element of the section (:func:`in_element_value`). Other quantities, decks and
    cross-beams: zero."""
    x = np.atleast_1d(np.asarray(x, dtype=float))
    out = np.zeros((x.size, len(outputs)))
    if bridge.kind != "beam":
        return out
    for i, output in enumerate(outputs):
        if output.quantity in ("moment", "shear") and output.x is not None:
            out[:, i] = in_element_value(bridge, float(output.x), x, output.quantity)
    return out


def in_element_value(bridge: Bridge, section: float, x: np.ndarray, quantity: str
                     ) -> np.ndarray:
    """The moment [N m per N] (``quantity="moment"``) or shear [N per N] (``"shear"``)
    that a unit downward force at ``x`` [m] (n,) makes at the section ``section`` [m] of a
    beam bridge beyond its element's nodal interpolation: zero unless the force is strictly
    inside the section's element.

    With the force at ``a`` from the element's left node, ``b = h - a`` and the section at
    ``s``: the fixed-fixed element's ``M(s) = -a b^2/h^2 + R s - <s - a>`` with
    ``R = b^2 (3a + b)/h^3``, and ``V(s) = R - [s > a]`` (the element's nodal
    displacements are exact for the consistent loads, so the internal forces are the
    Hermite ones plus this local solution; e.g. Przemieniecki 1968, ch. 5, fixed-end
    forces).
    """
    x = np.atleast_1d(np.asarray(x, dtype=float))
    out = np.zeros(x.size)
    element, offset, size = locate(bridge.x_nodes, np.array([section]), "x")
    h, s = float(size[0]), float(offset[0])
    a = x - float(bridge.x_nodes[int(element[0])])
    inside = (a > 0.0) & (a < h)
    a, b = a[inside], h - a[inside]
    reaction = b**2 * (3.0 * a + b) / h**3
    if quantity == "moment":
        out[inside] = -a * b**2 / h**2 + reaction * s - np.maximum(s - a, 0.0)
    elif quantity == "shear":
        out[inside] = reaction - (s > a)
    else:
        raise ValueError(f"quantity must be 'moment' or 'shear', got {quantity!r}")
    return out


def support_shape_rows(bridge: Bridge, x: np.ndarray, y: np.ndarray | None) -> np.ndarray:
    """The share of a unit load at points ``(x, y)`` [m] carried straight by each support
    node (its constrained ``w`` shape function there; none for an elastic bearing, whose
    ``w`` is free), shape (n_points, n_support)."""
    x = np.atleast_1d(np.asarray(x, dtype=float)).ravel()
    ex, sx, hx = locate(bridge.x_nodes, x, "x")
    ny1 = len(bridge.y_nodes)
    if bridge.kind == "beam":
        nodes = np.stack([ex, ex + 1], axis=1)
        n = beam_element.shape_functions(sx, hx)[0][:, [0, 2]]
    else:
        y = np.atleast_1d(np.asarray(y, dtype=float)).ravel()
        ey, sy, hy = locate(bridge.y_nodes, y, "y")
        n0 = ex * ny1 + ey
        nodes = np.stack([n0, n0 + ny1, n0 + ny1 + 1, n0 + 1], axis=1)
        n = plate_element.acm_shape_functions(sx, sy, hx, hy)[0][:, 0::3]
    support_node = bridge.support_dofs // bridge.dofs_per_node
    lookup = np.full(bridge.n_nodes, -1)
    held = bridge.dof_map[support_node, 0] < 0  # an elastic bearing's w is free: no share
    lookup[support_node[held]] = np.flatnonzero(held)
    out = np.zeros((x.size, support_node.size))
    points = np.arange(x.size)
    for corner in range(nodes.shape[1]):
        index = lookup[nodes[:, corner]]
        hit = index >= 0
        np.add.at(out, (points[hit], index[hit]), n[hit, corner])
    return out
