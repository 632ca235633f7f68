"""Drive-by studies (``[method] kind = "drive-by"``): the study's passes are those of
bvi_nb.driveby.campaign called directly (bitwise), its detection probabilities those of
driveby.detection_probability, every refusal names its key path, and a killed run reuses
the finished cases' outcome files."""

import csv
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from bvi_nb import bridges, cli, driveby, roughness, simulate, studies, vehicles
from bvi_nb.studies import drive_by

DRIVEBY = """
name = "drive-by"
seed = 11
vehicle = { kind = "oscillator", mass = "1 t", damping = 1.0e3, stiffness = "57 kN/m" }
speed = [5.0, 8.0]

[bridge]
builder = "beam"
length = "25 m"
EI = 2.0e10
mass_per_length = "10 t/m"
n_elements = 10
damping_ratio = 0.01
damage = [{ x = [8.0, 17.0], factor = 0.8 }]

[road]
iso_class = "A"

[method]
kind = "drive-by"
n_passes = 3
band = ["2.5 Hz", "5 Hz"]
signal = "contact"
speed_spread = 0.1
detect = true
passes_per_decision = [1, 3, 10]
false_alarm = 0.1

[run]
executor = "none"
n_modes = 3
"""

VEHICLE = 'vehicle = { kind = "oscillator", mass = "1 t", damping = 1.0e3, stiffness = "57 kN/m" }'


