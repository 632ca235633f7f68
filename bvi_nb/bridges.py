"""Finite-element bridge models: beam, plain plate and slab-girder deck.

Every model is returned as a :class:`Bridge`: sparse mass and stiffness matrices over the
free degrees of freedom, Rayleigh damping ``C = alpha M + beta K`` and the interpolation
``u_0 = N_c U`` of the deck displacement at a contact point (paper eq. 7) with its
x-derivatives (``N_c,x`` enters the convective terms of eq. 9.f).

Conventions
-----------
* Units SI: m, kg, N, Pa, s, Hz.
* The deck occupies ``0 <= x <= length`` (traffic direction) and ``0 <= y <= width``;
  the supports are the lines ``x = 0`` and ``x = length``.
* Displacements ``w`` are **upward** positive.
* Beam bridge: dofs per node ``(w, theta)`` with ``theta = dw/dx``.
* Plate / slab-girder deck: dofs per node ``(w, theta_x, theta_y)`` with the right-handed
  rotations ``theta_x = dw/dy`` and ``theta_y = -dw/dx``.
* Nodes are numbered as in the paper's Fig. 2, across the width first and 1-based:
  node ``k = i (n_y + 1) + j + 1`` for the node at x index ``i = 0..n_x`` and y index
  ``j = 0..n_y`` (a beam has ``n_y = 0``, so ``k = i + 1``).
* Simple supports are "hard": on a supported line both ``w`` and the rotation about the
  line (its tangential slope; ``theta_x = dw/dy`` on the end lines ``x = 0, L``) are
  constrained, since ``w = 0`` along the whole line implies a zero tangential slope; the
  normal rotation stays free.
* The matrices cover the free dofs only; :attr:`Bridge.dof_map` gives the free-dof index
  of each nodal dof (-1 if constrained).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg
from numpy.typing import ArrayLike

from . import beam as beam_element
from . import plate as plate_element
from . import validation
from .beam import _check_non_negative as _non_negative
from .beam import _check_positive as _positive
from .mesh import assemble, free_dof_map, locate, node_number, uniform_lines

#: above this many free dofs the eigenproblem is solved by sparse shift-invert
DENSE_EIGEN_LIMIT = 4000


def _count(name: str, value: int) -> int:
    return validation.count(name, value)


def _check_mesh(n_elements: int, dofs_per_element: int, n_dof: int) -> None:
    """Refuse a mesh whose assembly (COO triplets of M and K) or dense eigenproblem
    (``n_dof <= DENSE_EIGEN_LIMIT``) would exceed the memory limit."""
    assembly = 2 * 24.0 * n_elements * dofs_per_element**2
    eigen = 3 * 8.0 * n_dof**2 if n_dof <= DENSE_EIGEN_LIMIT else 0.0
    validation.check_memory(f"a mesh of {n_elements} elements ({n_dof} dofs)",
                            assembly + eigen, hint="use fewer elements")


def _poisson(value: float) -> float:
    value = float(value)
    if not (-1.0 < value < 0.5):
        raise ValueError(f"poisson_ratio must lie in the open interval (-1, 0.5), got {value!r}")
    return value


def _damping_ratio(name: str, value: float) -> float:
    value = float(value)
    if not np.isfinite(value) or not (0.0 <= value < 1.0):
        raise ValueError(f"{name} must lie in [0, 1), got {value!r}")
    return value


# ---------------------------------------------------------------------- damping laws
def _checked_ratios(values, name: str) -> np.ndarray:
    """Damping ratios as a float array, each finite and >= 0 (overdamped modes, ratio >= 1,
    are legitimate: stiffness-proportional damping gives them to the high modes)."""
    if isinstance(values, bool | str | bytes):
        raise ValueError(f"{name}: damping ratios must be numbers, got {values!r}")
    try:
        out = np.atleast_1d(np.asarray(values, dtype=float))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: damping ratios must be numbers, got {values!r}") from exc
    if out.ndim != 1 or out.size == 0:
        raise ValueError(f"{name}: need a non-empty 1-D sequence of damping ratios")
    if not np.all(np.isfinite(out)) or np.any(out < 0.0):
        raise ValueError(f"{name}: every damping ratio must be finite and >= 0, got {out}")
    return out


@dataclass(frozen=True)
class RayleighDamping:
    """Rayleigh damping ``C = alpha M + beta K`` and its modal ratios.

    Called with natural frequencies ``f`` [Hz] it returns the ratios
    ``xi(f) = alpha / (2 omega) + beta omega / 2`` with ``omega = 2 pi f``.

    Parameters
    ----------
    alpha : float
        Mass-proportional coefficient [1/s], >= 0.
    beta : float
        Stiffness-proportional coefficient [s], >= 0.
    """

    alpha: float
    beta: float

    def __post_init__(self) -> None:
        for name in ("alpha", "beta"):
            value = getattr(self, name)
            if isinstance(value, bool) or not np.isfinite(value) or value < 0:
                raise ValueError(f"Rayleigh {name} must be a finite number >= 0, got {value!r}")
        object.__setattr__(self, "alpha", float(self.alpha))
        object.__setattr__(self, "beta", float(self.beta))

    def __call__(self, frequency_hz) -> np.ndarray:
        omega = 2.0 * np.pi * np.asarray(frequency_hz, dtype=float)
        with np.errstate(divide="ignore"):
            return self.alpha / (2.0 * omega) + self.beta * omega / 2.0


#: No damping (a :class:`RayleighDamping` with both coefficients zero).
UNDAMPED = RayleighDamping(0.0, 0.0)


@dataclass(frozen=True)
class ModalDamping:
    """Classical damping given as one ratio per mode.

    Parameters
    ----------
    ratios : tuple of float
        Damping ratio [-] of modes ``1, 2, ...`` (``ratios[n - 1]`` for mode ``n``).
    """

    ratios: tuple[float, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "ratios", tuple(float(r) for r in _checked_ratios(
            self.ratios, "ModalDamping")))

    def __call__(self, frequency_hz) -> np.ndarray:
        f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
        if f.size > len(self.ratios):
            raise ValueError(f"ModalDamping has {len(self.ratios)} ratios, {f.size} requested")
        return np.asarray(self.ratios[: f.size])


def rayleigh_ratios(f1: float, f2: float, xi1: float, xi2: float) -> RayleighDamping:
    """Rayleigh damping with ratio ``xi1`` at ``f1`` [Hz] and ``xi2`` at ``f2`` [Hz].

    Solves ``xi_r = alpha / (2 omega_r) + beta omega_r / 2`` (``omega_r = 2 pi f_r``);
    for equal ratios ``xi``: ``alpha = 2 xi w1 w2/(w1 + w2)``, ``beta = 2 xi/(w1 + w2)``.
    ``f2 = inf`` gives the limit of an ever higher second frequency: mass-proportional
    damping ``alpha = 2 xi1 omega_1``, ``beta = 0`` (``xi(f) = xi1 f1 / f``).

    Parameters
    ----------
    f1, f2 : float
        Frequencies [Hz], ``0 < f1 < f2 <= inf``.
    xi1, xi2 : float
        Damping ratios [-] at ``f1`` and ``f2``, in [0, 1).

    Returns
    -------
    RayleighDamping
        A callable ``xi(f)`` of frequency [Hz] for :meth:`Bridge.with_damping`.
    """
    for name, value in (("f1", f1), ("f2", f2)):
        if isinstance(value, bool) or not (float(value) > 0):
            raise ValueError(f"{name} must be a frequency > 0 Hz, got {value!r}")
    if not np.isfinite(f1):
        raise ValueError(f"f1 must be finite, got {f1!r}")
    if not f2 > f1:
        raise ValueError(f"f2 must exceed f1 (got f1={f1!r} Hz, f2={f2!r} Hz)")
    xi1 = _damping_ratio("xi1", xi1)
    xi2 = _damping_ratio("xi2", xi2)
    if np.isinf(f2):
        return RayleighDamping(2.0 * xi1 * 2.0 * np.pi * float(f1), 0.0)
    alpha, beta = rayleigh_coefficients(2 * np.pi * float(f1), 2 * np.pi * float(f2), xi1, xi2)
    return RayleighDamping(alpha, beta)


def mass_proportional(ratio: float, frequency_hz: float) -> RayleighDamping:
    """Mass-proportional damping ``C = alpha M`` with ``ratio`` [-] at ``frequency_hz`` [Hz].

    ``xi(f) = ratio * frequency_hz / f``.
    """
    ratio = _damping_ratio("ratio", ratio)
    f = _positive("frequency_hz", frequency_hz)
    return RayleighDamping(2.0 * ratio * 2.0 * np.pi * f, 0.0)


def stiffness_proportional(ratio: float, frequency_hz: float) -> RayleighDamping:
    """Stiffness-proportional damping ``C = beta K`` with ``ratio`` [-] at ``frequency_hz``
    [Hz]: ``xi(f) = ratio * f / frequency_hz``."""
    ratio = _damping_ratio("ratio", ratio)
    f = _positive("frequency_hz", frequency_hz)
    return RayleighDamping(0.0, 2.0 * ratio / (2.0 * np.pi * f))



@dataclass(frozen=True)
class BeamSection:
    """Cross-section of a beam member as seen by the beam element.

    Parameters
    ----------
    area : float
        Cross-section area ``A`` [m^2] (mass per length ``rho A``).
    inertia : float
        Second moment of area for vertical bending ``I`` [m^4].
    torsion_constant : float
        St Venant torsion constant ``J`` [m^4] (``GJ`` is the torsional stiffness).
    polar_inertia : float
        Polar moment of area ``I_p`` [m^4] for the torsional mass ``rho I_p`` [kg m];
        0 neglects it.
    """

    area: float
    inertia: float
    torsion_constant: float = 0.0
    polar_inertia: float = 0.0

    def __post_init__(self) -> None:
        _positive("area", self.area)
        _positive("inertia", self.inertia)
        _non_negative("torsion_constant", self.torsion_constant)
        _non_negative("polar_inertia", self.polar_inertia)


@dataclass(frozen=True)
class GirderProfile:
    """A precast girder that acts compositely with the deck slab on top of it.

    Parameters
    ----------
    area : float
        Girder area ``A`` [m^2].
    inertia : float
        Girder second moment of area about its own centroid [m^4].
    torsion_constant : float
        St Venant torsion constant ``J`` [m^4].
    depth : float
        Girder depth [m] (the slab sits on its top, no haunch).
    centroid_height : float
        Height of the girder centroid above its soffit [m].
    polar_inertia : float
        Polar moment of area about the centroid [m^4] for the torsional mass; 0 to
        neglect.
    """

    area: float
    inertia: float
    torsion_constant: float
    depth: float
    centroid_height: float
    polar_inertia: float = 0.0

    def __post_init__(self) -> None:
        _positive("area", self.area)
        _positive("inertia", self.inertia)
        _non_negative("torsion_constant", self.torsion_constant)
        _positive("depth", self.depth)
        _positive("centroid_height", self.centroid_height)
        _non_negative("polar_inertia", self.polar_inertia)
        if self.centroid_height >= self.depth:
            raise ValueError("centroid_height must be below the girder top (< depth)")

    def composite_inertia(self, slab_thickness: float, slab_width: float) -> float:
        """Second moment of area of girder + slab about the composite neutral axis [m^4].

        Same material for slab and girder (no modular ratio), slab of width
        ``slab_width`` and thickness ``slab_thickness`` directly on the girder top.
        """
        t = _positive("slab_thickness", slab_thickness)
        b = _positive("slab_width", slab_width)
        slab_area = b * t
        slab_centroid = self.depth + 0.5 * t
        neutral_axis = (self.area * self.centroid_height + slab_area * slab_centroid) / (
            self.area + slab_area
        )
        return (
            self.inertia
            + self.area * (neutral_axis - self.centroid_height) ** 2
            + b * t**3 / 12.0
            + slab_area * (slab_centroid - neutral_axis) ** 2
        )

    def beam_section(self, slab_thickness: float, slab_width: float) -> BeamSection:
        """Equivalent mid-plane beam of the composite girder.

        The girder becomes an Euler beam on the deck mid-plane whose bending inertia is
        the composite section's (girder + tributary slab ``slab_width``) about the
        composite neutral axis **minus** the tributary slab's own ``b t^3 / 12``, which
        the plate elements already carry. Its area (hence mass ``rho A``), torsion
        constant and polar inertia are the girder's own: the slab's mass and twisting
        stiffness are in the plates.
        """
        inertia = self.composite_inertia(slab_thickness, slab_width)
        inertia -= slab_width * slab_thickness**3 / 12.0
        return BeamSection(self.area, inertia, self.torsion_constant, self.polar_inertia)


@dataclass(frozen=True, eq=False)
class Bridge:
    """A finite-element bridge model (free dofs only).

    Attributes
    ----------
    length : float
        Span ``L`` [m]; supports at ``x = 0`` and ``x = L``.
    width : float
        Deck width [m] (0.0 for a beam bridge); the deck spans ``0 <= y <= width``.
    mass, stiffness : scipy.sparse.csr_matrix
        (n_dof, n_dof) mass [kg, kg m, kg m^2] and stiffness [N/m, N, N m] matrices.
    damping_law : RayleighDamping, ModalDamping or callable
        Modal damping ratio of every mode [-]: a :class:`RayleighDamping`
        (``C = alpha M + beta K``), a :class:`ModalDamping` (one ratio per mode) or any
        callable of the natural frequency [Hz]. All are diagonal in the modal basis.
    kind : str
        ``"beam"``, ``"plate"`` or ``"slab_girder"``.
    x_nodes, y_nodes : numpy.ndarray
        Node-line coordinates [m] (``y_nodes = [0.0]`` for a beam).
    dof_map : numpy.ndarray
        (n_nodes, dofs_per_node) free-dof index of every nodal dof, -1 if constrained.
    girder_lines : tuple of int
        0-based y indices ``j`` of the girder lines (slab-girder decks).
    cross_beam_lines : tuple of int
        0-based x indices ``i`` of the cross-beam lines (slab-girder decks).
    """

    length: float
    width: float
    mass: sp.csr_matrix
    stiffness: sp.csr_matrix
    damping_law: object
    kind: str
    x_nodes: np.ndarray
    y_nodes: np.ndarray
    dof_map: np.ndarray
    girder_lines: tuple[int, ...] = ()
    cross_beam_lines: tuple[int, ...] = ()
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    # ------------------------------------------------------------------ sizes
    @property
    def n_dof(self) -> int:
        """Number of free degrees of freedom."""
        return int(self.mass.shape[0])

    @property
    def n_x(self) -> int:
        """Number of elements along x."""
        return len(self.x_nodes) - 1

    @property
    def n_y(self) -> int:
        """Number of plate elements across the width (0 for a beam)."""
        return len(self.y_nodes) - 1

    @property
    def n_nodes(self) -> int:
        """Number of nodes (constrained ones included)."""
        return int(self.dof_map.shape[0])

    @property
    def dofs_per_node(self) -> int:
        """2 for a beam ``(w, theta)``, 3 for a deck ``(w, theta_x, theta_y)``."""
        return int(self.dof_map.shape[1])

    @property
    def rayleigh(self) -> tuple[float, float] | None:
        """``(alpha [1/s], beta [s])`` of ``C = alpha M + beta K``; None if the damping is
        not of Rayleigh form (per-mode ratios or another callable)."""
        law = self.damping_law
        if isinstance(law, RayleighDamping):
            return (law.alpha, law.beta)
        return None

    @property
    def damping(self) -> sp.csr_matrix:
        """Damping matrix ``C`` [N s/m, N s, N m s] over the free dofs.

        Rayleigh damping gives the sparse ``alpha M + beta K``. Any other law gives the
        dense ``C = M Phi diag(2 xi_n omega_n) Phi^T M`` of all modes (classical damping,
        diagonal in the modal basis), returned as a sparse matrix.
        """
        if self.rayleigh is not None:
            alpha, beta = self.rayleigh
            return (alpha * self.mass + beta * self.stiffness).tocsr()
        phi = self.modes()
        m_phi = self.mass @ phi
        return sp.csr_matrix((m_phi * self.modal_damping()) @ m_phi.T)

    # ------------------------------------------------------------------ eigen
    def _eigen(self, n: int | None) -> tuple[np.ndarray, np.ndarray]:
        if n is not None:
            n = _count("n", n)
            if n > self.n_dof:
                raise ValueError(f"n={n} exceeds the number of dofs ({self.n_dof})")
        if self.n_dof <= DENSE_EIGEN_LIMIT or n is None or n >= self.n_dof - 1:
            if "dense" not in self._cache:
                validation.check_memory(f"the dense eigenproblem of {self.n_dof} dofs",
                                        4 * 8.0 * self.n_dof**2, hint="retain fewer modes")
                lam, phi = scipy.linalg.eigh(self.stiffness.toarray(), self.mass.toarray())
                self._cache["dense"] = (lam, _fix_signs(phi))
            lam, phi = self._cache["dense"]
        else:
            key = ("sparse", n)
            if key not in self._cache:
                lam, phi = scipy.sparse.linalg.eigsh(
                    self.stiffness.tocsc(), k=n, M=self.mass.tocsc(), sigma=0.0, which="LM"
                )
                order = np.argsort(lam)
                self._cache[key] = (lam[order], _fix_signs(phi[:, order]))
            lam, phi = self._cache[key]
        stop = None if n is None else n
        return lam[:stop], phi[:, :stop]

    def frequencies(self, n: int | None = None) -> np.ndarray:
        """Natural frequencies [Hz], ascending (the first ``n``; all if None)."""
        lam, _ = self._eigen(n)
        return np.sqrt(np.clip(lam, 0.0, None)) / (2.0 * np.pi)

    def modes(self, n: int | None = None) -> np.ndarray:
        """Mass-normalised mode shapes (n_dof, n): ``Phi.T @ M @ Phi = I``.

        Columns match :meth:`frequencies`; each is signed so that its largest-magnitude
        entry is positive (reproducible plots).
        """
        _, phi = self._eigen(n)
        return phi

    def damping_ratios(self, n: int | None = None) -> np.ndarray:
        """Modal damping ratios ``xi_n`` [-] of the first ``n`` modes (all if None).

        Whatever the damping law: Rayleigh ``alpha/(2 omega) + beta omega/2``, per-mode
        ratios, or a callable of frequency [Hz].
        """
        frequencies = self.frequencies(n)
        law = self.damping_law
        if isinstance(law, ModalDamping):
            if frequencies.size > len(law.ratios):
                raise ValueError(
                    f"the damping ratios cover {len(law.ratios)} modes but {frequencies.size} "
                    "are needed (n_modes=None uses all of them): give one ratio per mode or "
                    "a callable of frequency")
            return np.asarray(law.ratios[: frequencies.size], dtype=float)
        return _checked_ratios(law(frequencies), "damping law")

    def modal_damping(self, n: int | None = None) -> np.ndarray:
        """Diagonal of the modal damping matrix ``2 xi_n omega_n`` [1/s], first ``n`` modes.

        For Rayleigh damping this is ``alpha + beta omega_n^2`` evaluated as such.
        """
        omega = 2.0 * np.pi * self.frequencies(n)
        if self.rayleigh is not None:
            alpha, beta = self.rayleigh
            return alpha + beta * omega**2
        return 2.0 * self.damping_ratios(n) * omega

    def with_damping(self, ratios) -> Bridge:
        """A copy of this bridge with classical (modal) damping.

        Parameters
        ----------
        ratios : array_like or callable
            Damping ratio [-] of each mode: ``ratios[n - 1]`` for mode ``n`` (an array,
            at least as long as the number of modes a crossing uses), or ``ratios(f_n)`` for
            a callable of the natural frequency ``f_n`` [Hz] (vectorised over an array).
            :func:`rayleigh_ratios` and :class:`RayleighDamping` give Rayleigh damping
            (kept in Rayleigh form, so :attr:`rayleigh` is set).

        Returns
        -------
        Bridge
            Same mass, stiffness and mesh; modes and frequencies are shared (cached).
        """
        if callable(ratios):
            law = ratios
            _checked_ratios(law(self.frequencies(min(self.n_dof, 20))), "ratios")
        else:
            law = ModalDamping(tuple(_checked_ratios(ratios, "ratios")))
        return dataclasses.replace(self, damping_law=law, _cache=self._cache)

    # ------------------------------------------------------------------ nodes
    def _node_index(self, k: int) -> int:
        if isinstance(k, bool) or int(k) != k or not (1 <= k <= self.n_nodes):
            raise ValueError(f"node number must be an integer in 1..{self.n_nodes}, got {k!r}")
        return int(k) - 1

    def node_xy(self, k: int) -> tuple[float, float]:
        """Position ``(x, y)`` [m] of paper-style 1-based node ``k``."""
        n = self._node_index(k)
        i, j = divmod(n, len(self.y_nodes))
        return float(self.x_nodes[i]), float(self.y_nodes[j])

    def node_at(self, x: float, y: float = 0.0, tol: float = 1e-6) -> int:
        """Paper-style node number of the node at ``(x, y)`` [m] (within ``tol`` m)."""
        x, y = validation.real("x", x, "m"), validation.real("y", y, "m")
        i = int(np.argmin(np.abs(self.x_nodes - x)))
        j = int(np.argmin(np.abs(self.y_nodes - y)))
        if abs(self.x_nodes[i] - x) > tol or abs(self.y_nodes[j] - y) > tol:
            raise ValueError(f"no node at (x, y) = ({x!r}, {y!r}) m")
        return node_number(i, j, self.n_y)

    def w_dof(self, k: int) -> int:
        """Free-dof index of the vertical displacement ``w`` at node ``k``.

        Raises
        ------
        ValueError
            If ``w`` is constrained there (a support node) or the node does not exist.
        """
        dof = int(self.dof_map[self._node_index(k), 0])
        if dof < 0:
            raise ValueError(f"w at node {k} is constrained (support node)")
        return dof

    # ------------------------------------------------------------------ interpolation
    def check_lane(self, lane_y: float) -> None:
        """Raise ValueError if a lane at ``y = lane_y`` [m] is off the deck (no-op for beams)."""
        if self.kind == "beam":
            return
        lane_y = float(lane_y)
        tol = 1e-9 * max(self.width, 1.0)
        if not np.isfinite(lane_y) or lane_y < -tol or lane_y > self.width + tol:
            raise ValueError(f"lane y={lane_y!r} m is off the deck (0 <= y <= {self.width:g} m)")

    def shape_rows(
        self, x: ArrayLike, y: ArrayLike | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Interpolation rows of the deck displacement at points (paper eq. 7).

        Parameters
        ----------
        x : array_like
            Longitudinal positions (n,) [m], ``0 <= x <= length``.
        y : array_like or None
            Transverse positions (n,) [m], ``0 <= y <= width``; ignored (may be None) for
            a beam.

        Returns
        -------
        dofs : numpy.ndarray
            (n, k) int64 free-dof indices (k = 4 for a beam, 12 for a plate element);
            constrained dofs appear as index 0 with zero coefficients.
        N, N_x, N_xx : numpy.ndarray
            (n, k) shape-function values, ``dN/dx`` [1/m] and ``d2N/dx2`` [1/m^2], so that
            ``w(x, y) = sum_j N[:, j] U[dofs[:, j]]``.

        Notes
        -----
        A point on an interior element boundary is assigned to the element on its
        positive side (``w`` is continuous there for both element types).
        """
        x = np.atleast_1d(np.asarray(x, dtype=float)).ravel()
        ex, sx, hx = locate(self.x_nodes, x, "x")
        ny1 = len(self.y_nodes)
        if self.kind == "beam":
            nodes = np.stack([ex, ex + 1], axis=1)
            n, n_x, n_xx = beam_element.shape_functions(sx, hx)
        else:
            if y is None:
                raise ValueError("y positions are required for a plate deck")
            y = np.atleast_1d(np.asarray(y, dtype=float)).ravel()
            if y.shape != x.shape:
                raise ValueError(f"x and y must have the same shape, got {x.shape} and {y.shape}")
            ey, sy, hy = locate(self.y_nodes, y, "y")
            n0 = ex * ny1 + ey
            nodes = np.stack([n0, n0 + ny1, n0 + ny1 + 1, n0 + 1], axis=1)
            n, n_x, n_xx, _ = plate_element.acm_shape_functions(sx, sy, hx, hy)
        dofs = self.dof_map[nodes].reshape(len(x), -1)
        constrained = dofs < 0
        dofs = np.where(constrained, 0, dofs).astype(np.int64)
        n, n_x, n_xx = (np.where(constrained, 0.0, a) for a in (n, n_x, n_xx))
        return dofs, n, n_x, n_xx

    def contact_matrix(
        self, x: ArrayLike, y: ArrayLike | None = None, derivative: int = 0
    ) -> sp.csr_matrix:
        """Sparse (n_points, n_dof) matrix of :meth:`shape_rows`.

        ``derivative`` 0 gives ``N_c`` (``w = N_c U``), 1 gives ``N_c,x`` and 2 gives
        ``N_c,xx``.
        """
        if derivative not in (0, 1, 2):
            raise ValueError(f"derivative must be 0, 1 or 2, got {derivative!r}")
        dofs, *rows = self.shape_rows(x, y)
        vals = rows[derivative]
        n_pts = dofs.shape[0]
        out = sp.csr_matrix(
            (vals.ravel(), (np.repeat(np.arange(n_pts), dofs.shape[1]), dofs.ravel())),
            shape=(n_pts, self.n_dof),
        )
        out.sum_duplicates()
        out.eliminate_zeros()
        return out


