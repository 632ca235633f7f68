"""The reference march of :mod:`bvi_nb.march` in numpy, all samples of a block together.

Every per-sample operation is elementwise or a row reduction (``einsum``, not BLAS), so a
sample's numbers do not depend on how many others share its batch. The compiled kernel
(:mod:`bvi_nb._kernel`) follows this code operation by operation.
"""

from __future__ import annotations

import numpy as np

from .march import FORCE, MASS, SPRING, CoupledSystem, History
from .march import dot_rows as _dot
from .march import matvec_rows as _matvec
from .vehicles import GRAVITY


def _allocate(ns: int, nt: int, system: CoupledSystem, kinematics: bool) -> dict:
    n_out, n_con, n_y = system.output_rows.shape[0], system.kind.size, system.n_y
    hist = {"displacement": np.zeros((ns, nt, n_out)),
            "velocity": np.zeros((ns, nt, n_out)) if kinematics else None,
            "acceleration": np.zeros((ns, nt, n_out)) if kinematics else None,
            "tyre_force": np.zeros((ns, nt, n_con)), "deck": np.zeros((ns, nt, n_con)),
            "contact_acceleration": np.zeros((ns, nt, n_con)),
            "off": np.zeros((ns, nt, n_con), dtype=bool),
            "vehicle": np.zeros((ns, nt, n_y)),
            "vehicle_acceleration": np.zeros((ns, nt, n_y))}
    return hist


def _record(hist, s, system, ops, road, z, zd, zdd, off, unilateral) -> None:
    """Store step ``s``: outputs, tyre forces, deck under each contact, vehicle DOFs."""
    n_q, v = system.n_q, system.speed
    q, qd, qdd = z[:, :n_q], zd[:, :n_q], zdd[:, :n_q]
    y, yd = z[:, n_q:], zd[:, n_q:]
    for o, row in enumerate(system.output_rows):
        hist["displacement"][:, s, o] = _dot(q, row)
        if hist["velocity"] is not None:
            hist["velocity"][:, s, o] = _dot(qd, row)
            hist["acceleration"][:, s, o] = _dot(qdd, row)
    for c, kind in enumerate(system.kind):
        n, nx, nxx = system.rows[c, :, s]
        on = ops["on"][c, s]
        deck = _dot(q, n) if on else np.zeros(z.shape[0])
        hist["deck"][:, s, c] = deck
        if kind == SPRING:
            g = system.coupling[c]
            rate = -_dot(yd, g)
            if on:
                rate = rate + (_dot(qd, n) + v * _dot(q, nx))
            force = (system.static_load[c]
                     + system.tyre_stiffness[c] * (deck - _dot(y, g) + road[:, s, c, 0])
                     + system.tyre_damping[c] * (rate + v * road[:, s, c, 1]))
        else:
            acc = v**2 * road[:, s, c, 2]
            if on:
                acc = (_dot(qdd, n) + 2 * v * _dot(qd, nx) + v**2 * _dot(q, nxx)) + acc
            hist["contact_acceleration"][:, s, c] = acc
            force = (np.full(z.shape[0], system.static_load[c]) if kind == FORCE
                     else system.mass[c] * (GRAVITY + acc))
        if unilateral:
            hist["off"][:, s, c] = off[:, c]
            force = np.where(off[:, c], 0.0, force)
        else:
            hist["off"][:, s, c] = force < 0
        hist["tyre_force"][:, s, c] = force
    hist["vehicle"][:, s] = y
    hist["vehicle_acceleration"][:, s] = zdd[:, n_q:]


