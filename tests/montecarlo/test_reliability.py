"""No silent wrong answers and clear errors before heavy work (issue #15), one test per class.

Each test names the class of the issue it covers; the closing note of the issue lists them.
"""

import json
import math
import warnings

import numpy as np
import pytest

from bvi_nb import bridges, fitting, montecarlo, paper, roughness, simulate
from bvi_nb.simulate import crossing, default_dt
from bvi_nb.vehicles import MovingForce, MovingMass, Oscillator, Placement

L, MU = 20.0, 1.0e4
F1 = 1 / 0.16  # first frequency [Hz] of the beam (T1 = 0.16 s)
EI = (2 * L**2 * F1 / np.pi) ** 2 * MU  # f1 = pi / (2 L^2) sqrt(EI / mu)
PSD = roughness.honda("damaged")


@pytest.fixture(scope="module")
def beam():
    return bridges.beam(L, EI, MU, 12, damping_ratio=0.02)


def midspan_daf(bridge, dt, **kwargs):
    speed = 0.2 * 2 * F1 * L
    return crossing(bridge, MovingForce(1e5), speed=speed, points=[(L / 2, 0.0)], dt=dt,
                    n_modes=4, **kwargs).daf()[0, 0]


# ------------------------------------------------------------------ silent wrong answers


@pytest.mark.parametrize("dt", [0.05, 0.2])
def test_dt_too_coarse_for_the_bridge_is_refused(beam, dt):
    with pytest.raises(ValueError, match=r"bridge mode 1 \(6.25\d* Hz\).*need dt <= T/10"):
        midspan_daf(beam, dt)


def test_the_refused_dt_is_wrong_and_the_accepted_one_is_not(beam, monkeypatch):
    """The rule's N = 10: the DAF the issue reports 8-25 % off is refused, N >= 10 is within
    2 % of a converged run (T1/800)."""
    converged = midspan_daf(beam, 1 / F1 / 800)
    accepted = midspan_daf(beam, 1 / beam.frequencies(1)[0] / simulate.MIN_STEPS_PER_PERIOD)
    assert abs(accepted / converged - 1) < 0.02
    monkeypatch.setattr(simulate.timestep, "_check_bridge_dt", lambda dt, hz, f: {})
    assert abs(midspan_daf(beam, 0.05) / converged - 1) > 0.05


def test_modes_between_excitation_and_cutoff_warn_when_unresolved(beam):
    """Mode 2 (4 f1) lies between f_exc = 3 f1 (the vehicle) and f_c = 6 f1: 7.5 steps per
    period warn; mode 1 (30 steps) and the vehicle (10 steps) are resolved."""
    k = 1e4 * (2 * np.pi * 3 * F1) ** 2
    vehicle = Oscillator(mass=1e4, damping=0.0, stiffness=k)
    with pytest.warns(UserWarning, match=r"bridge mode 2 .*cut-off"):
        res = crossing(beam, vehicle, speed=20.0, dt=1 / (3 * F1 * 10), n_modes=4)
    assert res.info["dt_check"]["cutoff_hz"] == pytest.approx(6 * F1)