def _fix_signs(phi: np.ndarray) -> np.ndarray:
    """Sign each column so that its largest-magnitude entry is positive."""
    idx = np.argmax(np.abs(phi), axis=0)
    signs = np.sign(phi[idx, np.arange(phi.shape[1])])
    signs[signs == 0] = 1.0
    return phi * signs


def rayleigh_coefficients(
    omega_1: float, omega_2: float, ratio_1: float, ratio_2: float
) -> tuple[float, float]:
    """Rayleigh ``(alpha [1/s], beta [s])`` giving ratios ``ratio_1, ratio_2`` at two
    circular frequencies [rad/s].

    Solves ``xi_r = alpha / (2 omega_r) + beta omega_r / 2``; for equal ratios ``xi`` this
    is ``alpha = 2 xi w1 w2 / (w1 + w2)``, ``beta = 2 xi / (w1 + w2)``.
    """
    w1, w2 = _positive("omega_1", omega_1), _positive("omega_2", omega_2)
    if np.isclose(w1, w2, rtol=1e-12):
        raise ValueError("Rayleigh damping needs two distinct frequencies")
    a = np.array([[1.0 / (2.0 * w1), w1 / 2.0], [1.0 / (2.0 * w2), w2 / 2.0]])
    alpha, beta = np.linalg.solve(a, [ratio_1, ratio_2])
    return float(alpha), float(beta)


