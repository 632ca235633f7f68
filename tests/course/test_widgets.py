"""The ipywidgets explorer (bvi_nb.widgets), driven through its controls without a browser."""

import ipywidgets as W
import numpy as np
import pytest
from matplotlib.figure import Figure

from bvi_nb import montecarlo, paper, sweep
from bvi_nb.simulate import march
from bvi_nb.widgets import PAVEMENT_OPTIONS, Explorer, pavement_psd


@pytest.fixture(scope="module")
def bridge():
    return paper.bridge()


@pytest.fixture
def explorer(bridge):
    return Explorer(bridge, progress=False)


@pytest.fixture
def idle(bridge):
    """An explorer that has not computed anything yet (tests set controls first)."""
    return Explorer(bridge, progress=False, auto_update=False)


def test_layout_controls_and_state(explorer):
    assert isinstance(explorer.widget, W.Widget)
    assert {"pavement", "vehicle", "mass", "damping", "stiffness", "speed", "lane_y",
            "n_samples", "seed", "run_monte_carlo", "run_sweep"} <= set(explorer.controls)
    assert explorer.tabs.titles == ("Crossing", "Monte Carlo", "Speed sweep")
    assert explorer.controls["speed"].continuous_update  # redraws while dragged (issue 13)
    assert explorer.backend == ("compiled" if march.numba_available() else "numpy")
    s = explorer.state()
    assert s["pavement"] == "smooth" and s["vehicle"] == "Vehicle I"
    assert s["speed"] == paper.SPEED and s["lane_y"] == pytest.approx(paper.LANE_Y, abs=0.05)
    assert explorer.controls["lane_y"].max == pytest.approx(explorer.bridge.width)
    # the first crossing is drawn on construction, on the modal model
    assert explorer.last_crossing.n_modes == 40
    assert explorer.last_crossing.output_labels == ("node 10", "node 38", "node 59")
    assert set(explorer.figures) == {"deck", "histories"}
    assert all(isinstance(f, Figure) for f in explorer.figures.values())
    assert "DAF at node 10 / 38 / 59" in explorer.daf_text.value
    assert explorer.last_error is None and explorer.message.value == ""
    assert explorer.controls["damping"].disabled  # only for the custom oscillator
    # the Monte Carlo needs a rough pavement
    assert explorer.run_monte_carlo() is False
    assert "smooth pavement" in explorer.last_error and explorer.last_monte_carlo is None
    assert not explorer.controls["run_monte_carlo"].disabled
    with pytest.raises(KeyError, match="unknown controls"):
        explorer.set(colour="red")


def test_pavement_options_use_the_package_presets():
    keys = [k for _, k in PAVEMENT_OPTIONS]
    assert keys[:3] == ["smooth", "paper:normal", "paper:damaged"]
    assert len(keys) == 1 + 2 + 4 + 8
    assert pavement_psd("smooth") is None
    assert pavement_psd("paper:damaged") == paper.pavement("damaged")
    assert pavement_psd("iso:H").gd0 > pavement_psd("iso:A").gd0


def test_damaged_pavement_raises_daf_at_node_10(explorer):
    smooth = explorer.last_daf.copy()
    text = explorer.daf_text.value
    np.testing.assert_array_equal(smooth, explorer.last_smooth_daf)
    assert explorer.last_crossing.n_samples == 1
    explorer.controls["pavement"].value = "paper:damaged"
    assert explorer.last_crossing.n_samples == 2  # smooth + one rough sample, one march
    np.testing.assert_array_equal(explorer.last_smooth_daf[0] > 0, True)
    assert explorer.last_daf[0] > 1.5 * smooth[0]
    assert explorer.daf_text.value != text and "paper: damaged sample #0" in explorer.daf_text.value


def test_speed_changes_the_time_grid(explorer):
    t10 = explorer.last_crossing.t
    explorer.controls["speed"].value = 20.0
    t20 = explorer.last_crossing.t
    assert t20[-1] == pytest.approx(explorer.bridge.length / 20.0)
    assert t10[-1] == pytest.approx(explorer.bridge.length / 10.0)
    assert explorer.last_crossing.speed == 20.0
    # about a second on 2 shared cores (figures not rendered here); generous bound for CI
    assert explorer.last_update_seconds < 5.0


