"""The vehicles' speed along the road: a constant, or a profile over time or distance.

``speed=`` of :func:`~bvi_nb.simulate.crossing` (and :class:`CrossingOptions.speed
<bvi_nb.simulate.CrossingOptions>`, :func:`bvi_nb.montecarlo.run`) is a number ``v``
[m/s] or a :class:`SpeedProfile`: a braking or accelerating vehicle. Every vehicle of a
crossing moves with it (a convoy brakes together).

Motion
------
A :class:`SpeedProfile` is a motion of piecewise-constant acceleration: knots ``t_k`` [s]
with speeds ``v_k`` [m/s], the speed linear in time between them, so on ``[t_k, t_k+1]``

    s(t) = s_k + v_k (t - t_k) + a_k (t - t_k)^2 / 2,  v(t) = v_k + a_k (t - t_k),  a(t) = a_k

with ``a_k = (v_k+1 - v_k) / (t_k+1 - t_k)`` [m/s^2] (negative when braking) and ``s`` the
distance travelled since ``t = 0`` [m]. :meth:`SpeedProfile.from_distance` gives the
speeds at distances instead: between two of them the acceleration is constant too (``v^2``
linear in distance, ``a = (v_1^2 - v_0^2) / (2 dx)``, the segment lasting ``2 dx / (v_0 +
v_1)``), so both are the same kind of motion. At a knot the acceleration is the next
segment's. After the last knot (``after``): ``"end"`` -- the profile ends, and a crossing
that lasts longer is refused (no silent extrapolation); ``"hold"`` -- the last speed is
kept; ``"extend"`` -- the last acceleration goes on (:meth:`~SpeedProfile.constant_acceleration`
of an accelerating vehicle). A vehicle whose last speed is 0 stands still after it.

Distances are travelled distances from ``t = 0``, the same for every vehicle: with
``approach=A`` and a vehicle entering at ``entry_x = 0`` its front axle is on the left
support after ``A`` m. The march at each step uses the actual ``s(t)``, ``v(t)`` and
``a(t)``: a wheel reads the road at ``x(t)`` and its rate ``v(t) r'(x(t))``
(:mod:`bvi_nb.simulate.system`).

The end of a crossing
---------------------
The march ends when the rearmost wheel leaves the deck (``x = L``), as at a constant speed,
plus ``free_time`` [s]. The speed must stay above 0 from the moment the foremost wheel
reaches the deck until the rearmost one leaves it: a profile that stops the vehicles (or
lets them stand) before that is refused, its message naming ``speed``; over the approach and
the free time after, a stop is allowed.

What changes with the speed
---------------------------
The road input (``r`` at ``x(t)``, its rate ``v(t) r'``), the convective terms of every
contact (``v(t)``), a moving mass's tangential acceleration ``v' (N_x q + r')``, and a
:class:`~bvi_nb.vehicles.RigidVehicle`'s pitch load transfer ``m v' h / L`` (its
``cg_height``; in the initial equilibrium too). The quasi-static response
(``Crossing.static_response``, the DAF's denominator) is that of the static wheel loads at
the actual positions, without the load transfer. The time step is set by the largest speed
of the crossing (:func:`bvi_nb.simulate.default_dt`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .. import validation

__all__ = ["AFTER", "SpeedProfile", "Travel", "checked_speed", "exit_travel", "speed_record",
           "travel"]

#: What a :class:`SpeedProfile` does after its last knot.
AFTER = ("end", "hold", "extend")


def _speeds(name: str, value) -> np.ndarray:
    out = validation.reals(name, value, min_length=2, unit="m/s")
    if np.any(out < 0):
        raise ValueError(f"{name} must be >= 0 m/s (a vehicle does not reverse), got "
                         f"{out[out < 0][0]!r} m/s")
    return out


def _knots(name: str, value, unit: str) -> np.ndarray:
    out = validation.reals(name, value, min_length=2, unit=unit)
    if out[0] != 0.0:
        raise ValueError(f"{name} must start at 0 {unit} (t = 0 of the crossing), got "
                         f"{out[0]!r} {unit}")
    if np.any(np.diff(out) <= 0):
        raise ValueError(f"{name} must be strictly increasing, got {out.tolist()}")
    return out


def _finite_time(seconds: float, name: str, value: float, unit: str) -> float:
    """A knot time [s] of a profile, refused by the argument that makes it overflow."""
    if not np.isfinite(seconds):
        raise ValueError(f"{name} = {value!r} {unit} gives a profile longer than a float "
                         f"can hold (a knot at {seconds} s); give a larger |{name}|")
    return float(seconds)


@dataclass(frozen=True, eq=False)
class SpeedProfile:
    """The common speed of the vehicles over time (see the module docstring).

    Parameters
    ----------
    time : sequence of float
        Knots ``t_k`` [s]: ``0`` first, strictly increasing.
    speed : sequence of float
        Speeds ``v_k`` [m/s] at the knots, >= 0 (not all 0); linear in time between them.
    after : {"end", "hold", "extend"}
        After the last knot: the profile ends, keeps its last speed, or keeps its last
        acceleration (not for a decelerating last segment, which would reverse).

    Examples
    --------
    >>> SpeedProfile.constant_acceleration(25.0, -4.0).state([0.0, 1.0])[1]
    array([25., 21.])
    """

    time: np.ndarray
    speed: np.ndarray
    after: str = "end"

    def __post_init__(self) -> None:
        time = _knots("time", self.time, "s")
        speed = _speeds("speed", self.speed)
        if speed.size != time.size:
            raise ValueError(f"speed must have one value per time ({time.size}), got "
                             f"{speed.size}")
        if not np.any(speed > 0):
            raise ValueError("speed must be > 0 m/s somewhere (the vehicles never move)")
        after = validation.one_of("after", self.after, AFTER)
        if after == "extend" and speed[-1] < speed[-2]:
            raise ValueError("after='extend' needs a last segment that does not decelerate "
                             "(the speed would go negative); use 'hold' or a knot at v = 0")
        object.__setattr__(self, "time", time)
        object.__setattr__(self, "speed", speed)
        object.__setattr__(self, "after", after)

    @classmethod
    def constant_acceleration(cls, v0: float, a: float) -> SpeedProfile:
        """Speed ``v0`` [m/s] (> 0) at ``t = 0`` and a constant acceleration ``a`` [m/s^2]
        (< 0 braking): ``s = v0 t + a t^2 / 2``. A braking vehicle stops at ``t = v0/|a|``
        and stands there (a crossing in which that happens on the deck is refused)."""
        v0 = validation.positive("v0", v0, "m/s")
        a = validation.real("a", a, "m/s^2")
        if a < 0:
            return cls([0.0, _finite_time(v0 / -a, "a", a, "m/s^2")], [v0, 0.0], after="hold")
        return cls([0.0, 1.0], [v0, v0 + a], after="extend" if a > 0 else "hold")

    @classmethod
    def from_time(cls, t, v, *, after: str = "end") -> SpeedProfile:
        """The speeds ``v`` [m/s] at times ``t`` [s] (``t[0] = 0``), linear in time between
        them (``after`` as in the class)."""
        return cls(t, v, after=after)

    @classmethod
    def from_distance(cls, x, v, *, after: str = "end") -> SpeedProfile:
        """The speeds ``v`` [m/s] at travelled distances ``x`` [m] (``x[0] = 0``), each
        segment at constant acceleration (``v^2`` linear in ``x``); ``after`` as in the
        class."""
        x = _knots("x", x, "m")
        v = _speeds("v", v)
        if v.size != x.size:
            raise ValueError(f"v must have one value per x ({x.size}), got {v.size}")
        pair = v[:-1] + v[1:]
        if np.any(pair <= 0):
            k = int(np.flatnonzero(pair <= 0)[0])
            raise ValueError(f"v is 0 at both x = {x[k]:g} and {x[k + 1]:g} m: a vehicle at "
                             f"rest does not travel between them")
        return cls(np.concatenate([[0.0], np.cumsum(2.0 * np.diff(x) / pair)]), v,
                   after=after)

    @classmethod
    def braking(cls, v0: float, deceleration: float, *, start: float = 0.0,
                final_speed: float = 0.0) -> SpeedProfile:
        """Constant ``v0`` [m/s] over the first ``start`` m, then a constant
        ``deceleration`` [m/s^2] (> 0) down to ``final_speed`` [m/s] (default 0: to a
        stop), held after."""
        v0 = validation.positive("v0", v0, "m/s")
        rate = validation.positive("deceleration", deceleration, "m/s^2")
        final = validation.non_negative("final_speed", final_speed, "m/s")
        if final >= v0:
            raise ValueError(f"final_speed must be below v0 = {v0:g} m/s when braking, got "
                             f"{final_speed!r}")
        return cls._ramp(v0, rate, final, validation.non_negative("start", start, "m"),
                         "deceleration")

    @classmethod
    def accelerating(cls, v0: float, acceleration: float, final_speed: float, *,
                     start: float = 0.0) -> SpeedProfile:
        """Constant ``v0`` [m/s] (>= 0; 0 needs ``start = 0``) over the first ``start`` m,
        then a constant ``acceleration`` [m/s^2] (> 0) up to ``final_speed`` [m/s], held
        after."""
        v0 = validation.non_negative("v0", v0, "m/s")
        rate = validation.positive("acceleration", acceleration, "m/s^2")
        final = validation.positive("final_speed", final_speed, "m/s")
        if final <= v0:
            raise ValueError(f"final_speed must be above v0 = {v0:g} m/s when accelerating, "
                             f"got {final_speed!r}")
        start = validation.non_negative("start", start, "m")
        if v0 == 0 and start > 0:
            raise ValueError(f"start must be 0 m for a vehicle starting at rest (v0 = 0), got "
                             f"{start!r}")
        return cls._ramp(v0, rate, final, start, "acceleration")

    @classmethod
    def _ramp(cls, v0: float, rate: float, final: float, start: float,
              rate_name: str) -> SpeedProfile:
        """Cruise at ``v0`` for ``start`` m, then change to ``final`` at ``rate`` [m/s^2]
        (the argument ``rate_name``)."""
        cruise = 0.0 if start == 0 else _finite_time(start / v0, "v0", v0, "m/s")
        t = [0.0] if cruise == 0 else [0.0, cruise]  # a start below a float's resolution: 0
        v = [v0] if cruise == 0 else [v0, v0]
        ramp = _finite_time(t[-1] + abs(final - v0) / rate, rate_name, rate, "m/s^2")
        if ramp <= t[-1]:
            raise ValueError(f"{rate_name} = {rate!r} m/s^2 changes the speed from {v0:g} to "
                             f"{final:g} m/s in less time than a float resolves; give a "
                             f"smaller {rate_name}")
        return cls(t + [ramp], v + [final], after="hold")

    @cached_property
    def _segments(self) -> tuple[np.ndarray, np.ndarray]:
        """Distance at each knot [m] and acceleration of each segment [m/s^2], with the one
        after the last knot appended."""
        dt = np.diff(self.time)
        accel = np.diff(self.speed) / dt
        distance = np.concatenate([[0.0], np.cumsum(0.5 * (self.speed[:-1] + self.speed[1:])
                                                   * dt)])
        tail = accel[-1] if self.after == "extend" else 0.0
        return distance, np.append(accel, tail)

    @property
    def end_time(self) -> float:
        """Time [s] up to which the profile says how the vehicles move (``inf`` if it holds
        or extends, or ends at rest)."""
        return np.inf if self.after != "end" or self.speed[-1] == 0 else float(self.time[-1])

    @property
    def constant_speed(self) -> float | None:
        """The speed [m/s] if it is the same at every knot and after, else ``None``."""
        same = np.all(self.speed == self.speed[0])
        return float(self.speed[0]) if same else None

    def state(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Distance travelled [m], speed [m/s] and acceleration [m/s^2] at times ``t`` [s]
        (>= 0, within :attr:`end_time`)."""
        t = np.asarray(t, dtype=float)
        if np.any(t < 0) or np.any(t > self.end_time * (1 + 1e-12)):
            raise ValueError(f"t must lie in [0, {self.end_time:g}] s, the times this speed "
                             f"profile covers")
        distance, accel = self._segments
        k = np.clip(np.searchsorted(self.time, t, side="right") - 1, 0, self.time.size - 1)
        a = accel[k]
        tau = t - self.time[k]
        return (distance[k] + self.speed[k] * tau + 0.5 * a * tau**2,
                self.speed[k] + a * tau, a)

    def time_at(self, distance: float) -> float:
        """Time [s] at which the vehicles have travelled ``distance`` [m] (``inf`` if they
        come to rest before, ``nan`` if the profile ends before)."""
        knots, accel = self._segments
        if distance <= 0:
            return 0.0
        k = int(np.searchsorted(knots, distance, side="left")) - 1
        last = k >= self.time.size - 1
        if last and (self.speed[-1] == 0 and accel[-1] == 0):
            return np.inf
        if last and self.after == "end":
            return np.nan
        k = min(k, self.time.size - 1)
        rest, v, a = distance - knots[k], self.speed[k], accel[k]
        if v * v + 2 * a * rest < 0:  # comes to rest within the segment
            return np.inf
        return float(self.time[k] + 2 * rest / (v + np.sqrt(v * v + 2 * a * rest)))

    def speed_range(self, t0: float, t1: float) -> tuple[float, float]:
        """The smallest and largest speed [m/s] over ``[t0, t1]`` [s] (the speed is linear
        between knots, so they are at the ends or at knots)."""
        inside = self.time[(self.time > t0) & (self.time < t1)]
        v = self.state(np.concatenate([[t0, min(t1, self.end_time)], inside]))[1]
        return float(v.min()), float(v.max())

    def to_dict(self) -> dict:
        """A JSON record: ``{"time": [...], "speed": [...], "after": str}``."""
        return {"time": self.time.tolist(), "speed": self.speed.tolist(), "after": self.after}

    def __repr__(self) -> str:
        return (f"SpeedProfile(time={self.time.tolist()}, speed={self.speed.tolist()}, "
                f"after={self.after!r})")


