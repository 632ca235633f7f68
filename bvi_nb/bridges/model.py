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

from .. import validation
from .damping import ModalDamping, RayleighDamping, _checked_ratios
from .elements import beam as beam_element
from .elements import plate as plate_element
from .mesh import locate, node_number

__all__ = ["DENSE_EIGEN_LIMIT", "Assembly", "Bridge", "Joint", "Member", "Region", "Support"]

@dataclass(frozen=True)
class Support:
    """A support line of a bridge: the deck is held at ``x`` [m] across its whole width.

    Parameters
    ----------
    x : float
        Position of the support line along the bridge [m], ``0 <= x <= length``.
    stiffness : float, optional
        ``None`` (the default): a hard support, ``w = 0`` on the line (and, on a deck, the
        slope along the line). Otherwise an elastic bearing of this vertical stiffness
        [N/m] per support node.
    rotational_stiffness : float, optional
        Stiffness against rotation about the support line (the slope ``dw/dx``)
        [N m/rad] per support node: a partly fixed end (``None``: free to rotate).
    """

    x: float
    stiffness: float | None = None
    rotational_stiffness: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "x", validation.real("Support x", self.x, "m"))
        if self.stiffness is not None:
            object.__setattr__(self, "stiffness",
                               validation.positive("Support stiffness", self.stiffness, "N/m"))
        if self.rotational_stiffness is not None:
            object.__setattr__(self, "rotational_stiffness", validation.positive(
                "Support rotational_stiffness", self.rotational_stiffness, "N m/rad"))

    @property
    def hard(self) -> bool:
        """Whether the support is rigid (``stiffness is None``)."""
        return self.stiffness is None


@dataclass(frozen=True)
class Joint:
    """An expansion joint between two spans: the deck is cut there.

    Each span then bends on its own (a chain of simple spans), and the joint is a road
    feature under every wheel: a gap it drops into and/or a step up to the next span.

    Parameters
    ----------
    gap : float
        Width of the open gap a wheel crosses [m], >= 0 (0: none).
    depth : float
        How far a point contact drops into the gap [m], > 0 when ``gap > 0``.
    step : float
        Height of the next span's surface above the previous one's at the joint [m]
        (either sign; 0: none).
    """

    gap: float = 0.0
    depth: float = 0.0
    step: float = 0.0

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "gap", validation.non_negative("Joint gap", self.gap, "m"))
        set_(self, "depth", validation.non_negative("Joint depth", self.depth, "m"))
        set_(self, "step", validation.real("Joint step", self.step, "m"))
        if self.gap > 0 and self.depth <= 0:
            raise ValueError(f"Joint depth must be > 0 m for a gap of {self.gap} m (how far "
                             f"a wheel drops into it)")


@dataclass(frozen=True)
class Region:
    """A part of a bridge: an ``x`` range, optionally narrowed to a ``y`` range or to the
    member on one mesh line.

    Parameters
    ----------
    x : (float, float)
        ``x0 <= x <= x1`` [m]: the elements whose middle lies in it.
    y : (float, float), optional
        ``y0 <= y <= y1`` [m] across a deck (slab elements and members alike).
    line : int, optional
        Only the girder on this 1-based mesh line across the width (a deck), or the
        cross-beam on this 1-based line along x with ``axis="y"``.
    axis : {"x", "y"}
        The direction of the member ``line`` names.
    """

    x: tuple[float, float]
    y: tuple[float, float] | None = None
    line: int | None = None
    axis: str = "x"

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "x", _interval("Region x", self.x))
        if self.y is not None:
            set_(self, "y", _interval("Region y", self.y))
        if self.line is not None:
            set_(self, "line", validation.count("Region line", self.line))
        validation.one_of("Region axis", self.axis, ("x", "y"))

    def holds(self, kind: np.ndarray, x: np.ndarray, y: np.ndarray, line: np.ndarray
              ) -> np.ndarray:
        """Mask of the element records (kind code, middle ``x, y`` [m], 0-based line) in
        the region: kind 0 a slab (or the beam bridge's beam) element, 1 a member along x,
        2 a member along y."""
        tol = 1e-9 * max(abs(self.x[1]), 1.0)
        inside = (x >= self.x[0] - tol) & (x <= self.x[1] + tol)
        if self.y is not None:
            inside &= (y >= self.y[0] - tol) & (y <= self.y[1] + tol)
        if self.line is not None:
            inside &= (kind == (1 if self.axis == "x" else 2)) & (line == self.line - 1)
        return inside


