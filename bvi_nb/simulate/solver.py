"""One crossing of one or several vehicles over a bridge, for every roughness sample at
once: :func:`crossing` checks the inputs, builds the time grid, assembles the coupled
system (:mod:`.coupling`), marches it (:mod:`.march`) and returns a :class:`Crossing`
(:mod:`.result`). The equations are in the package's docstring (:mod:`bvi_nb.simulate`).
"""


from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np

from .. import validation
from ..outputs import Output, ResolvedOutputs, as_outputs, default_outputs, resolve
from ..roughness import Profiles, TrackProfiles
from ..vehicles import Placement
from . import coupling, march, response
from .coupling import contact_points, front_start, placements, rear_start, snap
from .options import CONTACT_MODELS, CrossingOptions
from .result import Crossing, TensileContactWarning
from .speed import SpeedProfile, exit_travel, travel
from .surface import road_with_features, wheel_roads
from .timestep import _check_dt, _check_vehicle_entries, _default_dt, crossing_bytes

__all__ = ["CONTACT_MODELS", "NEWMARK_BETA", "NEWMARK_GAMMA", "check_wheels_on_deck", "crossing",
           "crossing_options", "path_length"]

NEWMARK_BETA = 0.25
NEWMARK_GAMMA = 0.5


def path_length(bridge, vehicle, *, lane_y: float | None = None, approach: float = 0.0,
                free_time: float = 0.0, speed: float | SpeedProfile | None = None) -> float:
    """Length of road [m] a crossing reads, from the rearmost wheel's start to where the
    foremost wheel is when the march ends.

    The march ends when the rearmost wheel reaches ``x = L`` (plus ``free_time`` [s] at
    ``speed`` [m/s]); the road goes on beyond the deck, so the path is ``L + approach -
    (rearmost entry offset)`` plus the exit: the distance from the rearmost to the
    foremost wheel, plus ``speed * free_time`` (with a :class:`SpeedProfile`, the distance
    travelled in ``free_time``). A roughness profile must be at least this long
    (:func:`crossing` reads it from ``profile.x[0]``).
    """
    validation.bridge("bridge", bridge)
    places = placements(vehicle, lane_y, bridge)
    rear, front = rear_start(places, approach), front_start(places, approach)
    exit_length = front - rear
    if free_time:
        if speed is None:
            raise ValueError("path_length with free_time needs the speed [m/s]")
        free_time = validation.non_negative("free_time", free_time, "s")
        exit_length += exit_travel(speed, float(bridge.length) - rear, free_time,
                                   reach=-front)
    return float(bridge.length - rear + exit_length)


