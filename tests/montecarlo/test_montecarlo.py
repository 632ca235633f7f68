"""Monte Carlo: determinism over chunking and executors, statistics, persistence."""

from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

from bvi_nb import bridges, montecarlo, roughness
from bvi_nb.simulate import crossing
from bvi_nb.vehicles import Oscillator

L = 20.0
VEHICLE = Oscillator(mass=1e4, damping=4e4, stiffness=1e7)


@pytest.fixture(scope="module")
def beam():
    return bridges.beam(L, 2.5e10, 1e4, 16, damping_ratio=0.02)


def small_run(beam, **kwargs):
    options = dict(n_samples=9, seed=5, speed=15.0, points=[(L / 2, 0.0), (0.2 * L, 0.0)],
                   n_modes=6, progress=False, dx=0.1)
    options.update(kwargs)
    return montecarlo.run(beam, VEHICLE, roughness.honda("damaged"), **options)


@pytest.fixture(scope="module")
def reference(beam):
    return small_run(beam)


def test_identical_for_any_chunk_size(beam, reference):
    for chunk in (1, 4):
        other = small_run(beam, chunk_size=chunk)
        np.testing.assert_array_equal(other.daf, reference.daf)
        np.testing.assert_array_equal(other.mean, reference.mean)
        np.testing.assert_array_equal(other.std, reference.std)


def test_identical_with_a_process_pool(beam, reference):
    with ProcessPoolExecutor(max_workers=2) as pool:
        other = small_run(beam, chunk_size=2, executor=pool)
    np.testing.assert_array_equal(other.daf, reference.daf)
    np.testing.assert_array_equal(other.mean, reference.mean)
    np.testing.assert_array_equal(other.std, reference.std)


def test_statistics_match_a_direct_batched_crossing(beam, reference):
    profiles = roughness.sample(roughness.honda("damaged"), length=L, dx=0.1, n_samples=9,
                                seed=5)
    direct = crossing(beam, VEHICLE, speed=15.0, points=[(L / 2, 0.0), (0.2 * L, 0.0)],
                      n_modes=6, profile=profiles, dt=reference.inputs["dt"])
    np.testing.assert_array_equal(direct.daf(), reference.daf)
    # rounding only (observed 3e-16 and 2e-16 of the peak): absolute floors scaled to the
    # peak, since a relative bound trips near the zero crossings of the mean history
    mean = direct.displacement.mean(axis=0)
    std = direct.displacement.std(axis=0, ddof=1)
    np.testing.assert_allclose(reference.mean, mean, rtol=0, atol=1e-13 * np.abs(mean).max())
    np.testing.assert_allclose(reference.std, std, rtol=0, atol=1e-13 * std.max())
    smooth = crossing(beam, VEHICLE, speed=15.0, points=[(L / 2, 0.0), (0.2 * L, 0.0)],
                      n_modes=6, dt=reference.inputs["dt"])
    np.testing.assert_array_equal(reference.smooth, smooth.displacement[0])
    np.testing.assert_array_equal(reference.smooth_daf, smooth.daf()[0])


def test_mean_history_tends_to_the_smooth_one(beam):
    res = small_run(beam, n_samples=200, chunk_size=100)
    se = res.std / np.sqrt(res.n_samples)
    z = np.abs(res.mean - res.smooth)[1:] / se[1:]
    assert np.mean(z < 3) > 0.95  # zero-mean roughness, linear system
    assert np.all(res.std[-1] > 0)


def test_save_and_load_round_trip(tmp_path, reference):
    path = reference.save(tmp_path / "case.npz")
    back = montecarlo.load(path)
    for name in ("t", "mean", "std", "daf", "smooth", "smooth_daf", "static"):
        np.testing.assert_array_equal(getattr(back, name), getattr(reference, name))
    assert back.output_labels == reference.output_labels
    assert back.inputs == reference.inputs
    with pytest.raises(FileExistsError):
        reference.save(path)
    reference.save(path, overwrite=True)


def test_interrupted_run_resumes_to_the_same_numbers(beam, reference, tmp_path, monkeypatch):
    ckpt = tmp_path / "ckpt.npz"
    original = montecarlo.chunks.run_chunk
    calls = {"n": 0}

    def flaky(task):
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt("simulated interruption")
        return original(task)

    monkeypatch.setattr(montecarlo.runner, "run_chunk", flaky)
    with pytest.raises(KeyboardInterrupt):
        small_run(beam, chunk_size=2, checkpoint=ckpt)
    monkeypatch.setattr(montecarlo.runner, "run_chunk", original)
    resumed = small_run(beam, chunk_size=3, checkpoint=ckpt)
    np.testing.assert_array_equal(resumed.daf, reference.daf)
    np.testing.assert_array_equal(resumed.mean, reference.mean)
    np.testing.assert_array_equal(resumed.std, reference.std)
    with pytest.raises(ValueError, match="other inputs"):
        small_run(beam, seed=6, checkpoint=ckpt)