def checked_speed(value):
    """``value`` as a float > 0 [m/s] or a :class:`SpeedProfile` (``ValueError`` naming
    ``speed`` otherwise)."""
    if isinstance(value, SpeedProfile):
        return value
    if not isinstance(value, bool) and hasattr(value, "__len__"):
        raise ValueError(f"speed must be a number > 0 [m/s] or a simulate.SpeedProfile "
                         f"(SpeedProfile.from_time(t, v) for arrays), got {value!r}")
    return validation.positive("speed", value, "m/s")


def speed_record(speed) -> float | dict:
    """``speed`` for a JSON record (a float as is, a profile as :meth:`SpeedProfile.to_dict`)."""
    return speed.to_dict() if isinstance(speed, SpeedProfile) else speed


@dataclass(frozen=True)
class Travel:
    """How the vehicles of a crossing move (:func:`travel`).

    Attributes
    ----------
    constant : float or None
        The speed [m/s] if it is constant (a number, or a profile with one speed).
    motion_time : float
        When the rearmost wheel reaches ``x = L`` [s].
    end_time : float
        ``motion_time + free_time`` [s].
    max_speed : float
        The largest speed over ``[0, end_time]`` [m/s].
    profile : SpeedProfile or None
        The profile, ``None`` for a constant speed.
    """

    constant: float | None
    motion_time: float
    end_time: float
    max_speed: float
    profile: SpeedProfile | None

    def state(self, t: np.ndarray):
        """Distance [m], speed [m/s] and acceleration [m/s^2] at times ``t`` [s]."""
        t = np.asarray(t, dtype=float)
        if self.constant is not None:
            return self.constant * t, np.full(t.size, self.constant), np.zeros(t.size)
        return self.profile.state(t)