def _interval(name: str, value) -> tuple[float, float]:
    values = validation.reals(name, value, length=2)
    a, b = (float(v) for v in values)
    if not a < b:
        raise ValueError(f"{name} must be an increasing range (lo, hi) in m, got {value!r}")
    return a, b


@dataclass(frozen=True, eq=False)
class Assembly:
    """The element matrices a bridge was assembled from, to change some of them later
    (:meth:`Bridge.with_damage`).

    Attributes
    ----------
    n_total : int
        Number of nodal dofs (constrained ones included).
    free : ndarray
        Nodal-dof index of each free dof.
    dofs : tuple of ndarray
        Nodal-dof indices of each element.
    stiffness : tuple of ndarray
        Each element's stiffness matrix.
    kind, x, y, line : ndarray
        Per element: 0 a slab (or beam) element, 1 a member along x, 2 one along y; the
        middle ``(x, y)`` [m]; the member's 0-based mesh line (-1 for a slab element).
    factor : ndarray
        The factor multiplying each element's stiffness (1: as built).
    """

    n_total: int
    free: np.ndarray
    dofs: tuple
    stiffness: tuple
    kind: np.ndarray
    x: np.ndarray
    y: np.ndarray
    line: np.ndarray
    factor: np.ndarray


@dataclass(frozen=True)
class Member:
    """A beam member of a bridge model: the beam itself, a girder or a cross-beam.

    Attributes
    ----------
    axis : {"x", "y"}
        Direction of the member (girders and the beam bridge along ``x``, cross-beams
        along ``y``).
    line : int
        0-based node-line index it runs on (``j`` for a member along x, ``i`` along y).
    bending_stiffness : float
        ``EI`` of the member element [N m^2] (a composite girder: the composite section's
        inertia less the slab strip's own, which the plates carry).
    torsional_stiffness : float
        ``GJ`` [N m^2].
    mass_per_length, polar_mass_per_length : float
        ``rho A`` [kg/m] and ``rho I_p`` [kg m].
    youngs_modulus : float, optional
        ``E`` [Pa] (for stresses).
    neutral_axis : float, optional
        Height of the composite section's neutral axis above the girder's soffit [m].
    depth : float, optional
        Height of the section's top fibre (the top of the slab) above the soffit [m].
    """

    axis: str
    line: int
    bending_stiffness: float
    torsional_stiffness: float = 0.0
    mass_per_length: float = 0.0
    polar_mass_per_length: float = 0.0
    youngs_modulus: float | None = None
    neutral_axis: float | None = None
    depth: float | None = None


#: above this many free dofs the eigenproblem is solved by sparse shift-invert
DENSE_EIGEN_LIMIT = 4000


