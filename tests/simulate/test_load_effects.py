"""Load effects (moments, shears, reactions, strains, plate moments) against closed forms,
Frýba's series, equilibrium and Monte Carlo; the static correction against the full model."""

import numpy as np
import pytest

from bvi_nb import bridges, moments, montecarlo, paper, roughness, simulate
from bvi_nb.outputs import Output
from bvi_nb.vehicles import MovingForce, MovingMass, Oscillator

L, EI, MASS, P = 20.0, 2.0e9, 8.0e3, 1.0e5


@pytest.fixture(scope="module")
def beam20():
    return bridges.beam(L, EI, MASS, 20)


def _moment(x, a):
    """Simply supported beam, unit... load P at a: sagging moment at x [N m]."""
    return np.where(a <= x, P * a * (L - x) / L, P * x * (L - a) / L)


def _shear(x, a):
    """dM/dx at x under P at a [N] (beam convention: +P(L - a)/L left of the load)."""
    return np.where(a < x, -P * a / L, P * (L - a) / L)


def test_static_beam_effects_are_exact_for_any_load_position(beam20):
    """Moments and shears at nodes and inside elements under a load anywhere: the nodal
    interpolation plus the element's fixed-fixed solution under a load inside it
    (bridges.effects.in_element_lines) is the exact statics of the beam."""
    h = L / 20
    loads = np.linspace(0.0, L, 161)  # on nodes, and at 1/8-element steps inside them
    il = simulate.influence_line
    for x in (5.0, L / 2, 13.0, 13.0 + 0.3 * h, L):  # on nodes, inside an element, the end
        moment = P * il(beam20, Output("moment", x=x), loads)
        # observed 8e-13 of PL/4 (the old nodal-only moment erred by up to the fixed-end
        # moment P a b^2 / h^2 = 0.15 P h for a load inside the section's element)
        assert np.abs(moment - _moment(x, loads)).max() < 3e-12 * P * L / 4, x
        if x < L:
            shear = P * il(beam20, Output("shear", x=x + 0.5 * h), loads)
            off = ~np.isclose(loads, x + 0.5 * h)  # the jump itself
            # observed 5e-13 of P
            assert np.abs(shear - _shear(x + 0.5 * h, loads))[off].max() < 1.5e-12 * P, x
    left = P * il(beam20, Output("reaction", support=0), loads)
    right = P * il(beam20, Output("reaction", support=1), loads)
    # observed 6e-13 of P: statics of the supports (the load straight on a support too)
    np.testing.assert_allclose(left, P * (L - loads) / L, rtol=0, atol=3e-12 * P)
    np.testing.assert_allclose(right, P * loads / L, rtol=0, atol=3e-12 * P)
    np.testing.assert_allclose(P * il(beam20, Output("reaction", node=21), loads), right,
                               rtol=0, atol=3e-12 * P)


def test_two_span_moments_against_the_three_moment_equation():
    """A continuous beam of two equal spans l: Clapeyron gives the support moment
    M_B = -a (l^2 - a^2) / (4 l^2) for a unit load at a from the nearer end support, and
    the span moments follow by statics; the FE influence lines (8 elements a span) match
    for loads anywhere, also inside the elements next to the sections."""
    span = 20.0
    beam = bridges.beam(EI=EI, mass_per_length=MASS, n_elements=(8, 8), spans=(span, span))
    loads = np.linspace(0.0, 2 * span, 257)
    near = np.where(loads <= span, loads, 2 * span - loads)
    support = -near * (span**2 - near**2) / (4 * span**2)
    for x in (20.0, 10.0, 11.3, 26.7):
        if x <= span:
            simple = np.where(loads <= span, np.where(loads <= x, loads * (span - x) / span,
                                                      x * (span - loads) / span), 0.0)
            exact = simple + support * x / span
        else:
            xr = x - span
            simple = np.where(loads >= span, np.where(loads - span <= xr,
                                                      (loads - span) * (span - xr) / span,
                                                      xr * (2 * span - loads) / span), 0.0)
            exact = simple + support * (span - xr) / span
        moment = simulate.influence_line(beam, Output("moment", x=x), loads)
        # observed 6.5e-14 m (per N) against l/4 = 5 m
        assert np.abs(moment - exact).max() < 2e-14 * span, x