@pytest.mark.parametrize("kwargs", [dict(n_samples=0), dict(seed=-1), dict(chunk_size=0),
                                    dict(speed=0.0)])
def test_bad_input(beam, kwargs):
    (name,) = kwargs
    with pytest.raises(ValueError, match=f"^{name} must"):
        small_run(beam, **kwargs)


def test_inputs_record_what_was_asked(reference):
    """The run's inputs, as a user reads them back: the points given, no coherence."""
    assert reference.inputs["points"] == [[L / 2, 0.0], [0.2 * L, 0.0]]
    assert reference.inputs["coherence"] is None
    assert reference.inputs["n_samples"] == 9 and reference.inputs["seed"] == 5


def test_describe_vehicle_pairs_as_placements():
    """``(vehicle, lane_y)`` pairs enter at x = 0 (Placement's default entry_x)."""
    pairs = montecarlo.describe([(VEHICLE, 0.5), (VEHICLE, 1.0, -3.0)])
    one = {"type": "Oscillator", "mass": 1e4, "damping": 4e4, "stiffness": 1e7}
    assert pairs == {"vehicles": [{"vehicle": one, "lane_y": 0.5, "entry_x": 0.0},
                                  {"vehicle": one, "lane_y": 1.0, "entry_x": -3.0}]}
    # parameters left at None are kept (a one-wheel axle, no roll inertia)
    from bvi_nb.vehicles import Axle

    axle = Axle(offset=0.0, mass=500.0, suspension_stiffness=1e5, suspension_damping=1e3,
                tyre_stiffness=1e6)
    assert montecarlo.describe(axle) == {
        "type": "Axle", "offset": 0.0, "mass": 500.0, "suspension_stiffness": 1e5,
        "suspension_damping": 1e3, "tyre_stiffness": 1e6, "tyre_damping": 0.0, "track": None,
        "roll_inertia": None}


def test_a_finished_checkpoint_is_reused(beam, reference, tmp_path, monkeypatch):
    ckpt = tmp_path / "done.npz"
    small_run(beam, checkpoint=ckpt)

    def no_more_work(task):
        raise AssertionError("a finished checkpoint needs no chunk")

    monkeypatch.setattr(montecarlo.runner, "run_chunk", no_more_work)
    again = small_run(beam, checkpoint=ckpt)
    np.testing.assert_array_equal(again.daf, reference.daf)
    np.testing.assert_array_equal(again.std, reference.std)


def test_result_is_frozen(reference):
    import dataclasses

    with pytest.raises(dataclasses.FrozenInstanceError):
        reference.daf = None


def test_result_accessors_and_a_lift_off_round_trip(reference, tmp_path):
    assert reference.n_samples == 9
    np.testing.assert_array_equal(reference.daf_mean(), reference.daf.mean(axis=0))
    assert reference.lift_off.shape == (9, 1)
    # the damaged road pulls this tyre in every sample (linear contact)
    assert reference.lift_off_fraction() == 1.0
    back = montecarlo.load(reference.save(tmp_path / "new" / "folder" / "with_lift_off.npz"))
    np.testing.assert_array_equal(back.lift_off, reference.lift_off)


def test_the_tensile_warning_counts_the_samples(beam):
    """The warning's "in k of n samples" is the number of samples whose lift_off is not 0
    (the damaged road pulls this tyre in every sample, so k = n here)."""
    from bvi_nb.simulate import TensileContactWarning

    with pytest.warns(TensileContactWarning, match=r"in [1-9]\d* of 3 samples") as caught:
        res = small_run(beam, n_samples=3)
    k = int(np.any(res.lift_off > 0, axis=1).sum())
    assert k == 3
    assert [str(w.message).count(f"in {k} of 3 samples") for w in caught] == [1]


def test_load_refuses_pickled_arrays(reference, tmp_path):
    """Loading never unpickles: object arrays in place of the stored ones are refused."""
    path = reference.save(tmp_path / "ok.npz")
    with np.load(path) as data:
        arrays = {name: data[name] for name in data.files}
    for name in ("metadata", "lift_off"):
        bad = dict(arrays)
        bad[name] = arrays[name].astype(object)
        np.savez(tmp_path / f"{name}.npz", **bad)
        with pytest.raises(ValueError, match="allow_pickle"):
            montecarlo.load(tmp_path / f"{name}.npz")
    np.savez(tmp_path / "short.npz", **(arrays | {"lift_off": arrays["lift_off"][:5]}))
    with pytest.raises(ValueError, match="array 'lift_off' has shape"):
        montecarlo.load(tmp_path / "short.npz")