def _right_hand_side(system, ops, s, road, za, zc) -> np.ndarray:
    """Newmark's ``b = M za + C zc + f`` at step ``s`` (``za``, ``zc`` as in the kernel)."""
    n_q, v = system.n_q, system.speed
    rhs = np.empty_like(za)
    rhs[:, :n_q] = za[:, :n_q] + system.bridge_damping * zc[:, :n_q]
    rhs[:, n_q:] = (_matvec(system.vehicle_mass, za[:, n_q:])
                    + _matvec(system.vehicle_damping, zc[:, n_q:]))
    for c, kind in enumerate(system.kind):
        n, nx = system.rows[c, 0, s], system.rows[c, 1, s]
        on = ops["on"][c, s]
        if kind == FORCE:
            if on:
                rhs[:, :n_q] -= system.static_load[c] * n
            continue
        if kind == MASS:
            if on:
                m = system.mass[c]
                sigma = (m * _dot(za[:, :n_q], n) + 2 * m * v * _dot(zc[:, :n_q], nx)
                         - m * GRAVITY - m * v**2 * road[:, s, c, 2])
                rhs[:, :n_q] += sigma[:, None] * n
            continue
        g = system.coupling[c]
        rate = -_dot(zc[:, n_q:], g)
        if on:
            rate = _dot(zc[:, :n_q], n) + rate
        k, damping = system.tyre_stiffness[c], system.tyre_damping[c]
        tau = damping * rate - (k * road[:, s, c, 0] + damping * v * road[:, s, c, 1])
        rhs[:, n_q:] -= tau[:, None] * g
        if on:
            rhs[:, :n_q] += (tau - system.static_load[c])[:, None] * n
    return rhs


def _solve(system, ops, s, rhs) -> np.ndarray:
    """``A^-1 rhs`` at step ``s`` by Woodbury around the block diagonal ``D``."""
    n_q = system.n_q
    inv_d = ops["inv_d"]
    out = np.empty_like(rhs)
    out[:, :n_q] = rhs[:, :n_q] * inv_d
    out[:, n_q:] = _matvec(ops["vehicle_inverse"], rhs[:, n_q:])
    ranked = ops["ranked"]
    if ranked.size == 0:
        return out
    rows, weights, stiff = system.rows[:, :, s], ops["weights"], ops["stiff"]
    t = []
    for a, c in enumerate(ranked):
        value = (weights[a, 0] * _dot(out[:, :n_q], rows[c, 0])
                 + weights[a, 1] * _dot(out[:, :n_q], rows[c, 1])
                 + weights[a, 2] * _dot(out[:, :n_q], rows[c, 2]))
        t.append(value - stiff[a] * _dot(out[:, n_q:], system.coupling[c]))
    correction = _corrections(ops["capacitance_inverse"][s], t)
    _apply(system, ops, s, out, correction)
    return out


def _corrections(cap_inv: np.ndarray, t: list) -> list:
    """``S^-1 t`` per sample, summed left to right."""
    out = []
    for a in range(cap_inv.shape[0]):
        value = cap_inv[a, 0] * t[0]
        for b in range(1, len(t)):
            value = value + cap_inv[a, b] * t[b]
        out.append(value)
    return out


def _apply(system, ops, s, out, coefficients, sign: float = -1.0) -> None:
    """``out += sign * sum_a coefficients[a] D^-1 u_a`` in place."""
    n_q = system.n_q
    bridge = np.zeros((out.shape[0], n_q))
    for a, c in enumerate(ops["ranked"]):
        bridge += coefficients[a][:, None] * system.rows[c, 0, s]
        if system.kind[c] == SPRING:
            out[:, n_q:] -= sign * coefficients[a][:, None] * ops["vehicle_coupling"][c]
    out[:, :n_q] += sign * (bridge * ops["inv_d"])