def _fryba_moment(x, t, v, n_terms=2000):
    """Frýba's series for the sagging midspan moment EI sum (j pi/L)^2 a_j(t) sin(j pi x/L)."""
    w1 = (np.pi / L) ** 2 * np.sqrt(EI / MASS)
    alpha = np.pi * v / L / w1
    j = np.arange(1, n_terms + 1)[:, None]
    a = (np.sin(j * np.pi * v / L * t) - alpha / j * np.sin(j**2 * w1 * t)) / (
        j**2 * (j**2 - alpha**2))
    w0 = 2 * P * L**3 / (np.pi**4 * EI)
    return EI * np.sum((j * np.pi / L) ** 2 * w0 * a * np.sin(j * np.pi * x / L), axis=0)


@pytest.mark.parametrize("alpha", [0.05, 0.2, 0.5, 0.8])
def test_moving_force_moment_and_its_daf_against_frybas_series(beam20, alpha):
    f1 = beam20.frequencies(1)[0]
    v = alpha * 2 * f1 * L
    dt = L / v / 800  # the force on every node at some step
    res = simulate.crossing(beam20, MovingForce(P), speed=v, dt=dt,
                            outputs=[Output("moment", x=L / 2)])
    on = res.t <= L / v * (1 + 1e-12)
    ref = _fryba_moment(L / 2, res.t[on], v)
    # observed up to 6.3e-3 of PL/4 over the whole crossing (4.2e-3 at the steps the force
    # is on a node): the mesh's and the step's, the force inside an element included (the
    # element's fixed-fixed moment under it, in_element_lines)
    assert np.abs(res.response[0, on, 0] - ref).max() < 2e-2 * P * L / 4
    daf, daf_ref = res.daf()[0, 0], ref.max() / (P * L / 4)
    # observed up to 0.33 % (alpha = 0.2; 20 elements)
    assert abs(daf / daf_ref - 1) < 1e-2


def test_the_static_correction_converges_in_a_few_modes_where_plain_modes_do_not(beam20):
    v = 0.5 * 2 * beam20.frequencies(1)[0] * L
    out = [Output("moment", x=L / 2), Output("shear", x=L / 4)]
    full = simulate.crossing(beam20, MovingForce(P), speed=v, outputs=out)
    scale = np.abs(full.response[0]).max(axis=0)
    plain, corrected = [], []
    for n in (2, 5, 10):
        kw = dict(speed=v, outputs=out, n_modes=n, dt=full.dt)
        a = simulate.crossing(beam20, MovingForce(P), static_correction=False, **kw)
        b = simulate.crossing(beam20, MovingForce(P), **kw)  # default: on for load effects
        assert b.info["static_correction"] and not a.info["static_correction"]
        plain.append(np.abs(a.response[0] - full.response[0]).max(axis=0) / scale)
        corrected.append(np.abs(b.response[0] - full.response[0]).max(axis=0) / scale)
    plain, corrected = np.array(plain), np.array(corrected)
    # observed (moment): plain 14 %, 5.0 %, 3.0 %; corrected 1.5 %, 0.16 %, 0.05 %
    assert np.all(plain[:, 0] > 0.025)
    assert np.all(corrected[:, 0] < [0.045, 0.005, 0.0016])
    assert np.all(corrected < plain / 5)


