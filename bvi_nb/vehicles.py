"""Vehicle models crossing the bridge (paper eqs. 5-6), in SI units.

* :class:`MovingForce` -- a constant vertical force (no inertia, no interaction).
* :class:`MovingMass` -- a point mass rigidly following the surface (inertia interaction,
  including the convective terms of a moving contact point).
* :class:`Oscillator` -- the single-DOF "moving oscillator" of eq. (5): a mass on a
  spring-damper whose lower end follows the deck surface plus roughness.

A vehicle placed in a crossing is a :class:`Placement` (vehicle, lane ``y`` and entry
position); :func:`bvi_nb.simulate.crossing` accepts a single vehicle or a list of
``(vehicle, lane_y, entry_x)`` tuples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import validation

__all__ = ["GRAVITY", "MovingForce", "MovingMass", "Oscillator", "Placement", "Vehicle"]

#: Gravitational acceleration [m/s^2].
GRAVITY = 9.81


def _positive(name: str, value: float, unit: str) -> None:
    validation.positive(name, value, unit)


@dataclass(frozen=True)
class MovingForce:
    """A constant downward force moving across the deck.

    Parameters
    ----------
    weight : float
        Magnitude of the downward force [N], > 0.
    """

    weight: float

    def __post_init__(self) -> None:
        _positive("weight", self.weight, "N")


@dataclass(frozen=True)
class MovingMass:
    """A point mass rigidly following the deck surface (and roughness).

    Parameters
    ----------
    mass : float
        Mass [kg], > 0. Its weight ``mass * GRAVITY`` [N] is the static load.
    """

    mass: float

    def __post_init__(self) -> None:
        _positive("mass", self.mass, "kg")

    @property
    def weight(self) -> float:
        """Static load ``m g`` [N]."""
        return self.mass * GRAVITY


@dataclass(frozen=True)
class Oscillator:
    """Single-DOF moving oscillator (paper eq. 5): mass on a spring and damper.

    Parameters
    ----------
    mass : float
        Sprung mass ``m`` [kg], > 0.
    damping : float
        Viscous damping ``c`` [kg/s = N s/m], >= 0.
    stiffness : float
        Spring stiffness ``k`` [N/m], > 0.
    """

    mass: float
    damping: float
    stiffness: float

    def __post_init__(self) -> None:
        _positive("mass", self.mass, "kg")
        _positive("stiffness", self.stiffness, "N/m")
        validation.non_negative("damping", self.damping, "kg/s")

    @property
    def weight(self) -> float:
        """Static load ``m g`` [N]."""
        return self.mass * GRAVITY

    @property
    def natural_frequency(self) -> float:
        """Undamped natural circular frequency ``sqrt(k/m)`` [rad/s]."""
        return float(np.sqrt(self.stiffness / self.mass))

    @property
    def frequency_hz(self) -> float:
        """Undamped natural frequency [Hz]."""
        return self.natural_frequency / (2 * np.pi)

    @property
    def damping_ratio(self) -> float:
        """``c / (2 sqrt(k m))`` [-]."""
        return float(self.damping / (2 * np.sqrt(self.stiffness * self.mass)))


Vehicle = MovingForce | MovingMass | Oscillator


@dataclass(frozen=True)
class Placement:
    """A vehicle in a crossing.

    Parameters
    ----------
    vehicle : MovingForce, MovingMass or Oscillator
    lane_y : float
        Transverse position of its path [m] (ignored on a beam bridge).
    entry_x : float
        Position along the bridge at ``t = 0`` before any approach length is added [m];
        ``<= 0`` (0 = at the left support; negative = behind it, entering later).
    """

    vehicle: Vehicle
    lane_y: float = 0.0
    entry_x: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.vehicle, MovingForce | MovingMass | Oscillator):
            raise ValueError(
                f"vehicle must be a MovingForce, MovingMass or Oscillator, got "
                f"{type(self.vehicle).__name__}")
        if validation.real("entry_x", self.entry_x, "m") > 0:
            raise ValueError(
                f"entry_x must be <= 0 m (vehicles start at or behind the left support, "
                f"with the bridge at rest), got {self.entry_x}")
        validation.real("lane_y", self.lane_y, "m")
