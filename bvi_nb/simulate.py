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
time. :mod:`bvi_nb.coupling` assembles the crossing into plain arrays and
:mod:`bvi_nb.march` marches them: the effective matrix at every step is a block diagonal
(the modal bridge, the vehicles' own matrices) plus one rank-one term per moving mass or
tyre, solved by the Woodbury identity with a small capacitance matrix that does not depend
on the roughness sample. One march therefore carries an ``(n_samples, n_dof)`` block of
states, and a sample's numbers do not depend on how many others share its batch
(bitwise). ``backend`` chooses the numpy reference or the compiled kernel; they give the
same numbers.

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
import weakref
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse.linalg as spla

from . import coupling, march, validation
from .coupling import contact_points, placements, rear_start, rows_in_modes, snap
from .roughness import Profiles, TrackProfiles
from .vehicles import MULTI_DOF, MovingMass, Oscillator, Placement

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


#: Sparse LU of each bridge's stiffness, dropped with the bridge.
_STIFFNESS_LU: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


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
    contacts = contact_points(placements)
    wheel_x = np.stack([snap(positions[:, c.vehicle] + c.offset, bridge.length)
                        for c in contacts], axis=1)
    shapes = coupling.contact_shapes(bridge, placements, contacts, wheel_x)
    return _static(bridge, contacts, shapes, out_dofs, out_values, positions.shape[0])


def _static(bridge, contacts, shapes, out_dofs, out_values, nt: int) -> np.ndarray:
    """:func:`static_response` from the contacts' shape rows (:func:`coupling.contact_shapes`);
    the stiffness's sparse LU is kept per bridge object (:data:`_STIFFNESS_LU`)."""
    rhs = np.zeros((bridge.n_dof, out_dofs.shape[0]))
    for o in range(out_dofs.shape[0]):
        np.add.at(rhs[:, o], out_dofs[o], out_values[o])
    lu = _STIFFNESS_LU.get(bridge)
    if lu is None:  # not in bridge._cache: a SuperLU object cannot be pickled to a worker
        lu = _STIFFNESS_LU[bridge] = spla.splu(bridge.stiffness.tocsc())
    influence = lu.solve(rhs)  # (n_dof, n_out), K symmetric
    static = np.zeros((nt, out_dofs.shape[0]))
    for c, shape in zip(contacts, shapes, strict=True):
        if shape is None:
            continue
        on, d, v = shape[0], shape[1], shape[2]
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
    rear = rear_start(placements(vehicle, lane_y, bridge), approach)
    return float(bridge.length - rear)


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
    """Bytes :func:`crossing` allocates for ``n_steps`` steps, ``n_vehicles`` contacts: the
    contact rows ``(n_contacts, 3, nt, n_modes)``, the road input ``(n_samples, nt,
    n_contacts, 3)`` and the histories (outputs, tyre forces, deck and contact motion,
    vehicle DOFs -- counted as two per contact), 8 bytes each."""
    per_step = (3 * n_vehicles * n_modes + 3 * n_samples * n_vehicles
                + n_samples * n_outputs * (3 if kinematics else 1) + 8 * n_samples * n_vehicles
                + 2 * n_outputs + 2 * n_vehicles + n_vehicles**2 + 1)
    return 8.0 * float(n_steps) * per_step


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
    places = placements(vehicle, lane_y, bridge)
    rear = rear_start(places, approach)
    crossing_time = (bridge.length - rear) / speed
    dt = _default_dt(bridge, places, speed, f_road, crossing_time)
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
    backend: str = "auto",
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
    backend : {"auto", "numpy", "compiled"}
        The march (:mod:`bvi_nb.march`): the numpy reference or the numba kernel
        (``bvi-nb[fast]``); ``"auto"`` takes the kernel when numba is installed. The two
        agree to rounding.

    Returns
    -------
    Crossing
    """
    backend = march.resolve_backend(backend)
    places = _checked_inputs(bridge, vehicle, speed=speed, lane_y=lane_y, profile=profile,
                             approach=approach, free_time=free_time, contact=contact,
                             points=points)
    nodes = _node_numbers(nodes)
    n_q = bridge.n_dof if n_modes is None else validation.count("n_modes", n_modes,
                                                                  maximum=bridge.n_dof)
    grid = _time_grid(bridge, places, profile, speed=float(speed), dt=dt,
                      approach=float(approach), free_time=float(free_time), n_q=n_q,
                      n_out=len(nodes or ()) + (0 if points is None
                                                else len(np.atleast_2d(points))) or 1,
                      kinematics=kinematics)
    labels, out_xy, out_dofs, out_values = _outputs(bridge, nodes, points, places[0].lane_y)
    contacts = contact_points(places)
    shapes = coupling.contact_shapes(bridge, places, contacts, grid["wheel_x"])
    system = coupling.assemble(
        bridge, places, grid["wheel_x"], n_modes=n_q, dt=grid["dt"], speed=float(speed),
        output_rows=rows_in_modes(bridge.modes(n_q), out_dofs, out_values), shapes=shapes)
    road = coupling.road_input(profile, places, contacts, grid["wheel_x"],
                               float(bridge.length), grid["rear"],
                               1 if profile is None else profile.n_samples)
    history = march.march(system, road, coupling.initial_state(system, road),
                          unilateral=contact == "unilateral", kinematics=kinematics,
                          backend=backend)
    static = _static(bridge, contacts, shapes, out_dofs, out_values, grid["t"].size)
    info = {"n_dof": bridge.n_dof, "approach": float(approach),
            "free_time": grid["n_free"] * grid["dt"], "dt_check": grid["dt_info"],
            "backend": backend}
    return _result(places, contacts, history, road, grid, static, labels, out_xy, n_q,
                   float(speed), info, contact)


def _checked_inputs(bridge, vehicle, *, speed, lane_y, profile, approach, free_time,
                    contact, points) -> list[Placement]:
    """Refuse bad arguments before any heavy work; return the placed vehicles."""
    validation.positive("speed", speed, "m/s")
    validation.non_negative("approach", approach, "m")
    validation.non_negative("free_time", free_time, "s")
    if lane_y is not None:
        validation.real("lane_y", lane_y, "m")
    _check_vehicle_entries(vehicle)
    if points is not None:
        for point in np.atleast_2d(np.asarray(points, dtype=object)):
            for coordinate in point:
                validation.real("output point coordinate", coordinate, "m")
    if contact not in CONTACT_MODELS:
        raise ValueError(f"contact must be one of {CONTACT_MODELS}, got {contact!r}")
    places = placements(vehicle, lane_y, bridge)
    for c in contact_points(places):
        bridge.check_lane(places[c.vehicle].lane_y + c.lateral)
    if profile is not None and not isinstance(profile, Profiles | TrackProfiles):
        raise ValueError("profile must be a bvi_nb.roughness.Profiles or TrackProfiles "
                         "(or None for smooth)")
    if contact == "unilateral" and any(isinstance(p.vehicle, MovingMass) for p in places):
        raise ValueError("contact='unilateral' needs vehicles with a suspension: a MovingMass "
                         "cannot leave the surface in this model")
    return places


def _time_grid(bridge, places, profile, *, speed, dt, approach, free_time, n_q, n_out,
               kinematics) -> dict:
    """Time step (checked), times, vehicle and wheel positions of a crossing."""
    length = float(bridge.length)
    rear = rear_start(places, approach)
    crossing_time = (length - rear) / speed
    f_road = None
    if profile is not None and coupling.has_roughness(profile):
        f_road = profile.highest_frequency
    if dt is None:
        dt = _default_dt(bridge, places, speed, f_road, crossing_time)
    dt = validation.positive("dt", dt, "s")
    contacts = contact_points(places)
    n_samples = 1 if profile is None else profile.n_samples
    steps = crossing_time / dt + free_time / dt + 1
    validation.check_memory(
        f"a crossing of {steps:.4g} time steps x {n_samples} samples x {n_q} modes",
        crossing_bytes(steps, n_samples, len(contacts), n_q, n_out, kinematics),
        hint="check speed, free_time and dt, or use fewer samples per chunk")
    n_cross = int(np.ceil(crossing_time / dt - 1e-9))
    dt = crossing_time / n_cross
    dt_info = _check_dt(dt, places, speed, f_road, bridge.frequencies(n_q))
    n_free = int(round(free_time / dt))
    t = np.arange(n_cross + n_free + 1) * dt
    start_x = np.array([p.entry_x - approach for p in places])
    positions = start_x[None, :] + speed * t[:, None]  # (nt, n_veh)
    # snap rounding noise so the rearmost vehicle is exactly at x = L at the last crossing step
    positions[np.abs(positions - length) < 1e-9 * length] = length
    wheel_x = np.stack([snap(positions[:, c.vehicle] + c.offset, length) for c in contacts],
                       axis=1)  # (nt, n_contacts)
    return {"dt": float(dt), "t": t, "positions": positions, "wheel_x": wheel_x,
            "rear": rear, "n_free": n_free, "dt_info": dt_info}


def _result(places, contacts, history, road, grid, static, labels, out_xy, n_q, speed,
            info, contact) -> Crossing:
    """The :class:`Crossing` of a march's :class:`~bvi_nb.march.History`."""
    start = 0
    n_samples, nt = history.displacement.shape[:2]
    n_veh = len(places)
    contact_force = np.zeros((n_samples, nt, n_veh))
    veh_disp = np.empty_like(contact_force)
    veh_acc = np.empty_like(contact_force)
    dofs = []
    first = {}
    for ci, c in enumerate(contacts):
        first.setdefault(c.vehicle, ci)
        contact_force[:, :, c.vehicle] -= history.tyre_force[:, :, ci]
    for i, place in enumerate(places):
        veh, ci = place.vehicle, first[i]
        n_dof = veh.n_dof if isinstance(veh, MULTI_DOF) else int(isinstance(veh, Oscillator))
        if n_dof:
            veh_disp[:, :, i] = history.vehicle[:, :, start]
            veh_acc[:, :, i] = history.vehicle_acceleration[:, :, start]
        else:
            veh_disp[:, :, i] = history.deck[:, :, ci] + road[:, :, ci, 0]
            veh_acc[:, :, i] = history.contact_acceleration[:, :, ci]
        dofs.append(history.vehicle[:, :, start:start + n_dof])
        start += n_dof
    if contact == "linear" and np.any(history.off):
        warnings.warn(
            "a tyre force went tensile (the wheel pulls the deck down) with contact='linear'; "
            "use contact='unilateral' to let wheels lift off", TensileContactWarning,
            stacklevel=1)  # one location: Python's default filter shows it once per session
    return Crossing(
        t=grid["t"], displacement=history.displacement, static=static,
        contact_force=contact_force, vehicle_displacement=veh_disp,
        vehicle_acceleration=veh_acc, vehicle_position=grid["positions"],
        output_labels=labels, output_xy=out_xy, dt=grid["dt"], speed=speed, n_modes=n_q,
        velocity=history.velocity, acceleration=history.acceleration, info=info,
        tyre_force=history.tyre_force, static_wheel_load=np.array([c.load for c in contacts]),
        wheel_vehicle=np.array([c.vehicle for c in contacts], dtype=int),
        wheel_axle=np.array([c.axle for c in contacts], dtype=int),
        wheel_position=grid["wheel_x"], vehicle_dofs=tuple(dofs),
        lift_off=history.off.mean(axis=1), contact=contact)