def test_the_paper_default_dt_passes_the_bridge_rule():
    bridge = paper.bridge()
    profile = roughness.sample(paper.pavement("damaged"), length=paper.SPAN, dx=0.05,
                               n_samples=1, seed=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        # Vehicle I's tyre goes tensile on damaged pavement: that warning is not the dt's
        warnings.simplefilter("ignore", simulate.TensileContactWarning)
        res = crossing(bridge, paper.VEHICLE_I, speed=paper.SPEED, lane_y=paper.LANE_Y,
                       profile=profile, nodes=[38])
    assert res.info["dt_check"]["min_steps_below_cutoff"] >= simulate.MIN_STEPS_PER_PERIOD
    hz = bridge.frequencies()
    assert res.info["dt_check"]["unresolved_modes_above_cutoff"] == int(
        np.sum((hz > 66.0) & (1 / (hz * res.dt) < 10)))


@pytest.mark.parametrize("make, name", [
    (lambda b: crossing(b, MovingForce(1e5), speed=True), "speed"),
    (lambda b: crossing(b, MovingForce(1e5), speed=10.0, dt=True), "dt"),
    (lambda b: crossing(b, MovingForce(1e5), speed=10.0, free_time=True), "free_time"),
    (lambda b: crossing(b, MovingForce(1e5), speed=10.0, lane_y=True), "lane_y"),
    (lambda b: crossing(b, [(MovingForce(1e5), True, 0.0)], speed=10.0), "lane_y"),
    (lambda b: crossing(b, MovingForce(1e5), speed=10.0, points=[(True, 0.0)]),
     "points: output point coordinate"),
    (lambda b: bridges.beam(True, EI, MU, 10), "length"),
    (lambda b: bridges.beam(L, EI, True, 10), "mass_per_length"),
    (lambda b: roughness.HondaPSD(a=True), "roughness coefficient a"),
    (lambda b: roughness.HondaPSD(a=1e-6, b=True), "exponent b"),
    (lambda b: roughness.ISO8608PSD(gd0=True), "gd0"),
    (lambda b: MovingForce(weight=True), "weight"),
    (lambda b: MovingMass(mass=True), "mass"),
    (lambda b: Oscillator(mass=1e4, damping=True, stiffness=1e6), "damping"),
    (lambda b: Placement(MovingForce(1e5), lane_y=True), "lane_y"),
    (lambda b: roughness.sample(PSD, length=True, dx=0.1, n_samples=1, seed=1), "length"),
    (lambda b: roughness.sample(PSD, length=5.0, dx=0.1, n_samples=True, seed=1),
     "n_samples"),
    (lambda b: montecarlo.run(b, MovingForce(1e5), PSD, n_samples=2, seed=1, speed=True,
                              progress=False), "speed"),
])
def test_booleans_are_not_numbers(beam, make, name):
    with pytest.raises(ValueError, match=rf"{name} must be a real number.*\(bool\)|"
                                         rf"{name} must be an integer.*\(bool\)"):
        make(beam)


@pytest.mark.parametrize("make, match", [
    (lambda b: crossing(b, MovingForce(1e5), speed=10.0, n_modes=2.5), "n_modes must be an"),
    (lambda b: crossing(b, MovingForce(1e5), speed=10.0, nodes=[2.5]), "^nodes: node number must"),
    (lambda b: crossing(b, MovingForce(1e5), speed=10.0, nodes=[]), "nodes is empty"),
    (lambda b: fitting.fit_double_lognormal(np.linspace(1, 2, 20), max_iter=2.5),
     "max_iter must be an integer"),
    (lambda b: b.node_at(np.nan), "x must be finite"),
    (lambda b: roughness.sample(PSD, length=5.0, dx=0.1, n_samples=1, seed=1).at(np.nan),
     "positions x must be finite"),
    (lambda b: default_dt(b, MovingForce(1e5), speed=10.0, f_road=-1.0), "f_road must be > 0"),
])
def test_non_integers_and_nan_positions_are_refused(beam, make, match):
    with pytest.raises(ValueError, match=match):
        make(beam)


def test_integral_floats_are_still_counts(beam):
    a = crossing(beam, MovingForce(1e5), speed=10.0, n_modes=3.0, nodes=[4.0])
    b = crossing(beam, MovingForce(1e5), speed=10.0, n_modes=3, nodes=[4])
    np.testing.assert_array_equal(a.displacement, b.displacement)


def small_run(bridge, **kwargs):
    options = dict(n_samples=4, seed=3, speed=15.0, points=[(L / 2, 0.0)], n_modes=4,
                   progress=False, dx=0.1, chunk_size=2)
    options.update(kwargs)
    return montecarlo.run(bridge, Oscillator(1e4, 4e4, 1e7), PSD, **options)


def test_stale_checkpoint_of_a_bridge_with_the_same_frequencies_is_refused(tmp_path):
    """EI and mass both x4: same frequencies, same length, width and dofs, other numbers."""
    light = bridges.beam(L, EI, MU, 12, damping_ratio=0.02)
    heavy = bridges.beam(L, 4 * EI, 4 * MU, 12, damping_ratio=0.02)
    np.testing.assert_allclose(heavy.frequencies(4), light.frequencies(4), rtol=1e-12)
    ckpt = tmp_path / "ckpt.npz"
    first = small_run(light, checkpoint=ckpt)
    assert small_run(light, checkpoint=ckpt).daf.tolist() == first.daf.tolist()  # resumes
    with pytest.raises(montecarlo.StaleCheckpointError, match="other inputs"):
        small_run(heavy, checkpoint=ckpt)
    with pytest.raises(ValueError, match="other inputs"):
        small_run(light, checkpoint=ckpt, speed=15.5)
    assert first.inputs["fingerprint"] != small_run(heavy).inputs["fingerprint"]


def test_the_fingerprint_follows_modal_damping_of_any_law(tmp_path):
    base = bridges.beam(L, EI, MU, 12)
    two = base.with_damping(np.full(base.n_dof, 0.02))
    three = base.with_damping(np.full(base.n_dof, 0.03))
    assert two.rayleigh is None and three.rayleigh is None
    ckpt = tmp_path / "ckpt.npz"
    small_run(two, checkpoint=ckpt)
    with pytest.raises(montecarlo.StaleCheckpointError, match="other inputs"):
        small_run(three, checkpoint=ckpt)
    # a law given as a function: its numbers count, not the function object's address
    laws = [base.with_damping(lambda f: 0.02 + 0 * f) for _ in range(2)]
    assert laws[0].damping_law is not laws[1].damping_law
    assert (montecarlo.fingerprint(laws[0], None, PSD, {}, 4)
            == montecarlo.fingerprint(laws[1], None, PSD, {}, 4))


@pytest.mark.parametrize("name, shape", [("daf", (3, 1)), ("mean", (5, 1)),
                                         ("smooth_daf", (2,))])
def test_load_refuses_arrays_that_contradict_the_metadata(beam, tmp_path, name, shape):
    res = small_run(beam)
    path = res.save(tmp_path / "r.npz")
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    arrays[name] = np.zeros(shape)
    np.savez(path, **arrays)
    with pytest.raises(ValueError, match=rf"array '{name}' has shape"):
        montecarlo.load(path)


# ------------------------------------------------------------------ result files


def test_save_keeps_the_name_and_appends_npz(beam, tmp_path):
    res = small_run(beam)
    assert res.save(tmp_path / "run.v1").name == "run.v1.npz"
    assert res.save(tmp_path / "run.v2").name == "run.v2.npz"
    assert res.save(tmp_path / "run.npz").name == "run.npz"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.npz", "run.v1.npz",
                                                          "run.v2.npz"]
    back = montecarlo.load(tmp_path / "run.v1.npz")
    np.testing.assert_array_equal(back.daf, res.daf)


