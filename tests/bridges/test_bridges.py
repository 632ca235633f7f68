"""Slab-girder decks and the paper's bridge."""

import dataclasses

import numpy as np
import pytest

from bvi_nb import bridges, paper

E, RHO = 30.0e9, 2400.0


@pytest.fixture(scope="module")
def paper_bridge():
    return paper.bridge()


# Regression tests on stored numbers: the two tests below compare the code with numbers it
# produced itself (the span calibrated to f1 = 3.45 Hz, stored as paper.SPAN). They catch a
# change of the model, not a wrong model; the independent checks of the same bridge (f1 and
# f2 against a composite-beam formula and a hand torsion estimate) are in
# tests/bridges/test_ref_members.py::test_paper_bridge_frequencies_match_hand_estimates.


def test_paper_first_frequency_and_damping(paper_bridge):
    """Regression (stored number): f1 at the stored span is the calibration target."""
    f = paper_bridge.frequencies(10)
    assert f[0] == pytest.approx(paper.FIRST_FREQUENCY_HZ, rel=5e-3)
    assert np.all(np.diff(f) >= 0)
    # calibrated damping: Rayleigh with 2 % at 3.45 Hz (and at f2, far above mode 2)
    assert paper_bridge.damping_ratios(1)[0] == pytest.approx(0.02, rel=1e-4)
    assert paper_bridge.damping_ratios(2)[1] < 0.02
    assert paper_bridge.kind == "slab_girder"
    assert (paper_bridge.n_x, paper_bridge.n_y) == (10, 6)
    assert paper_bridge.length == pytest.approx(paper.SPAN)
    assert paper_bridge.width == pytest.approx(9.6012)


def test_calibration_reproduces_stored_span():
    """Regression (stored number): re-running the calibration gives the stored span."""
    assert paper.calibrate_span() == pytest.approx(paper.SPAN, abs=5e-4)


def test_paper_output_nodes_on_the_lane(paper_bridge):
    length = paper_bridge.length
    for k, fraction in zip(paper.OUTPUT_NODES, (0.1, 0.5, 0.8), strict=True):
        x, y = paper_bridge.node_xy(k)
        assert x == pytest.approx(fraction * length, abs=1e-9)
        assert abs(y - paper.LANE_Y) < 1e-3
        assert paper_bridge.node_at(x, y) == k
        # w at the node is its own dof: the contact row picks exactly that dof
        row = paper_bridge.contact_matrix([x], [y]).toarray().ravel()
        assert row[paper_bridge.w_dof(k)] == pytest.approx(1.0)
        assert np.sum(np.abs(row)) == pytest.approx(1.0)
    paper_bridge.check_lane(paper.LANE_Y)
    # the lane lies over the second girder
    assert paper_bridge.y_nodes[paper_bridge.girder_lines[1]] == pytest.approx(3.2004)


def test_paper_mesh_members(paper_bridge):
    assert len(paper_bridge.girder_lines) * paper_bridge.n_x == 50
    assert paper_bridge.girder_lines == (1, 2, 3, 4, 5)
    assert paper_bridge.cross_beam_lines == (5,)
    for k in (1, 7, 71, 77):  # end-line nodes are supported
        with pytest.raises(ValueError, match="constrained"):
            paper_bridge.w_dof(k)


def test_paper_modes_mass_normalised_and_symmetry(paper_bridge):
    phi = paper_bridge.modes(10)
    assert np.allclose(phi.T @ paper_bridge.mass @ phi, np.eye(10), atol=1e-9)
    # first mode: bending, symmetric across the width; second: torsion, antisymmetric
    width = paper_bridge.width
    y = np.linspace(0.0, width, 7)
    x = np.full(7, paper_bridge.length / 2)
    left = paper_bridge.contact_matrix(x, y) @ phi[:, :2]
    mirror = paper_bridge.contact_matrix(x, width - y) @ phi[:, :2]
    assert np.allclose(left[:, 0], mirror[:, 0], atol=1e-9 * np.abs(left).max())
    assert np.allclose(left[:, 1], -mirror[:, 1], atol=1e-9 * np.abs(left).max())


def test_composite_inertia_of_two_rectangles():
    b, h, t = 0.4, 1.0, 0.2
    profile = bridges.GirderProfile(b * h, b * h**3 / 12, 0.01, h, h / 2)
    assert profile.composite_inertia(t, b) == pytest.approx(b * (h + t) ** 3 / 12)
    section = profile.beam_section(t, b)
    assert section.inertia == pytest.approx(b * (h + t) ** 3 / 12 - b * t**3 / 12)
    assert section.area == profile.area