def _release(system, ops, s, road, z, zd, zdd, z_new, a) -> np.ndarray:
    """Lift-off at step ``s``: correct ``z_new`` in place; return the off flags."""
    n_q, v = system.n_q, system.speed
    ranked = ops["ranked"]
    springs = [i for i, c in enumerate(ranked) if system.kind[c] == SPRING]
    off = np.zeros((z.shape[0], system.kind.size), dtype=bool)
    if not springs:
        return off
    zd_new = a[1] * (z_new - z) - a[4] * zd - a[5] * zdd
    force = np.empty((z.shape[0], len(springs)))
    for j, i in enumerate(springs):
        c = ranked[i]
        n, nx = system.rows[c, 0, s], system.rows[c, 1, s]
        g = system.coupling[c]
        deck, rate = -_dot(z_new[:, n_q:], g), -_dot(zd_new[:, n_q:], g)
        if ops["on"][c, s]:
            deck = _dot(z_new[:, :n_q], n) + deck
            rate = (_dot(zd_new[:, :n_q], n) + v * _dot(z_new[:, :n_q], nx)) + rate
        force[:, j] = (system.static_load[c]
                       + system.tyre_stiffness[c] * (deck + road[:, s, c, 0])
                       + system.tyre_damping[c] * (rate + v * road[:, s, c, 1]))
    need = np.flatnonzero(np.any(force < 0, axis=1))
    if need.size == 0:
        return off
    cap_inv = ops["capacitance_inverse"][s]
    coupling = np.eye(len(springs)) - cap_inv[np.ix_(springs, springs)]
    lam, released = _active_set(force[need], coupling)
    # z_new += sum_w lam_w A^-1 e_w,  A^-1 e_w = sum_a D^-1 u_a S^-1[a, w]
    coefficients = [_combine_columns(cap_inv[a, springs], lam) for a in range(len(ranked))]
    part = z_new[need]
    _apply(system, ops, s, part, coefficients, sign=1.0)
    z_new[need] = part
    for j, i in enumerate(springs):
        off[need, ranked[i]] = released[:, j]
    return off


def _combine_columns(weights: np.ndarray, lam: np.ndarray) -> np.ndarray:
    value = weights[0] * lam[:, 0]
    for w in range(1, lam.shape[1]):
        value = value + weights[w] * lam[:, w]
    return value


def _active_set(force: np.ndarray, coupling: np.ndarray, max_iter: int = 50):
    """Corrective forces ``lambda`` (n, n_w) and off sets for tensile ``force`` (n, n_w).

    ``coupling`` ``G = I - S^-1`` (restricted to the tyres): the forces after a correction
    are ``force + G lambda``; the released set ``L`` takes ``(I - G_LL) lambda_L =
    force_L``. Each distinct set is solved once, so a sample's result does not depend on
    its batch.
    """
    n, n_w = force.shape
    off = force < 0
    bits = 1 << np.arange(n_w)
    lam = np.zeros_like(force)
    for _ in range(max_iter):
        lam = np.zeros_like(force)
        codes = off.astype(np.int64) @ bits
        for code in np.unique(codes):
            rows = np.flatnonzero(codes == code)
            idx = np.flatnonzero(code & bits)
            if idx.size == 0:
                continue
            inv = np.linalg.inv(np.eye(idx.size) - coupling[np.ix_(idx, idx)])
            f = force[rows][:, idx]
            for a, wa in enumerate(idx):
                acc = inv[a, 0] * f[:, 0]
                for b in range(1, idx.size):
                    acc = acc + inv[a, b] * f[:, b]
                lam[rows, wa] = acc
        new_force = force.copy()
        for w in range(n_w):
            new_force += lam[:, w, None] * coupling[None, :, w]
        new_off = np.where(off, lam < 0, new_force < 0)
        if np.array_equal(new_off, off):
            break
        off = new_off
    return lam, off


def march(system: CoupledSystem, ops: dict, road: np.ndarray, initial: tuple,
          unilateral: bool, kinematics: bool) -> History:
    """See :func:`bvi_nb.march.march`."""
    a = system.coefficients
    z, zd, zdd = (np.array(x, dtype=float) for x in initial)
    ns, nt = z.shape[0], system.n_steps
    hist = _allocate(ns, nt, system, kinematics)
    off = np.zeros((ns, system.kind.size), dtype=bool)
    _record(hist, 0, system, ops, road, z, zd, zdd, off, unilateral)
    for s in range(1, nt):
        za = a[0] * z + a[2] * zd + a[3] * zdd
        zc = a[1] * z + a[4] * zd + a[5] * zdd
        z_new = _solve(system, ops, s, _right_hand_side(system, ops, s, road, za, zc))
        if unilateral:
            off = _release(system, ops, s, road, z, zd, zdd, z_new, a)
        zdd_new = a[0] * (z_new - z) - a[2] * zd - a[3] * zdd
        zd = zd + a[6] * zdd + a[7] * zdd_new
        z, zdd = z_new, zdd_new
        _record(hist, s, system, ops, road, z, zd, zdd, off, unilateral)
    return History(**hist)
