"""Coupled bridge-vehicle time integration, batched over roughness samples (eqs. 4-9).

Equations
---------
For each oscillator ``i`` (mass ``m``, damping ``c``, stiffness ``k``) with contact row
``N_i`` (``u_0i = N_i U``, eq. 7) and speed ``v`` the coupled system is the paper's eq. (8):

    M_b U'' + N_i^T m u_i''                      + C_b U' + K_b U = -N_i^T m g
    m u_i'' + c (u_i' - N_i U' - v N_i,x U - v r_i') + k (u_i - N_i U - r_i) = 0

with the convective term ``v N_i,x U`` of the moving contact (eq. 9.f), roughness input
``F_v = c v r' + k r`` (eq. 9.c) and ``u_i`` measured from the vehicle's static
equilibrium. A :class:`~bvi_nb.vehicles.MovingMass` adds ``m N^T N`` to the mass,
``2 m v N^T N_x`` to the damping and ``m v^2 N^T N_xx`` to the stiffness (the mass follows
``w(x(t), t) + r``), with load ``-m (g + v^2 r'') N^T``; a
:class:`~bvi_nb.vehicles.MovingForce` is the load ``-W N^T``. Displacements are upward
positive [m].

A :class:`~bvi_nb.vehicles.QuarterCar` or :class:`~bvi_nb.vehicles.RigidVehicle` brings its
own ``M``, ``C``, ``K`` (tyres on rigid ground included) and its wheels; wheel ``w`` (tyre
``k_t``, ``c_t``, coupling row ``G_w``, static load ``P_w``) with contact row ``N_w`` couples
them through the tyre force ``F_w = P_w + k_t (N_w U + r - G_w u) + c_t (N_w U' + v N_w,x U
+ v r' - G_w u')`` (compression positive), which loads the deck with ``-N_w^T F_w`` and the
vehicle with ``+G_w^T F_w``. With ``contact="unilateral"`` a tyre force that would be tensile
is zero (wheel lift-off, see :class:`_Tyres`).

Bridge representation
---------------------
The bridge is written in mass-normalised modal coordinates ``U = Phi q``: ``n_modes``
retained modes (the *modal model*) or all of them (``n_modes=None``, the *full FE model*).
With Rayleigh or any classical (modal) damping
(:meth:`~bvi_nb.bridges.Bridge.with_damping`) the full modal basis diagonalises
``M_b, C_b, K_b`` exactly, and Newmark's scheme commutes with a constant change of
coordinates, so ``n_modes=None`` reproduces the time march of the physical FE equations to
rounding (tested against a direct physical-coordinate integration).

Time integration
----------------
Newmark's average-acceleration scheme (beta = 1/4, gamma = 1/2: unconditionally stable,
second order, no numerical damping) with the time-varying matrices evaluated at the new
time. The effective matrix at every step is a diagonal (the modal bridge and the vehicle
springs) plus a low-rank part from the moving contacts (rank ``2`` per oscillator, ``1`` per
moving mass); it is solved by the Woodbury identity with a small capacitance matrix that
does not depend on the roughness sample. One march therefore carries an
``(n_samples, n_dof)`` block of states: the per-step factorisation is shared by all
samples, and every per-sample operation is elementwise or a row reduction, so a sample's
numbers do not depend on how many others share its batch (bitwise).

Initial state and geometry
--------------------------
The bridge starts at rest and undeformed; each oscillator starts in static equilibrium on
its spring following the surface (``u = r``, ``u' = v r'`` at its start), with its
accelerations from the equations of motion at ``t = 0``. Vehicle ``i`` is at
``x_i(t) = entry_x_i - approach + v t``; off the deck it rides the road profile (no contact
with the bridge). The profile is read at the distance travelled from the start position of
the rearmost vehicle: ``profile.x[0]`` lies under that vehicle at ``t = 0``. The march
ends when the last vehicle leaves the deck (``x = L``), plus ``free_time`` of free
vibration; a vehicle that has left rides a level road at its exit elevation.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse.linalg as spla

from . import validation
from .roughness import Profiles, TrackProfiles
from .vehicles import (
    GRAVITY,
    MULTI_DOF,
    MovingForce,
    MovingMass,
    Oscillator,
    Placement,
    QuarterCar,
    RigidVehicle,
)

__all__ = ["Crossing", "TensileContactWarning", "crossing", "default_dt", "path_length",
           "static_response",
           "CONTACT_MODELS", "NEWMARK_BETA", "NEWMARK_GAMMA"]

NEWMARK_BETA = 0.25
NEWMARK_GAMMA = 0.5
#: Minimum steps per period of the vehicle and of the highest roughness frequency.
MIN_STEPS_PER_PERIOD = 10
#: Steps per period used when ``dt`` is chosen automatically.
DEFAULT_STEPS_PER_PERIOD = 20
#: Bridge modes up to ``CUTOFF_FACTOR`` times the excitation frequency must be resolved.
CUTOFF_FACTOR = 2.0
#: Tyre contact models of :func:`crossing`.
CONTACT_MODELS = ("linear", "unilateral")


class TensileContactWarning(UserWarning):
    """A tyre (contact) force went tensile under ``contact="linear"``.

    The wheel then pulls the deck down, which a real wheel cannot do: the DAF is that of
    a model that cannot exist. ``contact="unilateral"`` lets the wheel lift off.
    """


@dataclass(frozen=True, eq=False)
class Crossing:
    """Result of :func:`crossing`; arrays in SI units, displacements upward positive.

    Attributes
    ----------
    t : ndarray (nt,)
        Time [s].
    displacement : ndarray (n_samples, nt, n_outputs)
        Bridge displacement at the outputs [m].
    static : ndarray (nt, n_outputs)
        Quasi-static displacement under the vehicles' weights at the same positions [m]
        (full FE stiffness, ``K U = sum N_c^T W``).
    contact_force : ndarray (n_samples, nt, n_vehicles)
        The paper's contact force ``F_c`` (eq. 6): the force the vehicle applies to the
        surface, upward positive [N] (``-m g`` at rest, ``-W`` for a moving force).
    vehicle_displacement, vehicle_acceleration : ndarray (n_samples, nt, n_vehicles)
        Oscillator mass displacement from its static equilibrium [m] and acceleration
        [m/s^2]; for a moving mass or force, the contact point (deck + roughness).
    vehicle_position : ndarray (nt, n_vehicles)
        ``x`` of each vehicle [m].
    velocity, acceleration : ndarray (n_samples, nt, n_outputs) or None
        Bridge velocity [m/s] and acceleration [m/s^2] at the outputs when requested.
    output_labels : tuple of str
        ``"node 38"`` or ``"x=13.25 y=3.20"`` per output.
    output_xy : ndarray (n_outputs, 2)
        Output positions [m].
    dt : float
        Time step [s].
    n_modes : int
        Bridge modes used (``n_dof`` for the full FE model).
    tyre_force : ndarray (n_samples, nt, n_wheels)
        Total force of every wheel on the surface [N], compression positive, static load
        included: ``-contact_force`` for an oscillator or moving mass, ``W`` for a moving
        force, the tyre forces of a :class:`~bvi_nb.vehicles.QuarterCar` or
        :class:`~bvi_nb.vehicles.RigidVehicle` (zero while a wheel is off the surface).
        Wheels are ordered by vehicle, then front axle first, left before right.
    static_wheel_load : ndarray (n_wheels,)
        Static load of each wheel [N].
    wheel_vehicle, wheel_axle : ndarray (n_wheels,) of int
        Vehicle index and axle index (within its vehicle) of each wheel.
    wheel_position : ndarray (nt, n_wheels)
        ``x`` of each wheel [m].
    vehicle_dofs : tuple of ndarray (n_samples, nt, n_dof_i)
        Per vehicle its DOF histories [m, rad] (``dof_labels`` order of the model; the
        oscillator's mass displacement; empty for a moving mass or force).
    lift_off : ndarray (n_samples, n_wheels)
        Fraction of the time steps each wheel was off the surface (``contact="unilateral"``)
        or had a tensile tyre force (``"linear"``).
    contact : str
        ``"linear"`` or ``"unilateral"``.
    """

    t: np.ndarray
    displacement: np.ndarray
    static: np.ndarray
    contact_force: np.ndarray
    vehicle_displacement: np.ndarray
    vehicle_acceleration: np.ndarray
    vehicle_position: np.ndarray
    output_labels: tuple[str, ...]
    output_xy: np.ndarray
    dt: float
    speed: float
    n_modes: int
    velocity: np.ndarray | None = None
    acceleration: np.ndarray | None = None
    info: dict = field(default_factory=dict)
    tyre_force: np.ndarray | None = None
    static_wheel_load: np.ndarray | None = None
    wheel_vehicle: np.ndarray | None = None
    wheel_axle: np.ndarray | None = None
    wheel_position: np.ndarray | None = None
    vehicle_dofs: tuple = ()
    lift_off: np.ndarray | None = None
    contact: str = "linear"

    @property
    def n_samples(self) -> int:
        """Number of roughness samples carried."""
        return self.displacement.shape[0]

    @property
    def axles(self) -> list[tuple[int, int]]:
        """``(vehicle, axle)`` of every axle, in wheel order."""
        return list(dict.fromkeys(zip(self.wheel_vehicle.tolist(), self.wheel_axle.tolist(),
                                      strict=True)))

    def axle_load_factor(self) -> np.ndarray:
        """Dynamic load factor of every axle, shape (n_samples, n_axles) [-].

        ``max_t (sum of the axle's tyre forces) / (sum of their static loads)`` over the
        simulated window; see :attr:`axles` for the order.
        """
        out = []
        for veh, axle in self.axles:
            wheels = (self.wheel_vehicle == veh) & (self.wheel_axle == axle)
            force = self.tyre_force[:, :, wheels].sum(axis=2)
            out.append(force.max(axis=1) / self.static_wheel_load[wheels].sum())
        return np.stack(out, axis=1)

    def any_lift_off(self) -> np.ndarray:
        """Per sample, whether any wheel was off (or tensile, with linear contact) (n_samples,)."""
        return np.any(self.lift_off > 0, axis=1)

    def daf(self) -> np.ndarray:
        """Dynamic amplification factor per sample and output, shape (n_samples, n_outputs).

        ``max_t |displacement| / max_t |static|`` over the whole simulated window (the
        crossing, plus approach and free vibration if requested).
        """
        static_peak = np.max(np.abs(self.static), axis=0)
        if np.any(static_peak <= 0):
            raise ValueError("an output has zero static response (a support?): DAF undefined")
        return np.max(np.abs(self.displacement), axis=1) / static_peak


# --------------------------------------------------------------------------- helpers


def _placements(vehicle, lane_y, bridge) -> list[Placement]:
    if isinstance(vehicle, MovingForce | MovingMass | Oscillator | QuarterCar | RigidVehicle):
        if lane_y is None:
            lane_y = 0.5 * bridge.width
        return [Placement(vehicle, float(lane_y), 0.0)]
    if isinstance(vehicle, Placement):
        return [vehicle]
    if not isinstance(vehicle, Sequence) or len(vehicle) == 0:
        raise ValueError("vehicle must be a vehicle or a non-empty list of "
                         "(vehicle, lane_y, entry_x)")
    out = []
    for item in vehicle:
        if isinstance(item, Placement):
            out.append(item)
        elif isinstance(item, Sequence) and len(item) in (2, 3):
            out.append(Placement(item[0], float(item[1]),
                                 float(item[2]) if len(item) == 3 else 0.0))
        else:
            raise ValueError(f"each vehicle entry must be (vehicle, lane_y, entry_x), got {item!r}")
    return out


def _weight(vehicle) -> float:
    return float(vehicle.weight)


@dataclass
class _Contact:
    """One contact point: a wheel of a multi-DOF vehicle or a single-contact vehicle."""

    vehicle: int
    offset: float  # behind the vehicle's front axle [m], <= 0
    lateral: float  # from the lane line [m], + left
    load: float  # static load [N]
    axle: int = 0
    stiffness: float = 0.0
    damping: float = 0.0
    coupling: np.ndarray | None = None  # tyre's upper end in the vehicle's own DOFs


def _contact_points(placements: Sequence[Placement]) -> list[_Contact]:
    out = []
    for i, place in enumerate(placements):
        veh = place.vehicle
        if isinstance(veh, MULTI_DOF):
            offsets = veh.wheel_offsets_from_front
            for w, (wheel, g, load) in enumerate(zip(veh.wheels, veh.wheel_coupling,
                                                     veh.static_wheel_loads, strict=True)):
                out.append(_Contact(i, float(offsets[w]), wheel.lateral, float(load),
                                    wheel.axle, wheel.stiffness, wheel.damping, g))
        else:
            out.append(_Contact(i, 0.0, 0.0, _weight(veh)))
    return out


def _rear_start(placements: Sequence[Placement], approach: float) -> float:
    """``x`` of the rearmost wheel at ``t = 0`` [m]."""
    return float(min(placements[c.vehicle].entry_x - approach + c.offset
                     for c in _contact_points(placements)))


def _check_vehicle_entries(vehicle) -> None:
    """Lane and entry of each ``(vehicle, lane_y, entry_x)`` entry must be real numbers."""
    if isinstance(vehicle, Sequence) and not isinstance(vehicle, str):
        for item in vehicle:
            if isinstance(item, Sequence) and len(item) in (2, 3):
                for name, value in zip(("lane_y", "entry_x"), item[1:], strict=False):
                    validation.real(name, value, "m")


def _node_numbers(nodes) -> list[int] | None:
    """``nodes`` as a non-empty list of integer node numbers (``None`` stays ``None``)."""
    if nodes is None:
        return None
    if isinstance(nodes, str) or np.ndim(nodes) > 1:
        raise ValueError(f"nodes must be a sequence of integer node numbers, got {nodes!r}")
    values = [nodes] if np.ndim(nodes) == 0 else list(np.asarray(nodes, dtype=object))
    if not values:
        raise ValueError("nodes is empty: give node numbers, or None for the default output")
    return [validation.count("node number", k) for k in values]


def _outputs(bridge, nodes, points, lane_y_default):
    """Output rows: list of (label, x, y) and physical (dofs, N) gathers."""
    labels, xy = [], []
    nodes = _node_numbers(nodes)
    if nodes is not None:
        for k in nodes:
            x, y = bridge.node_xy(k)
            labels.append(f"node {k}")
            xy.append((x, y))
    if points is not None:
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        if pts.shape[1] == 1:
            pts = np.column_stack([pts[:, 0], np.zeros(len(pts))])
        for x, y in pts:
            labels.append(f"x={x:.2f} y={y:.2f}")
            xy.append((float(x), float(y)))
    if not labels:
        labels.append(f"x={bridge.length / 2:.2f} y={lane_y_default:.2f}")
        xy.append((bridge.length / 2, lane_y_default))
    xy = np.asarray(xy, dtype=float)
    dofs, values, _, _ = bridge.shape_rows(xy[:, 0], xy[:, 1])
    if nodes is not None:  # exact nodal dof for node outputs
        for i, k in enumerate(np.atleast_1d(nodes)):
            dofs[i] = 0
            values[i] = 0.0
            dofs[i, 0] = bridge.w_dof(int(k))
            values[i, 0] = 1.0
    return tuple(labels), xy, dofs, values


def _rows_in_modes(phi: np.ndarray, dofs: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Shape-function rows in modal coordinates: sum_j values[..., j] * phi[dofs[..., j]]."""
    out = np.zeros(dofs.shape[:-1] + (phi.shape[1],))
    for j in range(dofs.shape[-1]):
        out += values[..., j, None] * phi[dofs[..., j]]
    return out


def static_response(bridge, placements: Sequence[Placement], positions: np.ndarray,
                    out_dofs: np.ndarray, out_values: np.ndarray) -> np.ndarray:
    """Quasi-static displacement at the outputs under the moving weights [m].

    Solves ``K U = sum_i N_c,i^T (-W_i)`` for the influence of each output once (``K X =
    E^T``, one sparse LU of the full FE stiffness) and evaluates it at the vehicle
    positions.

    Parameters
    ----------
    positions : ndarray (nt, n_vehicles)
        Vehicle positions ``x`` [m] (a multi-axle vehicle's front axle; its wheels carry
        their static wheel loads); wheels off the deck carry no load.
    out_dofs, out_values : ndarray (n_outputs, k)
        Output rows (free dof indices and weights).

    Returns
    -------
    ndarray (nt, n_outputs)
    """
    n_dof = bridge.n_dof
    rhs = np.zeros((n_dof, out_dofs.shape[0]))
    for o in range(out_dofs.shape[0]):
        np.add.at(rhs[:, o], out_dofs[o], out_values[o])
    influence = spla.splu(bridge.stiffness.tocsc()).solve(rhs)  # (n_dof, n_out), K symmetric
    static = np.zeros((positions.shape[0], out_dofs.shape[0]))
    for c in _contact_points(placements):
        x = _snap(positions[:, c.vehicle] + c.offset, bridge.length)
        on = (x >= 0.0) & (x <= bridge.length)
        if not np.any(on):
            continue
        y = placements[c.vehicle].lane_y + c.lateral
        d, v, _, _ = bridge.shape_rows(x[on], np.full(on.sum(), y))
        line = np.zeros((on.sum(), out_dofs.shape[0]))
        for j in range(d.shape[1]):
            line += v[:, j, None] * influence[d[:, j]]
        static[on] -= c.load * line
    return static


def path_length(bridge, vehicle, *, lane_y: float | None = None,
                approach: float = 0.0) -> float:
    """Length of road [m] a crossing reads: from the rearmost wheel's start to ``x = L``.

    ``bridge.length + approach - (rearmost wheel's entry offset)``; a roughness profile must
    be at least this long (:func:`crossing` reads it from ``profile.x[0]``).
    """
    rear = _rear_start(_placements(vehicle, lane_y, bridge), approach)
    return float(bridge.length - rear)


def _snap(x: np.ndarray, length: float) -> np.ndarray:
    """Snap rounding noise so a wheel due at ``x = L`` is exactly there."""
    x = np.array(x, dtype=float)
    x[np.abs(x - length) < 1e-9 * length] = length
    return x


def _vehicle_frequencies(vehicle) -> list[float]:
    """Natural frequencies [Hz] of a vehicle's own dofs (none for a force or a mass)."""
    own = getattr(vehicle, "natural_frequencies_hz", None)
    if own is not None:
        return [float(f) for f in np.atleast_1d(own() if callable(own) else own)]
    if isinstance(vehicle, Oscillator):
        return [vehicle.frequency_hz]
    return []


def excitation_frequency(placements, speed: float, f_road: float | None,
                         first_bridge_hz: float) -> float:
    """Highest frequency [Hz] the crossing excites resonantly: the largest of the bridge's
    first frequency, the vehicles' frequencies and ``v f_road`` (the highest roughness
    frequency seen at speed ``v``; ``None`` = smooth)."""
    candidates = [float(first_bridge_hz)]
    for place in placements:
        candidates += _vehicle_frequencies(place.vehicle)
    if f_road is not None:
        candidates.append(speed * f_road)
    return max(candidates)


def _check_bridge_dt(dt: float, bridge_hz: np.ndarray, f_exc: float) -> dict:
    """Resolution of the retained bridge modes ``bridge_hz`` [Hz] by the step ``dt`` [s].

    Modes up to the cut-off ``f_c = CUTOFF_FACTOR * f_exc`` respond dynamically to the
    crossing; they need ``MIN_STEPS_PER_PERIOD`` steps per period. Modes above ``f_c`` are
    driven quasi-statically (dynamic magnification below ``1 / (1 - 1/CUTOFF_FACTOR^2)``),
    and Newmark's average-acceleration scheme -- unconditionally stable, and exact for the
    quasi-static response -- carries them unresolved. A ``dt`` that leaves modes up to
    ``f_exc`` (the resonantly excited band) unresolved is refused; one that leaves modes in
    ``(f_exc, f_c]`` unresolved gives a ``UserWarning``. Returns a summary for
    ``Crossing.info``.
    """
    f_c = CUTOFF_FACTOR * f_exc
    steps = 1.0 / (bridge_hz * dt)
    info = {"excitation_hz": f_exc, "cutoff_hz": f_c,
            "modes_below_cutoff": int(np.sum(bridge_hz <= f_c)),
            "min_steps_below_cutoff": float(np.min(steps[bridge_hz <= f_c], initial=np.inf)),
            "unresolved_modes_above_cutoff": int(np.sum((bridge_hz > f_c)
                                                        & (steps < MIN_STEPS_PER_PERIOD)))}
    for band, top in (("excitation band", f_exc), ("cut-off", f_c)):
        inside = np.flatnonzero(bridge_hz <= top)
        if inside.size == 0:
            continue
        j = inside[np.argmax(bridge_hz[inside])]
        limit = 1.0 / (bridge_hz[j] * MIN_STEPS_PER_PERIOD)
        if dt <= limit * (1 + 1e-12):
            continue
        message = (f"time step dt = {dt:.4g} s gives {steps[j]:.3g} steps per period of "
                   f"bridge mode {j + 1} ({bridge_hz[j]:.4g} Hz), below the {band} "
                   f"{top:.4g} Hz of this crossing (excitation {f_exc:.4g} Hz = max of the "
                   f"bridge's first, the vehicles' and the roughness frequencies): need "
                   f"dt <= T/{MIN_STEPS_PER_PERIOD} = {limit:.4g} s")
        if band == "excitation band":
            raise ValueError(message)
        warnings.warn(message + "; its response is not resolved", UserWarning, stacklevel=4)
    return info


def _check_dt(dt: float, placements, speed: float, f_road: float | None,
              bridge_hz: np.ndarray | None = None) -> dict:
    """Refuse a step ``dt`` [s] that under-resolves a vehicle, the roughness or the bridge.

    ``bridge_hz`` are the retained bridge modes' frequencies [Hz] (see
    :func:`_check_bridge_dt`); ``None`` skips the bridge check.
    """
    for place in placements:
        veh = place.vehicle
        if isinstance(veh, Oscillator):
            limit = 2 * np.pi / veh.natural_frequency / MIN_STEPS_PER_PERIOD
            if dt > limit * (1 + 1e-12):
                raise ValueError(
                    f"time step dt = {dt:.4g} s under-resolves the vehicle frequency "
                    f"{veh.frequency_hz:.3g} Hz: need dt <= T/{MIN_STEPS_PER_PERIOD} = "
                    f"{limit:.4g} s")
        elif isinstance(veh, MULTI_DOF):
            f_top = float(veh.natural_frequencies_hz.max())
            limit = 1.0 / f_top / MIN_STEPS_PER_PERIOD
            if dt > limit * (1 + 1e-12):
                raise ValueError(
                    f"time step dt = {dt:.4g} s under-resolves the vehicle frequency "
                    f"{f_top:.3g} Hz (its highest): need dt <= T/{MIN_STEPS_PER_PERIOD} = "
                    f"{limit:.4g} s")
    if f_road is not None:
        limit = 1.0 / (speed * f_road) / MIN_STEPS_PER_PERIOD
        if dt > limit * (1 + 1e-12):
            raise ValueError(
                f"time step dt = {dt:.4g} s under-resolves the shortest roughness wavelength "
                f"{1 / f_road:.3g} m at {speed:g} m/s ({speed * f_road:.3g} Hz): need dt <= "
                f"{limit:.4g} s")
    if bridge_hz is None:
        return {}
    f_exc = excitation_frequency(placements, speed, f_road, bridge_hz[0])
    return _check_bridge_dt(dt, np.asarray(bridge_hz, dtype=float), f_exc)


def _default_dt(bridge, placements, speed, f_road, crossing_time) -> float:
    candidates = [1.0 / bridge.frequencies(1)[0] / 50.0, crossing_time / 200.0]
    for place in placements:
        if isinstance(place.vehicle, Oscillator):
            candidates.append(2 * np.pi / place.vehicle.natural_frequency
                              / DEFAULT_STEPS_PER_PERIOD)
        elif isinstance(place.vehicle, MULTI_DOF):
            candidates.append(1.0 / float(place.vehicle.natural_frequencies_hz.max())
                              / DEFAULT_STEPS_PER_PERIOD)
    if f_road is not None:
        candidates.append(1.0 / (speed * f_road) / DEFAULT_STEPS_PER_PERIOD)
    return float(min(candidates))


def crossing_bytes(n_steps: float, n_samples: int, n_vehicles: int, n_modes: int,
                   n_outputs: int, kinematics: bool = False) -> float:
    """Bytes :func:`crossing` allocates for ``n_steps`` steps: the contact rows
    ``(n_vehicles, 3, nt, n_modes)``, the road input ``(3, n_samples, nt, n_vehicles)``
    and the histories (outputs, contact force, vehicle motion), 8 bytes each."""
    per_step = (3 * n_vehicles * n_modes + 3 * n_samples * n_vehicles
                + n_samples * n_outputs * (3 if kinematics else 1) + 3 * n_samples * n_vehicles
                + 2 * n_outputs + 2 * n_vehicles + 1)
    return 8.0 * float(n_steps) * per_step


def _unit(n: int, index: int) -> np.ndarray:
    out = np.zeros(n)
    out[index] = 1.0
    return out


def _dot_rows(x: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``x @ v`` row by row; unlike BLAS ``gemv`` its rounding does not depend on the batch."""
    return np.einsum("ij,j->i", x, v)


def _combine(weights: np.ndarray, columns: list[np.ndarray]) -> np.ndarray:
    """``sum_c weights[c] * columns[c]`` for per-sample columns, summed left to right (no
    BLAS: a sample's rounding does not depend on its batch)."""
    out = weights[0] * columns[0]
    for c in range(1, len(columns)):
        out = out + weights[c] * columns[c]
    return out


class _LowRank:
    """A matrix ``diag(d) + sum_k u_k v_k^T`` applied to / solved for row-batched vectors.

    ``u_k`` and ``v_k`` are dense vectors or an ``int`` standing for a unit vector. Every
    operation is elementwise or a per-row reduction, so a row's result does not depend on
    the other rows in the batch. ``blocks`` (used by :meth:`solver` only) replaces the
    diagonal on ``start .. start + n`` by small dense blocks ``(start, B)`` (a vehicle's
    own DOFs), applied and inverted column by column.
    """

    def __init__(self, diag: np.ndarray, u: list, v: list, blocks: list | None = None):
        self.diag = diag
        self.u = u
        self.v = v
        self.blocks = blocks or []

    @staticmethod
    def _coef(x: np.ndarray, v) -> np.ndarray:
        return x[:, v] if isinstance(v, int) else _dot_rows(x, v)

    @staticmethod
    def _add(out: np.ndarray, coef: np.ndarray, u) -> None:
        if isinstance(u, int):
            out[:, u] += coef
        else:
            out += coef[:, None] * u

    def apply(self, x: np.ndarray) -> np.ndarray:
        out = x * self.diag
        for u, v in zip(self.u, self.v, strict=True):
            self._add(out, self._coef(x, v), u)
        return out

    def solver(self):
        """Return ``solve(b)`` for this matrix (Woodbury with a small capacitance matrix)."""
        if self.blocks:
            return self._block_solver()
        inv_d = 1.0 / self.diag
        r = len(self.u)
        if r == 0:
            return lambda b: b * inv_d
        n = self.diag.size
        dense_u = [_unit(n, u) if isinstance(u, int) else u for u in self.u]
        du = [u * inv_d for u in dense_u]
        du_terms = [(u, inv_d[u]) if isinstance(u, int) else (None, d)
                    for u, d in zip(self.u, du, strict=True)]
        cap = np.eye(r)
        for a in range(r):
            v = self.v[a]
            for b in range(r):
                cap[a, b] += du[b][v] if isinstance(v, int) else np.dot(v, du[b])
        cap_inv = np.linalg.inv(cap)

        def solve(b: np.ndarray) -> np.ndarray:
            y = b * inv_d
            w = [self._coef(y, v) for v in self.v]
            out = y
            for a in range(r):
                coef = _combine(cap_inv[a], w)
                index, vec = du_terms[a]
                if index is not None:
                    out[:, index] -= vec * coef
                else:
                    out -= coef[:, None] * vec
            return out

        return solve

    def _block_solver(self):
        """Woodbury around a block-diagonal ``D`` (diagonal plus the dense blocks)."""
        inv_d = 1.0 / self.diag
        inv_blocks = [(o, np.linalg.inv(b)) for o, b in self.blocks]

        def d_solve(b: np.ndarray) -> np.ndarray:
            y = b * inv_d
            for o, inv in inv_blocks:
                part = inv[:, 0] * b[:, o, None]
                for j in range(1, inv.shape[0]):
                    part = part + inv[:, j] * b[:, o + j, None]
                y[:, o:o + inv.shape[0]] = part
            return y

        r = len(self.u)
        if r == 0:
            return d_solve
        n = self.diag.size
        dense_u = np.array([_unit(n, u) if isinstance(u, int) else u for u in self.u])
        dense_v = np.array([_unit(n, v) if isinstance(v, int) else v for v in self.v])
        du = d_solve(dense_u)  # D^-1 u_k, (r, n)
        cap_inv = np.linalg.inv(np.eye(r) + dense_v @ du.T)  # shared by all samples

        def solve(b: np.ndarray) -> np.ndarray:
            y = d_solve(b)
            w = [self._coef(y, v) for v in self.v]
            out = y
            for a in range(r):
                out -= _combine(cap_inv[a], w)[:, None] * du[a]
            return out

        return solve


def default_dt(bridge, vehicle, *, speed: float, lane_y: float | None = None,
               f_road: float | None = None, approach: float = 0.0) -> float:
    """The time step [s] :func:`crossing` uses when ``dt`` is not given.

    1/20 of the shortest of the vehicle periods and the period ``1/(v f_road)`` of the
    highest roughness frequency ``f_road`` [cycle/m] (``None`` = smooth), at most 1/50 of the
    bridge's first period and 1/200 of the crossing time, then shortened so the crossing is
    a whole number of steps. This step always passes the bridge-mode check of
    :func:`crossing`: it is at most ``1/(20 f_exc)`` = ``1/(10 f_c)``.
    """
    speed = validation.positive("speed", speed, "m/s")
    approach = validation.non_negative("approach", approach, "m")
    if f_road is not None:
        f_road = validation.positive("f_road", f_road, "cycle/m")
    if lane_y is not None:
        validation.real("lane_y", lane_y, "m")
    _check_vehicle_entries(vehicle)
    placements = _placements(vehicle, lane_y, bridge)
    rear = _rear_start(placements, approach)
    crossing_time = (bridge.length - rear) / speed
    dt = _default_dt(bridge, placements, speed, f_road, crossing_time)
    return crossing_time / int(np.ceil(crossing_time / dt - 1e-9))


# --------------------------------------------------------------------------- solver


def crossing(
    bridge,
    vehicle,
    *,
    speed: float,
    lane_y: float | None = None,
    profile: Profiles | TrackProfiles | None = None,
    dt: float | None = None,
    n_modes: int | None = None,
    nodes: Sequence[int] | None = None,
    points: Sequence[tuple[float, float]] | None = None,
    approach: float = 0.0,
    free_time: float = 0.0,
    kinematics: bool = False,
    contact: str = "linear",
) -> Crossing:
    """Simulate one crossing for every roughness sample at once (paper eqs. 4-9).

    Parameters
    ----------
    bridge : bvi_nb.bridges.Bridge
        Beam or slab-girder bridge.
    vehicle : vehicle or list of (vehicle, lane_y, entry_x)
        One vehicle (``MovingForce``, ``MovingMass``, ``Oscillator``, ``QuarterCar`` or
        ``RigidVehicle``, on lane ``lane_y``, entering at ``x = 0``) or several (a convoy
        in one lane, vehicles side by side in several); ``entry_x`` [m] is each vehicle's
        position (its front axle) at ``t = 0`` (<= 0) before the approach is added.
    speed : float
        Common speed ``v`` [m/s], > 0.
    lane_y : float, optional
        Lane of a single vehicle [m]; default the deck centre line (ignored for beams).
    profile : Profiles or TrackProfiles, optional
        Roughness samples (``None`` = smooth surface); all samples are carried in one
        batched march. Read at the distance travelled from the rearmost wheel's start.
        With :class:`~bvi_nb.roughness.TrackProfiles` a wheel left of its lane line
        (``lateral > 0``) reads the left track, one right of it the right track, and a
        wheel on the lane line the left track; with one :class:`Profiles` every wheel
        reads the same road.
    dt : float, optional
        Time step [s]; default 1/20 of the shortest of the vehicle periods (all natural
        periods of a multi-DOF vehicle) and the period of
        the highest roughness frequency at this speed (and at most 1/50 of the bridge's
        first period and 1/200 of the crossing). Rounded down so the crossing is a whole
        number of steps. Must resolve both with at least 10 steps per period, and so must
        every retained bridge mode up to the excitation frequency ``f_exc`` (the largest
        of the bridge's first, the vehicles' and the highest roughness frequency ``v
        f_max``); retained modes in ``(f_exc, 2 f_exc]`` with fewer steps warn, higher ones
        are left to Newmark's unconditional stability (``Crossing.info["dt_check"]``
        counts them; ``benchmarks/dt_bridge_modes.py`` measures the errors).
    n_modes : int, optional
        Number of bridge modes retained; ``None`` = all (the full FE model).
    nodes : sequence of int, optional
        Paper-style node numbers to output (w at the node).
    points : sequence of (x, y), optional
        Further output points [m] (``y`` ignored on a beam). With neither ``nodes`` nor
        ``points``, the output is midspan on the lane.
    approach : float
        Approach length before the bridge [m] over which the vehicle already rides the
        rough road (bridge at rest).
    free_time : float
        Free-vibration time after the last wheel leaves [s].
    kinematics : bool
        Also return bridge velocity and acceleration at the outputs.
    contact : {"linear", "unilateral"}
        ``"linear"`` (the paper's model): a tyre may pull (a :class:`TensileContactWarning`
        is issued once when a tyre force goes tensile). ``"unilateral"``: a tyre force
        that would be tensile is zero, the wheel flies and lands again (oscillators and
        multi-DOF vehicles; a moving mass cannot leave the surface in this model).

    Returns
    -------
    Crossing
    """
    speed = validation.positive("speed", speed, "m/s")
    approach = validation.non_negative("approach", approach, "m")
    free_time = validation.non_negative("free_time", free_time, "s")
    if lane_y is not None:
        validation.real("lane_y", lane_y, "m")
    if n_modes is not None:
        n_modes = validation.count("n_modes", n_modes, maximum=bridge.n_dof)
    nodes = _node_numbers(nodes)
    _check_vehicle_entries(vehicle)
    if points is not None:
        for point in np.atleast_2d(np.asarray(points, dtype=object)):
            for coordinate in point:
                validation.real("output point coordinate", coordinate, "m")
    if contact not in CONTACT_MODELS:
        raise ValueError(f"contact must be one of {CONTACT_MODELS}, got {contact!r}")
    placements = _placements(vehicle, lane_y, bridge)
    contacts = _contact_points(placements)
    for c in contacts:
        bridge.check_lane(placements[c.vehicle].lane_y + c.lateral)
    if profile is not None and not isinstance(profile, Profiles | TrackProfiles):
        raise ValueError("profile must be a bvi_nb.roughness.Profiles or TrackProfiles "
                         "(or None for smooth)")
    if contact == "unilateral" and any(isinstance(p.vehicle, MovingMass) for p in placements):
        raise ValueError("contact='unilateral' needs vehicles with a suspension: a MovingMass "
                         "cannot leave the surface in this model")

    length = float(bridge.length)
    start_x = np.array([p.entry_x - approach for p in placements])
    rear = _rear_start(placements, approach)
    crossing_time = (length - rear) / speed
    f_road = None
    if profile is not None and _has_roughness(profile):
        f_road = profile.highest_frequency
    if dt is None:
        dt = _default_dt(bridge, placements, speed, f_road, crossing_time)
    dt = validation.positive("dt", dt, "s")
    steps = crossing_time / dt + free_time / dt + 1
    n_out = len(nodes or ()) + (0 if points is None else len(np.atleast_2d(points))) or 1
    n_samples = 1 if profile is None else profile.n_samples
    n_q = bridge.n_dof if n_modes is None else n_modes
    validation.check_memory(
        f"a crossing of {steps:.4g} time steps x {n_samples} samples x {n_q} modes",
        crossing_bytes(steps, n_samples, len(contacts), n_q, n_out, kinematics),
        hint="check speed, free_time and dt, or use fewer samples per chunk")
    n_cross = int(np.ceil(crossing_time / dt - 1e-9))
    dt = crossing_time / n_cross
    dt_info = _check_dt(dt, placements, speed, f_road, bridge.frequencies(n_q))
    n_free = int(round(free_time / dt))
    nt = n_cross + n_free + 1
    t = np.arange(nt) * dt
    positions = start_x[None, :] + speed * t[:, None]  # (nt, n_veh)
    # snap rounding noise so the rearmost vehicle is exactly at x = L at the last crossing step
    positions[np.abs(positions - length) < 1e-9 * length] = length
    wheel_x = np.stack([_snap(positions[:, c.vehicle] + c.offset, length) for c in contacts],
                       axis=1)  # (nt, n_contacts)
    n_samples = 1 if profile is None else profile.n_samples
    n_veh = len(placements)
    n_con = len(contacts)
    road = _road_inputs(profile, placements, contacts, wheel_x, length, rear, n_samples)

    # bridge in modal coordinates
    n_dof = bridge.n_dof
    n_q = n_dof if n_modes is None else int(n_modes)
    if not 1 <= n_q <= n_dof:
        raise ValueError(f"n_modes must be between 1 and {n_dof}, got {n_modes}")
    omega = 2 * np.pi * bridge.frequencies(n_q)
    phi = bridge.modes(n_q)
    modal_damping = bridge.modal_damping(n_q)  # 2 xi_n omega_n [1/s]

    labels, out_xy, out_dofs, out_values = _outputs(
        bridge, nodes, points, placements[0].lane_y)
    out_rows = _rows_in_modes(phi, out_dofs, out_values)  # (n_out, n_q)
    static = static_response(bridge, placements, positions, out_dofs, out_values)

    # contact rows in modal coordinates per contact and step: N, N_x, N_xx (nt, n_q)
    contact_rows = np.zeros((n_con, 3, nt, n_q))
    for ci, c in enumerate(contacts):
        x = wheel_x[:, ci]
        on = (x >= 0.0) & (x <= length)
        if np.any(on):
            y = placements[c.vehicle].lane_y + c.lateral
            d, v, vx, vxx = bridge.shape_rows(x[on], np.full(on.sum(), y))
            contact_rows[ci, 0, on] = _rows_in_modes(phi, d, v)
            contact_rows[ci, 1, on] = _rows_in_modes(phi, d, vx)
            contact_rows[ci, 2, on] = _rows_in_modes(phi, d, vxx)
    first = {}
    for ci, c in enumerate(contacts):
        first.setdefault(c.vehicle, ci)

    oscillators = [i for i, p in enumerate(placements) if isinstance(p.vehicle, Oscillator)]
    osc_index = {i: n_q + j for j, i in enumerate(oscillators)}
    n_z = n_q + len(oscillators)
    multi = [i for i, p in enumerate(placements) if isinstance(p.vehicle, MULTI_DOF)]
    dof_start = {}
    for i in multi:
        dof_start[i] = n_z
        n_z += placements[i].vehicle.n_dof

    def embed(row: np.ndarray) -> np.ndarray:
        out = np.zeros(n_z)
        out[:n_q] = row
        return out

    diag_m = np.ones(n_z)
    diag_c = np.zeros(n_z)
    diag_k = np.zeros(n_z)
    diag_c[:n_q] = modal_damping
    diag_k[:n_q] = omega**2
    for i in oscillators:
        veh = placements[i].vehicle
        diag_m[osc_index[i]] = veh.mass
        diag_c[osc_index[i]] = veh.damping
        diag_k[osc_index[i]] = veh.stiffness

    beta, gamma = NEWMARK_BETA, NEWMARK_GAMMA
    a0, a1 = 1 / (beta * dt**2), gamma / (beta * dt)
    a2, a3 = 1 / (beta * dt), 1 / (2 * beta) - 1
    a4, a5 = gamma / beta - 1, dt / 2 * (gamma / beta - 2)
    a6, a7 = dt * (1 - gamma), gamma * dt

    # multi-DOF vehicles: dense blocks as diagonal + unit-row terms, tyres' coupling vectors
    blocks = _VehicleBlocks(placements, multi, dof_start, contacts, n_z, a1)
    blocks.fill_diagonals(diag_m, diag_c, diag_k)

    def operators(step: int):
        """M, C, K at a step as (diag, [u], [v]) lists, and the deterministic load."""
        terms = {"m": ([], []), "c": ([], []), "k": ([], []), "eff": ([], [])}
        load = np.zeros(n_z)
        for i, place in enumerate(placements):
            veh = place.vehicle
            if isinstance(veh, MULTI_DOF):
                continue
            n = embed(contact_rows[first[i], 0, step])
            nx = embed(contact_rows[first[i], 1, step])
            if not (np.any(n) or np.any(nx)):  # off the deck (at a support N = 0, N_x != 0)
                continue
            if isinstance(veh, Oscillator):
                e = osc_index[i]  # unit vector of the oscillator dof
                terms["m"][0].append(veh.mass * n)
                terms["m"][1].append(e)
                terms["c"][0].append(e)
                terms["c"][1].append(-veh.damping * n)
                terms["k"][0].append(e)
                terms["k"][1].append(-(veh.damping * speed * nx + veh.stiffness * n))
                terms["eff"][0].extend([a0 * veh.mass * n, e])
                terms["eff"][1].extend([e, -((a1 * veh.damping + veh.stiffness) * n
                                             + veh.damping * speed * nx)])
                load -= veh.mass * GRAVITY * n
            elif isinstance(veh, MovingMass):
                nxx = embed(contact_rows[first[i], 2, step])
                terms["m"][0].append(n)
                terms["m"][1].append(veh.mass * n)
                terms["c"][0].append(n)
                terms["c"][1].append(2 * veh.mass * speed * nx)
                terms["k"][0].append(n)
                terms["k"][1].append(veh.mass * speed**2 * nxx)
                terms["eff"][0].append(n)
                terms["eff"][1].append(veh.mass * (a0 * n + 2 * a1 * speed * nx
                                                   + speed**2 * nxx))
                load -= veh.mass * GRAVITY * n
            else:
                load -= veh.weight * n
        if multi:
            blocks.add_terms(terms, load, contact_rows[:, :2, step], embed, speed)
        return terms, load

    def add_sample_load(rhs: np.ndarray, step: int) -> None:
        """Add the roughness part of the load to ``rhs`` (n_samples, n_z) in place."""
        for i, place in enumerate(placements):
            veh = place.vehicle
            ci = first[i]
            if isinstance(veh, Oscillator):
                rhs[:, osc_index[i]] += (veh.damping * speed * road[1, :, step, ci]
                                         + veh.stiffness * road[0, :, step, ci])
            elif isinstance(veh, MovingMass) and np.any(contact_rows[ci, 0, step]):
                rhs -= (veh.mass * speed**2 * road[2, :, step, ci])[:, None] * embed(
                    contact_rows[ci, 0, step])
        if multi:
            blocks.add_road_load(rhs, road[:2, :, step], contact_rows[:, 0, step], embed, speed)

    # initial state
    z = np.zeros((n_samples, n_z))
    zd = np.zeros((n_samples, n_z))
    for i in oscillators:
        z[:, osc_index[i]] = road[0, :, 0, first[i]]
        zd[:, osc_index[i]] = speed * road[1, :, 0, first[i]]
    blocks.initial_state(z, zd, road[:2, :, 0], speed)
    terms, load = operators(0)
    rhs = load - _LowRank(diag_c, *terms["c"]).apply(zd) - _LowRank(diag_k, *terms["k"]).apply(z)
    add_sample_load(rhs, 0)
    zdd = _LowRank(diag_m, *terms["m"]).solver()(rhs)

    displacement = np.empty((n_samples, nt, len(labels)))
    velocity = np.empty_like(displacement) if kinematics else None
    acceleration = np.empty_like(displacement) if kinematics else None
    contact_force = np.empty((n_samples, nt, n_veh))
    veh_disp = np.empty((n_samples, nt, n_veh))
    veh_acc = np.empty((n_samples, nt, n_veh))
    tyre_force = np.empty((n_samples, nt, n_con))
    off = np.zeros((n_samples, nt, n_con), dtype=bool)
    veh_dofs = {i: np.empty((n_samples, nt, placements[i].vehicle.n_dof)) for i in multi}
    tyres = _Tyres(placements, contacts, first, osc_index, blocks, n_q, n_z, speed, a1)

    def record(step: int) -> None:
        q, qd, qdd = z[:, :n_q], zd[:, :n_q], zdd[:, :n_q]
        for o in range(len(labels)):
            displacement[:, step, o] = _dot_rows(q, out_rows[o])
            if kinematics:
                velocity[:, step, o] = _dot_rows(qd, out_rows[o])
                acceleration[:, step, o] = _dot_rows(qdd, out_rows[o])
        for i, place in enumerate(placements):
            veh = place.vehicle
            ci = first[i]
            if isinstance(veh, MULTI_DOF):
                o = dof_start[i]
                veh_dofs[i][:, step] = z[:, o:o + veh.n_dof]
                veh_disp[:, step, i] = z[:, o]
                veh_acc[:, step, i] = zdd[:, o]
                continue
            if isinstance(veh, Oscillator):
                veh_disp[:, step, i] = z[:, osc_index[i]]
                veh_acc[:, step, i] = zdd[:, osc_index[i]]
                contact_force[:, step, i] = -veh.mass * (GRAVITY + zdd[:, osc_index[i]])
                continue
            n, nx, nxx = contact_rows[ci, :, step]
            veh_disp[:, step, i] = _dot_rows(q, n) + road[0, :, step, ci]
            acc = (_dot_rows(qdd, n) + 2 * speed * _dot_rows(qd, nx)
                   + speed**2 * _dot_rows(q, nxx) + speed**2 * road[2, :, step, ci])
            veh_acc[:, step, i] = acc
            if isinstance(veh, MovingMass):
                contact_force[:, step, i] = -veh.mass * (GRAVITY + acc)
            else:
                contact_force[:, step, i] = -veh.weight
        for ci, c in enumerate(contacts):
            if isinstance(placements[c.vehicle].vehicle, MULTI_DOF):
                force = tyres.multi_force(ci, z, zd, road[:2, :, step], contact_rows[:, :2, step])
            else:
                force = -contact_force[:, step, c.vehicle]
            tyre_force[:, step, ci] = np.where(off[:, step, ci], 0.0, force)
        for i in multi:
            contact_force[:, step, i] = -tyre_force[:, step, [ci for ci, c in enumerate(contacts)
                                                               if c.vehicle == i]].sum(axis=1)

    record(0)
    # Newmark right-hand side M (a0 z + a2 z' + a3 z'') + C (a1 z + a4 z' + a5 z''): the
    # diagonal parts fused into three products, the low-rank parts applied term by term
    weight_z, weight_zd = a0 * diag_m + a1 * diag_c, a2 * diag_m + a4 * diag_c
    weight_zdd = a3 * diag_m + a5 * diag_c
    diag_eff = a0 * diag_m + a1 * diag_c + diag_k
    eff_blocks = blocks.effective_blocks(a0)
    buffer = np.empty_like(z)
    for step in range(1, nt):
        terms, load = operators(step)
        rhs = z * weight_z
        np.multiply(zd, weight_zd, out=buffer)
        rhs += buffer
        np.multiply(zdd, weight_zdd, out=buffer)
        rhs += buffer
        rhs += load
        for (us, vs), (c0, c1, c2) in ((terms["m"], (a0, a2, a3)), (terms["c"], (a1, a4, a5))):
            for u, v in zip(us, vs, strict=True):
                coef = (c0 * _LowRank._coef(z, v) + c1 * _LowRank._coef(zd, v)
                        + c2 * _LowRank._coef(zdd, v))
                _LowRank._add(rhs, coef, u)
        add_sample_load(rhs, step)
        solve = _LowRank(diag_eff, *terms["eff"], eff_blocks).solver()
        z_new = solve(rhs)
        if contact == "unilateral" and tyres.active:
            zd_trial = a1 * (z_new - z) - a4 * zd - a5 * zdd
            z_new, off[:, step] = tyres.release(z_new, zd_trial, solve, road[:2, :, step],
                                                contact_rows[:, :2, step])
        # z'' = a0 (z_new - z) - a2 z' - a3 z'';  z' += a6 z''_old + a7 z''_new
        zdd_new = np.subtract(z_new, z)
        zdd_new *= a0
        np.multiply(zd, a2, out=buffer)
        zdd_new -= buffer
        np.multiply(zdd, a3, out=buffer)
        zdd_new -= buffer
        np.multiply(zdd, a6, out=buffer)
        zd += buffer
        np.multiply(zdd_new, a7, out=buffer)
        zd += buffer
        z, zdd = z_new, zdd_new
        record(step)

    tensile = off if contact == "unilateral" else tyre_force < 0
    if contact == "linear" and np.any(tensile):
        warnings.warn(
            "a tyre force went tensile (the wheel pulls the deck down) with contact='linear'; "
            "use contact='unilateral' to let wheels lift off", TensileContactWarning,
            stacklevel=1)  # one location: Python's default filter shows it once per session
    dofs = tuple(veh_dofs[i] if i in veh_dofs else (
        veh_disp[:, :, i:i + 1] if isinstance(placements[i].vehicle, Oscillator)
        else np.empty((n_samples, nt, 0))) for i in range(n_veh))
    return Crossing(
        t=t, displacement=displacement, static=static, contact_force=contact_force,
        vehicle_displacement=veh_disp, vehicle_acceleration=veh_acc,
        vehicle_position=positions, output_labels=labels, output_xy=out_xy, dt=float(dt),
        speed=float(speed), n_modes=n_q, velocity=velocity, acceleration=acceleration,
        info={"n_dof": n_dof, "approach": float(approach), "free_time": n_free * dt,
              "dt_check": dt_info},
        tyre_force=tyre_force, static_wheel_load=np.array([c.load for c in contacts]),
        wheel_vehicle=np.array([c.vehicle for c in contacts], dtype=int),
        wheel_axle=np.array([c.axle for c in contacts], dtype=int), wheel_position=wheel_x,
        vehicle_dofs=dofs, lift_off=tensile.mean(axis=1), contact=contact,
    )


def _has_roughness(profile) -> bool:
    if isinstance(profile, TrackProfiles):
        return bool(np.any(profile.left.elevation != 0.0)
                    or np.any(profile.right.elevation != 0.0))
    return bool(np.any(profile.elevation != 0.0))


def _road_inputs(profile, placements, contacts, wheel_x, length, rear, n_samples):
    """Road input per contact: r, r', r'' at the distance travelled (held after exit).

    Returns an array (3, n_samples, nt, n_contacts).
    """
    nt, n_con = wheel_x.shape
    road = np.zeros((3, n_samples, nt, n_con))
    if profile is None:
        return road
    travelled = np.minimum(wheel_x, length) - rear
    need = travelled.max()
    if profile.x[0] + need > profile.x[-1] + 1e-9 * max(1.0, need):
        raise ValueError(
            f"the roughness profile ({profile.length:.3f} m) is shorter than the path "
            f"({need:.3f} m = approach + rearmost entry offset + span)")
    for ci, c in enumerate(contacts):
        track = profile
        if isinstance(profile, TrackProfiles):
            track = profile.right if c.lateral < 0 else profile.left
        s = track.x[0] + travelled[:, ci]
        road[0, :, :, ci], road[1, :, :, ci] = track.at(s)
        if isinstance(placements[c.vehicle].vehicle, MovingMass):
            road[2, :, :, ci] = track.curvature(s)
        exited = wheel_x[:, ci] > length
        road[1, :, exited, ci] = 0.0
        road[2, :, exited, ci] = 0.0
    return road


class _VehicleBlocks:
    """The multi-DOF vehicles' part of the coupled matrices.

    A vehicle's own ``M`` (diagonal), ``C`` and ``K`` (small, dense, tyres on rigid ground
    included) enter the products with ``C`` and ``K`` as their diagonals plus one unit-row
    term ``e_j (row_j - diag)^T`` per row, and the effective matrix as a dense block of
    the block-diagonal part that the Woodbury solve inverts (so they add no rank); each
    wheel on the deck adds rank-2 coupling terms with its contact row ``N``::

        C:  N^T c_t (N - G_w)^T            - G_w c_t N^T
        K:  N^T [k_t (N - G_w) + c_t v N_x]^T - G_w (k_t N + c_t v N_x)^T

    (``G_w`` embedded in the global DOFs), load ``-N^T P_w`` and roughness load
    ``(k_t r + c_t v r') (G_w - N)``.
    """

    def __init__(self, placements, multi, dof_start, contacts, n_z, a1):
        self.rows = {"c": [], "k": []}
        self.eff_blocks = []
        self.diagonals = []
        self.wheels = []  # (contact index, k_t, c_t, P, g embedded, nonzero dofs)
        self.quasi_static = []  # (contact index, vector in z) for the initial state
        for i in multi:
            veh = placements[i].vehicle
            o, n = dof_start[i], veh.n_dof
            m, c, k = veh.mass_matrix, veh.damping_matrix, veh.stiffness_matrix
            self.diagonals.append((o, n, np.diag(m), np.diag(c), np.diag(k)))
            self.eff_blocks.append((o, m, c, k))
            for name, matrix in (("c", c), ("k", k)):
                off = matrix - np.diag(np.diag(matrix))
                for j in range(n):
                    if np.any(off[j]):
                        row = np.zeros(n_z)
                        row[o:o + n] = off[j]
                        self.rows[name].append((o + j, row))
            k_inv = np.linalg.pinv(k)
            for ci, cnt in enumerate(contacts):
                if cnt.vehicle != i:
                    continue
                g = np.zeros(n_z)
                g[o:o + n] = cnt.coupling
                self.wheels.append((ci, cnt.stiffness, cnt.damping, cnt.load, g,
                                    np.flatnonzero(g)))
                vec = np.zeros(n_z)
                vec[o:o + n] = k_inv @ (cnt.stiffness * cnt.coupling)
                self.quasi_static.append((ci, vec))
        self.a1 = a1

    def effective_blocks(self, a0: float) -> list:
        """Each vehicle's dense block ``a0 M + a1 C + K`` of the effective matrix."""
        return [(o, a0 * m + self.a1 * c + k) for o, m, c, k in self.eff_blocks]

    def fill_diagonals(self, diag_m, diag_c, diag_k) -> None:
        for o, n, m, c, k in self.diagonals:
            diag_m[o:o + n] = m
            diag_c[o:o + n] = c
            diag_k[o:o + n] = k

    def add_terms(self, terms, load, rows, embed, speed) -> None:
        """Append the vehicles' and on-deck wheels' terms of a step; ``rows`` (n_con, 2, n_q)."""
        for name in ("c", "k"):
            for j, row in self.rows[name]:
                terms[name][0].append(j)
                terms[name][1].append(row)
        a1 = self.a1
        for ci, kt, ct, p, g, _ in self.wheels:
            n = embed(rows[ci, 0])
            nx = embed(rows[ci, 1])
            if not (np.any(n) or np.any(nx)):
                continue
            if ct:
                terms["c"][0].extend([n, g])
                terms["c"][1].extend([ct * (n - g), -ct * n])
            terms["k"][0].extend([n, g])
            terms["k"][1].extend([kt * (n - g) + ct * speed * nx, -(kt * n + ct * speed * nx)])
            terms["eff"][0].extend([n, g])
            terms["eff"][1].extend([(kt + a1 * ct) * (n - g) + ct * speed * nx,
                                    -((kt + a1 * ct) * n + ct * speed * nx)])
            load -= p * n

    def add_road_load(self, rhs, road, rows, embed, speed) -> None:
        """``road`` (2, n_samples, n_con) r and r'; ``rows`` (n_con, n_q) contact rows N."""
        n_q = rows.shape[1]
        for ci, kt, ct, _, g, nz in self.wheels:
            force = kt * road[0, :, ci] + ct * speed * road[1, :, ci]
            for j in nz:
                rhs[:, j] += g[j] * force
            if np.any(rows[ci]):
                rhs[:, :n_q] -= force[:, None] * rows[ci]

    def initial_state(self, z, zd, road, speed) -> None:
        """Each vehicle in static equilibrium on the road under its wheels (deck at rest)."""
        for ci, vec in self.quasi_static:
            z += road[0, :, ci, None] * vec
            zd += (speed * road[1, :, ci])[:, None] * vec


class _Tyres:
    """Tyre forces and the unilateral contact of oscillators and multi-DOF vehicles.

    Lift-off (``contact="unilateral"``): after the linear solve of a step, a sample whose
    tyre force ``F_w`` would be tensile gets corrective forces ``lambda_w`` that cancel
    the tyre forces of the wheels in its off set ``S``. ``F`` is linear in the new
    displacements (the Newmark velocity is), ``F = F_lin + G lambda`` with
    ``G[w, w'] = h_w . A^-1 c_w'`` (``h_w`` the gradient of ``F_w``, ``c_w`` the
    corrective load direction, ``A`` the effective matrix), so ``lambda_S`` solves
    ``(I - G_SS) lambda_S = F_lin,S``; ``S`` is updated (a wheel leaves it when its
    ``lambda`` is compressive, joins it when its force turns tensile) until it no longer
    changes. ``G`` is shared by all samples and each distinct off set is factorised once,
    so a sample's result does not depend on its batch.
    """

    def __init__(self, placements, contacts, first, osc_index, blocks, n_q, n_z, speed, a1):
        self.items = []  # (contact index, kind, data)
        for i, place in enumerate(placements):
            if isinstance(place.vehicle, Oscillator):
                self.items.append((first[i], "osc", (place.vehicle, osc_index[i])))
        for wheel in blocks.wheels:
            self.items.append((wheel[0], "tyre", wheel))
        self.active = bool(self.items)
        self.n_q, self.n_z, self.speed, self.a1 = n_q, n_z, speed, a1

    def multi_force(self, ci, z, zd, road, rows) -> np.ndarray:
        """Tyre force of a multi-DOF wheel (compression positive) [N], shape (n_samples,)."""
        for item in self.items:
            if item[0] == ci:
                return self._force(item, z, zd, road, rows)
        raise KeyError(ci)  # pragma: no cover

    def _force(self, item, z, zd, road, rows) -> np.ndarray:
        ci, kind, data = item
        q, qd = z[:, :self.n_q], zd[:, :self.n_q]
        n, nx = rows[ci]
        if np.any(n) or np.any(nx):
            w = _dot_rows(q, n)
            wd = _dot_rows(qd, n) + self.speed * _dot_rows(q, nx)
        else:  # off the deck
            w = wd = np.zeros(z.shape[0])
        r, rd = road[0, :, ci], self.speed * road[1, :, ci]
        if kind == "osc":
            veh, e = data
            return (veh.mass * GRAVITY - veh.stiffness * (z[:, e] - w - r)
                    - veh.damping * (zd[:, e] - wd - rd))
        _, kt, ct, p, g, _ = data
        return p + kt * (w + r - _dot_rows(z, g)) + ct * (wd + rd - _dot_rows(zd, g))

    def _gradient(self, item, rows):
        """``(h, c)``: gradient of the force w.r.t. the new displacements, corrective load."""
        ci, kind, data = item
        n = np.zeros(self.n_z)
        nx = np.zeros(self.n_z)
        n[:self.n_q], nx[:self.n_q] = rows[ci]
        if kind == "osc":
            veh, e = data
            unit = np.zeros(self.n_z)
            unit[e] = 1.0
            return (veh.stiffness + self.a1 * veh.damping) * (n - unit) + (
                veh.damping * self.speed * nx), -unit
        _, kt, ct, _, g, _ = data
        return (kt + self.a1 * ct) * (n - g) + ct * self.speed * nx, n - g

    def release(self, z_new, zd_new, solve, road, rows):
        """Apply lift-off to a step's solution; return it and the off flags (n_samples, n_con)."""
        n_samples, n_w = z_new.shape[0], len(self.items)
        force = np.stack([self._force(it, z_new, zd_new, road, rows) for it in self.items],
                         axis=1)
        off_all = np.zeros((n_samples, rows.shape[0]), dtype=bool)
        need = np.flatnonzero(np.any(force < 0, axis=1))
        if need.size == 0:
            return z_new, off_all
        grads = [self._gradient(it, rows) for it in self.items]
        h = np.array([gr[0] for gr in grads])
        y = solve(np.array([gr[1] for gr in grads]))  # A^-1 c_w, (n_w, n_z)
        coupling = h @ y.T  # G[w, w'] (shared by all samples)
        lam, off = _active_set(force[need], coupling)
        corrected = z_new[need]
        for w in range(n_w):
            corrected += lam[:, w, None] * y[w]
        z_new[need] = corrected
        for w, item in enumerate(self.items):
            off_all[need, item[0]] = off[:, w]
        return z_new, off_all


def _active_set(force: np.ndarray, coupling: np.ndarray, max_iter: int = 50):
    """Corrective forces ``lambda`` (n, n_w) and off sets for tensile ``force`` (n, n_w)."""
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