def test_negative_mass_shows_message_and_keeps_last_result(explorer):
    explorer.controls["vehicle"].value = "custom oscillator"
    assert not explorer.controls["damping"].disabled
    good, good_daf = explorer.last_crossing, explorer.last_daf
    explorer.controls["mass"].value = -100.0
    assert explorer.last_crossing is good and explorer.last_daf is good_daf
    assert "mass must be > 0 kg" in explorer.last_error
    assert "mass must be &gt; 0 kg" in explorer.message.value
    assert "Traceback" not in explorer.message.value
    explorer.controls["mass"].value = 2.0e4  # fixing it clears the message
    assert explorer.last_error is None and explorer.message.value == ""
    assert explorer.last_crossing is not good


def test_other_vehicles(idle):
    for name in ("moving force", "moving mass", "Vehicle II"):
        assert idle.set(vehicle=name, pavement="paper:normal")
        assert idle.last_error is None
        assert np.all(idle.last_daf > 0.9), name
        assert idle.controls["mass"].disabled == (name == "Vehicle II")


def test_monte_carlo_button_equals_montecarlo_run(idle, bridge):
    explorer, c = idle, idle.controls
    explorer.set(pavement="paper:damaged", vehicle="Vehicle II", n_samples=10)
    single = explorer.last_daf.copy()
    c["run_monte_carlo"].click()
    mc = explorer.last_monte_carlo
    assert mc is not None and mc.daf.shape == (10, 3)
    direct = montecarlo.run(bridge, paper.VEHICLE_II, paper.pavement("damaged"), n_samples=10,
                            seed=paper.SEED, speed=paper.SPEED, lane_y=c["lane_y"].value,
                            nodes=paper.OUTPUT_NODES, n_modes=40, static_correction=True,
                            progress=False)
    np.testing.assert_array_equal(mc.daf, direct.daf)
    np.testing.assert_array_equal(mc.smooth_daf, explorer.last_smooth_daf)
    # the rough sample shown is the Monte Carlo's sample 0
    np.testing.assert_allclose(mc.daf[0], single, rtol=1e-12)
    assert set(explorer.last_fits) == {0, 1, 2}
    assert "histogram" in explorer.figures
    assert "n = 10" in explorer.mc_text.value


def test_speed_sweep_button(idle):
    explorer, c = idle, idle.controls
    explorer.controls["vehicle"].value = "moving force"
    c["sweep_speeds"].value = (5.0, 25.0)
    c["sweep_count"].value = 3
    c["run_sweep"].click()
    res = explorer.last_sweep
    np.testing.assert_allclose(res.speeds, [5.0, 15.0, 25.0])
    assert res.mean_daf.shape == (3, 3) and res.n_samples == 0
    assert "sweep" in explorer.figures
    assert "2 f1 L = " in explorer.sweep_text.value and "DAF on the smooth surface" in \
        explorer.sweep_text.value and "±" not in explorer.sweep_text.value  # no samples, no SE


def test_exact_sd_sweep_button(idle):
    from bvi_nb import moments

    explorer, c = idle, idle.controls
    c["run_exact_sweep"].click()  # smooth pavement: refused with a message, nothing computed
    assert explorer.last_exact_sweep is None and "smooth" in explorer.message.value
    explorer.controls["pavement"].value = "paper:normal"
    explorer.controls["vehicle"].value = "Vehicle II"
    c["sweep_speeds"].value = (8.0, 12.0)
    c["sweep_count"].value = 2
    c["run_exact_sweep"].click()
    res = explorer.last_exact_sweep
    np.testing.assert_allclose(res.speeds, [8.0, 12.0])
    # the button's curve is the exact SD of each speed's crossing
    st = moments.response_statistics(explorer.bridge, paper.VEHICLE_II, paper.pavement("normal"),
                                     speed=12.0, lane_y=explorer.state()["lane_y"],
                                     nodes=paper.OUTPUT_NODES, n_modes=40,
                                     static_correction=True)
    np.testing.assert_allclose(res.std_peak[1], st.std_peak(), rtol=1e-12)
    line = explorer.figures["exact_sweep"].axes[0].get_lines()[0]
    np.testing.assert_allclose(line.get_ydata(), res.std_peak_ratio[:, 0])
    assert "no sampling" in explorer.sweep_text.value