def crossing(
    bridge,
    vehicle,
    *,
    speed: float | SpeedProfile | None = None,
    lane_y: float | None = None,
    profile: Profiles | TrackProfiles | None = None,
    dt: float | None = None,
    n_modes: int | None = None,
    nodes: Sequence[int] | None = None,
    points: Sequence[tuple[float, float]] | None = None,
    outputs: Sequence[Output] | None = None,
    approach: float = 0.0,
    free_time: float = 0.0,
    kinematics: bool = False,
    contact: str = "linear",
    backend: str = "auto",
    static_correction: bool | None = None,
    envelopment=None,
    options: CrossingOptions | None = None,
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
    speed : float or SpeedProfile
        Common speed ``v`` [m/s], > 0, or a speed that varies (a braking or accelerating
        vehicle, :class:`~bvi_nb.simulate.SpeedProfile`: every wheel then reads the road at
        its actual position ``x(t)`` with the rate ``v(t) r'``, a moving mass feels the
        tangential ``v' (N_x q + r')``, and a :class:`~bvi_nb.vehicles.RigidVehicle` with a
        ``cg_height`` the pitch load transfer). Its speed must stay > 0 while a wheel is on
        the deck (:mod:`bvi_nb.simulate.speed`).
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
        Paper-style node numbers to output (w at the node): ``Output("displacement",
        node=k)`` for each.
    points : sequence of (x, y), optional
        Further output points [m] (``y`` ignored on a beam): the displacement there.
    outputs : sequence of bvi_nb.outputs.Output, optional
        What to record, in this order (instead of ``nodes`` / ``points``). With none of the
        three, the output is the displacement at the middle of every span, on the lane.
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
        The march (:mod:`bvi_nb.simulate.march`): the numpy reference or the numba kernel
        (``bvi-nb[fast]``); ``"auto"`` takes the kernel when numba is installed. The two
        agree to rounding.
    static_correction : bool, optional
        The mode-acceleration form of the outputs when modes are truncated
        (:mod:`bvi_nb.simulate.response`): ``None`` (default) on for load effects
        (moments, shears, reactions, strains, plate moments), ``True`` for every
        displacement-level output, ``False`` off. No effect on the full FE model.
    envelopment : float, Envelopment or sequence, optional
        The tyres' contact patch (:mod:`bvi_nb.roughness.envelope`): ``None`` a point
        contact (the paper's model); a length ``L`` [m] > 0 (a moving average over the
        patch) or an :class:`~bvi_nb.roughness.Envelopment` (length and weight) for every
        wheel; or one of these (or ``None``) per wheel, in the order of
        ``Crossing.wheel_axle``. Each wheel reads the road -- the profile with the
        bridge's joints and surface features -- filtered by its patch, whose PSD is
        ``|H(n)|^2 G(n)`` (:func:`~bvi_nb.roughness.envelope_gain`); the first and last
        ``L/2`` of the profile are filtered with the road continued along its end tangent.
        The time step follows the filtered ``f_max``. Moving forces and masses read it
        too.
    options : CrossingOptions, optional
        All of the above but ``profile`` as one value (:mod:`bvi_nb.simulate.options`);
        then the keywords must be left at their defaults.

    Returns
    -------
    Crossing
    """
    opts = crossing_options(options, speed=speed, lane_y=lane_y, dt=dt, n_modes=n_modes,
                            nodes=nodes, points=points, outputs=outputs, approach=approach,
                            free_time=free_time, kinematics=kinematics, contact=contact,
                            backend=backend, static_correction=static_correction,
                            envelopment=envelopment)
    backend = march.resolve_backend(opts.backend)
    places = _checked_inputs(bridge, vehicle, opts, profile)
    profile = _with_bridge_features(bridge, places, profile, opts)
    contacts = contact_points(places)
    roads = wheel_roads(profile, opts.envelopment, len(contacts))
    n_q = bridge.n_dof if opts.n_modes is None else validation.count(
        "n_modes", opts.n_modes, maximum=bridge.n_dof)
    rows = resolve(bridge, opts.outputs or default_outputs(bridge, places[0].lane_y))
    grid = _time_grid(bridge, places, roads, opts, n_q=n_q, n_out=rows.term_owner.size)
    shapes = coupling.contact_shapes(bridge, places, contacts, grid["wheel_x"])
    system = coupling.assemble(
        bridge, places, grid["wheel_x"], n_modes=n_q, dt=grid["dt"], speed=grid["speed"],
        output_rows=response.march_rows(bridge, rows, n_q), shapes=shapes,
        acceleration=grid["acceleration"])
    road = coupling.road_input(roads, places, contacts, grid["wheel_x"],
                               float(bridge.length), grid["rear"],
                               1 if profile is None else profile.n_samples)
    history = march.march(system, road, coupling.initial_state(system, road),
                          unilateral=opts.contact == "unilateral",
                          kinematics=opts.needs_kinematics, backend=backend)
    direct = response.direct_lines(bridge, places, contacts, grid["wheel_x"], rows)
    static = response.static_of(bridge, contacts, shapes, rows, grid["t"].size, direct)
    correction = response.correction_lines(bridge, contacts, shapes, rows, system, n_q,
                                           _corrected(rows, opts))
    info = {"n_dof": bridge.n_dof, "approach": opts.approach,
            "free_time": grid["n_free"] * grid["dt"], "dt_check": grid["dt_info"],
            "backend": backend}
    values = response.output_response(history, rows, direct, correction)
    info["static_correction"] = correction is not None
    return _result(places, contacts, history, road, grid, values, static, rows, n_q, opts,
                   info)


def _with_bridge_features(bridge, places, profile, opts: CrossingOptions):
    """The profile with the bridge's joints and surface features added
    (:mod:`bvi_nb.simulate.surface`)."""
    rear = rear_start(places, opts.approach)
    length, front = float(bridge.length), front_start(places, opts.approach)
    path = (length - rear + front - rear
            + exit_travel(opts.speed, length - rear, opts.free_time, reach=-front))
    return road_with_features(bridge, profile, rear, path)


def _corrected(rows, opts: CrossingOptions) -> np.ndarray:
    """Which outputs take the static correction (:class:`CrossingOptions`)."""
    if opts.static_correction is None:
        return rows.load_effect & rows.static
    return rows.static if opts.static_correction else np.zeros(len(rows), dtype=bool)


_KEYWORD_DEFAULTS = {"speed": None, "lane_y": None, "dt": None, "n_modes": None,
                     "nodes": None, "points": None, "outputs": None, "approach": 0.0,
                     "free_time": 0.0, "kinematics": False, "contact": "linear",
                     "backend": "auto", "static_correction": None, "envelopment": None}


def _is_default(value, default) -> bool:
    if value is default:
        return True
    if default is None or not isinstance(value, int | float | str):
        return False
    return value == default


def crossing_options(options: CrossingOptions | None = None, **keywords) -> CrossingOptions:
    """``options``, or the :class:`CrossingOptions` of the older keywords of
    :func:`crossing` (``speed``, ``lane_y``, ``dt``, ``n_modes``, ``nodes``, ``points``,
    ``outputs``, ``approach``, ``free_time``, ``kinematics``, ``contact``, ``backend``,
    ``static_correction``, ``envelopment``)."""
    if options is not None:
        if not isinstance(options, CrossingOptions):
            raise ValueError(f"options must be a bvi_nb.simulate.CrossingOptions, got "
                             f"{options!r}")
        given = [k for k, v in keywords.items() if not _is_default(v, _KEYWORD_DEFAULTS[k])]
        if given:
            raise ValueError(f"give either options= or the keywords {given}, not both")
        return options
    if keywords.get("speed") is None:
        raise ValueError("speed is required (m/s), or options=CrossingOptions(speed=...)")
    nodes, points = keywords.pop("nodes", None), keywords.pop("points", None)
    keywords["outputs"] = as_outputs(keywords.get("outputs"), nodes=nodes, points=points)
    return CrossingOptions(**keywords)


def _check_wheel_on_deck(bridge, place: Placement, contact) -> None:
    """Refuse a wheel whose track is off the deck, naming the wheel and where it is."""
    y = place.lane_y + contact.lateral
    try:
        bridge.check_lane(y)
    except ValueError:
        side = "right" if contact.lateral < 0 else "left" if contact.lateral > 0 else "centre"
        raise ValueError(
            f"the {side} wheel of axle {contact.axle + 1} of vehicle {place.vehicle.summary()!r} "
            f"(lane_y = {place.lane_y:g} m, the wheel {contact.lateral:+g} m from it) runs "
            f"at y = {y:g} m, off the deck (0 <= y <= {bridge.width:g} m): move the lane "
            f"(lane_y) or narrow the track") from None


def check_wheels_on_deck(bridge, places: list[Placement]) -> None:
    """Refuse placed vehicles (:func:`~bvi_nb.simulate.coupling.placements`) any of whose
    wheels runs off the deck, with a ``ValueError`` naming the wheel, its ``y`` [m] and the
    deck's width; what :func:`crossing` checks before any work."""
    for c in contact_points(places):
        _check_wheel_on_deck(bridge, places[c.vehicle], c)