def test_one_way_slab_matches_beam_formula():
    # nu = 0: a slab supported on x = 0, L only bends like a beam of EI = D W
    length, width, t = 12.0, 4.0, 0.3
    deck = bridges.slab_girder(length, width, 12, 4, t, E, 0.0, RHO, damping_ratios=(0, 0))
    ei = E * t**3 / 12 * width
    m = RHO * t * width
    exact = (np.pi / length) ** 2 * np.sqrt(ei / m) / (2 * np.pi)
    # observed 1.1e-5 (12 x 4 ACM elements); tolerance ~3x
    assert deck.frequencies(1)[0] == pytest.approx(exact, rel=3.5e-5)


def test_girders_on_every_line_add_bending_stiffness_and_mass():
    length, width, t, n_y = 12.0, 4.0, 0.2, 4
    section = bridges.BeamSection(area=0.3, inertia=0.02, torsion_constant=0.0)
    deck = bridges.slab_girder(
        length, width, 12, n_y, t, E, 0.0, RHO, girder_lines=range(1, n_y + 2),
        girder_section=section, damping_ratios=(0, 0),
    )  # fmt: skip
    ei = E * (t**3 / 12 * width + (n_y + 1) * section.inertia)
    m = RHO * (t * width + (n_y + 1) * section.area)
    exact = (np.pi / length) ** 2 * np.sqrt(ei / m) / (2 * np.pi)
    # observed 9.8e-4 (the girders' consistent mass on a coarse mesh); tolerance ~3x
    assert deck.frequencies(1)[0] == pytest.approx(exact, rel=3e-3)


def test_sparse_eigen_path_agrees_with_dense(monkeypatch):
    dense = paper.bridge()
    monkeypatch.setattr(bridges, "DENSE_EIGEN_LIMIT", 10)
    sparse = paper.bridge()
    assert np.allclose(sparse.frequencies(6), dense.frequencies(6), rtol=1e-8)
    phi = sparse.modes(6)
    assert np.allclose(phi.T @ sparse.mass @ phi, np.eye(6), atol=1e-8)
    assert np.allclose(np.abs(phi), np.abs(dense.modes(6)), atol=1e-6)


def test_bridge_is_frozen(paper_bridge):
    with pytest.raises(dataclasses.FrozenInstanceError):
        paper_bridge.length = 3.0


def _deck(**kwargs):
    args = dict(
        length=20.0, width=6.0, n_x=4, n_y=3, slab_thickness=0.2, youngs_modulus=E,
        poisson_ratio=0.2, density=RHO, girder_lines=(2, 3), girder_section=paper.GIRDER,
        cross_beam_lines=(3,), cross_beam_section=paper.DIAPHRAGM,
    )  # fmt: skip
    return bridges.slab_girder(**(args | kwargs))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(length=0.0), "^length must"),
        (dict(width=-1.0), "^width must"),
        (dict(slab_thickness=0.0), "^slab_thickness must"),
        (dict(youngs_modulus=0.0), "^youngs_modulus must"),
        (dict(density=-2.0), "^density must"),
        (dict(poisson_ratio=0.5), "^poisson_ratio must"),
        (dict(poisson_ratio=-1.2), "^poisson_ratio must"),
        (dict(n_x=0), "^n_x must"),
        (dict(girder_lines=(0,)), "girder_lines: mesh line 0 does not exist"),
        (dict(girder_lines=(5,)), "girder_lines: mesh line 5 does not exist"),
        (dict(girder_lines=(2, 2)), "girder_lines: repeated"),
        (dict(cross_beam_lines=(6,)), "cross_beam_lines: mesh line 6"),
        (dict(girder_section=None), "girder_section is required"),
        (dict(cross_beam_section=None), "cross_beam_section .* is required"),
        (dict(damping_ratios=(-0.1, 0.02)), r"damping_ratios\[0\] must lie in \[0, 1\)"),
        (dict(damping_modes=(1, 1)), "damping_modes must be two different"),
    ],
)
def test_bad_slab_girder_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        _deck(**kwargs)


def test_bad_sections_and_points():
    with pytest.raises(ValueError, match="^area must"):
        bridges.BeamSection(area=0.0, inertia=1.0)
    with pytest.raises(ValueError, match="^inertia must"):
        bridges.BeamSection(area=1.0, inertia=-1.0)
    with pytest.raises(ValueError, match="centroid_height must be below"):
        bridges.GirderProfile(0.3, 0.05, 0.01, depth=1.0, centroid_height=1.2)
    deck = _deck()
    with pytest.raises(ValueError, match="outside"):
        deck.shape_rows([5.0], [6.5])
    with pytest.raises(ValueError, match="outside"):
        deck.contact_matrix([20.5], [1.0])
    with pytest.raises(ValueError, match="off the deck"):
        deck.check_lane(-0.2)
    with pytest.raises(ValueError, match="^k: node number must be"):
        deck.node_xy(0)
    with pytest.raises(ValueError, match="n must be an integer >= 1"):
        deck.frequencies(0)