def write(tmp_path: Path, text: str, name: str = "study.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def reference(speed: float, damaged: bool, n_passes: int = 3) -> driveby.Campaign:
    """A case of DRIVEBY by hand: the campaign on the bridge built directly."""
    bridge = bridges.beam(25.0, 2.0e10, 1.0e4, 10, 0.01)
    if damaged:
        bridge = bridge.with_damage((8.0, 17.0), 0.8)
    vehicle = vehicles.Oscillator(mass=1.0e3, damping=1.0e3, stiffness=5.7e4)
    return driveby.campaign(bridge, vehicle, speeds=(speed * (1 - 0.1), speed * (1 + 0.1)),
                            n_passes=n_passes, band=(2.5, 5.0), psd=roughness.iso8608("A"),
                            seed=11, signal="contact", n_modes=3)


def test_a_drive_by_study_gives_the_campaigns_passes_and_detection_bitwise(tmp_path, capsys):
    path = write(tmp_path, DRIVEBY)
    assert cli.main(["check", str(path)]) == 0
    assert cli.main(["run", str(path), "--dry-run"]) == 0
    dry = capsys.readouterr().out
    assert "case-0001" in dry and "6 passes x" in dry and "MiB" in dry
    assert cli.main(["run", str(path), "--quiet"]) == 0
    ds = studies.load_study(tmp_path / "study")
    # the passes in chunks on a pool of processes: the same dataset
    assert cli.main(["run", str(path), "--quiet", "--executor", "processes", "--out",
                     str(tmp_path / "pooled")]) == 0
    xr.testing.assert_identical(studies.load_study(tmp_path / "pooled"), ds)
    assert ds["frequency"].dims == ("case", "pass") and ds["frequency"].attrs["units"] == "Hz"
    assert ds["pass_speed"].attrs["units"] == "m/s"
    assert ds["detection_probability"].dims == ("case", "decision")
    assert list(ds["passes_per_decision"].values) == [1, 3, 10]
    for c, speed in enumerate((5.0, 8.0)):
        healthy, damaged = reference(speed, False), reference(speed, True)
        case = ds.isel(case=c)
        np.testing.assert_array_equal(case["frequency"].values, healthy.frequency.per_pass)
        np.testing.assert_array_equal(case["frequency_damaged"].values,
                                      damaged.frequency.per_pass)
        np.testing.assert_array_equal(case["pass_speed"].values, healthy.speeds)
        assert np.all(np.abs(case["pass_speed"].values / speed - 1) <= 0.1)
        expected = [driveby.detection_probability(healthy.frequency, damaged.frequency,
                                                  n_passes=n, false_alarm=0.1)
                    for n in (1, 3, 10)]
        np.testing.assert_array_equal(case["detection_probability"].values, expected)
    # the cases share the seed: pass k draws the same uniform variate at every speed
    u = (ds["pass_speed"].values / ds["speed"].values[:, None] - 0.9) / 0.2
    np.testing.assert_allclose(u[0], u[1], rtol=0, atol=1e-12)  # observed ~1e-16
    with (tmp_path / "study" / "summary.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 2
    for row in rows:
        case = ds.isel(case=int(row["case"]))
        assert float(row["frequency_mean_hz"]) == case["frequency"].values.mean()
        assert float(row["frequency_damaged_sd_hz"]) == case["frequency_damaged"].values.std(
            ddof=1)
        assert float(row["detection_probability_3_passes"]) == float(
            case["detection_probability"].values[1])


def test_without_detect_the_campaign_crosses_the_bridge_as_given(tmp_path):
    text = DRIVEBY.replace("detect = true\npasses_per_decision = [1, 3, 10]\n", "").replace(
        "speed = [5.0, 8.0]", "speed = 5.0")
    ds = studies.load_study(studies.run_study(write(tmp_path, text), quiet=True))
    assert "frequency_damaged" not in ds and "detection_probability" not in ds
    damaged = reference(5.0, True)  # bridge.damage applied
    np.testing.assert_array_equal(ds["frequency"].values[0], damaged.frequency.per_pass)


def test_a_killed_drive_by_run_reuses_the_finished_cases_outcome(tmp_path, monkeypatch):
    (tmp_path / "clean").mkdir()
    clean = studies.run_study(write(tmp_path / "clean", DRIVEBY), quiet=True)
    (tmp_path / "killed").mkdir()
    path = write(tmp_path / "killed", DRIVEBY)
    real, calls = drive_by.run_case, []

    def flaky(study, ci, key, progress, executor=None):
        calls.append(ci.case.index)
        if len(calls) == 2:  # the second case
            raise KeyboardInterrupt
        return real(study, ci, key, progress, executor)

    monkeypatch.setattr(drive_by, "run_case", flaky)
    with pytest.raises(KeyboardInterrupt):
        studies.run_study(path, quiet=True)
    partial = tmp_path / "killed" / ".study.partial" / "cases"
    assert len(list(partial.glob("case-0000-*.npz"))) == 1
    calls.clear()
    studies.run_study(path, quiet=True)
    assert calls == [1]  # case 0 read back from its outcome file, not rerun
    out = tmp_path / "killed" / "study"
    for name in ("results.nc", "summary.csv", "study.toml", "study.json"):
        assert (out / name).read_bytes() == (clean / name).read_bytes(), name


# --------------------------------------------------------------------------- refusals
BAD = [  # (change to DRIVEBY, key path in the message, reason): refused by bvi-nb check
    (('band = ["2.5 Hz", "5 Hz"]', 'band = ["5 Hz", "2.5 Hz"]'), "method.band",
     "0 < f_low < f_high"),
    (('band = ["2.5 Hz", "5 Hz"]', 'band = [0.0, 5.0]'), "method.band", "0 < f_low < f_high"),
    (('band = ["2.5 Hz", "5 Hz"]', 'band = ["2.5 m", "5 Hz"]'), "method.band[0]",
     "unit 'm' is not a unit of frequency"),
    (("n_passes = 3", "n_passes = 1"), "method.n_passes", "greater than or equal to 2"),
    (("n_passes = 3\n", ""), "method.n_passes", "missing field"),
    (('signal = "contact"', 'signal = "video"'), "method.signal", "'residual'"),
    (("speed_spread = 0.1", "speed_spread = 1.0"), "method.speed_spread", "less than 1"),
    (("speed_spread = 0.1", "speed_spread = 0.1\nspacing = 4.0"), "method.spacing",
     "for signal 'residual'"),
    (("passes_per_decision = [1, 3, 10]\n", ""), "method.passes_per_decision",
     "detect needs passes_per_decision"),
    (("detect = true\n", ""), "method.passes_per_decision", "goes with detect = true"),
    (("passes_per_decision = [1, 3, 10]", "passes_per_decision = [0]"),
     "method.passes_per_decision[0]", "greater than or equal to 1"),
    (("false_alarm = 0.1", "false_alarm = 1.5"), "method.false_alarm", "less than 1"),
    (("damage = [{ x = [8.0, 17.0], factor = 0.8 }]\n", ""), "method.detect",
     "give bridge.damage"),
    ((VEHICLE, 'vehicle = { kind = "force", weight = 1.0e4 }'), "vehicle",
     "one-tyre test vehicle"),
    ((VEHICLE, 'vehicle = "hs20"'), "vehicle", "one-tyre test vehicle"),
    ((VEHICLE, 'vehicle = ["paper-I", "two-axle"]'), "vehicle[1]", "one-tyre test vehicle"),
    ((VEHICLE, 'convoy = [{ vehicle = "paper-I" }]'), "vehicle", "not convoy"),
    (("speed = [5.0, 8.0]", "speed = [5.0, 8.0]\nlane_y = 0.0"), "lane_y",
     "leave out lane_y"),
    (("[road]", "[[outputs]]\nquantity = 'displacement'\nx = 10.0\n\n[road]"), "outputs",
     "leave out outputs"),
    (('executor = "none"', 'executor = "none"\ncontact = "unilateral"'), "run.contact",
     "needs 'linear'"),
    (('executor = "none"', 'executor = "none"\nbackend = "numpy"'), "run.backend",
     "backend 'auto'"),
    (('signal = "contact"', 'signal = "residual"'), None, None),  # valid
    ((VEHICLE, 'vehicle = "paper-I"'), None, None),
    ((VEHICLE, 'vehicle = { kind = "quarter-car", body_mass = 400.0, axle_mass = 50.0, '
               'suspension_stiffness = 2.0e4, suspension_damping = 1.5e3, '
               'tyre_stiffness = 2.0e5 }'), None, None),
    (('executor = "none"', 'executor = "none"\ndt = 0.002'), None, None),
    (('executor = "none"', 'executor = "processes"'), None, None),
    ([('signal = "contact"', 'signal = "residual"'),
      ('executor = "none"', 'executor = "none"\ndt = 0.002')], "run.dt",
     "chooses its own time step"),
]

PLAN_BAD = [  # refused by bvi-nb run (the plan), before any folder exists
    (("false_alarm = 0.1", "false_alarm = 0.1\nresolution_hz = 0.3"),
     "method.resolution_hz", "the fastest pass of case-0001 lasts"),
    (('band = ["2.5 Hz", "5 Hz"]', 'band = ["2.5 Hz", "2.6 Hz"]'), "method.band",
     "fewer than 3 spectral bins"),
    (('band = ["2.5 Hz", "5 Hz"]', 'band = ["2.5 Hz", "5 kHz"]'), "method.band",
     "above the passes' Nyquist frequency"),
]


def _edited(change) -> str:
    """DRIVEBY with ``change``: one ``(old, new)`` replacement or a list of them."""
    text = DRIVEBY
    for old, new in [change] if isinstance(change, tuple) else change:
        assert old in text, old
        text = text.replace(old, new, 1)
    return text


@pytest.mark.parametrize(("change", "key", "reason"),
                         [pytest.param(change, key, reason, id=f"{key}-{i}")
                          for i, (change, key, reason) in enumerate(BAD) if key is not None])
def test_a_bad_drive_by_file_is_refused_with_its_key_path(tmp_path, assert_refused, change,
                                                           key, reason):
    assert_refused(write(tmp_path, _edited(change)), key, reason)


@pytest.mark.parametrize(("change", "key", "reason"),
                         [pytest.param(change, key, reason, id=f"{key}-{i}")
                          for i, (change, key, reason) in enumerate(PLAN_BAD)])
def test_a_drive_by_spectrum_the_passes_cannot_give_is_refused_by_the_plan(
        tmp_path, assert_refused, change, key, reason):
    assert_refused(write(tmp_path, _edited(change)), key, reason, check=False)


def test_the_valid_drive_by_variants_pass_check(tmp_path, capsys):
    for change, key, _ in BAD:
        if key is None:
            assert cli.main(["check", str(write(tmp_path, _edited(change)))]) == 0, change
            assert "is valid: 2 case(s)" in capsys.readouterr().out


@pytest.mark.parametrize("signal", ["contact", "residual"])
def test_the_plan_counts_the_slowest_pass_steps(tmp_path, signal):
    """--dry-run's steps per pass are those of a crossing at the slowest speed of the case
    (speed (1 - speed_spread)) with the plan's step, the residual's pair and approach
    included."""
    text = DRIVEBY.replace('signal = "contact"', f'signal = "{signal}"').replace(
        'executor = "none"', 'executor = "none"\napproach = 2.0')
    plan = studies.plan_study(write(tmp_path, text))
    for ci, estimate in zip(plan.inputs, plan.estimates, strict=True):
        low = ci.speed * 0.9
        fleet, approach = ci.vehicle, 2.0
        if signal == "residual":
            fleet, dt, approach = driveby.pair_grid(ci.bridge, ci.vehicle, speed=low,
                                                    spacing=5.0, approach=2.0,
                                                    f_road=ci.psd.f_max)
            assert dt == estimate["dt_s"]
        smooth = simulate.crossing(ci.bridge, fleet, speed=low, approach=approach,
                                   dt=estimate["dt_s"], n_modes=3)
        assert estimate["steps"] == len(smooth.t)
        assert estimate["passes"] == 6 and estimate["work"] == 6 * len(smooth.t)