def test_reactions_balance_the_applied_load_and_the_inertia_at_every_step():
    beam = bridges.beam(L, EI, MASS, 10)  # undamped: no dashpot forces to ground
    g, wg = np.polynomial.legendre.leggauss(3)  # exact for the cubic accelerations
    h = L / 10
    xs = np.concatenate([e * h + (g + 1) / 2 * h for e in range(10)])
    weights = np.tile(wg * h / 2, 10)
    outputs = [Output("reaction", support=0), Output("reaction", support=1)] + [
        Output("acceleration", x=float(x)) for x in xs]
    profile = roughness.sample(roughness.honda("damaged"), length=L + 1, dx=0.05,
                               n_samples=2, seed=3)
    for vehicle, n_modes in ((MovingMass(2e4), None), (MovingMass(2e4), 6),
                             (Oscillator(2e4, 4e4, 4e6), 6)):
        res = simulate.crossing(beam, vehicle, speed=15.0, outputs=outputs,
                                n_modes=n_modes, profile=profile)
        total = res.response[:, :, 0] + res.response[:, :, 1]
        inertia = MASS * (res.response[:, :, 2:] * weights).sum(axis=2)
        load = res.tyre_force[:, :, 0]
        # observed 7e-13 (full model) to 2e-11 (six modes, corrected) of the largest load
        assert np.abs(total - load - inertia).max() < 6e-11 * np.abs(load).max()


def test_girders_and_slab_carry_the_statical_moment_of_a_section():
    deck = paper.deck()
    x = 0.25 * deck.length + 1e-3
    g, wg = np.polynomial.legendre.leggauss(4)
    edges = deck.y_nodes
    ys = np.concatenate([(edges[j] + edges[j + 1]) / 2 + g * (edges[j + 1] - edges[j]) / 2
                         for j in range(deck.n_y)])
    widths = np.concatenate([wg * (edges[j + 1] - edges[j]) / 2 for j in range(deck.n_y)])
    girders = [Output("moment", line=j + 1, x=x) for j in deck.girder_lines]
    slab = [Output("m_x", point=(x, float(y))) for y in ys]
    a = 0.6 * deck.length
    values = simulate.influence_line(deck, girders + slab, [a], lane_y=paper.LANE_Y)[0]
    total = values[:len(girders)].sum() + (values[len(girders):] * widths).sum()
    # a cut's equilibrium: observed 4e-14 relative (the ACM curvatures integrate exactly)
    assert total == pytest.approx((deck.length - a) * x / deck.length, rel=1e-11)
    assert values[:len(girders)].sum() > 0.98 * total  # the girders carry 99.1 %


def test_girder_strain_and_stress_follow_the_composite_section():
    deck = paper.deck()
    x = 0.5 * deck.length
    g = next(m for m in deck.members if m.axis == "x")
    out = [Output("moment", line=g.line + 1, x=x),
           Output("strain", line=g.line + 1, x=x, fibre="bottom"),
           Output("strain", line=g.line + 1, x=x, fibre="top"),
           Output("stress", line=g.line + 1, x=x, fibre=0.2)]
    values = simulate.influence_line(deck, out, [0.5 * deck.length], lane_y=paper.LANE_Y)[0]
    kappa = values[0] / g.bending_stiffness
    assert values[1] == pytest.approx(kappa * g.neutral_axis, rel=1e-12)  # tension
    assert values[2] == pytest.approx(-kappa * (g.depth - g.neutral_axis), rel=1e-12)
    assert values[1] > 0 > values[2]
    assert values[3] == pytest.approx(g.youngs_modulus * kappa * (g.neutral_axis - 0.2),
                                      rel=1e-12)
    # composite neutral axis of the paper's Type III girder with a 1.6002 m slab strip
    area, c, d, t, b = 0.3610, 0.515, 1.143, paper.SLAB_THICKNESS, paper.GIRDER_SPACING
    assert g.neutral_axis == pytest.approx((area * c + b * t * (d + t / 2)) / (area + b * t))


def test_signed_daf_and_concurrent_values(beam20):
    v = 0.3 * 2 * beam20.frequencies(1)[0] * L
    out = [Output("shear", x=0.75 * L), Output("moment", x=0.75 * L),
           Output("displacement", x=L / 2)]
    res = simulate.crossing(beam20, MovingForce(P), speed=v, outputs=out)
    shear, static = res.response[0, :, 0], res.static_response[:, 0]
    assert static[np.argmax(np.abs(static))] < 0  # the shear's static extreme is negative
    assert res.daf()[0, 0] == pytest.approx(np.max(-shear) / np.max(-static))
    at = np.argmax(res.response[0, :, 1])
    np.testing.assert_array_equal(res.concurrent(1)[0], res.response[0, at])
    at_w = np.argmax(np.abs(res.response[0, :, 2]))
    np.testing.assert_array_equal(res.concurrent(2)[0], res.response[0, at_w])