def test_saves_use_distinct_temporary_files_and_reproducible_bytes(beam, tmp_path,
                                                                   monkeypatch):
    res = small_run(beam)
    temps = []
    original = montecarlo.result.os.replace

    def spy(src, dst):
        temps.append(src)
        original(src, dst)

    monkeypatch.setattr(montecarlo.result.os, "replace", spy)
    a = res.save(tmp_path / "a.npz")
    b = res.save(tmp_path / "a.npz", overwrite=True)
    assert len(set(temps)) == 2  # two writers never share a temporary name
    res.save(tmp_path / "b.npz")
    assert a == b and a.read_bytes() == (tmp_path / "b.npz").read_bytes()


# ------------------------------------------------------------------ clear errors, early


@pytest.mark.parametrize("make", [
    lambda b: roughness.sample(paper.pavement("normal"), length=paper.SPAN, dx=0.05,
                               n_samples=10**5, seed=1),
    lambda b: crossing(b, MovingForce(1e5), speed=1e-6),
    lambda b: crossing(b, MovingForce(1e5), speed=10.0, free_time=1e9),
    lambda b: bridges.beam(L, EI, MU, 10**9),
    lambda b: bridges.plate(L, 10.0, 10**5, 10**4, thickness=0.2, youngs_modulus=3e10,
                            poisson_ratio=0.2, density=2400.0),
    lambda b: bridges.plate(L, 10.0, 200, 100, thickness=0.2, youngs_modulus=3e10,
                            poisson_ratio=0.2, density=2400.0).frequencies(),
])
def test_requests_beyond_the_memory_limit_are_refused_with_the_estimate(beam, make):
    with pytest.raises(ValueError, match=r"would need about .* more than the memory limit"):
        make(beam)