def _with_rayleigh(model: Bridge, ratios: tuple[float, float], modes: tuple[int, int]) -> Bridge:
    """Copy of ``model`` with Rayleigh damping fitted to two modal ratios at two mode numbers."""
    r1 = _damping_ratio("damping ratio", ratios[0])
    r2 = _damping_ratio("damping ratio", ratios[1])
    m1, m2 = (_count("damping mode", m) for m in modes)
    if m1 == m2:
        raise ValueError("damping_modes must be two different mode numbers")
    if r1 == 0.0 and r2 == 0.0:
        return model
    omega = 2.0 * np.pi * model.frequencies(max(m1, m2))
    alpha, beta = rayleigh_coefficients(omega[m1 - 1], omega[m2 - 1], r1, r2)
    return model.with_damping(RayleighDamping(alpha, beta))


def _reduce(matrix: sp.csr_matrix, free: np.ndarray) -> sp.csr_matrix:
    return matrix[free][:, free].tocsr()


# ---------------------------------------------------------------------- beam bridge
def beam(
    length: float,
    EI: float,  # noqa: N803  (the customary name of the flexural rigidity)
    mass_per_length: float,
    n_elements: int,
    damping_ratio: float = 0.0,
) -> Bridge:
    """Simply supported Euler–Bernoulli beam bridge.

    Hermite cubic elements with consistent mass; ``w = 0`` at ``x = 0`` and
    ``x = length``, rotations free. Nodes ``1..n_elements + 1`` along x.

    Parameters
    ----------
    length : float
        Span ``L`` [m].
    EI : float
        Flexural rigidity [N m^2].
    mass_per_length : float
        ``rho A`` [kg/m].
    n_elements : int
        Number of equal elements.
    damping_ratio : float
        Rayleigh damping ratio at modes 1 and 2 (``alpha = 2 xi w1 w2/(w1 + w2)``,
        ``beta = 2 xi/(w1 + w2)``); 0 gives no damping.

    Returns
    -------
    Bridge
        ``kind="beam"``, dofs ``(w, theta = dw/dx)`` per node.
    """
    length = _positive("length", length)
    ei = _positive("EI", EI)
    m = _positive("mass_per_length", mass_per_length)
    n_el = _count("n_elements", n_elements)
    _check_mesh(n_el, 4, 2 * n_el)
    xi = _damping_ratio("damping_ratio", damping_ratio)
    x_nodes = uniform_lines(length, n_el, "length")
    n_nodes = n_el + 1
    h = length / n_el
    k_el = beam_element.stiffness(h, ei)
    m_el = beam_element.consistent_mass(h, m)
    dofs = [np.arange(2 * e, 2 * e + 4) for e in range(n_el)]
    k_full = assemble(2 * n_nodes, dofs, [k_el] * n_el)
    m_full = assemble(2 * n_nodes, dofs, [m_el] * n_el)
    constrained = np.zeros(2 * n_nodes, dtype=bool)
    constrained[[0, 2 * (n_nodes - 1)]] = True
    dof_map, free = free_dof_map(n_nodes, 2, constrained)
    model = Bridge(
        length=length,
        width=0.0,
        mass=_reduce(m_full, free),
        stiffness=_reduce(k_full, free),
        damping_law=UNDAMPED,
        kind="beam",
        x_nodes=x_nodes,
        y_nodes=np.zeros(1),
        dof_map=dof_map,
    )
    return _with_rayleigh(model, (xi, xi), (1, 2))