def _checked_inputs(bridge, vehicle, opts: CrossingOptions, profile) -> list[Placement]:
    """Refuse bad arguments before any heavy work; return the placed vehicles."""
    validation.bridge("bridge", bridge)
    _check_vehicle_entries(vehicle)
    places = placements(vehicle, opts.lane_y, bridge)
    check_wheels_on_deck(bridge, places)
    if profile is not None and not isinstance(profile, Profiles | TrackProfiles):
        raise ValueError("profile must be a bvi_nb.roughness.Profiles or TrackProfiles "
                         "(or None for smooth)")
    if opts.contact == "unilateral" and any(c.kind == "mass" for c in contact_points(places)):
        raise ValueError("contact='unilateral' needs vehicles with a suspension: a MovingMass "
                         "cannot leave the surface in this model")
    n_wheels = len(contact_points(places))
    if isinstance(opts.envelopment, tuple) and len(opts.envelopment) != n_wheels:
        wheel_roads(None, opts.envelopment, n_wheels)  # raises, naming the counts
    return places


def _time_grid(bridge, places, roads, opts: CrossingOptions, *, n_q, n_out) -> dict:
    """Time step (checked), times, vehicle and wheel positions, speed and acceleration of a
    crossing (``speed`` a float and ``acceleration`` ``None`` at a constant speed; ``roads``:
    the road each wheel reads, :func:`~bvi_nb.simulate.surface.wheel_roads`)."""
    dt, approach, free_time = opts.dt, opts.approach, opts.free_time
    length = float(bridge.length)
    rear = rear_start(places, approach)
    motion = travel(opts.speed, length - rear, free_time, reach=-front_start(places, approach))
    speed = motion.max_speed  # for the time step: the highest road frequency
    crossing_time = motion.motion_time
    rough = [p.highest_frequency for p in roads if p is not None and coupling.has_roughness(p)]
    f_road = max(rough) if rough else None
    if dt is None:
        dt = _default_dt(bridge, places, speed, f_road, crossing_time)
    dt = validation.positive("dt", dt, "s")
    contacts = contact_points(places)
    n_samples = 1 if roads[0] is None else roads[0].n_samples
    steps = crossing_time / dt + free_time / dt + 1
    validation.check_memory(
        f"a crossing of {steps:.4g} time steps x {n_samples} samples x {n_q} modes",
        crossing_bytes(steps, n_samples, len(contacts), n_q, n_out, opts.needs_kinematics,
                       n_vehicle_dofs=sum(p.vehicle.n_dof for p in places)),
        hint="check speed, free_time and dt, or use fewer samples per chunk")
    n_cross = int(np.ceil(crossing_time / dt - 1e-9))
    dt = crossing_time / n_cross
    dt_info = _check_dt(dt, places, speed, f_road, bridge.frequencies(n_q))
    n_free = int(round(free_time / dt))
    if crossing_time + n_free * dt > motion.end_time * (1 + 1e-12):  # a profile that ends
        n_free -= 1
    t = np.arange(n_cross + n_free + 1) * dt
    start_x = np.array([p.entry_x - approach for p in places])
    travelled, speeds, rates = motion.state(t)
    positions = start_x[None, :] + travelled[:, None]  # (nt, n_veh)
    # snap rounding noise so the rearmost vehicle is exactly at x = L at the last crossing step
    positions[np.abs(positions - length) < 1e-9 * length] = length
    wheel_x = np.stack([snap(positions[:, c.vehicle] + c.offset, length) for c in contacts],
                       axis=1)  # (nt, n_contacts)
    constant = motion.constant is not None
    return {"dt": float(dt), "t": t, "positions": positions, "wheel_x": wheel_x,
            "rear": rear, "n_free": n_free, "dt_info": dt_info,
            "speed": motion.constant if constant else speeds,
            "acceleration": None if constant else rates}


