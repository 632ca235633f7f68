"""The output spec (bvi_nb.outputs) on every path: crossing, Monte Carlo, exact statistics."""

import numpy as np
import pytest

from bvi_nb import bridges, moments, montecarlo, roughness, simulate
from bvi_nb.outputs import Output
from bvi_nb.simulate import CrossingOptions
from bvi_nb.vehicles import MovingForce, Oscillator

L, EI, MASS = 20.0, 2.0e9, 8.0e3
CAR = Oscillator(mass=2.0e3, damping=6.0e3, stiffness=4.0e5)


@pytest.fixture(scope="module")
def beam():
    return bridges.beam(L, EI, MASS, 10, damping_ratio=0.02)


def test_outputs_are_the_nodes_and_points_in_order(beam):
    old = simulate.crossing(beam, CAR, speed=12.0, nodes=[6, 3], points=[(7.0, 0.0)])
    new = simulate.crossing(beam, CAR, speed=12.0, outputs=[
        Output("displacement", node=6), Output("displacement", node=3),
        Output("displacement", x=7.0)])
    np.testing.assert_array_equal(new.response, old.response)  # same rows, same march
    np.testing.assert_array_equal(new.static_response, old.static_response)
    np.testing.assert_array_equal(new.daf(), old.daf())
    assert new.output_labels == ("node 6", "node 3", "x=7.00")
    assert old.displacement is old.response


def test_velocity_and_acceleration_are_the_kinematics_of_the_same_rows(beam):
    kin = simulate.crossing(beam, CAR, speed=12.0, nodes=[6], kinematics=True)
    res = simulate.crossing(beam, CAR, speed=12.0, outputs=[
        Output("acceleration", node=6), Output("displacement", node=6),
        Output("velocity", node=6)])
    np.testing.assert_array_equal(res.response[..., 0], kin.acceleration[..., 0])
    np.testing.assert_array_equal(res.response[..., 1], kin.response[..., 0])
    np.testing.assert_array_equal(res.response[..., 2], kin.velocity[..., 0])
    # a velocity has no quasi-static counterpart: static zero, DAF NaN
    assert np.all(res.static_response[:, [0, 2]] == 0.0)
    daf = res.daf()
    assert np.isnan(daf[0, 0]) and np.isnan(daf[0, 2]) and daf[0, 1] == kin.daf()[0, 0]
    np.testing.assert_array_equal(res.displacement, kin.response)
    # the velocity is the time derivative of the displacement (Newmark: trapezoidal rule)
    w, v = res.response[0, :, 1], res.response[0, :, 2]
    np.testing.assert_allclose(np.diff(w), 0.5 * res.dt * (v[1:] + v[:-1]),
                               atol=1e-9 * np.abs(w).max())  # exact to rounding


def test_default_output_is_midspan_on_the_lane(beam):
    res = simulate.crossing(beam, MovingForce(1e4), speed=10.0)
    assert res.output_labels == (f"x={L / 2:.2f} y=0.00",)
    assert beam.span_midpoints() == (L / 2,) and beam.spans == (L,)


def test_monte_carlo_and_exact_statistics_take_the_same_outputs(beam):
    psd = roughness.HondaPSD(a=2e-6, f_max=1.5)
    outputs = [Output("acceleration", node=6), Output("displacement", node=6)]
    kw = dict(speed=12.0, n_modes=6)
    mc = montecarlo.run(beam, CAR, psd, n_samples=6, seed=2, outputs=outputs, progress=False,
                        **kw)
    ref = montecarlo.run(beam, CAR, psd, n_samples=6, seed=2, nodes=[6], progress=False, **kw)
    np.testing.assert_array_equal(mc.mean[:, 1], ref.mean[:, 0])
    np.testing.assert_array_equal(mc.daf[:, 1], ref.daf[:, 0])
    assert np.all(np.isnan(mc.daf[:, 0]))
    assert mc.inputs["outputs"][0] == {"quantity": "acceleration", "node": 6}
    assert "outputs" not in ref.inputs  # the older keywords keep their record (and checkpoints)
    st = moments.response_statistics(beam, CAR, psd, outputs=outputs, dx=0.1, **kw)
    st_ref = moments.response_statistics(beam, CAR, psd, nodes=[6], dx=0.1, **kw)
    np.testing.assert_array_equal(st.std[:, 1], st_ref.std[:, 0])
    assert np.all(np.isfinite(st.std[:, 0])) and st.std[:, 0].max() > 0
    sup = montecarlo.run(beam, CAR, psd, n_samples=6, seed=2, outputs=outputs,
                         progress=False, method="superposition", **kw)
    # the same samples by superposition of unit responses: observed 3.0e-12 (acceleration)
    # and 2.4e-13 (displacement) of each output's peak
    error = np.abs(sup.mean - mc.mean).max(axis=0) / np.abs(mc.mean).max(axis=0)
    assert np.all(error < 1e-11), error


