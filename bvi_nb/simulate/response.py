"""From the march's recorded rows to each output's response: terms summed per output, the
loads applied straight to the supports, and the static correction.

Static correction (the mode-acceleration method, Williams 1945; Cornwell, Craig & Johnson
1983): with ``n`` modes retained, an output ``R = r U`` is

    R(t) = sum_j r_j q_j(t) - sum_c F_c(t) [IL_c(x_c(t)) - sum_j r_j N_cj(x_c(t)) / w_j^2]

with ``F_c`` the force of contact ``c`` on the deck (compression positive: a tyre's force,
a moving mass's ``m (g + a)``, a moving force's weight), ``IL_c`` the output's static
influence line along the contact's path (a unit upward force, full stiffness) and ``N_cj``
the contact's modal row: the quasi-static response of the modes *not* retained is added to
the retained modes' dynamic response. With every mode retained the bracket is zero.
"""

from __future__ import annotations

import numpy as np

from .. import validation
from ..bridges.effects import support_shape_rows
from ..outputs import ResolvedOutputs
from ..outputs import resolve as _resolve
from .coupling import rows_in_modes
from .statics import influence_lines
from .system import History

__all__ = ["correction_lines", "direct_lines", "influence_line", "march_rows",
           "output_response", "static_of"]


def march_rows(bridge, rows: ResolvedOutputs, n_q: int) -> np.ndarray:
    """Every term's row in modal coordinates (n_terms, n_q) for the march to record."""
    out = rows_in_modes(bridge.modes(n_q), rows.term_dofs, rows.term_values)
    if np.any(rows.term_modal):
        out[rows.term_modal] *= bridge.modal_damping(n_q)[None, :]
    return out


def direct_lines(bridge, places, contacts, wheel_x: np.ndarray, rows: ResolvedOutputs
                 ) -> list | None:
    """Per contact (nt, n_outputs): what a unit load at the contact adds to each output
    beyond the free dofs: the share that goes straight into the output's support nodes
    (reactions), and a beam section's in-element moment and shear
    (:attr:`bvi_nb.outputs.OutputRows.in_element`); ``None`` when there is neither."""
    in_element = _has_in_element(rows)
    if rows.support_weights is None and not in_element:
        return None
    length = float(bridge.length)
    out = []
    for ci, c in enumerate(contacts):
        x = wheel_x[:, ci]
        on = (x >= 0.0) & (x <= length)
        line = np.zeros((x.size, len(rows)))
        if np.any(on) and rows.support_weights is not None:
            y = np.full(on.sum(), places[c.vehicle].lane_y + c.lateral)
            line[on] = support_shape_rows(bridge, x[on], y) @ rows.support_weights.T
        if in_element:
            line += _in_element(rows, x)
        out.append(line)
    return out


def _has_in_element(rows: ResolvedOutputs) -> bool:
    return any(f is not None for f in rows.in_element)


def _in_element(rows: ResolvedOutputs, x: np.ndarray) -> np.ndarray:
    """(n, n_outputs): what a unit force at ``x`` [m] adds to each output beyond its terms."""
    out = np.zeros((np.size(x), len(rows)))
    for i, local in enumerate(rows.in_element):
        if local is not None:
            out[:, i] = local(x)
    return out