@dataclass(frozen=True, eq=False)
class Bridge:
    """A finite-element bridge model (free dofs only).

    Attributes
    ----------
    length : float
        Length of the deck ``L`` [m] (``0 <= x <= L``).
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
    supports : tuple of Support
        The support lines, in ascending ``x`` (default: hard supports at ``x = 0`` and
        ``x = L``). A plate built with ``supports="all"`` is also held on its side edges
        ``y = 0`` and ``y = width``, which are not support lines.
    members : tuple of Member
        The beam members (the beam bridge's beam, girders, cross-beams).
    rigidity : ndarray (3, 3), optional
        The plate's rigidity ``D`` [N m] (decks).
    support_dofs : ndarray of int, optional
        Nodal-dof indices ``node * dofs_per_node`` of the constrained ``w`` of every
        support node (whose reactions the model reports).
    support_stiffness, support_mass : scipy.sparse.csr_matrix, optional
        Their rows of the unconstrained stiffness [N/m, N] and mass [kg, kg m] matrices
        over the free dofs: a hard support node's reaction is ``K_cf U + C_cf U' +
        M_cf U''`` plus the loads applied straight to it; an elastic bearing's is its
        spring force ``-k w`` (its row holds ``-k`` at the node's free ``w``).
    support_lines : tuple of int
        The node-line index ``i`` (into ``x_nodes``) of each support in :attr:`supports`.
    joints : tuple of (float, Joint)
        ``x`` [m] and the :class:`Joint` of each cut in the deck; at a cut the node line
        appears twice in ``x_nodes`` (one per span end, not connected).
    assembly : Assembly, optional
        The element stiffness matrices, for :meth:`with_damage`.
    surface : tuple
        Road features fixed to the bridge, at positions on its own ``x`` [m] (an approach
        slab's settlement ramp before ``x = 0``, a bump on the deck): any object with an
        ``x`` that :func:`bvi_nb.roughness.add_defects` takes. Every crossing adds them,
        and the joints' gaps and steps, to its road (:meth:`with_surface`).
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
    supports: tuple[Support, ...] = ()
    members: tuple[Member, ...] = ()
    rigidity: np.ndarray | None = None
    support_dofs: np.ndarray | None = None
    support_stiffness: sp.csr_matrix | None = None
    support_mass: sp.csr_matrix | None = None
    support_lines: tuple[int, ...] = ()
    joints: tuple = ()
    assembly: Assembly | None = None
    surface: tuple = ()
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        supports = tuple(self.supports) or (Support(0.0), Support(float(self.length)))
        if not all(isinstance(s, Support) for s in supports):
            raise ValueError("supports must be a sequence of bvi_nb.bridges.Support")
        if not self.support_lines:
            lines = tuple(int(np.argmin(np.abs(np.asarray(self.x_nodes) - s.x)))
                          for s in supports)
            object.__setattr__(self, "support_lines", lines)
        order = sorted(range(len(supports)), key=lambda k: (supports[k].x,
                                                            self.support_lines[k]))
        object.__setattr__(self, "supports", tuple(supports[k] for k in order))
        object.__setattr__(self, "support_lines",
                           tuple(int(self.support_lines[k]) for k in order))

    def _support_xs(self) -> np.ndarray:
        return np.unique([s.x for s in self.supports])

    @property
    def spans(self) -> tuple[float, ...]:
        """Lengths between consecutive support lines [m] (one span: ``(length,)``; the two
        supports of a joint count once)."""
        return tuple(float(d) for d in np.diff(self._support_xs()))

    def span_midpoints(self) -> tuple[float, ...]:
        """``x`` of the middle of each span [m]: the default output locations."""
        xs = self._support_xs()
        return tuple(float(0.5 * (a + b)) for a, b in zip(xs[:-1], xs[1:], strict=True))

    def continuous_supports(self) -> tuple[int, ...]:
        """Indices into :attr:`supports` of the interior supports the deck is continuous
        over (where it hogs): not an end of the deck, not at a joint."""
        xs = [s.x for s in self.supports]
        tol = 1e-9 * max(self.length, 1.0)
        return tuple(k for k, x in enumerate(xs)
                     if tol < x < self.length - tol
                     and sum(abs(x - other) <= tol for other in xs) == 1
                     and 0 < self.support_lines[k] < self.n_x)

    def with_surface(self, *features) -> Bridge:
        """A copy of this bridge with road features fixed to it (positions on the bridge's
        ``x`` [m]; :attr:`surface`), added to those it has.

        Parameters
        ----------
        *features
            Defects of :mod:`bvi_nb.roughness.defects` (``SettlementRamp(x=0.0, length=6,
            depth=0.02)`` for a settled approach slab, a ``Bump``, a ``Step``, ...).
        """
        for f in features:
            if not (hasattr(f, "x") and hasattr(f, "part") and hasattr(f, "jumps")):
                raise ValueError(f"with_surface takes road defects (bvi_nb.roughness.Bump, "
                                 f"Step, JointGap, SettlementRamp, ...), got {f!r}")
        return dataclasses.replace(self, surface=self.surface + tuple(features),
                                   _cache=self._cache)

    # ------------------------------------------------------------------ damage
    def with_damage(self, region, factor: float) -> Bridge:
        """A copy of this bridge whose stiffness is ``factor`` times its own in ``region``.

        Parameters
        ----------
        region : Region or (float, float)
            Where: a :class:`Region` or an ``x`` range ``(x0, x1)`` [m] (the whole
            cross-section there). An element belongs to it if its middle does.
        factor : float
            Multiplies the stiffness of the elements there (> 0; 0.7 is a 30 % loss, and a
            factor above 1 a stiffening, e.g. a repair or a strengthened region).

        Returns
        -------
        Bridge
            Same mesh, mass and damping law (the same Rayleigh ``alpha, beta``); the
            stiffness, the support rows and the moments recovered in the region (``EI``,
            ``D`` times the factor) change. Damage compounds: a second call on an
            overlapping region multiplies again.
        """
        if not isinstance(region, Region):
            region = Region(x=region)
        factor = validation.positive("factor", factor)
        a = self.assembly
        if a is None:
            raise ValueError("this bridge keeps no element matrices: build it with "
                             "bridges.beam, plate or slab_girder")
        hit = np.flatnonzero(region.holds(a.kind, a.x, a.y, a.line))
        if hit.size == 0:
            raise ValueError(f"region {region} holds no element of this bridge (x 0.."
                             f"{self.length:g} m)")
        rows, cols, vals = [], [], []
        for e in hit:
            dofs = np.asarray(a.dofs[e], dtype=np.int64)
            rows.append(np.repeat(dofs, dofs.size))
            cols.append(np.tile(dofs, dofs.size))
            vals.append((factor - 1.0) * a.factor[e] * np.asarray(a.stiffness[e]).ravel())
        change = sp.coo_matrix((np.concatenate(vals), (np.concatenate(rows),
                               np.concatenate(cols))), shape=(a.n_total, a.n_total)).tocsr()
        stiffness = (self.stiffness + change[a.free][:, a.free]).tocsr()
        support_stiffness = self.support_stiffness
        if support_stiffness is not None:
            hard = sp.diags((self.dof_map.ravel()[self.support_dofs] < 0).astype(float))
            support_stiffness = (support_stiffness  # a bearing's row is its spring alone
                                 + hard @ change[self.support_dofs][:, a.free]).tocsr()
        factors = a.factor.copy()
        factors[hit] *= factor
        return dataclasses.replace(self, stiffness=stiffness,
                                   support_stiffness=support_stiffness,
                                   assembly=dataclasses.replace(a, factor=factors), _cache={})

    def stiffness_factor(self, kind: int, x: float, y: float = 0.0, line: int = -1
                         ) -> float:
        """The damage factor of the element of ``kind`` (0 slab or beam, 1 member along x,
        2 along y; on 0-based ``line``) whose middle is nearest ``(x, y)`` [m] (a point on
        a node: the element on its positive side; 1.0 if the bridge keeps no element
        matrices)."""
        a = self.assembly
        if a is None:
            return 1.0
        mask = a.kind == kind
        if kind:
            mask &= a.line == line
        candidates = np.flatnonzero(mask)
        if candidates.size == 0:
            return 1.0
        nudge = 1e-9 * max(self.length, 1.0)  # a point on a node: the positive side's
        distance = np.hypot(a.x[candidates] - x - nudge, a.y[candidates] - y - nudge)
        return float(a.factor[candidates[np.argmin(distance)]])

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
            n = validation.count("n", n)
            if n > self.n_dof:
                raise ValueError(f"n={n} modes requested, but the model has {self.n_dof} "
                                 f"(one per free dof): n must lie in 1..{self.n_dof}")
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
        values = validation.function_values("the damping law", law, frequencies,
                                            what="natural frequency")
        return _checked_ratios(values, "damping law")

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
        if isinstance(ratios, ModalDamping | RayleighDamping):
            law = ratios
        elif callable(ratios):
            law = ratios
            values = validation.function_values(
                "ratios", law, self.frequencies(min(self.n_dof, 20)), what="natural frequency")
            _checked_ratios(values, "ratios")
        else:
            law = ModalDamping(tuple(_checked_ratios(ratios, "ratios")))
        return dataclasses.replace(self, damping_law=law, _cache=self._cache)

    # ------------------------------------------------------------------ nodes
    def _node_index(self, k: int) -> int:
        return validation.count("k: node number", k, 1, self.n_nodes) - 1

    def node_xy(self, k: int) -> tuple[float, float]:
        """Position ``(x, y)`` [m] of paper-style 1-based node ``k``."""
        n = self._node_index(k)
        i, j = divmod(n, len(self.y_nodes))
        return float(self.x_nodes[i]), float(self.y_nodes[j])

    def node_at(self, x: float, y: float = 0.0, tol: float = 1e-6) -> int:
        """Paper-style node number of the node at ``(x, y)`` [m] (within ``tol`` m)."""
        x, y = validation.real("x", x, "m"), validation.real("y", y, "m")
        tol = validation.positive("tol", tol, "m")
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
        lane_y = validation.real("lane_y", lane_y, "m")
        tol = 1e-9 * max(self.width, 1.0)
        if lane_y < -tol or lane_y > self.width + tol:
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
        x = np.atleast_1d(validation.array("x", x, unit="m")).ravel()
        ex, sx, hx = locate(self.x_nodes, x, "x")
        ny1 = len(self.y_nodes)
        if self.kind == "beam":
            nodes = np.stack([ex, ex + 1], axis=1)
            n, n_x, n_xx = beam_element.shape_functions(sx, hx)
        else:
            if y is None:
                raise ValueError("y positions are required for a plate deck")
            y = np.atleast_1d(validation.array("y", y, unit="m")).ravel()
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
        if isinstance(derivative, bool) or derivative not in (0, 1, 2):
            raise ValueError(f"derivative must be 0, 1 or 2, got {derivative!r}")
        derivative = int(derivative)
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

