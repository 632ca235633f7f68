"""Study files (bvi_nb.studies): refused with the key path before any folder exists; a small
study end to end against an independent montecarlo.run; the same numbers whatever the
executor; a killed run resumes to byte-identical files."""

import csv
import json
import os
from pathlib import Path

import numpy as np
import pytest

from bvi_nb import bridges, cli, montecarlo, roughness, simulate, studies, vehicles
from bvi_nb.montecarlo import runner
from bvi_nb.outputs import Output

SMALL = """
name = "small"
seed = 7
vehicle = {{ kind = "oscillator", mass = "10 t", damping = 4.0e4, stiffness = 1.0e7 }}
speed = [15.0, "72 km/h"]

[bridge]
builder = "beam"
length = "20 m"
EI = 2.0e10
mass_per_length = 8000.0
n_elements = 8
damping_ratio = 0.02

[road]
iso_class = "A"

[[outputs]]
quantity = "displacement"
x = 10.0

[[outputs]]
quantity = "moment"
x = 10.0

[method]
kind = "monte-carlo"
n_samples = {n_samples}
{chunk}

[run]
executor = "none"
"""


def write(tmp_path: Path, text: str, name: str = "study.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def small(tmp_path, n_samples=5, chunk="") -> Path:
    return write(tmp_path, SMALL.format(n_samples=n_samples, chunk=chunk))


# --------------------------------------------------------------------------- refusals
BAD = [  # (change to the small file, key path in the message, reason)
    (("[road]", "[road]\nclas = 'B'"), "road.clas", "unknown key"),
    (("name = \"small\"\n", "name = \"small\"\ncolour = 1\n"), "colour", "unknown key"),
    (('speed = [15.0, "72 km/h"]', 'speed = [15.0, "72 kg"]'), "speed[1]",
     "unit 'kg' is not a unit of speed"),
    (('length = "20 m"', 'length = "20 kg"'), "bridge.length", "not a unit of length"),
    (('speed = [15.0, "72 km/h"]', 'speed = { start = 15.0, stop = "72 kg", step = 1.0 }'),
     "speed.stop", "unit 'kg' is not a unit of speed"),
    (("EI = 2.0e10\n", ""), "bridge.EI", "missing field"),
    (("n_samples = 5", ""), "method.n_samples", "missing field"),
    (("n_samples = 5", "n_samples = 1"), "method.n_samples", "greater than or equal to 2"),
    (("executor = \"none\"", "executor = \"dask\""), "run.scheduler",
     "executor 'dask' needs scheduler"),
    (("kind = \"monte-carlo\"\nn_samples = 5", "kind = \"exact\""), None, None),  # valid
    (("executor = \"none\"", "executor = \"none\"\ncontact = \"unilateral\""), None, None),
    (("kind = \"monte-carlo\"\nn_samples = 5", "kind = \"superposition\"\nn_samples = 5"),
     None, None),
    (("iso_class = \"A\"", "iso_class = \"A\"\ncondition = \"good\""), "road",
     "exactly one of iso_class, condition, paper, psd or file"),
    (("iso_class = \"A\"", "iso_class = [\"A\", \"Z\"]"), "road.iso_class",
     "ISO 8608 class"),
    (("x = 10.0\n\n[[outputs]]", "x = 50.0\n\n[[outputs]]"), "outputs[0]", "x"),
    (("damping_ratio = 0.02", "damping_ratio = 1.5"), "bridge.damping_ratio",
     "less than 1"),
    (('speed = [15.0, "72 km/h"]', "speed = { start = 0.0, stop = 20.0, step = 10.0 }"),
     "speed", "a speed must be > 0 m/s; the range gives 0"),
    (("damping_ratio = 0.02", "damping_ratio = { start = 0.0, stop = 1.2, step = 0.6 }"),
     "bridge.damping_ratio", "a damping ratio must be in [0, 1); the range gives 1.2"),
    (("seed = 7", "seed = 3000000000"), "seed", "less than 2147483648"),
    (('executor = "none"', 'executor = "none"\ndt = 0.05'), "run.dt",
     "under-resolves the vehicle frequency"),
    (('speed = [15.0, "72 km/h"]', "speed = true"), "speed", "true is not a number"),
    (('speed = [15.0, "72 km/h"]', "speed = inf"), "speed", "finite number"),
    (('executor = "none"', 'executor = "none"\napproach = -10.0'), "run.approach",
     "greater than or equal to 0"),
    (('iso_class = "A"', 'iso_class = "A"\ndefects = [{ kind = "bump", x = 500.0, '
      'length = 0.3, height = 0.02 }]'), "road.defects[0].x", "500 m is off the road"),
    (("damping_ratio = 0.02", "damping_ratio = 0.02\ndamage = [{ x = [15.0, 5.0], "
      "factor = 0.8 }]"), "bridge.damage[0].x", "increasing range"),
]


def _bad_cases():
    for (old, new), key, reason in BAD:
        if key is None:
            continue
        yield pytest.param(old, new, key, reason, id=key)
    yield pytest.param('vehicle = { kind = "oscillator", mass = "10 t", damping = 4.0e4, '
                       'stiffness = 1.0e7 }', 'vehicle = "hs21"', "vehicle",
                       "unknown vehicle preset 'hs21'", id="vehicle-preset")
    yield pytest.param('damping = 4.0e4, stiffness', 'stiffness', "vehicle",
                       "needs damping", id="vehicle-missing")
    yield pytest.param("[method]\nkind = \"monte-carlo\"\nn_samples = 5",
                       "[method]\nkind = \"superposition\"\nn_samples = 5",
                       "run.contact", "needs 'linear'", id="combination-contact")
    yield pytest.param("speed = [15.0", "lane_y = 1.0\nconvoy = [{vehicle='hs20'}]\n"
                       "speed = [15.0", "vehicle", "exactly one of vehicle and convoy",
                       id="combination-convoy")


@pytest.mark.parametrize(("old", "new", "key", "reason"), list(_bad_cases()))
def test_a_bad_file_is_refused_with_its_key_path_and_no_folder(tmp_path, assert_refused, old,
                                                               new, key, reason):
    text = SMALL.format(n_samples=5, chunk="")
    if reason == "needs 'linear'":
        text = text.replace('executor = "none"', 'executor = "none"\ncontact = "unilateral"')
    assert old in text
    assert_refused(write(tmp_path, text.replace(old, new, 1)), key, reason)


def test_the_valid_variants_pass_check(tmp_path, capsys):
    for (old, new), key, _ in BAD:
        if key is None:
            text = SMALL.format(n_samples=5, chunk="").replace(old, new, 1)
            assert cli.main(["check", str(write(tmp_path, text))]) == 0, text
            assert "is valid: 2 case(s)" in capsys.readouterr().out


def test_a_range_sweep_includes_its_stop_and_crosses_the_axes(tmp_path):
    text = SMALL.format(n_samples=5, chunk="").replace(
        'speed = [15.0, "72 km/h"]', 'speed = { start = "36 km/h", stop = "72 km/h", '
        'step = "18 km/h" }\nlane_y = [0.0, 0.5]')
    study, _, inputs = studies.check_study(write(tmp_path, text))
    points = np.array([(ci.speed, ci.lane_y) for ci in inputs])
    np.testing.assert_allclose(points, [(10, 0), (10, 0.5), (15, 0), (15, 0.5), (20, 0),
                                        (20, 0.5)], rtol=1e-12)  # km/h to m/s: 1 ulp
    assert len(study.speed.values()) == 3


# --------------------------------------------------------------------------- end to end
def reference(n_samples, speed, **options):
    """The small study's case by hand, with the library."""
    bridge = bridges.beam(20.0, 2.0e10, 8000.0, 8, 0.02)
    vehicle = vehicles.Oscillator(mass=1.0e4, damping=4.0e4, stiffness=1.0e7)
    return montecarlo.run(bridge, vehicle, roughness.iso8608("A"), n_samples=n_samples,
                          seed=7, speed=speed, outputs=[Output("displacement", x=10.0),
                                                        Output("moment", x=10.0)],
                          progress=False, **options)


def test_a_small_study_end_to_end(tmp_path, capsys):
    path = small(tmp_path)
    assert cli.main(["run", str(path), "--dry-run"]) == 0
    dry = capsys.readouterr().out
    assert "2 case(s)" in dry and "case-0001" in dry and "MiB" in dry
    assert not (tmp_path / "study").exists()  # a dry run writes nothing
    assert cli.main(["run", str(path), "--quiet"]) == 0
    folder = tmp_path / "study"
    assert sorted(p.name for p in folder.iterdir()) == ["results.nc", "study.json",
                                                        "study.toml", "summary.csv"]
    assert (folder / "study.toml").read_text() == path.read_text()
    record = json.loads((folder / "study.json").read_text())
    assert record["versions"]["bvi_nb"] and len(record["cases"]) == 2
    ds = studies.load_study(folder)
    assert ds["daf"].dims == ("case", "sample", "output")
    assert ds["mean"].dims == ("case", "time", "output")
    assert list(ds["speed"].values) == [15.0, 20.0] and ds["speed"].attrs["units"] == "m/s"
    assert list(ds["quantity"].values) == ["displacement", "moment"]
    assert list(ds["unit"].values) == ["m", "N m"]
    for c, speed in enumerate((15.0, 20.0)):
        ref = reference(5, speed)
        case = ds.isel(case=c)
        nt = len(ref.t)
        np.testing.assert_array_equal(case["daf"].values, ref.daf)  # bitwise
        np.testing.assert_array_equal(case["mean"].values[:nt], ref.mean)
        np.testing.assert_array_equal(case["std"].values[:nt], ref.std)
        np.testing.assert_array_equal(case["t"].values[:nt], ref.t)
        assert np.isnan(case["t"].values[nt:]).all()
        assert str(case["fingerprint"].values) == ref.inputs["fingerprint"]
    with (folder / "summary.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 4
    for row in rows:
        daf = ds["daf"].isel(case=int(row["case"])).sel(output=row["output"]).values
        assert float(row["daf_mean"]) == daf.mean()  # 17 digits: the same double
        assert float(row["daf_std"]) == daf.std(ddof=1)
        assert float(row["daf_p50_low"]) <= float(row["daf_p50"]) <= float(
            row["daf_p50_high"])
    assert cli.main(["run", str(path), "--quiet"]) == 2  # earlier results: refused
    assert "--overwrite" in capsys.readouterr().err


def test_the_same_numbers_whatever_the_executor_and_chunking(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    serial = studies.run_study(small(tmp_path / "a", 6), quiet=True)
    pooled = studies.run_study(small(tmp_path / "b", 6, chunk="chunk_size = 2"),
                               executor="processes", quiet=True)
    a, b = studies.load_study(serial), studies.load_study(pooled)
    for name in ("daf", "mean", "std", "smooth", "static", "smooth_daf", "t"):
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


def test_a_killed_run_resumes_to_byte_identical_files(tmp_path, monkeypatch):
    (tmp_path / "clean").mkdir()
    clean = studies.run_study(small(tmp_path / "clean", 4, "chunk_size = 2"), quiet=True)
    (tmp_path / "killed").mkdir()
    path = small(tmp_path / "killed", 4, "chunk_size = 2")
    calls = {"n": 0}
    real = runner.run_chunk

    def flaky(task):
        calls["n"] += 1
        if calls["n"] == 3:  # the second case's first chunk
            raise KeyboardInterrupt
        return real(task)

    monkeypatch.setattr(runner, "run_chunk", flaky)
    with pytest.raises(KeyboardInterrupt):
        studies.run_study(path, quiet=True)
    out = tmp_path / "killed" / "study"
    assert not out.exists()  # nothing published
    partial = tmp_path / "killed" / ".study.partial" / "cases"
    assert len(list(partial.glob("case-0000-*.npz"))) == 1  # the finished case is kept
    monkeypatch.undo()
    studies.run_study(path, quiet=True)
    for name in ("results.nc", "summary.csv", "study.toml", "study.json"):
        assert (out / name).read_bytes() == (clean / name).read_bytes(), name
    assert not (tmp_path / "killed" / ".study.partial").exists()


def test_superposition_and_exact_methods_run(tmp_path):
    text = SMALL.format(n_samples=5, chunk="").replace(
        'kind = "monte-carlo"', 'kind = "superposition"')
    (tmp_path / "s").mkdir()
    ds = studies.load_study(studies.run_study(write(tmp_path / "s", text), quiet=True))
    ref = reference(5, 15.0)
    # superposition forms the same samples as the march to rounding (observed ~1e-13)
    np.testing.assert_allclose(ds["daf"].isel(case=0).values, ref.daf, rtol=1e-9)
    text = SMALL.format(n_samples=5, chunk="").replace(
        'kind = "monte-carlo"\nn_samples = 5', 'kind = "exact"')
    (tmp_path / "e").mkdir()
    folder = studies.run_study(write(tmp_path / "e", text), quiet=True)
    ds = studies.load_study(folder)
    assert "daf" not in ds and ds["std"].dims == ("case", "time", "output")
    # the exact SD and 5 samples' SD agree in order of magnitude only (5 samples)
    peak = np.nanmax(ds["std"].isel(case=0).values[:, 0])
    assert 0.3 < peak / ref.std[:, 0].max() < 3
    with (folder / "summary.csv").open() as handle:
        assert "std_peak" in handle.readline()


@pytest.fixture
def restore_environ():
    """dask's Nanny writes its pre-spawn environment into ``os.environ``; undo it (as
    tests/montecarlo/test_dask.py)."""
    saved = dict(os.environ)
    yield
    os.environ.clear()
    os.environ.update(saved)


def test_a_dask_cluster_gives_the_in_process_numbers_bitwise(tmp_path, restore_environ):
    distributed = pytest.importorskip("distributed")
    for name in ("serial", "dask", "local"):
        (tmp_path / name).mkdir()
    serial = studies.load_study(studies.run_study(small(tmp_path / "serial", 6), quiet=True))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        folder = studies.run_study(small(tmp_path / "dask", 6, "chunk_size = 2"),
                                   executor="dask", scheduler=cluster.scheduler_address,
                                   quiet=True)
    local = studies.run_study(small(tmp_path / "local", 6), executor="dask-local",
                              quiet=True)
    import xarray as xr

    for other in (studies.load_study(folder), studies.load_study(local)):
        # every variable and coordinate, bitwise (the attributes hold the study file's
        # text, which differs by its chunk_size line)
        xr.testing.assert_equal(serial, other)
        for name in serial.data_vars:
            np.testing.assert_array_equal(serial[name].values, other[name].values,
                                          err_msg=name)


def test_a_measured_profile_file_is_crossed_as_simulate_crossing_does(tmp_path, capsys):
    profile = roughness.sample(roughness.iso8608("A"), length=40.0, dx=0.05, n_samples=2,
                               seed=3)
    with (tmp_path / "road.csv").open("w") as handle:  # the first sample as a file
        handle.write("distance,elevation\n")
        for x, z in zip(profile.x, profile.elevation[0], strict=True):
            handle.write(f"{float(x)!r},{float(z) * 1e3!r}\n")
    text = SMALL.format(n_samples=5, chunk="").replace(
        'iso_class = "A"', 'file = "road.csv"\nunits = "mm"').replace(
        'kind = "monte-carlo"\nn_samples = 5', 'kind = "measured"')
    path = write(tmp_path, text)
    ds = studies.load_study(studies.run_study(path, quiet=True))
    measured = roughness.read_profile_csv(tmp_path / "road.csv", units="mm")
    bridge = bridges.beam(20.0, 2.0e10, 8000.0, 8, 0.02)
    vehicle = vehicles.Oscillator(mass=1.0e4, damping=4.0e4, stiffness=1.0e7)
    outputs = [Output("displacement", x=10.0), Output("moment", x=10.0)]
    for c, speed in enumerate((15.0, 20.0)):
        dt = simulate.default_dt(bridge, vehicle, speed=speed,
                                 f_road=measured.highest_frequency)
        ref = simulate.crossing(bridge, vehicle, speed=speed, profile=measured,
                                outputs=outputs, dt=dt)
        np.testing.assert_array_equal(ds["daf"].isel(case=c).values, ref.daf())
        assert str(ds["road"].values[c]) == "road.csv"
    # a profile shorter than the crossing, a missing file, a file with a PSD method
    short = text.replace('length = "20 m"', 'length = "60 m"')
    for bad, key, reason in ((short, "road.file", "m long"),
                             (text.replace("road.csv", "none.csv"), "road.file", "no file"),
                             (text.replace('kind = "measured"',
                                           'kind = "monte-carlo"\nn_samples = 5'),
                              "method.kind", "goes with method 'measured'")):
        assert cli.main(["run", str(write(tmp_path, bad, "bad.toml")), "--dry-run"]) == 2
        err = capsys.readouterr().err
        assert f": {key}:" in err and reason in err, err


def test_a_convoy_and_a_slab_girder_deck_check_and_plan(tmp_path):
    text = """
name = "convoy"
seed = 1
speed = "20 m/s"

[[convoy]]
vehicle = "hs20"
lane_y = 1.8

[[convoy]]
vehicle = "two-axle"
lane_y = 5.4
entry_x = -15.0

[bridge]
builder = "slab_girder"
length = 20.0
width = 7.2
n_x = 10
n_y = 4
slab_thickness = "200 mm"
youngs_modulus = 30e9
poisson_ratio = 0.2
density = 2400.0
girder_lines = [1, 3, 5]
girder_section = { area = 0.4, inertia = 0.05 }
damage = [{ x = [8.0, 12.0], factor = 0.7 }]

[road]
condition = "good"
defects = [{ kind = "bump", x = 5.0, length = 0.5, height = "20 mm" }]

[method]
kind = "monte-carlo"
n_samples = 4
"""
    plan = studies.plan_study(write(tmp_path, text))
    (ci,) = plan.inputs
    assert [p[1] for p in ci.vehicle] == [1.8, 5.4] and ci.vehicle[1][2] == -15.0
    assert len(ci.bridge.surface) == 1  # the bump, fixed to the deck
    intact = bridges.slab_girder(20.0, 7.2, 10, 4, 0.2, 30e9, 0.2, 2400.0, (1, 3, 5),
                                 bridges.BeamSection(0.4, 0.05))
    assert ci.bridge.frequencies(1)[0] < intact.frequencies(1)[0]  # damaged: softer
    assert "case-0000" in plan.format() and "MiB" in plan.format()


def test_a_lane_off_the_deck_is_refused_at_check(tmp_path, capsys):
    """The crossing's wheel check, made for every case before any folder exists."""
    text = (Path(__file__).resolve().parents[2] / "examples" / "paper_study.toml").read_text()
    path = write(tmp_path, text.replace('lane_y = "3.201 m"', 'lane_y = "30 m"'))
    assert cli.main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert ": lane_y: case-0000:" in err and "off the deck (0 <= y <= 9.6012 m)" in err, err


@pytest.mark.parametrize("vehicle", [
    'vehicle = "two-axle"',
    'convoy = [{ vehicle = "two-axle" }, { vehicle = "hs20", entry_x = -20.0 }]'])
def test_the_plan_counts_the_steps_the_crossing_takes(tmp_path, vehicle):
    """--dry-run's steps are the march's: the rearmost wheel travels from its start to the
    far abutment (the road read beyond it, path_length, takes no extra steps)."""
    text = SMALL.format(n_samples=5, chunk="").replace(
        'vehicle = { kind = "oscillator", mass = "10 t", damping = 4.0e4, stiffness = 1.0e7 }',
        vehicle).replace('executor = "none"', 'executor = "none"\napproach = 3.0')
    plan = studies.plan_study(write(tmp_path, text))
    for ci, estimate in zip(plan.inputs, plan.estimates, strict=True):
        smooth = simulate.crossing(ci.bridge, ci.vehicle, speed=ci.speed, approach=3.0,
                                   dt=studies.runner.case_dt(plan.study, ci), n_modes=4)
        assert estimate["steps"] == len(smooth.t)


def test_a_narrow_joint_gap_refines_the_grid_and_the_plan_steps_are_the_runs(tmp_path):
    """A 5 cm joint gap does not fit the default 5 cm profile grid: the study samples on a
    grid that holds it, and --dry-run's time step and steps are those of the run (which
    raises the road frequency to the features' grid, simulate.plan_crossing)."""
    text = """
name = "joint"
seed = 1
vehicle = "two-axle"
speed = "80 km/h"

[bridge]
builder = "beam"
spans = [20.0, 20.0]
EI = 2.0e10
mass_per_length = "8 t/m"
n_elements = [8, 8]
damping_ratio = 0.02
joints = [{ gap = "0.05 m", depth = "0.02 m", step = "0.01 m" }]

[road]
iso_class = "A"
defects = [{ kind = "bump", x = 10.0, length = 0.3, height = 0.02 }]

[method]
kind = "monte-carlo"
n_samples = 2
"""
    path = write(tmp_path, text)
    plan = studies.plan_study(path)
    (ci,), (estimate,) = plan.inputs, plan.estimates
    assert studies.runner.case_dx(ci) < studies.runner.DX
    ds = studies.load_study(studies.run_study(path, tmp_path / "out", quiet=True))
    assert float(ds["dt"][0]) == pytest.approx(estimate["dt_s"], rel=1e-12)
    assert int(np.isfinite(ds["t"].values[0]).sum()) == estimate["steps"]
    assert np.all(ds["daf"].values > 1.0)  # the joint and the bump amplify