# ---------------------------------------------------------------------- decks
@dataclass(frozen=True)
class _Member:
    line: int  # 0-based node-line index (j for girders along x, i for cross-beams along y)
    bending_stiffness: float
    torsional_stiffness: float
    mass_per_length: float
    polar_mass_per_length: float


def _deck(
    kind: str,
    x_nodes: np.ndarray,
    y_nodes: np.ndarray,
    rigidity: np.ndarray,
    mass_per_area: float,
    supports: str,
    girders: tuple[_Member, ...] = (),
    cross_beams: tuple[_Member, ...] = (),
) -> Bridge:
    """Assemble a rectilinear ACM plate mesh with optional beam members."""
    nx, ny = len(x_nodes) - 1, len(y_nodes) - 1
    ny1 = ny + 1
    n_nodes = (nx + 1) * ny1
    n_total = 3 * n_nodes
    dofs, k_list, m_list = [], [], []
    cache: dict[tuple[float, float], tuple[np.ndarray, np.ndarray]] = {}
    for i in range(nx):
        a = float(x_nodes[i + 1] - x_nodes[i])
        for j in range(ny):
            b = float(y_nodes[j + 1] - y_nodes[j])
            key = (round(a, 12), round(b, 12))
            if key not in cache:
                cache[key] = (
                    plate_element.acm_stiffness(a, b, rigidity),
                    plate_element.acm_mass(a, b, mass_per_area),
                )
            n0 = i * ny1 + j
            nodes = np.array([n0, n0 + ny1, n0 + ny1 + 1, n0 + 1])
            dofs.append((3 * nodes[:, None] + np.arange(3)).ravel())
            k_list.append(cache[key][0])
            m_list.append(cache[key][1])
    for g in girders:
        for i in range(nx):
            h = float(x_nodes[i + 1] - x_nodes[i])
            nodes = np.array([i * ny1 + g.line, (i + 1) * ny1 + g.line])
            dofs.append((3 * nodes[:, None] + np.arange(3)).ravel())
            k_list.append(
                beam_element.grillage_stiffness(
                    h, g.bending_stiffness, g.torsional_stiffness, axis="x"
                )
            )
            m_list.append(
                beam_element.grillage_mass(h, g.mass_per_length, g.polar_mass_per_length, "x")
            )
    for c in cross_beams:
        for j in range(ny):
            h = float(y_nodes[j + 1] - y_nodes[j])
            nodes = np.array([c.line * ny1 + j, c.line * ny1 + j + 1])
            dofs.append((3 * nodes[:, None] + np.arange(3)).ravel())
            k_list.append(
                beam_element.grillage_stiffness(
                    h, c.bending_stiffness, c.torsional_stiffness, axis="y"
                )
            )
            m_list.append(
                beam_element.grillage_mass(h, c.mass_per_length, c.polar_mass_per_length, "y")
            )
    k_full = assemble(n_total, dofs, k_list)
    m_full = assemble(n_total, dofs, m_list)

    constrained = np.zeros((n_nodes, 3), dtype=bool)
    ends = np.r_[np.arange(ny1), nx * ny1 + np.arange(ny1)]
    constrained[ends, 0] = True  # w
    constrained[ends, 1] = True  # theta_x = dw/dy, tangential along x = 0, L
    if supports == "all":
        sides = np.r_[np.arange(nx + 1) * ny1, np.arange(nx + 1) * ny1 + ny]
        constrained[sides, 0] = True
        constrained[sides, 2] = True  # theta_y = -dw/dx, tangential along y = 0, W
    elif supports != "ends":
        raise ValueError(f"supports must be 'all' or 'ends', got {supports!r}")
    dof_map, free = free_dof_map(n_nodes, 3, constrained.ravel())
    return Bridge(
        length=float(x_nodes[-1]),
        width=float(y_nodes[-1]),
        mass=_reduce(m_full, free),
        stiffness=_reduce(k_full, free),
        damping_law=UNDAMPED,
        kind=kind,
        x_nodes=np.asarray(x_nodes, dtype=float),
        y_nodes=np.asarray(y_nodes, dtype=float),
        dof_map=dof_map,
        girder_lines=tuple(g.line for g in girders),
        cross_beam_lines=tuple(c.line for c in cross_beams),
    )


