"""The coupled Newmark march on plain arrays: one reference in numpy, one compiled kernel.

:mod:`bvi_nb.coupling` turns a crossing into a :class:`CoupledSystem` (the bridge in modal
coordinates, the vehicles' own matrices, and one row of contact data per wheel); this module
marches it, for a whole block of roughness samples at once, and returns the histories a
:class:`~bvi_nb.simulate.Crossing` is built from. It knows no vehicle classes, only three
kinds of contact.

Equations
---------
The state is ``z = [q; y]``: ``n_q`` mass-normalised bridge modal coordinates ``q`` and
``n_y`` vehicle DOFs ``y`` (every vehicle's, stacked; measured from static equilibrium on
rigid level ground). Contact ``c`` is at a point of the deck with modal rows ``N_c``,
``N_c,x``, ``N_c,xx`` (zero off the deck) and reads the road ``r_c``, ``r_c'``, ``r_c''``
(derivatives along the path). Its kind is

* ``FORCE`` -- a constant load ``-P_c N_c^T``;
* ``MASS`` -- a mass ``m_c`` that follows the surface; its contact force is
  ``F_c = m_c (g + a_c)`` with ``a_c = N_c q'' + 2 v N_c,x q' + v^2 N_c,xx q + v^2 r_c''``;
* ``SPRING`` -- a tyre (stiffness ``k_c``, damping ``c_c``) between the deck and the
  vehicle point ``G_c y``; with ``e_c = [N_c; -G_c]`` its force (compression positive) is
  ``F_c = P_c + k_c (e_c z + r_c) + c_c (e_c z' + v N_c,x q + v r_c')``.

The coupled equations (the paper's eq. 8 generalised) are::

    q'' + diag(2 xi w) q' + diag(w^2) q = -sum_c N_c^T F_c
    M_v y'' + C_v y' + K_v y             = +sum_SPRING G_c^T (F_c - P_c)

with ``M_v``, ``C_v``, ``K_v`` the vehicles' own matrices *without* their tyres (here
``vehicle_damping`` and ``vehicle_stiffness``). A single-DOF oscillator is a one-DOF
vehicle with ``M_v = m``, ``C_v = K_v = 0`` and one ``SPRING`` contact ``(k, c)``.

Newmark's scheme (``beta``, ``gamma``) at step ``n + 1`` solves ``A z_{n+1} = b`` with the
effective matrix ``A = a0 M + a1 C + K`` at the new time. ``A`` is the block diagonal
``D = diag(a0 + a1 2 xi w + w^2) (+) (a0 M_v + a1 C_v + K_v)`` plus one rank-one term
``u_c w_c^T`` per ``MASS`` or ``SPRING`` contact:

* ``MASS``: ``u = [N; 0]``, ``w = m [a0 N + 2 a1 v N_x + v^2 N_xx; 0]``;
* ``SPRING``: ``u = e``, ``w = (k + a1 c) e + c v [N_x; 0]``.

The Woodbury identity solves it with the capacitance matrix ``S = I + W^T D^-1 U`` (one
``r x r`` matrix per step, shared by every sample: :func:`step_operators`). A wheel that
lifts off (``unilateral=True``) is one whose tyre force would be tensile; its force is
cancelled by a corrective load ``lambda_w e_w``. Since ``A^-1 e_w = sum_a D^-1 u_a
S^-1[a, w]`` and the tyre-force gradient is ``w_w``, the forces after the correction are
``F = F_lin + (I - S^-1) lambda``, so the released set ``L`` takes
``lambda_L = (S^-1_LL)^-1 F_lin,L``, iterated until the set no longer changes.

Backends
--------
``"numpy"`` marches all samples together, step by step, with elementwise operations and
sums in index order, so a sample's numbers do not depend on its batch. ``"compiled"``
(numba, the ``bvi-nb[fast]`` extra) runs the same operations in the same order per sample,
in blocks of samples, blocks on several threads; a sample's numbers do not depend on its
batch either, and the two backends give the same numbers (``tests/test_march.py``: bitwise,
within the contract of 1e-12 of each output's peak). ``"auto"`` is ``"compiled"`` when
numba imports, else ``"numpy"``.
"""

from __future__ import annotations

import contextlib
import os
import threading
from dataclasses import dataclass

import numpy as np

__all__ = ["BACKENDS", "FORCE", "MASS", "SPRING", "CoupledSystem", "History", "dot_rows",
           "invert_small", "march", "matvec_rows", "numba_available", "resolve_backend", "serial",
           "step_operators", "warm_up"]