def test_two_samples_with_the_defaults_on_a_good_road(beam):
    """Seed 0 is allowed; the default grid dx is the signature's
    0.05 m; the SD of two samples (ddof = 1) is that of direct crossings; on a very good
    road no tyre pulls: no warning and a lift-off fraction of 0."""
    import inspect
    import warnings

    from bvi_nb.simulate import TensileContactWarning

    psd = roughness.honda("very good")
    with warnings.catch_warnings():
        warnings.simplefilter("error", TensileContactWarning)
        res = montecarlo.run(beam, VEHICLE, psd, n_samples=2, seed=0, speed=15.0,
                             points=[(L / 2, 0.0)], n_modes=6, progress=False)
    assert res.inputs["dx"] == inspect.signature(montecarlo.run).parameters["dx"].default
    assert res.inputs["dx"] == 0.05
    profiles = roughness.sample(psd, length=L, dx=0.05, n_samples=2, seed=0)
    direct = crossing(beam, VEHICLE, speed=15.0, points=[(L / 2, 0.0)], n_modes=6,
                      profile=profiles, dt=res.inputs["dt"])
    std = direct.displacement.std(axis=0, ddof=1)
    np.testing.assert_allclose(res.std, std, rtol=0, atol=1e-13 * std.max())
    assert res.lift_off_fraction() == 0.0


def test_profiles_sampled_on_threads_or_kept_for_the_next_case_are_the_same_numbers():
    """A chunk sampled on several threads equals the same chunk sampled on one; a second
    run of the same road takes its profiles from the process's cache (read-only) and gives
    the same DAFs as a run with the cache off."""
    from dataclasses import replace

    from bvi_nb.montecarlo import chunks

    psd = roughness.honda("good")
    task = chunks.chunk_tasks(None, None, psd, first=0, n_samples=40, chunk_size=40, seed=9,
                              path_length=20.0, dx=0.05, n_terms=None, options=None)[0]
    before = chunks.PROFILE_CACHE_BYTES
    try:
        chunks.PROFILE_CACHE_BYTES = 0  # nothing kept: both are sampled here
        threaded = chunks.chunk_profiles(task)
        alone = chunks.chunk_profiles(replace(task, serial=True))
    finally:
        chunks.PROFILE_CACHE_BYTES = before
    np.testing.assert_array_equal(threaded.elevation, alone.elevation)
    np.testing.assert_array_equal(threaded.slope, alone.slope)
    kept = chunks.chunk_profiles(task)
    assert chunks.chunk_profiles(task) is kept and not kept.elevation.flags.writeable

    class UserPSD:  # equal by identity and changeable: never taken from the cache
        f_min, f_max = 0.05, 3.0

        def __call__(self, f):
            return 1e-6 * f**-2.0

    mine = replace(task, psd=UserPSD())
    assert chunks.chunk_profiles(mine) is not chunks.chunk_profiles(mine)
    bridge = bridges.beam(20.0, 2.5e10, 1e4, 10, damping_ratio=0.02)
    kw = dict(speed=15.0, n_samples=8, seed=4, progress=False, n_modes=4)
    first = montecarlo.run(bridge, Oscillator(1000.0, 1.0e3, 1.0e5), psd, **kw)
    again = montecarlo.run(bridge, Oscillator(2000.0, 1.0e3, 1.0e5), psd, **kw)
    try:
        chunks.PROFILE_CACHE_BYTES = 0
        cold = montecarlo.run(bridge, Oscillator(2000.0, 1.0e3, 1.0e5), psd, **kw)
    finally:
        chunks.PROFILE_CACHE_BYTES = before
    np.testing.assert_array_equal(again.daf, cold.daf)
    assert not np.array_equal(first.daf, again.daf)


def test_a_grid_too_coarse_for_a_joint_gap_is_refused_naming_dx():
    """A 5 cm gap needs cells of at most its smallest feature: refused before any work with
    the argument and the largest dx that works; that dx runs."""
    chain = bridges.beam(EI=2.5e10, mass_per_length=1e4, n_elements=8, spans=(10.0, 10.0),
                         joints=bridges.Joint(gap=0.05, depth=0.01), damping_ratio=0.02)
    kw = dict(speed=15.0, n_samples=2, seed=1, progress=False, n_modes=4)
    car = Oscillator(1000.0, 1.0e3, 1.0e5)
    with pytest.raises(ValueError, match=r"dx = 0.05 m is coarser .* pass dx <= 0.025 m"):
        montecarlo.run(chain, car, roughness.honda("good"), dx=0.05, **kw)
    res = montecarlo.run(chain, car, roughness.honda("good"), dx=0.025, **kw)
    assert np.all(res.daf > 1.0)  # the gap amplifies