def plate(
    length: float,
    width: float,
    n_x: int,
    n_y: int,
    thickness: float,
    youngs_modulus: float,
    poisson_ratio: float,
    density: float,
    supports: str = "all",
    damping_ratios: tuple[float, float] = (0.0, 0.0),
    damping_modes: tuple[int, int] = (1, 2),
) -> Bridge:
    """Plain isotropic Kirchhoff plate of ACM elements on a uniform ``n_x x n_y`` mesh.

    Parameters
    ----------
    length, width : float
        Plate sides ``a`` (along x) and ``b`` (along y) [m].
    n_x, n_y : int
        Number of elements along x and y.
    thickness : float
        ``t`` [m].
    youngs_modulus : float
        ``E`` [Pa].
    poisson_ratio : float
        ``nu`` in (-1, 0.5).
    density : float
        ``rho`` [kg/m^3].
    supports : {"all", "ends"}
        ``"all"``: hard simple support on all four edges (Navier's problem); ``"ends"``:
        only the lines ``x = 0`` and ``x = length`` (a one-way slab bridge).
    damping_ratios, damping_modes
        Rayleigh damping fitted to these ratios at these 1-based mode numbers.

    Returns
    -------
    Bridge
        ``kind="plate"``.
    """
    length = _positive("length", length)
    width = _positive("width", width)
    nx, ny = _count("n_x", n_x), _count("n_y", n_y)
    _check_mesh(nx * ny, 12, 3 * (nx + 1) * (ny + 1))
    rigidity = plate_element.isotropic_rigidity(youngs_modulus, _poisson(poisson_ratio), thickness)
    mu = _positive("density", density) * _positive("thickness", thickness)
    model = _deck(
        "plate",
        uniform_lines(length, nx, "length"),
        uniform_lines(width, ny, "width"),
        rigidity,
        mu,
        supports,
    )
    return _with_rayleigh(model, damping_ratios, damping_modes)