def test_the_memory_limit_is_documented_and_overridable(beam, monkeypatch):
    from bvi_nb import validation

    assert validation.MEMORY_LIMIT_BYTES <= 8 * 1024**3
    request = dict(length=5.0, dx=0.1, n_samples=50, seed=1)
    roughness.sample(PSD, **request)  # ~ 10 MB: fits the default
    monkeypatch.setenv(validation.MEMORY_LIMIT_ENV, "1MiB")
    with pytest.raises(ValueError, match=r"memory limit 1 MiB"):
        roughness.sample(PSD, **request)
    monkeypatch.delenv(validation.MEMORY_LIMIT_ENV)
    monkeypatch.setattr(validation, "MEMORY_LIMIT_BYTES", 10**6)
    with pytest.raises(ValueError, match=r"memory limit 977 KiB"):
        roughness.sample(PSD, **request)
    with pytest.raises(ValueError, match="more than the memory limit"):
        validation.check_memory("x", 2e6, limit=1e6)


@pytest.mark.parametrize("make, match", [
    (lambda b: roughness.HondaPSD(a="1e-6"), r"roughness coefficient a must be a real number"
                                              r".*'1e-6' \(str\)"),
    (lambda b: roughness.sample(None, length=5.0, dx=0.1, n_samples=1, seed=1),
     r"psd must be a roughness PSD.*None"),
    (lambda b: montecarlo.run(b, MovingForce(1e5), None, n_samples=2, seed=1, speed=10.0,
                              progress=False), r"psd must be a roughness PSD.*None"),
    (lambda b: small_run(b, executor="threads"), r"executor 'threads' unknown"),
    (lambda b: small_run(b, executor=object()), r"executor must be a concurrent"),
    (lambda b: paper.pavement("normal", "excellent"),
     r"unknown pavement preset 'excellent'; choose one of 'calibrated'.*'honda'.*'A'"),
    (lambda b: roughness.honda("good", b=np.nan), r"exponent b must be finite"),
])
def test_wrong_types_name_the_argument(beam, make, match):
    with pytest.raises(ValueError, match=match):
        make(beam)


def test_preset_names_are_case_insensitive():
    assert paper.pavement("normal", "Calibrated") == paper.pavement("normal")
    assert paper.pavement("damaged", "c").iso_class() == "C"


def test_executor_given_by_name_builds_a_pool_with_the_same_numbers(beam):
    reference = small_run(beam)
    pooled = small_run(beam, executor="processes")
    np.testing.assert_array_equal(pooled.daf, reference.daf)
    np.testing.assert_array_equal(pooled.std, reference.std)
    np.testing.assert_array_equal(small_run(beam, executor="none").daf, reference.daf)


def test_a_truncated_checkpoint_names_the_file(beam, tmp_path):
    ckpt = tmp_path / "ckpt.npz"
    small_run(beam, checkpoint=ckpt)
    ckpt.write_bytes(ckpt.read_bytes()[:200])
    with pytest.raises(ValueError, match=rf"{ckpt.name} cannot be read"):
        small_run(beam, checkpoint=ckpt)
    path = small_run(beam).save(tmp_path / "r.npz")
    path.write_bytes(path.read_bytes()[:-300])
    with pytest.raises(ValueError, match=r"r.npz cannot be read"):
        montecarlo.load(path)


def test_summary_json_is_strict():
    from bvi_nb.paper.pipeline import json_safe as _json_safe

    text = json.dumps(_json_safe({"a": [math.nan, 1.0], "b": {"c": math.inf}}),
                      allow_nan=False)
    assert json.loads(text) == {"a": [None, 1.0], "b": {"c": None}}