def test_options_travel_as_one_value(beam):
    opts = CrossingOptions(speed=12.0, outputs=[Output("displacement", node=6)], n_modes=6)
    a = simulate.crossing(beam, CAR, options=opts)
    b = simulate.crossing(beam, CAR, speed=12.0, nodes=[6], n_modes=6)
    np.testing.assert_array_equal(a.response, b.response)
    with pytest.raises(ValueError, match="either options= or the keywords"):
        simulate.crossing(beam, CAR, options=opts, n_modes=4)
    with pytest.raises(ValueError, match="speed is required"):
        simulate.crossing(beam, CAR)


@pytest.mark.parametrize(("make", "match"), [
    (lambda: Output("moment_z", node=3), "Output quantity"),
    (lambda: Output("displacement"), "exactly one location"),
    (lambda: Output("displacement", node=3, x=2.0), "exactly one location"),
    (lambda: Output("displacement", node=2.5), "Output node"),
    (lambda: Output("displacement", point=(1.0, 2.0, 3.0)), "Output point"),
    (lambda: Output("displacement", x=float("nan")), "Output x"),
])
def test_bad_outputs_are_refused(make, match):
    with pytest.raises(ValueError, match=match):
        make()


@pytest.mark.parametrize(("kwargs", "match"), [
    (dict(nodes=[2.5]), "^nodes: node number"),
    (dict(nodes=[1]), "constrained"),
    (dict(points=[(5.0, 0.0, 1.0)]), "output point"),
    (dict(points=[]), "points is empty"),
    (dict(outputs=[Output("displacement", node=3)], nodes=[3]), "either outputs="),
    (dict(outputs=["node 3"]), "outputs must hold"),
])
def test_bad_output_arguments_are_refused_by_every_path(beam, kwargs, match):
    with pytest.raises(ValueError, match=match):
        simulate.crossing(beam, CAR, speed=10.0, **kwargs)
    with pytest.raises(ValueError, match=match):
        montecarlo.run(beam, CAR, roughness.honda("good"), n_samples=2, seed=0, speed=10.0,
                       progress=False, **kwargs)


def test_x_outputs_are_for_beams_only():
    from bvi_nb import paper

    with pytest.raises(ValueError, match="Output x=.*beam bridges"):
        simulate.crossing(paper.bridge(), CAR, speed=10.0, n_modes=4,
                          outputs=[Output("displacement", x=5.0)])


def test_an_output_names_its_location():
    """Output(quantity, *, node=..., ...): a bare second argument could be a node, a line
    or a support, so it is refused (the issue's signature)."""
    with pytest.raises(TypeError, match="positional"):
        Output("displacement", 3)


def test_a_new_output_quantity_is_one_entry_of_the_spec(monkeypatch):
    """Issue 21: a quantity is one entry of outputs.QUANTITIES -- here the curvature
    [1/m] of a beam, from the moment's rows over EI -- and the crossing, the Monte Carlo
    and the exact statistics record it with no other change."""
    from dataclasses import replace

    from bvi_nb import outputs

    beam = bridges.beam(20.0, 2.0e9, 1.0e4, 10, damping_ratio=0.02)
    moment = outputs.QUANTITIES["moment"]

    def curvature_rows(bridge, output):
        rows = moment.rows(bridge, replace(output, quantity="moment"))
        return outputs.OutputRows(tuple(replace(t, weights=t.weights / 2.0e9)
                                        for t in rows.terms),
                                  in_element=lambda x: rows.in_element(x) / 2.0e9)

    monkeypatch.setitem(outputs.QUANTITIES, "curvature",
                        replace(moment, name="curvature", unit="1/m", rows=curvature_rows))
    pair = [Output("moment", x=8.0), Output("curvature", x=8.0)]
    psd = roughness.HondaPSD(a=2e-6, f_max=1.5)
    run = dict(speed=12.0, outputs=pair, n_modes=6)
    res = simulate.crossing(beam, Oscillator(2e4, 6e4, 1.6e6), **run)
    np.testing.assert_allclose(res.response[..., 1] * 2.0e9, res.response[..., 0], rtol=1e-12)
    mc = montecarlo.run(beam, Oscillator(2e4, 6e4, 1.6e6), psd, n_samples=4, seed=1,
                        progress=False, **run)
    np.testing.assert_allclose(mc.daf[:, 1], mc.daf[:, 0], rtol=1e-12)
    st = moments.response_statistics(beam, Oscillator(2e4, 6e4, 1.6e6), psd, **run)
    np.testing.assert_allclose(st.std[:, 1] * 2.0e9, st.std[:, 0], rtol=1e-10)