def _lines(name: str, lines, n_lines: int) -> tuple[int, ...]:
    """Validate 1-based mesh line numbers; return 0-based indices."""
    out = []
    for line in lines:
        if isinstance(line, bool) or int(line) != line or not (1 <= line <= n_lines):
            raise ValueError(
                f"{name}: mesh line {line!r} does not exist (lines are numbered 1..{n_lines})"
            )
        out.append(int(line) - 1)
    if len(set(out)) != len(out):
        raise ValueError(f"{name}: repeated mesh line in {tuple(lines)!r}")
    return tuple(sorted(out))


def slab_girder(
    length: float,
    width: float,
    n_x: int,
    n_y: int,
    slab_thickness: float,
    youngs_modulus: float,
    poisson_ratio: float,
    density: float,
    girder_lines: tuple[int, ...] = (),
    girder_section: BeamSection | GirderProfile | None = None,
    cross_beam_lines: tuple[int, ...] = (),
    cross_beam_section: BeamSection | None = None,
    damping_ratios: tuple[float, float] = (0.02, 0.02),
    damping_modes: tuple[int, int] = (1, 2),
    rigidity: ArrayLike | None = None,
) -> Bridge:
    """Slab-girder deck: ACM plates plus girders along x and cross-beams along y.

    A uniform ``n_x x n_y`` mesh of 12-dof ACM plate elements models the slab; Euler beam
    elements with St Venant torsion (:func:`bvi_nb.beam.grillage_stiffness`) on the slab
    mid-plane model the girders (along mesh lines ``y = const``) and the cross-beams
    (along ``x = const``), all with consistent mass. The end lines ``x = 0`` and
    ``x = length`` are hard simple supports (``w = 0`` and ``theta_x = dw/dy = 0``).

    Parameters
    ----------
    length, width : float
        Span ``L`` and deck width [m].
    n_x, n_y : int
        Plate elements along x and across the width.
    slab_thickness : float
        ``t`` [m].
    youngs_modulus : float
        ``E`` [Pa] (slab, girders and cross-beams).
    poisson_ratio : float
        ``nu`` in (-1, 0.5); the shear modulus is ``G = E / (2 (1 + nu))``.
    density : float
        ``rho`` [kg/m^3].
    girder_lines : tuple of int
        **1-based** mesh line numbers across the width (``j + 1``, ``1..n_y + 1``) that
        carry a girder; the paper's bridge uses lines 2–6 of 7.
    girder_section : BeamSection or GirderProfile
        A :class:`BeamSection` is used as given. A :class:`GirderProfile` is made
        composite with a tributary slab of width equal to the girder spacing (the
        smallest distance between girder lines, the deck width for a single girder): the
        beam's bending inertia is the composite section's about its neutral axis minus
        the slab strip's own ``b t^3/12`` (already in the plates); its mass is only the
        girder's ``rho A`` (see :meth:`GirderProfile.beam_section`).
    cross_beam_lines : tuple of int
        **1-based** mesh line numbers along x (``i + 1``, ``1..n_x + 1``) carrying a
        cross-beam over the whole width (midspan of a 10-element span is line 6).
    cross_beam_section : BeamSection
        Section of the cross-beams (used as given, no composite action).
    damping_ratios : tuple of float
        Modal damping ratios at the two ``damping_modes`` (1-based) for Rayleigh damping.
    rigidity : array_like, optional
        (3, 3) slab rigidity ``D`` [N m] overriding the isotropic one (orthotropic decks).

    Returns
    -------
    Bridge
        ``kind="slab_girder"``.
    """
    length = _positive("length", length)
    width = _positive("width", width)
    nx, ny = _count("n_x", n_x), _count("n_y", n_y)
    _check_mesh(nx * ny, 12, 3 * (nx + 1) * (ny + 1))
    t = _positive("slab_thickness", slab_thickness)
    e = _positive("youngs_modulus", youngs_modulus)
    nu = _poisson(poisson_ratio)
    rho = _positive("density", density)
    if rigidity is None:
        rigidity = plate_element.isotropic_rigidity(e, nu, t)
    rigidity = np.asarray(rigidity, dtype=float)
    shear = e / (2.0 * (1.0 + nu))
    x_nodes = uniform_lines(length, nx, "length")
    y_nodes = uniform_lines(width, ny, "width")

    girder_idx = _lines("girder_lines", girder_lines, ny + 1)
    girders: tuple[_Member, ...] = ()
    if girder_idx:
        if girder_section is None:
            raise ValueError("girder_section is required when girder_lines are given")
        if isinstance(girder_section, GirderProfile):
            y_g = y_nodes[list(girder_idx)]
            spacing = float(np.min(np.diff(y_g))) if len(y_g) > 1 else width
            section = girder_section.beam_section(t, spacing)
        elif isinstance(girder_section, BeamSection):
            section = girder_section
        else:
            raise ValueError("girder_section must be a BeamSection or a GirderProfile")
        girders = tuple(
            _Member(
                j,
                e * section.inertia,
                shear * section.torsion_constant,
                rho * section.area,
                rho * section.polar_inertia,
            )
            for j in girder_idx
        )
    cross_idx = _lines("cross_beam_lines", cross_beam_lines, nx + 1)
    cross: tuple[_Member, ...] = ()
    if cross_idx:
        if not isinstance(cross_beam_section, BeamSection):
            raise ValueError("cross_beam_section (a BeamSection) is required with cross_beam_lines")
        s = cross_beam_section
        cross = tuple(
            _Member(
                i, e * s.inertia, shear * s.torsion_constant, rho * s.area, rho * s.polar_inertia
            )
            for i in cross_idx
        )
    model = _deck("slab_girder", x_nodes, y_nodes, rigidity, rho * t, "ends", girders, cross)
    return _with_rayleigh(model, damping_ratios, damping_modes)