def _result(places, contacts, history, road, grid, values, static, rows: ResolvedOutputs,
            n_q, opts: CrossingOptions, info) -> Crossing:
    """The :class:`Crossing` of a march's :class:`~bvi_nb.simulate.History`."""
    contact = opts.contact
    start = 0
    n_samples, nt = history.displacement.shape[:2]
    n_veh = len(places)
    contact_force = np.zeros((n_samples, nt, n_veh))
    veh_disp = np.empty_like(contact_force)
    veh_acc = np.empty_like(contact_force)
    dofs, dof_acc = [], []
    first = {}
    for ci, c in enumerate(contacts):
        first.setdefault(c.vehicle, ci)
        contact_force[:, :, c.vehicle] -= history.tyre_force[:, :, ci]
    for i, place in enumerate(places):
        veh, ci = place.vehicle, first[i]
        n_dof = veh.n_dof
        if n_dof:
            veh_disp[:, :, i] = history.vehicle[:, :, start]
            veh_acc[:, :, i] = history.vehicle_acceleration[:, :, start]
        else:
            veh_disp[:, :, i] = history.deck[:, :, ci] + road[:, :, ci, 0]
            veh_acc[:, :, i] = history.contact_acceleration[:, :, ci]
        dofs.append(history.vehicle[:, :, start:start + n_dof])
        dof_acc.append(history.vehicle_acceleration[:, :, start:start + n_dof])
        start += n_dof
    if contact == "linear" and np.any(history.off):
        warnings.warn(
            "a tyre force went tensile (the wheel pulls the deck up) with contact='linear'; "
            "use contact='unilateral' to let wheels lift off", TensileContactWarning,
            stacklevel=1)  # one location: Python's default filter shows it once per session
    return Crossing(
        t=grid["t"], response=values, static_response=static,
        contact_force=contact_force, vehicle_displacement=veh_disp,
        vehicle_acceleration=veh_acc, vehicle_position=grid["positions"],
        output_labels=rows.labels, output_xy=rows.xy, dt=grid["dt"], speed=opts.speed,
        n_modes=n_q, velocity=history.velocity if opts.kinematics else None,
        acceleration=history.acceleration if opts.kinematics else None, info=info,
        tyre_force=history.tyre_force, static_wheel_load=np.array([c.load for c in contacts]),
        wheel_vehicle=np.array([c.vehicle for c in contacts], dtype=int),
        wheel_axle=np.array([c.axle for c in contacts], dtype=int),
        wheel_position=grid["wheel_x"], vehicle_dofs=tuple(dofs),
        vehicle_dof_accelerations=tuple(dof_acc), vehicles=tuple(p.vehicle for p in places),
        wheel_deck_displacement=history.deck, wheel_road=road[:, :, :, 0],
        lift_off=history.off.mean(axis=1), contact=contact, outputs=rows.outputs)

