"""Local defects added to a road profile: bump, pothole, step, joint gap, settlement ramp.

Each defect is a small frozen dataclass with its dimensions in m; :func:`add_defects` adds
their elevation ``r(s)`` [m] and slope ``r'(s)`` [-] to every sample of a profile (or of
both wheel tracks) on its own grid and returns new profiles. Positions ``s`` are on the
profile's own axis ``x`` [m]. Shapes (``u = s - x``):

* :class:`Bump` (centre ``x``, ``length`` L, ``height`` h > 0) and :class:`Pothole` (the
  same with depth d > 0 downward): the raised cosine
  ``r = +-(h/2)(1 + cos(2 pi u / L))``, ``r' = -+(pi h / L) sin(2 pi u / L)`` for
  ``|u| <= L/2``, zero outside; continuous in elevation and slope, with a jump of curvature
  ``+-2 pi^2 h / L^2`` at both ends. Highest frequency taken as ``3/L``: beyond it the
  shape's amplitude spectrum ``(h L/2) |sinc(f L) / (1 - (f L)^2)|`` stays below
  ``1/(24 pi)`` = 1.3 % of its peak (tested).
* :class:`Step` (at ``x``, ``height`` h of either sign): ``r = h`` for ``s > x``, 0
  before; ``r' = 0``.
* :class:`JointGap` (centre ``x``, ``width`` g, ``depth`` d > 0): ``r = -d`` for
  ``-g/2 < u <= g/2``, ``r' = 0``: an open expansion joint that a point contact drops into
  (a tyre bridges it: :func:`~bvi_nb.simulate.crossing`'s ``envelopment=`` filters the road a
  wheel reads, :mod:`.envelope`).
* :class:`SettlementRamp` (abutment at ``x``, ``length`` L, ``depth`` d > 0): the settled
  approach slab, ``r = -d (u + L)/L`` for ``-L <= u <= 0`` (``side="approach"``: the road
  sinks linearly towards the abutment), 0 elsewhere, so the surface steps back up by
  ``d`` onto the deck just after ``x``; ``side="exit"`` mirrors it: 0 up to ``x``, a step
  down by ``d`` just after it, then ``r = -d (L - u)/L`` for ``0 < u <= L``. The slope is
  ``-d/L`` (approach) or ``+d/L`` (exit) on the ramp; at a grid point on the ramp's far end
  it is the mean of the two sides, half that.

Jumps on a grid
---------------
A step, a gap's walls and a ramp's step are jumps. On the grid a jump of ``h`` at ``p``
is the difference between the points ``s <= p`` (the level before) and ``s > p`` (the level
after), with nothing added to the slopes there, so the profile's cubic
Hermite interpolant (:meth:`Profiles.at`) rises by ``h`` inside the one cell that holds
``p`` along a cubic with zero end slopes (mean slope ``h/dx``, largest ``1.5 h/dx``): the
jump is resolved at the grid's spacing, and refining the grid sharpens it. Its highest
frequency is taken as ``1/dx`` (the inverse of the rise), and the returned profile's
``f_max`` is the largest of the input's :attr:`~Profiles.highest_frequency` and its
defects', so the solver's time-step check sees the rise. A gap must span at least two
cells, a bump or pothole at least four, or they are refused (the grid would not hold them).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .. import validation
from .profiles import Profiles
from .tracks import TrackProfiles

__all__ = ["Bump", "JointGap", "Pothole", "SettlementRamp", "Step", "add_defects"]


def _real(owner: str, name: str, value: object) -> float:
    return validation.real(f"{owner}.{name}", value, "m")


def _positive(owner: str, name: str, value: object) -> float:
    return validation.positive(f"{owner}.{name}", value, "m")


def _cosine(u: np.ndarray, length: float, amplitude: float) -> tuple[np.ndarray, np.ndarray]:
    """Raised cosine of ``length`` and peak ``amplitude`` centred at ``u = 0``."""
    inside = np.abs(u) <= 0.5 * length
    phase = 2.0 * np.pi * u / length
    r = np.where(inside, 0.5 * amplitude * (1.0 + np.cos(phase)), 0.0)
    slope = np.where(inside, -np.pi * amplitude / length * np.sin(phase), 0.0)
    return r, slope


class _CosineShape:
    """What a bump and a pothole share: no jumps, a smooth cosine of ``length`` [m]."""

    length: float

    def jumps(self) -> list[tuple[float, float]]:
        """Jumps ``(position [m], height [m])``: none."""
        return []

    def highest_frequency(self, dx: float) -> float:
        """``3 / length`` [cycle/m]."""
        return 3.0 / self.length

    def smallest_feature(self) -> float:
        """Length the grid must resolve with 4 cells [m]."""
        return self.length / 4.0


@dataclass(frozen=True)
class Bump(_CosineShape):
    """A cosine bump: centre ``x`` [m], ``length`` [m] > 0, ``height`` [m] > 0."""

    x: float
    length: float
    height: float

    def __post_init__(self) -> None:
        _real("Bump", "x", self.x)
        _positive("Bump", "length", self.length)
        _positive("Bump", "height", self.height)

    def part(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Elevation [m] and slope [-] at positions ``s`` [m] (module docstring)."""
        return _cosine(np.asarray(s, dtype=float) - self.x, self.length, self.height)