def test_exact_sd_of_a_moment_against_monte_carlo():
    beam = bridges.beam(L, EI, MASS, 20, damping_ratio=0.02)
    car = Oscillator(2e4, 6e4, 1.6e6)
    psd = roughness.HondaPSD(a=4e-6, f_max=1.5)
    out = [Output("moment", x=L / 2), Output("shear", x=L / 4), Output("reaction", support=0)]
    kw = dict(speed=15.0, n_modes=8, outputs=out)
    mc = montecarlo.run(beam, car, psd, n_samples=400, seed=1, progress=False, **kw)
    exact = moments.response_statistics(beam, car, psd, dx=0.1, **kw)
    ratio = mc.std.max(axis=0) / exact.std.max(axis=0)
    # the SD's sampling error at 400 samples is about 1/sqrt(2 n) = 3.5 %; observed
    # 0.981, 0.987, 1.006
    np.testing.assert_allclose(ratio, 1.0, atol=3 / np.sqrt(2 * 400))
    assert mc.concurrent.shape == (400, 3, 3)
    np.testing.assert_array_equal(mc.smooth[:, 0], exact.mean[:, 0])  # the smooth crossing


@pytest.mark.parametrize(("output", "match"), [
    (Output("moment", line=1, x=5.0), "no girder on mesh line 1"),
    (Output("moment", x=5.0), "needs line="),
    (Output("reaction", support=5), "support must be an index"),
    (Output("reaction", node=10), "not a support node"),
    (Output("m_x", point=(5.0, 1.0)), "plate moments need a plate deck"),
])
def test_load_effects_the_bridge_cannot_give_are_refused(output, match):
    bridge = bridges.beam(L, EI, MASS, 10) if output.quantity == "m_x" else paper.deck()
    if output.quantity == "reaction" and output.node == 10:
        bridge = bridges.beam(L, EI, MASS, 10)
    with pytest.raises(ValueError, match=match):
        simulate.crossing(bridge, MovingForce(P), speed=10.0, outputs=[output], n_modes=4)


def test_cross_beam_moments_sag_under_the_load_and_mirror_with_it():
    """The paper deck's midspan diaphragm (cross_beam = its 1-based x line): a unit load
    over its middle sags it there (observed +0.543 m) and hogs it slightly over the
    girders at 1.6 m from each edge (-0.013 m), symmetrically; a lane mirrored about the
    deck's centre line mirrors the moments (observed 1e-13 of the peak). Slopes of the
    wrong sign in the member's dofs would break both."""
    from bvi_nb import paper

    deck = paper.bridge()
    line, width = deck.cross_beam_lines[0] + 1, deck.width
    at = [Output("moment", cross_beam=line, y=y) for y in (width / 2, 1.6002, width - 1.6002)]
    x = np.linspace(0.0, deck.length, 201)
    centre = simulate.influence_line(deck, at, x, lane_y=width / 2)
    peak = np.argmax(np.abs(centre[:, 0]))
    assert centre[peak, 0] > 0 and x[peak] == pytest.approx(deck.x_nodes[line - 1])
    assert centre[peak, 1] < 0
    scale = np.abs(centre).max()
    np.testing.assert_allclose(centre[:, 1], centre[:, 2], rtol=0, atol=1e-12 * scale)
    left = simulate.influence_line(deck, at, x, lane_y=2.0)
    right = simulate.influence_line(deck, at, x, lane_y=width - 2.0)
    np.testing.assert_allclose(left[:, 1], right[:, 2], rtol=0, atol=1e-12 * scale)
    with pytest.raises(ValueError, match="no cross-beam on mesh line 1"):
        simulate.influence_line(deck, Output("moment", cross_beam=1, y=1.0), x, lane_y=2.0)
