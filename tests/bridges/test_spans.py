"""Bridges of several spans (issue 24): continuous beams against their exact frequency
equation, the three-moment equation and an exact modal series; bearings against their
limits and the rigid beam on springs; a chain of simple spans against independent spans;
damage against virtual work."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate, optimize

from bvi_nb import bridges, simulate, vehicles
from bvi_nb.bridges import Joint, Region, Support
from bvi_nb.outputs import Output, span_load_effects

EI, MU = 2.0e10, 1.2e4  # N m^2, kg/m


def beam(spans, n=16, **keywords):
    return bridges.beam(EI=EI, mass_per_length=MU, n_elements=n, spans=spans, **keywords)


def two_span_roots(l1: float, l2: float, count: int) -> np.ndarray:
    """Wavenumbers k [1/m] of a two-span continuous beam: the slope at the middle support
    is continuous, cot kL1 - coth kL1 + cot kL2 - coth kL2 = 0, multiplied through by
    sin kL1 sin kL2 to remove the poles (spans not commensurate)."""
    def g(k):
        return ((np.cos(k * l1) - np.sin(k * l1) / np.tanh(k * l1)) * np.sin(k * l2)
                + (np.cos(k * l2) - np.sin(k * l2) / np.tanh(k * l2)) * np.sin(k * l1))
    grid = np.linspace(0.05 / max(l1, l2), (count + 2) * np.pi / min(l1, l2), 20000)
    values = g(grid)
    roots = [optimize.brentq(g, a, b, xtol=1e-14) for a, b, va, vb in
             zip(grid[:-1], grid[1:], values[:-1], values[1:], strict=True) if va * vb < 0]
    return np.array(roots[:count])


def test_two_equal_spans_have_the_frequency_ratio_of_the_clamped_pinned_span():
    f = beam((30.0, 30.0), n=24).frequencies(2)
    # observed |f2/f1 - (3.9266/pi)^2| = 2.3e-6 (3.9266 is the root to 4 decimals)
    assert f[1] / f[0] == pytest.approx((3.9266 / np.pi) ** 2, abs=7e-6)


def test_unequal_spans_match_the_exact_frequency_equation():
    l1, l2 = 20.0, 27.0
    k = two_span_roots(l1, l2, 5)
    exact = k**2 * np.sqrt(EI / MU) / (2 * np.pi)
    fe = beam((l1, l2), n=24).frequencies(5)
    # observed largest relative error 1.8e-5 (mode 5; 24 Hermite elements per span)
    np.testing.assert_allclose(fe, exact, rtol=6e-5)


def three_moment(spans, span: int, a: float) -> np.ndarray:
    """Interior support moments [N m per N] (hogging negative) of a continuous beam under a
    unit load at ``a`` [m] from the left end of span ``span``, by Clapeyron's three-moment
    equation ``M_{n-1} L_n + 2 M_n (L_n + L_{n+1}) + M_{n+1} L_{n+1} = -(load terms)``,
    with the term ``a' (L^2 - a'^2)/L`` of a unit load at ``a'`` from the span's far end."""
    spans = np.asarray(spans, dtype=float)
    n = spans.size - 1
    matrix, rhs = np.zeros((n, n)), np.zeros(n)
    for i in range(n):  # the equation at interior support i + 1
        left, right = spans[i], spans[i + 1]
        matrix[i, i] = 2 * (left + right)
        if i > 0:
            matrix[i, i - 1] = left
        if i < n - 1:
            matrix[i, i + 1] = right
        if span == i:  # the load in the span to the left: far end its left support
            rhs[i] -= a * (left**2 - a**2) / left
        if span == i + 1:  # the load in the span to the right: far end its right support
            b = right - a
            rhs[i] -= b * (right**2 - b**2) / right
    return np.linalg.solve(matrix, rhs)


@pytest.mark.parametrize("spans", [(20.0, 28.0), (25.0, 30.0, 25.0)])
def test_support_moments_and_reactions_match_the_three_moment_equation(spans):
    model = beam(spans, n=20)
    ends = np.concatenate([[0.0], np.cumsum(spans)])
    for span in range(len(spans)):
        a = 0.35 * spans[span]
        x = ends[span] + a
        moments = three_moment(spans, span, a)
        fe = [simulate.influence_line(model, Output("moment", x=float(s)), x)[0]
              for s in ends[1:-1]]
        # observed relative error 5.8e-13 (nodal exactness of the Hermite beam)
        np.testing.assert_allclose(fe, moments, rtol=2e-12, atol=1e-12 * max(spans))
        # reactions from the support moments, span by span (moments at the ends zero)
        m = np.concatenate([[0.0], moments, [0.0]])
        reactions = np.zeros(len(spans) + 1)
        for i, length in enumerate(spans):
            shear = (m[i + 1] - m[i]) / length  # end shears of the span from its moments
            reactions[i] += shear
            reactions[i + 1] -= shear
            if i == span:
                reactions[i] += (length - a) / length
                reactions[i + 1] += a / length
        fe_r = [simulate.influence_line(model, Output("reaction", support=i), x)[0]
                for i in range(len(spans) + 1)]
        # observed 3.2e-13 of the unit load (two and three spans)
        np.testing.assert_allclose(fe_r, reactions, rtol=0.0, atol=1e-12)


def exact_modes(l1, l2, count):
    """Mass-normalised exact modes of the two-span beam: ``(omega [rad/s], shape(x))``.

    Span 1: ``A [sin kx - (sin kL1/sinh kL1) sinh kx]``; span 2 with ``x' = L - x``:
    ``B [...]``; the moment at the middle support is continuous, ``A sin kL1 = B sin kL2``."""
    k = two_span_roots(l1, l2, count)
    length = l1 + l2

    def raw(kn, x):
        x = np.asarray(x, dtype=float)
        xr = length - x
        left = np.sin(kn * l2) * (np.sin(kn * x) - np.sin(kn * l1) / np.sinh(kn * l1)
                                  * np.sinh(kn * x))
        right = np.sin(kn * l1) * (np.sin(kn * xr) - np.sin(kn * l2) / np.sinh(kn * l2)
                                   * np.sinh(kn * xr))
        return np.where(x <= l1, left, right)

    grid = np.linspace(0.0, length, 40001)
    norms = [np.sqrt(MU * integrate.simpson(raw(kn, grid) ** 2, x=grid)) for kn in k]
    return k**2 * np.sqrt(EI / MU), [lambda x, kn=kn, c=c: raw(kn, x) / c
                                      for kn, c in zip(k, norms, strict=True)]


def test_a_moving_force_on_two_spans_matches_the_exact_modal_series():
    l1, l2, weight, speed, n_modes = 20.0, 27.0, 1.0e5, 25.0, 6
    omega, shapes = exact_modes(l1, l2, n_modes)
    x_out = 0.5 * l1
    duration = (l1 + l2) / speed

    def rhs(t, y):
        q, dq = y[:n_modes], y[n_modes:]
        force = np.array([-weight * phi(speed * t) for phi in shapes])
        return np.concatenate([dq, force - omega**2 * q])

    model = beam((l1, l2), n=30)
    res = simulate.crossing(model, vehicles.MovingForce(weight), speed=speed,
                            n_modes=n_modes, dt=2.0e-4, outputs=[Output("displacement",
                                                                        point=(x_out, 0.0))])
    sol = integrate.solve_ivp(rhs, (0.0, duration), np.zeros(2 * n_modes), t_eval=res.t,
                              rtol=1e-11, atol=1e-14, max_step=1e-3)
    exact = np.array([phi(x_out) for phi in shapes]) @ sol.y[:n_modes]
    fe = res.response[0, :, 0]
    # observed max |fe - exact| / max |exact| = 6.4e-5 (Newmark dt and the FE modes)
    assert np.max(np.abs(fe - exact)) / np.max(np.abs(exact)) < 2e-4


def test_elastic_bearings_tend_to_free_and_to_hard_supports():
    length = 30.0
    hard = bridges.beam(length, EI, MU, 20).frequencies(3)
    stiff = beam((length,), n=20, supports=[Support(0.0, 1e16), Support(length, 1e16)])
    # observed relative change 3.2e-7 at k = 1e16 N/m (the beam's 48EI/L^3 is 3.6e7 N/m;
    # the rest is the conditioning of K)
    np.testing.assert_allclose(stiff.frequencies(3), hard, rtol=1e-6)
    soft = beam((length,), n=20, supports=[Support(0.0, 1e-2), Support(length, 1e-2)])
    free_free = (np.array([4.730041, 7.853205]) / length) ** 2 * np.sqrt(EI / MU) / (2 * np.pi)
    f = soft.frequencies(4)
    assert f[1] < 1e-4  # heave and pitch: rigid-body modes on vanishing springs
    # observed relative error 1.6e-5 (the free-free beam's (beta L) = 4.730, 7.853; 20
    # elements)
    np.testing.assert_allclose(f[2:], free_free, rtol=5e-5)


def test_a_rigid_beam_on_two_springs_heaves_and_pitches_as_its_closed_form():
    length, k = 24.0, 2.0e6
    model = bridges.beam(EI=1e15, mass_per_length=MU, n_elements=8, spans=(length,),
                         supports=[Support(0.0, k), Support(length, k)])
    heave = np.sqrt(2 * k / (MU * length)) / (2 * np.pi)
    pitch = np.sqrt(2 * k * (length / 2) ** 2 / (MU * length**3 / 12)) / (2 * np.pi)
    # observed relative error 4.9e-7 (the beam's flexibility, 1e-6 of the springs', and
    # the conditioning of K)
    np.testing.assert_allclose(model.frequencies(2), [heave, pitch], rtol=1.5e-6)
    a = 7.0  # a unit load: statics of the rigid beam
    reactions = [simulate.influence_line(model, Output("reaction", support=i), a)[0]
                 for i in (0, 1)]
    # observed relative error 2e-8
    np.testing.assert_allclose(reactions, [(length - a) / length, a / length], rtol=6e-8)
    w = simulate.influence_line(model, Output("displacement", point=(12.0, 0.0)), a)[0]
    # observed relative error 8.8e-7 (the beam's own bending)
    assert w == pytest.approx(-0.5 * ((length - a) / length + a / length) / k, rel=3e-6)


def test_rotational_bearings_tend_to_a_clamped_beam():
    length = 30.0
    clamped = bridges.beam(EI=EI, mass_per_length=MU, n_elements=24, spans=(length,),
                           supports=[Support(0.0, rotational_stiffness=1e16),
                                     Support(length, rotational_stiffness=1e16)])
    exact = (4.730041 / length) ** 2 * np.sqrt(EI / MU) / (2 * np.pi)
    # observed relative error 1.1e-6 (k_r = 1e16 N m/rad against EI/h = 1.6e10)
    assert clamped.frequencies(1)[0] == pytest.approx(exact, rel=3e-6)


def test_a_chain_of_simple_spans_is_two_independent_spans():
    l1, l2 = 20.0, 27.0
    chain = beam((l1, l2), n=16, joints=Joint())
    single = [bridges.beam(length, EI, MU, 16) for length in (l1, l2)]
    expected = np.sort(np.concatenate([s.frequencies(4) for s in single]))[:6]
    # observed relative difference 1.3e-10: the same element matrices, uncoupled (the
    # eigensolver's rounding on the larger matrix)
    np.testing.assert_allclose(chain.frequencies(6), expected, rtol=5e-10)
    x = np.array([5.0, 10.0, 15.0])
    mid = Output("displacement", point=(0.5 * l1, 0.0))
    np.testing.assert_allclose(simulate.influence_line(chain, mid, x),
                               simulate.influence_line(single[0], mid, x), rtol=1e-10)
    assert np.all(simulate.influence_line(chain, mid, l1 + np.array([3.0, 13.0])) == 0.0)
    assert chain.continuous_supports() == ()
    assert chain.spans == (l1, l2) and len(chain.supports) == 4


def test_reactions_of_a_continuous_deck_with_a_joint_and_bearings_balance_a_unit_load():
    section = bridges.BeamSection(area=0.6, inertia=0.12, torsion_constant=0.02,
                                  polar_inertia=0.1)
    deck = bridges.slab_girder(width=8.0, n_x=6, n_y=4, slab_thickness=0.2,
                               youngs_modulus=3.2e10, poisson_ratio=0.2, density=2500.0,
                               girder_lines=(2, 3, 4), girder_section=section,
                               spans=(18.0, 22.0, 18.0), joints=[None, Joint(step=0.01)],
                               supports=[Support(0.0, 5e8), 18.0, 40.0, Support(58.0, 5e8)])
    assert deck.continuous_supports() == (1,)
    total = sum(simulate.influence_line(deck, Output("reaction", support=i),
                                        np.array([4.0, 19.0, 33.0, 50.0]), lane_y=2.5)
                for i in range(len(deck.supports)))
    # observed |sum - 1| = 1.2e-13
    np.testing.assert_allclose(total, 1.0, atol=4e-13)


def test_damage_scales_the_frequencies_and_follows_virtual_work():
    length, p = 20.0, 1.0
    intact = bridges.beam(length, EI, MU, 20)
    everywhere = intact.with_damage((0.0, length), 0.64)
    # all of the stiffness times 0.64: every frequency times 0.8 (observed 1.8e-10, the
    # eigensolver's rounding)
    np.testing.assert_allclose(everywhere.frequencies(4), 0.8 * intact.frequencies(4),
                               rtol=6e-10)
    x0, x1, f = 4.0, 8.0, 0.5
    damaged = intact.with_damage(Region(x=(x0, x1)), f)
    mid = length / 2
    w = simulate.influence_line(damaged, Output("displacement", point=(mid, 0.0)), mid)[0]
    exact = -p / (4 * EI) * (length**3 / 12 + (1 / f - 1) * (x1**3 - x0**3) / 3)
    # observed relative error 1.7e-13 (nodal exactness, EI constant per element)
    assert w == pytest.approx(exact, rel=1e-12)
    moment = simulate.influence_line(damaged, Output("moment", x=6.0), mid)[0]
    # statically determinate: M = P x / 2 whatever the EI (observed 2.1e-13)
    assert moment == pytest.approx(p * 6.0 / 2, rel=1e-12)


def test_damage_of_one_girder_is_less_than_of_the_whole_section():
    section = bridges.BeamSection(area=0.6, inertia=0.12, torsion_constant=0.02,
                                  polar_inertia=0.1)
    deck = bridges.slab_girder(20.0, 8.0, 8, 4, 0.2, 3.2e10, 0.2, 2500.0,
                               girder_lines=(2, 3, 4), girder_section=section)
    f0 = deck.frequencies(1)[0]
    one = deck.with_damage(Region(x=(5.0, 15.0), line=3), 0.5).frequencies(1)[0]
    whole = deck.with_damage(Region(x=(5.0, 15.0)), 0.5).frequencies(1)[0]
    assert whole < one < f0
    with pytest.raises(ValueError, match="holds no element"):
        deck.with_damage(Region(x=(5.0, 15.0), line=1), 0.5)


def test_span_outputs_and_zero_static_dafs():
    model = beam((25.0, 30.0, 25.0), n=12, damping_ratio=0.02)
    assert model.span_midpoints() == (12.5, 40.0, 67.5)
    effects = span_load_effects(model)
    res = simulate.crossing(model, vehicles.MovingForce(1e5), speed=20.0, outputs=effects)
    static = res.static_response
    assert np.all(static[:, :3].max(axis=0) > 0) and np.all(static[:, 3:].min(axis=0) < 0)
    assert np.all(res.daf() > 0.99)
    on_support = simulate.crossing(model, vehicles.MovingForce(1e5), speed=20.0,
                                   outputs=[Output("displacement", point=(25.0, 0.0))])
    with pytest.raises(ValueError, match="zero static response"):
        on_support.daf()


def test_a_joint_step_under_a_quarter_car_matches_its_step_response():
    height, speed, x_joint = 0.01, 10.0, 20.0
    car = vehicles.QuarterCar(body_mass=8000.0, axle_mass=800.0, suspension_stiffness=4e5,
                              suspension_damping=2e4, tyre_stiffness=3e6, tyre_damping=2e3)
    rigid = bridges.beam(EI=1e14, mass_per_length=MU, n_elements=8, spans=(x_joint, 20.0),
                         joints=Joint(step=height))
    res = simulate.crossing(rigid, car, speed=speed, dt=5e-5)
    rise = simulate.surface.DEFAULT_FEATURE_SPACING  # the step rises over one grid cell

    def road(t):
        u = np.clip((speed * t - x_joint) / rise, 0.0, 1.0)
        return height * (3 * u**2 - 2 * u**3), height * 6 * u * (1 - u) * speed / rise

    def rhs(t, y):
        zb, za, vb, va = y
        r, dr = road(t)
        spring = car.suspension_stiffness * (zb - za) + car.suspension_damping * (vb - va)
        tyre = car.tyre_stiffness * (za - r) + car.tyre_damping * (va - dr)
        return [vb, va, -spring / car.body_mass, (spring - tyre) / car.axle_mass]

    sol = integrate.solve_ivp(rhs, (0.0, res.t[-1]), np.zeros(4), t_eval=res.t,
                              rtol=1e-10, atol=1e-13, max_step=2e-4, method="DOP853")
    dofs = res.vehicle_dofs[0][0]  # (nt, 2): body, axle
    for column in (0, 1):
        error = np.max(np.abs(dofs[:, column] - sol.y[column]))
        # observed 1.0e-5 (body) and 1.1e-5 (axle) of the largest motion: Newmark's dt and
        # the near-rigid deck's own (tiny) deflection
        assert error < 3.5e-5 * np.max(np.abs(sol.y[column]))