#: Contact kinds.
FORCE, MASS, SPRING = 0, 1, 2
BACKENDS = ("auto", "numpy", "compiled")


def dot_rows(x: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``x @ v`` row by row; unlike BLAS ``gemv`` its rounding does not depend on the batch."""
    return np.einsum("ij,j->i", x, v)


def matvec_rows(matrix: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``x @ matrix.T`` row by row for a small dense ``matrix`` (batch-independent)."""
    out = np.zeros((x.shape[0], matrix.shape[0]))
    for i in range(matrix.shape[0]):
        out[:, i] = dot_rows(x, matrix[i])
    return out


def invert_small(matrix: np.ndarray) -> np.ndarray:
    """Inverse of a small matrix by Gauss-Jordan elimination with partial pivoting.

    Plain loops, so the compiled kernel (which compiles this very function) and the numpy
    march invert the lift-off matrices with the same arithmetic.
    """
    n = matrix.shape[0]
    work = matrix.copy()
    inv = np.eye(n)
    for col in range(n):
        pivot = col
        for i in range(col + 1, n):
            if abs(work[i, col]) > abs(work[pivot, col]):
                pivot = i
        if pivot != col:
            for j in range(n):
                work[col, j], work[pivot, j] = work[pivot, j], work[col, j]
                inv[col, j], inv[pivot, j] = inv[pivot, j], inv[col, j]
        scale = 1.0 / work[col, col]
        for j in range(n):
            work[col, j] *= scale
            inv[col, j] *= scale
        for i in range(n):
            if i != col and work[i, col] != 0.0:
                f = work[i, col]
                for j in range(n):
                    work[i, j] -= f * work[col, j]
                    inv[i, j] -= f * inv[col, j]
    return inv


_LOCAL = threading.local()


@contextlib.contextmanager
def serial():
    """Within this context (per thread) the compiled march runs on the calling thread only.

    Monte Carlo workers (processes or threads of an executor) march in this context: one
    level of parallelism.
    """
    before = getattr(_LOCAL, "serial", False)
    _LOCAL.serial = True
    try:
        yield
    finally:
        _LOCAL.serial = before


def numba_available() -> bool:
    """Whether numba imports (the ``bvi-nb[fast]`` extra)."""
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


def resolve_backend(backend: str) -> str:
    """``"numpy"`` or ``"compiled"`` for a requested ``backend`` (see :data:`BACKENDS`).

    ``"auto"`` is the environment variable ``BVI_NB_BACKEND`` if it is set (``numpy`` or
    ``compiled``), else ``"compiled"`` when numba imports and ``"numpy"`` otherwise.
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if backend == "auto":
        preferred = os.environ.get("BVI_NB_BACKEND", "").strip()
        if preferred:
            if preferred not in BACKENDS[1:]:
                raise ValueError(f"BVI_NB_BACKEND must be 'numpy' or 'compiled', got "
                                 f"{preferred!r}")
            return resolve_backend(preferred)
        return "compiled" if numba_available() else "numpy"
    if backend == "compiled" and not numba_available():
        raise ValueError("backend='compiled' needs numba: pip install 'bvi-nb[fast]' "
                         "(or use backend='numpy' or 'auto')")
    return backend


@dataclass(frozen=True)
class CoupledSystem:
    """The sample-independent data of a crossing's coupled equations (see module docstring).

    Attributes
    ----------
    dt : float
        Time step [s].
    speed : float
        Vehicle speed ``v`` [m/s].
    bridge_damping, bridge_stiffness : ndarray (n_q,)
        Modal ``2 xi_n w_n`` [1/s] and ``w_n^2`` [1/s^2] (mass-normalised modes).
    vehicle_mass, vehicle_damping, vehicle_stiffness : ndarray (n_y, n_y)
        The vehicles' own ``M_v`` [kg], ``C_v`` [N s/m], ``K_v`` [N/m], tyres excluded.
    kind : ndarray (n_con,) of int
        ``FORCE``, ``MASS`` or ``SPRING`` per contact.
    static_load : ndarray (n_con,)
        ``P_c`` [N]: the weight of a force or a mass, a tyre's static load.
    mass : ndarray (n_con,)
        ``m_c`` [kg] of a ``MASS`` contact (0 otherwise).
    tyre_stiffness, tyre_damping : ndarray (n_con,)
        ``k_c`` [N/m], ``c_c`` [N s/m] of a ``SPRING`` contact (0 otherwise).
    coupling : ndarray (n_con, n_y)
        ``G_c``: the tyre's upper end in the vehicle DOFs [-] (zero row otherwise).
    rows : ndarray (n_con, 3, nt, n_q)
        ``N_c``, ``N_c,x`` [1/m], ``N_c,xx`` [1/m^2] at each step, in modal coordinates.
    output_rows : ndarray (n_out, n_q)
        Deck outputs ``w_o = output_rows[o] q`` [m].
    beta, gamma : float
        Newmark parameters.
    """

    dt: float
    speed: float
    bridge_damping: np.ndarray
    bridge_stiffness: np.ndarray
    vehicle_mass: np.ndarray
    vehicle_damping: np.ndarray
    vehicle_stiffness: np.ndarray
    kind: np.ndarray
    static_load: np.ndarray
    mass: np.ndarray
    tyre_stiffness: np.ndarray
    tyre_damping: np.ndarray
    coupling: np.ndarray
    rows: np.ndarray
    output_rows: np.ndarray
    beta: float = 0.25
    gamma: float = 0.5

    @property
    def n_q(self) -> int:
        return int(self.bridge_stiffness.size)

    @property
    def n_y(self) -> int:
        return int(self.vehicle_mass.shape[0])

    @property
    def n_steps(self) -> int:
        return int(self.rows.shape[2])

    @property
    def coefficients(self) -> np.ndarray:
        """Newmark's ``a0 .. a7`` for ``dt``, ``beta``, ``gamma``."""
        b, g, dt = self.beta, self.gamma, self.dt
        return np.array([1 / (b * dt**2), g / (b * dt), 1 / (b * dt), 1 / (2 * b) - 1,
                         g / b - 1, dt / 2 * (g / b - 2), dt * (1 - g), g * dt])

    @property
    def ranked(self) -> np.ndarray:
        """Indices of the contacts with a rank-one term (``MASS`` and ``SPRING``)."""
        return np.flatnonzero(self.kind != FORCE)


@dataclass(frozen=True)
class History:
    """What a march records at every step, per sample.

    Attributes
    ----------
    displacement : ndarray (n_samples, nt, n_out)
        Deck outputs [m]; ``velocity`` [m/s] and ``acceleration`` [m/s^2] likewise, or
        ``None`` without kinematics.
    tyre_force : ndarray (n_samples, nt, n_con)
        ``F_c`` [N], compression positive, zero for a wheel in the air.
    off : ndarray (n_samples, nt, n_con) of bool
        Wheel in the air (``unilateral``) or tyre force tensile (linear contact).
    deck : ndarray (n_samples, nt, n_con)
        Deck displacement under the contact ``N_c q`` [m].
    contact_acceleration : ndarray (n_samples, nt, n_con)
        ``a_c`` [m/s^2] of a ``FORCE`` or ``MASS`` contact (0 for a tyre).
    vehicle, vehicle_acceleration : ndarray (n_samples, nt, n_y)
        Vehicle DOFs ``y`` [m or rad] and ``y''``.
    """

    displacement: np.ndarray
    velocity: np.ndarray | None
    acceleration: np.ndarray | None
    tyre_force: np.ndarray
    off: np.ndarray
    deck: np.ndarray
    contact_acceleration: np.ndarray
    vehicle: np.ndarray
    vehicle_acceleration: np.ndarray


def _weights(system: CoupledSystem, a: np.ndarray):
    """Per ranked contact: ``(alpha, beta, gamma)`` of ``w_q = alpha N + beta N_x + gamma
    N_xx`` and the factor ``k + a1 c`` of its vehicle part ``-(k + a1 c) G``."""
    v = system.speed
    idx = system.ranked
    kind, m = system.kind[idx], system.mass[idx]
    k, c = system.tyre_stiffness[idx], system.tyre_damping[idx]
    spring = kind == SPRING
    stiff = np.where(spring, k + a[1] * c, 0.0)
    alpha = np.where(spring, stiff, m * a[0])
    beta = np.where(spring, c * v, 2 * m * a[1] * v)
    gamma = np.where(spring, 0.0, m * v**2)
    return np.stack([alpha, beta, gamma], axis=1), stiff


def step_operators(system: CoupledSystem) -> dict:
    """The sample-independent operators of every step.

    Returns
    -------
    dict
        ``inv_d`` (n_q,) the inverse bridge diagonal of ``A`` [-];
        ``vehicle_inverse`` (n_y, n_y) ``(a0 M_v + a1 C_v + K_v)^-1``; ``vehicle_coupling``
        (n_con, n_y) ``(a0 M_v + a1 C_v + K_v)^-1 G_c``; ``weights`` (r, 3) and
        ``stiff`` (r,) as in the module docstring; ``capacitance_inverse`` (nt, r, r)
        ``S^-1`` per step; ``ranked`` (r,) contact indices; ``on`` (n_con, nt) contact on
        the deck.
    """
    a = system.coefficients
    d = a[0] + a[1] * system.bridge_damping + system.bridge_stiffness
    inv_d = 1.0 / d
    av = a[0] * system.vehicle_mass + a[1] * system.vehicle_damping + system.vehicle_stiffness
    vehicle_inverse = np.linalg.inv(av) if system.n_y else np.zeros((0, 0))
    vehicle_coupling = system.coupling @ vehicle_inverse.T if system.n_y else (
        np.zeros((system.kind.size, 0)))
    weights, stiff = _weights(system, a)
    idx = system.ranked
    r, nt = idx.size, system.n_steps
    rows = system.rows
    cap = np.zeros((nt, r, r))
    for i, ci in enumerate(idx):
        wq = (weights[i, 0] * rows[ci, 0] + weights[i, 1] * rows[ci, 1]
              + weights[i, 2] * rows[ci, 2])  # (nt, n_q)
        for j, cj in enumerate(idx):
            cap[:, i, j] = np.einsum("sq,sq->s", wq, rows[cj, 0] * inv_d)
            cap[:, i, j] += stiff[i] * (system.coupling[ci] @ vehicle_coupling[cj])
        cap[:, i, i] += 1.0
    on = np.any(rows[:, :2] != 0.0, axis=(1, 3))
    return {"inv_d": inv_d, "vehicle_inverse": vehicle_inverse,
            "vehicle_coupling": vehicle_coupling, "weights": weights, "stiff": stiff,
            "capacitance_inverse": np.linalg.inv(cap) if r else cap, "ranked": idx, "on": on}


def warm_up() -> float:
    """Load (or, the first time on a machine, compile) the compiled kernel; return seconds.

    numba keeps the machine code in its cache next to the package, so this costs 10-30 s
    once per machine (11 s measured on a quiet 2-core machine; again after an update of
    bvi_nb or numba) and well under a second in later sessions. Does nothing (returns 0)
    without numba, or when ``"auto"`` means numpy (``BVI_NB_BACKEND=numpy``).
    """
    if resolve_backend("auto") != "compiled":
        return 0.0
    import time

    t0 = time.perf_counter()
    system = CoupledSystem(
        dt=1e-3, speed=10.0, bridge_damping=np.array([0.1]), bridge_stiffness=np.array([100.0]),
        vehicle_mass=np.ones((1, 1)), vehicle_damping=np.zeros((1, 1)),
        vehicle_stiffness=np.zeros((1, 1)), kind=np.array([SPRING]), static_load=np.array([9.81]),
        mass=np.zeros(1), tyre_stiffness=np.array([1e3]), tyre_damping=np.array([1.0]),
        coupling=np.ones((1, 1)), rows=np.full((1, 3, 3, 1), 0.5), output_rows=np.ones((1, 1)))
    from . import _kernel
    initial = tuple(np.zeros((2 * _kernel.LANES, 2)) for _ in range(3))
    road = np.zeros((2 * _kernel.LANES, 3, 1, 3))
    for unilateral in (False, True):
        _kernel.march(system, step_operators(system), road, initial, unilateral, False)
    return time.perf_counter() - t0


def march(system: CoupledSystem, road: np.ndarray, initial: tuple, *, unilateral: bool,
          kinematics: bool, backend: str = "auto") -> History:
    """March ``system`` for a block of roughness samples.

    Parameters
    ----------
    system : CoupledSystem
    road : ndarray (n_samples, nt, n_con, 3)
        ``r`` [m], ``r'`` [-], ``r''`` [1/m] under each contact at each step.
    initial : (z, z', z'') ndarrays (n_samples, n_q + n_y)
        State at ``t = 0`` (see :func:`bvi_nb.coupling.initial_state`).
    unilateral : bool
        Release tyres whose force would be tensile (wheel lift-off).
    kinematics : bool
        Also record the outputs' velocity and acceleration.
    backend : {"auto", "numpy", "compiled"}

    Returns
    -------
    History
    """
    backend = resolve_backend(backend)
    ops = step_operators(system)
    if backend == "compiled":
        from . import _kernel
        return _kernel.march(system, ops, road, initial, unilateral, kinematics,
                             parallel=not getattr(_LOCAL, "serial", False))
    from . import _numpy_march
    return _numpy_march.march(system, ops, road, initial, unilateral, kinematics)