def test_classify_mode(paper_bridge):
    assert bridges.classify_mode(paper_bridge, 0) == "bending (n=1)"
    assert bridges.classify_mode(paper_bridge, 1) == "torsion (n=1)"
    beam = bridges.beam(20.0, 1e10, 1e4, 8)
    assert [bridges.classify_mode(beam, i) for i in range(3)] == [
        "bending (n=1)", "bending (n=2)", "bending (n=3)",
    ]  # fmt: skip


# ----------------------------------------------------------------- small guards and accessors


def test_model_guards_and_accessors():
    """Mutation survivors of bridges.py that a user meets directly."""
    with pytest.raises(ValueError, match=r"damping_ratio must lie in \[0, 1\)"):
        bridges.beam(10.0, 1e9, 1e3, 4, damping_ratio=1.0)
    with pytest.raises(ValueError, match="centroid_height must be below"):
        bridges.GirderProfile(area=0.5, inertia=0.2, torsion_constant=0.0, depth=1.0,
                              centroid_height=1.0)
    for obj, name in ((bridges.RayleighDamping(0.1, 0.001), "alpha"),
                      (bridges.GirderProfile(0.5, 0.2, 0.0, 1.0, 0.5), "area")):
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(obj, name, 1.0)
    # torsion and torsional mass are neglected unless given
    section = bridges.BeamSection(0.5, 0.2)
    assert (section.torsion_constant, section.polar_inertia) == (0.0, 0.0)
    assert bridges.GirderProfile(0.5, 0.2, 0.0, 1.0, 0.5).polar_inertia == 0.0
    beam = bridges.beam(10.0, 1e9, 1e3, 4)
    deck = bridges.plate(2.0, 1.0, 4, 2, 0.01, 2e11, 0.3, 7800.0)
    assert (beam.dofs_per_node, deck.dofs_per_node) == (2, 3)
    # node_at: y defaults to 0 (a beam's line), a tolerance of 1e-6 m
    assert beam.node_xy(beam.node_at(5.0)) == (5.0, 0.0)
    assert beam.node_at(5.0 + 5e-7) == beam.node_at(5.0)
    for x, y in ((5.0 + 2e-6, 0.0), (5.0, 0.3)):
        with pytest.raises(ValueError, match="no node at"):
            deck.node_at(x / 5.0, y) if y else beam.node_at(x)
    # lanes on the deck edges are on the deck
    deck.check_lane(0.0)
    deck.check_lane(1.0)


def test_plate_rayleigh_damping_defaults_to_modes_one_and_two():
    deck = bridges.plate(2.0, 1.0, 4, 2, 0.01, 2e11, 0.3, 7800.0, damping_ratios=(0.02, 0.03))
    np.testing.assert_allclose(deck.damping_ratios(2), [0.02, 0.03], rtol=1e-9)


def test_proportional_laws_give_their_ratio_at_their_frequency():
    """Rayleigh ratio xi(w) = alpha / (2 w) + beta w / 2 (written here, not taken from the
    code): each one-term law gives the requested ratio at the requested frequency."""
    f, w = 2.5, 2 * np.pi * 2.5
    mass = bridges.mass_proportional(0.05, f)
    stiff = bridges.stiffness_proportional(0.03, f)
    assert mass.beta == 0.0 and stiff.alpha == 0.0
    assert mass.alpha / (2 * w) == pytest.approx(0.05, rel=1e-12)
    assert stiff.beta * w / 2 == pytest.approx(0.03, rel=1e-12)
    with pytest.raises(dataclasses.FrozenInstanceError):
        bridges.BeamSection(0.5, 0.2).area = 1.0


def test_sparse_eigen_path_gives_the_dense_modes(monkeypatch):
    # above DENSE_EIGEN_LIMIT dofs a few modes come from sparse shift-invert; lower the
    # limit so a small beam takes that path, and compare with the dense solution
    dense = bridges.beam(20.0, 2e10, 1e4, 30)
    f_dense, phi_dense = dense.frequencies(), dense.modes()
    monkeypatch.setattr(bridges.model, "DENSE_EIGEN_LIMIT", 5)
    sparse = bridges.beam(20.0, 2e10, 1e4, 30)
    f, phi = sparse.frequencies(6), sparse.modes(6)
    assert ("sparse", 6) in sparse._cache and "dense" not in sparse._cache
    # eigsh's own tolerance: observed 2.1e-10 (frequencies)
    np.testing.assert_allclose(f, f_dense[:6], rtol=2e-9)
    # up to sign: _fix_signs' reference entry is round-off small for the antisymmetric modes
    signs = np.sign(np.sum(phi * phi_dense[:, :6], axis=0))
    np.testing.assert_allclose(phi * signs, phi_dense[:, :6], rtol=0,
                               atol=1e-6 * np.abs(phi_dense[:, :6]).max())
    # all modes but one: beyond what shift-invert can give (k < n_dof - 1), hence dense
    np.testing.assert_allclose(sparse.frequencies(sparse.n_dof - 1), f_dense[:-1], rtol=1e-12)