@dataclass(frozen=True)
class Pothole(_CosineShape):
    """A cosine pothole: centre ``x`` [m], ``length`` [m] > 0, ``depth`` [m] > 0 (down)."""

    x: float
    length: float
    depth: float

    def __post_init__(self) -> None:
        _real("Pothole", "x", self.x)
        _positive("Pothole", "length", self.length)
        _positive("Pothole", "depth", self.depth)

    def part(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Elevation [m] and slope [-] at positions ``s`` [m] (module docstring)."""
        return _cosine(np.asarray(s, dtype=float) - self.x, self.length, -self.depth)


@dataclass(frozen=True)
class Step:
    """A step (jump) of ``height`` [m] (either sign, non-zero) at ``x`` [m]."""

    x: float
    height: float

    def __post_init__(self) -> None:
        _real("Step", "x", self.x)
        if _real("Step", "height", self.height) == 0.0:
            raise ValueError("Step.height must be non-zero [m], got 0")

    def part(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Elevation [m] (``height`` for ``s > x``) and slope (0) at ``s`` [m]."""
        s = np.asarray(s, dtype=float)
        return np.where(s > self.x, float(self.height), 0.0), np.zeros_like(s)

    def jumps(self) -> list[tuple[float, float]]:
        """``[(x, height)]``."""
        return [(float(self.x), float(self.height))]

    def highest_frequency(self, dx: float) -> float:
        """``1 / dx`` [cycle/m]: the rise within one cell."""
        return 1.0 / dx

    def smallest_feature(self) -> float:
        """Nothing to resolve [m]."""
        return 0.0


@dataclass(frozen=True)
class JointGap:
    """An open joint: centre ``x`` [m], ``width`` [m] > 0, ``depth`` [m] > 0."""

    x: float
    width: float
    depth: float

    def __post_init__(self) -> None:
        _real("JointGap", "x", self.x)
        _positive("JointGap", "width", self.width)
        _positive("JointGap", "depth", self.depth)

    def part(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Elevation [m] (``-depth`` inside the gap) and slope (0) at ``s`` [m]."""
        u = np.asarray(s, dtype=float) - self.x
        half = 0.5 * self.width
        return np.where((u > -half) & (u <= half), -float(self.depth), 0.0), np.zeros_like(u)

    def jumps(self) -> list[tuple[float, float]]:
        """The two walls: down by ``depth`` at ``x - width/2``, up at ``x + width/2``."""
        half = 0.5 * self.width
        return [(self.x - half, -float(self.depth)), (self.x + half, float(self.depth))]

    def highest_frequency(self, dx: float) -> float:
        """``1 / dx`` [cycle/m]: the walls rise within one cell."""
        return 1.0 / dx

    def smallest_feature(self) -> float:
        """The width must hold 2 cells: ``width / 2`` [m] (a quarter of it, over 4)."""
        return self.width / 2.0


@dataclass(frozen=True)
class SettlementRamp:
    """A settled approach (or exit) slab meeting the deck at ``x`` [m] with a step.

    ``length`` [m] > 0 of the linear ramp, ``depth`` [m] > 0 of the settlement at the
    abutment, ``side`` ``"approach"`` (ramp before ``x``) or ``"exit"`` (ramp after ``x``).
    """

    x: float
    length: float
    depth: float
    side: str = "approach"

    def __post_init__(self) -> None:
        _real("SettlementRamp", "x", self.x)
        _positive("SettlementRamp", "length", self.length)
        _positive("SettlementRamp", "depth", self.depth)
        if self.side not in ("approach", "exit"):
            raise ValueError(f"SettlementRamp.side must be 'approach' or 'exit', got "
                             f"{self.side!r}")

    def part(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Elevation [m] and slope [-] at ``s`` [m], the step included (module docstring)."""
        u = np.asarray(s, dtype=float) - self.x
        length, depth = float(self.length), float(self.depth)
        if self.side == "approach":
            on = (u >= -length) & (u <= 0.0)
            r = np.where(on, -depth * (u + length) / length, 0.0)
            slope = np.where(on, -depth / length, 0.0)
            far = u == -length
        else:
            on = (u > 0.0) & (u <= length)
            r = np.where(on, -depth * (length - u) / length, 0.0)
            slope = np.where(on, depth / length, 0.0)
            far = u == length
        return r, np.where(far, 0.5 * slope, slope)  # a grid point on the far end

    def jumps(self) -> list[tuple[float, float]]:
        """The step just after ``x``: up by ``depth`` (approach) or down (exit)."""
        return [(float(self.x), self.depth if self.side == "approach" else -self.depth)]

    def highest_frequency(self, dx: float) -> float:
        """``1 / dx`` [cycle/m]: the step rises within one cell."""
        return 1.0 / dx

    def smallest_feature(self) -> float:
        """The ramp must hold 4 cells: ``length / 4`` [m]."""
        return self.length / 4.0


_DEFECTS = (Bump, Pothole, Step, JointGap, SettlementRamp)


def _start(defect) -> float:
    """Where a defect begins along the road [m]: the first point its elevation differs."""
    if isinstance(defect, Bump | Pothole):
        return float(defect.x) - 0.5 * float(defect.length)
    if isinstance(defect, JointGap):
        return float(defect.x) - 0.5 * float(defect.width)
    if isinstance(defect, SettlementRamp) and defect.side == "approach":
        return float(defect.x) - float(defect.length)
    return float(defect.x)


def _add_to(profile: Profiles, defects: Sequence) -> Profiles:
    x = profile.x
    dx = float(np.min(np.diff(x)))
    extra = np.zeros(x.size)
    extra_slope = np.zeros(x.size)
    f_max = profile.highest_frequency
    for defect in defects:
        if 0.0 < defect.smallest_feature() < dx * (1 - 1e-9):
            raise ValueError(f"{defect!r} is too small for the profile's grid dx = {dx:g} m "
                             f"(see bvi_nb.roughness.defects): use a finer grid")
        for position, _ in defect.jumps():
            if not x[0] <= position < x[-1]:
                raise ValueError(f"{defect!r} has a jump at {position:g} m outside the "
                                 f"profile {x[0]:g}..{x[-1]:g} m")
        if _start(defect) < x[0] - 1e-9 * max(1.0, abs(x[0])):
            raise ValueError(f"{defect!r} starts at {_start(defect):g} m, before the profile's "
                             f"start {x[0]:g} m: only part of it would be added")
        r, slope = defect.part(x)
        extra += r
        extra_slope += slope
        f_max = max(f_max, defect.highest_frequency(dx))
    return Profiles(x, profile.elevation + extra, profile.slope + extra_slope, f_max=f_max)


def add_defects(profiles: Profiles | TrackProfiles, defects: Sequence, *,
                tracks: str = "both") -> Profiles | TrackProfiles:
    """Add local defects to every sample of a profile set (module docstring).

    Parameters
    ----------
    profiles : Profiles or TrackProfiles
        Sampled, measured or smooth (:meth:`Profiles.smooth`) profiles; not changed.
    defects : sequence
        :class:`Bump`, :class:`Pothole`, :class:`Step`, :class:`JointGap`,
        :class:`SettlementRamp` (any number, superposed).
    tracks : {"both", "left", "right"}
        For :class:`TrackProfiles`: which tracks get the defects (a joint spans the deck:
        ``"both"``).

    Returns
    -------
    Profiles or TrackProfiles
        New profiles with the defects' elevation and slope added and ``f_max`` raised to
        the defects' highest frequency where that is higher.
    """
    if isinstance(defects, _DEFECTS) or not isinstance(defects, Sequence):
        raise ValueError(f"defects must be a list of defects (Bump, Pothole, Step, JointGap, "
                         f"SettlementRamp), got {defects!r}")
    for d in defects:
        if not isinstance(d, _DEFECTS):
            raise ValueError(f"defects must hold Bump, Pothole, Step, JointGap or "
                             f"SettlementRamp, got {d!r} ({type(d).__name__})")
    if tracks not in ("both", "left", "right"):
        raise ValueError(f"tracks must be 'both', 'left' or 'right', got {tracks!r}")
    if isinstance(profiles, TrackProfiles):
        left = _add_to(profiles.left, defects) if tracks != "right" else profiles.left
        right = _add_to(profiles.right, defects) if tracks != "left" else profiles.right
        return TrackProfiles(left, right, profiles.track, profiles.coherence)
    if isinstance(profiles, Profiles):
        return _add_to(profiles, defects)
    raise ValueError(f"profiles must be Profiles or TrackProfiles, got "
                     f"{type(profiles).__name__}")