def test_trucks_and_lift_off_in_the_explorer(idle):
    import warnings

    from bvi_nb.simulate import TensileContactWarning
    from bvi_nb.vehicles import hs20_truck

    assert idle.set(vehicle="HS20 truck", pavement="paper:normal")
    res = idle.last_crossing
    assert res.tyre_force.shape[2] == len(hs20_truck().wheels)
    # on a smooth deck at rest the tyres carry the AASHTO axle loads (35.6/142.3/142.3 kN)
    assert res.static_wheel_load.sum() == pytest.approx(hs20_truck().weight, rel=1e-9)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TensileContactWarning)
        assert idle.set(vehicle="Vehicle I", pavement="paper:damaged", contact="linear")
    linear = idle.last_crossing
    assert idle.set(contact="unilateral")
    lifted = idle.last_crossing
    assert lifted.contact == "unilateral" and lifted.lift_off[1, 0] > 0
    assert np.all(lifted.tyre_force >= 0)  # a wheel never pulls
    assert linear.tyre_force.min() < 0  # the paper's linear contact does
    assert idle.monte_carlo_kwargs()["contact"] == "unilateral"


def test_histories_show_the_crossing_on_the_daf_scale(idle):
    """Each panel draws w / max|w_s| against the vehicle's position: the static curve's
    deepest point is -1 and the deepest |w| of a curve is its DAF."""
    assert idle.set(pavement="paper:normal", vehicle="Vehicle II")
    res = idle.last_crossing
    for o, ax in enumerate(idle.figures["histories"].axes):
        static, smooth, rough = ax.get_lines()
        np.testing.assert_array_equal(static.get_xdata(), res.vehicle_position[:, 0])
        assert np.max(np.abs(static.get_ydata())) == pytest.approx(1.0, rel=1e-12)
        assert np.max(np.abs(smooth.get_ydata())) == pytest.approx(idle.last_smooth_daf[o],
                                                                   rel=1e-12)
        assert np.max(np.abs(rough.get_ydata())) == pytest.approx(idle.last_daf[o], rel=1e-12)
        low, high = ax.get_ylim()
        assert low <= rough.get_ydata().min() and high >= rough.get_ydata().max()
    assert idle.set(pavement="smooth")  # no rough sample: its curve and legend entry go
    assert not idle.figures["histories"].axes[0].get_lines()[2].get_visible()
    legend = idle.figures["histories"].legends[0]
    assert [t.get_text() for t in legend.get_texts()] == ["quasi-static", "smooth surface"]


def _pixels(out) -> np.ndarray:
    import base64
    import io

    from PIL import Image

    data = base64.b64decode(out.outputs[0]["data"]["image/png"])
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"), dtype=int)


def test_a_slider_move_redraws_only_the_curves_and_looks_like_a_full_draw(idle):
    assert idle.set(pavement="paper:damaged", vehicle="Vehicle II", speed=10.0)
    assert idle.set(speed=10.5)  # the same axes limits (checked below): curves only
    limits = [ax.get_ylim() for ax in idle.figures["histories"].axes]
    assert idle.set(speed=11.0)
    assert not idle.last_full_redraw
    assert [ax.get_ylim() for ax in idle.figures["histories"].axes] == limits
    blitted = _pixels(idle.history_out)
    idle._histories.live._key = None  # force a full draw of the same state
    idle._show_png(idle.history_out, idle._histories.show(idle.last_crossing,
                                                          "paper: damaged, sample #0"),
                   idle.figures["histories"])
    assert idle._histories.live.full_draws >= 2
    full = _pixels(idle.history_out)
    assert blitted.shape == full.shape
    # the curves drawn over the cached axes rather than among them: no pixel differs
    # (observed); a spine or tick drawn over a curve's end may differ in another version
    assert np.mean(np.any(blitted != full, axis=2)) < 1e-3
    # a new vehicle changes the legend or the limits: the axes are redrawn
    assert idle.set(vehicle="Vehicle I")
    assert idle.last_full_redraw