def test_slab_girder_default_damping_is_two_percent_on_the_first_two_modes():
    deck = bridges.slab_girder(10.0, 4.0, 6, 4, 0.2, 30e9, 0.2, 2400.0)
    np.testing.assert_allclose(deck.damping_ratios(2), [0.02, 0.02], rtol=1e-12)
    assert deck.damping_ratios(4)[2] != pytest.approx(0.02, rel=1e-3)  # pinned at 1 and 2


def test_cross_beams_may_sit_on_every_mesh_line_and_no_further():
    section = paper.DIAPHRAGM
    bridges.slab_girder(10.0, 4.0, 6, 4, 0.2, 30e9, 0.2, 2400.0,
                        cross_beam_lines=(1, 7), cross_beam_section=section)
    with pytest.raises(ValueError, match=r"cross_beam_lines: mesh line 8 does not exist"):
        bridges.slab_girder(10.0, 4.0, 6, 4, 0.2, 30e9, 0.2, 2400.0,
                            cross_beam_lines=(8,), cross_beam_section=section)


def test_simply_supported_plate_fixes_w_and_the_tangential_slope_on_every_edge():
    # supports="all": w and the slope along the edge vanish on x = 0, L (theta_x) and on
    # y = 0, W (theta_y); counted independently from the mesh
    nx, ny = 4, 3
    deck = bridges.plate(8.0, 6.0, nx, ny, 0.2, 30e9, 0.2, 2400.0, supports="all")
    nodes = [(i, j) for i in range(nx + 1) for j in range(ny + 1)]
    fixed = set()
    for i, j in nodes:
        if i in (0, nx):
            fixed |= {(i, j, "w"), (i, j, "theta_x")}
        if j in (0, ny):
            fixed |= {(i, j, "w"), (i, j, "theta_y")}
    assert deck.n_dof == 3 * len(nodes) - len(fixed)


def test_one_zero_rayleigh_ratio_is_refused_not_taken_as_undamped():
    # xi(w) = alpha/(2w) + beta w/2 vanishing at one mode needs alpha, beta of opposite
    # signs: refused, whereas two zero ratios are the undamped deck
    for ratios in ((0.0, 0.03), (0.03, 0.0)):
        with pytest.raises(ValueError, match=r"damping_ratios\[0\] = .*(alpha|beta) would be "
                           "negative"):
            bridges.slab_girder(10.0, 4.0, 6, 4, 0.2, 30e9, 0.2, 2400.0,
                                damping_ratios=ratios)
    deck = bridges.slab_girder(10.0, 4.0, 6, 4, 0.2, 30e9, 0.2, 2400.0, damping_ratios=(0, 0))
    np.testing.assert_array_equal(deck.damping_ratios(3), 0.0)


def test_a_single_girder_acts_with_the_whole_deck_width():
    width, t = 4.0, 0.2
    kw = dict(girder_lines=(3,))
    profile = bridges.slab_girder(10.0, width, 6, 4, t, 30e9, 0.2, 2400.0,
                                  girder_section=paper.GIRDER, **kw)
    section = bridges.slab_girder(10.0, width, 6, 4, t, 30e9, 0.2, 2400.0,
                                  girder_section=paper.GIRDER.beam_section(t, width), **kw)
    assert abs(profile.stiffness - section.stiffness).max() == 0.0
    np.testing.assert_allclose(profile.frequencies(3), section.frequencies(3), rtol=1e-12)


def test_two_girders_act_with_the_slab_between_them():
    width, t = 4.0, 0.2  # 4 strips of 1 m: girders on lines 2 and 4 are 2 m apart
    kw = dict(girder_lines=(2, 4))
    profile = bridges.slab_girder(10.0, width, 6, 4, t, 30e9, 0.2, 2400.0,
                                  girder_section=paper.GIRDER, **kw)
    section = bridges.slab_girder(10.0, width, 6, 4, t, 30e9, 0.2, 2400.0,
                                  girder_section=paper.GIRDER.beam_section(t, 2.0), **kw)
    assert abs(profile.stiffness - section.stiffness).max() == 0.0