def travel(speed, distance: float, free_time: float = 0.0, *, reach: float = 0.0) -> Travel:
    """The motion of a crossing whose rearmost wheel has ``distance`` [m] to go to ``x = L``
    and whose foremost wheel ``reach`` [m] to the left support ``x = 0``.

    Refused (``ValueError`` naming ``speed``): a profile that does not cover the crossing
    and ``free_time`` [s], or whose speed is 0 at some time between the foremost wheel's
    arrival on the deck and the rearmost wheel's departure.
    """
    speed = checked_speed(speed)
    if not isinstance(speed, SpeedProfile):
        return Travel(speed, distance / speed, distance / speed + free_time, speed, None)
    leave = speed.time_at(distance)
    if np.isnan(leave) or leave + free_time > speed.end_time * (1 + 1e-12):
        raise ValueError(
            f"speed: the profile ends at t = {speed.end_time:g} s, but the crossing lasts "
            f"{'longer' if np.isnan(leave) else f'{leave + free_time:g} s'} (the rearmost "
            f"wheel has {distance:g} m to go to the end of the deck, plus free_time = "
            f"{free_time:g} s): give speeds up to then, or after='hold'")
    enter = speed.time_at(max(reach, 0.0))
    if leave == np.inf or enter == np.inf:
        stop = _rest_distance(speed)
        raise ValueError(
            f"speed: the profile brings the vehicles to rest after {stop:g} m, before the "
            f"rearmost wheel leaves the bridge ({distance:g} m to go): the speed must stay "
            f"> 0 m/s while a wheel is on the deck")
    slowest = speed.speed_range(enter, leave)[0]
    if slowest <= 0:
        raise ValueError(f"speed: the profile's speed reaches {slowest:g} m/s between t = "
                         f"{enter:g} and {leave:g} s, while a wheel is on the deck: it must "
                         f"stay > 0 m/s there")
    constant = speed.constant_speed
    motion = distance / constant if constant is not None else leave
    return Travel(constant, motion, motion + free_time,
                  speed.speed_range(0.0, motion + free_time)[1], speed)


def _rest_distance(profile: SpeedProfile) -> float:
    """Distance [m] at which a profile first comes to rest for good."""
    distance, accel = profile._segments
    for k in range(profile.time.size):
        v, a = profile.speed[k], accel[k]
        if a < 0 and (k == profile.time.size - 1 or profile.speed[k + 1] == 0):
            return float(distance[k] + v * v / (-2 * a))
        if v == 0 and a == 0:
            return float(distance[k])
    return float(distance[-1])


def exit_travel(speed, distance: float, free_time: float, *, reach: float = 0.0) -> float:
    """Distance [m] the vehicles travel during ``free_time`` [s] after the rearmost wheel has
    gone ``distance`` [m] (to ``x = L``; the foremost one ``reach`` [m] to ``x = 0``, as in
    :func:`travel`): ``v free_time`` at a constant speed."""
    motion = travel(speed, distance, free_time, reach=reach)
    if motion.constant is not None:
        return motion.constant * free_time
    return float(motion.state(motion.end_time)[0]) - distance