def test_the_deck_moves_its_lane_only(idle):
    assert idle.set(lane_y=3.2)
    deck = idle.figures["deck"]
    lane = next(line for line in deck.axes[0].get_lines() if line.get_linestyle() == "--")
    np.testing.assert_array_equal(lane.get_ydata(), [3.2, 3.2])
    before = _pixels(idle.deck_out)
    assert idle.set(lane_y=1.6)
    np.testing.assert_array_equal(lane.get_ydata(), [1.6, 1.6])
    assert idle._deck.live.full_draws == 1  # drawn once, then only the lane
    assert np.any(_pixels(idle.deck_out) != before)


def test_the_static_correction_gives_the_full_models_daf(bridge):
    """40 modes with the quasi-static response of the others: the full FE model's DAF."""
    from bvi_nb import simulate

    explorer = Explorer(bridge, progress=False, auto_update=False)
    bare = Explorer(bridge, progress=False, auto_update=False, static_correction=False)
    for e in (explorer, bare):
        assert e.set(vehicle="Vehicle II", speed=1.0)
    full = simulate.crossing(bridge, paper.VEHICLE_II, speed=1.0,
                             lane_y=explorer.state()["lane_y"],
                             nodes=paper.OUTPUT_NODES).daf()[0]
    # observed: 2e-5 from the full model, and a quasi-static DAF of 1.0000-1.0001
    np.testing.assert_allclose(explorer.last_daf, full, atol=2e-4)
    np.testing.assert_allclose(explorer.last_daf, 1.0, atol=5e-4)
    # the bare 40-mode model misses 0.7 % of the static deflection at midspan (observed
    # 0.9928) and overshoots near the ends (1.0043)
    assert bare.last_daf[1] < 0.995 and bare.last_daf[0] > 1.002
    assert "static correction" in explorer.widget.children[0].children[0].value


def test_the_bending_moment_output_is_the_girders_on_every_tab(idle, bridge):
    """output = bending moment: the moment of the girder under each output node (line 3 of
    the paper's deck), in the crossing tab and the Monte Carlo button, as montecarlo.run
    gives it with those outputs; the histories are drawn on M / max|M_s|."""
    from bvi_nb.outputs import Output

    explorer, c = idle, idle.controls
    explorer.set(output="moment", pavement="paper:normal", vehicle="Vehicle II", n_samples=6)
    moments = [Output("moment", line=3, x=bridge.node_xy(k)[0]) for k in paper.OUTPUT_NODES]
    assert explorer.outputs() == {"outputs": moments}
    assert explorer.last_crossing.output_labels[0].startswith("moment line 3")
    assert "moment DAF at node 10 / 38 / 59" in explorer.daf_text.value
    assert "M" in explorer.figures["histories"].axes[0].get_ylabel()
    c["run_monte_carlo"].click()
    direct = montecarlo.run(bridge, paper.VEHICLE_II, paper.pavement("normal"), n_samples=6,
                            seed=paper.SEED, speed=paper.SPEED, lane_y=c["lane_y"].value,
                            outputs=moments, n_modes=40, static_correction=True,
                            progress=False)
    np.testing.assert_array_equal(explorer.last_monte_carlo.daf, direct.daf)
    np.testing.assert_allclose(direct.daf[0], explorer.last_daf, rtol=1e-12)
    # the speed sweep too, as sweep.speed_sweep gives it with those outputs
    c["sweep_count"].value, c["sweep_samples"].value = 2, 2
    assert explorer.run_speed_sweep(), explorer.last_error
    alone = sweep.speed_sweep(bridge, paper.VEHICLE_II, paper.pavement("normal"),
                              explorer.sweep_speeds(), n_samples=2, seed=paper.SEED,
                              n_modes=40, outputs=moments, lane_y=c["lane_y"].value,
                              static_correction=True)
    np.testing.assert_array_equal(explorer.last_sweep.mean_daf, alone.mean_daf)
    assert explorer.last_sweep.output_labels == alone.output_labels
    # and back: the deflection at the nodes, as before
    explorer.set(output="displacement")
    assert explorer.last_crossing.output_labels == ("node 10", "node 38", "node 59")