def influence_line(bridge, output, x, *, lane_y: float | None = None) -> np.ndarray:
    """The static value of ``output`` under a unit downward force [1 N] at positions ``x``
    [m] along the lane ``y = lane_y`` [m] (default the deck's centre line): its influence
    line, in the output's unit per N (full FE stiffness).

    Parameters
    ----------
    bridge : Bridge
    output : bvi_nb.outputs.Output
        A quantity with a static counterpart (displacement, moment, shear, reaction, ...).
    x : array_like
        Load positions on the deck [m].
    lane_y : float, optional
        Transverse position of the load [m] (ignored on a beam).
    """
    validation.bridge("bridge", bridge)
    rows = _resolve(bridge, [output] if not isinstance(output, list) else output)
    x = np.atleast_1d(np.asarray(x, dtype=float)).ravel()
    y = np.full(x.size, 0.5 * bridge.width if lane_y is None else float(lane_y))
    shape = (np.ones(x.size, dtype=bool), *bridge.shape_rows(x, y))
    (on, line), = influence_lines(bridge, [shape], rows.static_dofs, rows.static_values)
    value = -line
    if rows.support_weights is not None:
        value = value + support_shape_rows(bridge, x, y) @ rows.support_weights.T
    value = value + _in_element(rows, x)
    value[:, ~rows.static] = np.nan
    return value[:, 0] if not isinstance(output, list) else value


def static_of(bridge, contacts, shapes, rows: ResolvedOutputs, nt: int, direct) -> np.ndarray:
    """Each output's quasi-static response under the contacts' static loads (nt, n_out):
    its displacement-level part from the full stiffness, plus the direct support loads;
    zero for an output without a static counterpart."""
    static = np.zeros((nt, len(rows)))
    for c, pair in zip(contacts, influence_lines(bridge, shapes, rows.static_dofs,
                                                 rows.static_values), strict=True):
        if pair is not None:
            static[pair[0]] -= c.load * pair[1]
    if direct is not None:
        for c, line in zip(contacts, direct, strict=True):
            static += c.load * line
    static[:, ~rows.static] = 0.0
    return static


def correction_lines(bridge, contacts, shapes, rows: ResolvedOutputs, system, n_q: int,
                     which: np.ndarray) -> list | None:
    """Per contact (nt, n_out): ``IL_c - sum_j r_j N_cj / w_j^2`` of the outputs ``which``
    (zero elsewhere); ``None`` when no output is corrected or every mode is retained."""
    if not np.any(which) or n_q >= bridge.n_dof:
        return None
    modal = rows_in_modes(bridge.modes(n_q), rows.static_dofs, rows.static_values)
    modal = modal / (2 * np.pi * bridge.frequencies(n_q))[None, :] ** 2
    nt = system.n_steps
    out = []
    for ci, pair in enumerate(influence_lines(bridge, shapes, rows.static_dofs,
                                              rows.static_values)):
        line = np.zeros((nt, len(rows)))
        if pair is not None:
            line[pair[0]] = pair[1]
        line -= system.rows[ci, 0] @ modal.T
        line[:, ~which] = 0.0
        out.append(line)
    return out


def output_response(history: History, rows: ResolvedOutputs, direct, correction
                    ) -> np.ndarray:
    """Each output's response (n_samples, nt, n_out): its terms' recorded values summed in
    order, plus ``sum_c F_c direct_c`` and ``- sum_c F_c correction_c`` (contact forces
    ``F_c`` = ``history.tyre_force``, compression positive). The march's own arrays are
    reused where an output is one displacement-level term (no copy)."""
    if rows.simple and not np.any(rows.term_derivative):
        out = history.displacement
    else:
        recorded = (history.displacement, history.velocity, history.acceleration)
        ns, nt = history.displacement.shape[:2]
        out = np.zeros((ns, nt, len(rows)))
        for term, (owner, order) in enumerate(zip(rows.term_owner, rows.term_derivative,
                                                  strict=True)):
            out[:, :, owner] += recorded[order][:, :, term]
    if direct is None and correction is None:
        return out
    force = np.ascontiguousarray(np.moveaxis(history.tyre_force, 2, 0))  # (n_con, ns, nt)
    for lines, sign in ((direct, 1.0), (correction, -1.0)):
        if lines is None:
            continue
        for o in np.flatnonzero(np.any([np.any(line != 0.0, axis=0) for line in lines],
                                       axis=0)):
            total = force[0] * lines[0][None, :, o]
            for c in range(1, len(lines)):  # summed over the contacts in order
                total += force[c] * lines[c][None, :, o]
            out[:, :, o] += sign * total
    return out