def classify_mode(model: Bridge, index: int, n_points: int = 41) -> str:
    """Describe mode ``index`` (0-based) of a deck as bending, torsion or other.

    The mode's ``w`` is sampled on a grid and compared with its mirror image across the
    deck's centre line ``y = width/2``: a symmetric mode with no sign change across the
    width is ``"bending"``, an antisymmetric one with a single sign change across the
    width is ``"torsion"``, anything else (transverse bending of the slab, higher
    transverse modes) is ``"other"``. The number of longitudinal half-waves ``n`` (sign
    changes along the line of largest ``|w|``, plus one) is appended, e.g.
    ``"bending (n=1)"``. A beam's modes are all ``"bending"``.
    """
    phi = model.modes(index + 1)[:, index]
    x = np.linspace(0.0, model.length, 2 * n_points - 1)
    if model.kind == "beam":
        w = model.contact_matrix(x) @ phi
        return f"bending (n={_sign_changes(w) + 1})"
    y = np.linspace(0.0, model.width, n_points)
    gx, gy = np.meshgrid(x, y)  # rows: y, columns: x
    w = (model.contact_matrix(gx.ravel(), gy.ravel()) @ phi).reshape(gx.shape)
    w /= np.max(np.abs(w))
    mirrored = w[::-1, :]
    symmetric = np.max(np.abs(w - mirrored)) < 1e-6
    antisymmetric = np.max(np.abs(w + mirrored)) < 1e-6
    row, col = np.unravel_index(np.argmax(np.abs(w)), w.shape)
    n_long = _sign_changes(w[row, :]) + 1
    n_trans = _sign_changes(w[:, col])
    if symmetric and n_trans == 0:
        name = "bending"
    elif antisymmetric and n_trans == 1:
        name = "torsion"
    else:
        name = "other"
    return f"{name} (n={n_long})"


def _sign_changes(values: np.ndarray, tol: float = 1e-3) -> int:
    """Sign changes along a sampled line, ignoring near-zero samples."""
    v = np.asarray(values, dtype=float)
    v = v[np.abs(v) > tol * np.max(np.abs(v))]
    return int(np.sum(np.sign(v[1:]) != np.sign(v[:-1])))
