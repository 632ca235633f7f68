"""The study files of examples/: the paper's study gives the numbers of the paper pipeline
(same seed, identical DAFs), and the three-span HS20 speed sweep runs (small sample
counts, as CI)."""

import csv
import tomllib
from pathlib import Path

import numpy as np
import pytest

from bvi_nb import paper, studies
from bvi_nb.paper import study as paper_study

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def reduced(name: str, tmp_path: Path, n_samples: int, **replace) -> Path:
    """The example file with ``n_samples`` samples (and textual replacements)."""
    text = (EXAMPLES / name).read_text()
    old = f"n_samples = {tomllib.loads(text)['method']['n_samples']}"
    text = text.replace(old, f"n_samples = {n_samples}")
    for a, b in replace.items():
        text = text.replace(a, b)
    path = tmp_path / name
    path.write_text(text)
    return path


def test_the_paper_study_file_gives_the_paper_pipelines_numbers(tmp_path):
    path = reduced("paper_study.toml", tmp_path, 6)
    ds = studies.load_study(studies.run_study(path, tmp_path / "out", quiet=True))
    reference = paper_study.run_study(n_samples=6, seed=paper.SEED, progress=False)
    assert [(str(r), str(v)) for r, v in zip(ds["road"].values, ds["vehicle"].values,
                                              strict=True)] == [
        (p, f"paper-{v}") for p, v in paper_study.CASES]
    for c, case in enumerate(paper_study.CASES):
        np.testing.assert_array_equal(ds["daf"].isel(case=c).values, reference[case].daf)
        np.testing.assert_array_equal(ds["smooth_daf"].isel(case=c).values,
                                      reference[case].smooth_daf)
    rows = paper_study.table1(reference)
    with (tmp_path / "out" / "summary.csv").open() as handle:
        summary = list(csv.DictReader(handle))
    assert len(summary) == len(rows) == 12
    for ours, theirs in zip(summary, rows, strict=True):
        assert float(ours["daf_mean"]) == theirs["daf_mean"]
        assert float(ours["daf_std"]) == theirs["daf_std"]


def test_the_three_span_speed_sweep_runs(tmp_path, capsys):
    path = reduced("three_span_hs20.toml", tmp_path, 2)
    plan = studies.plan_study(path)
    assert [round(ci.speed * 3.6, 9) for ci in plan.inputs] == [60, 70, 80, 90, 100]
    assert plan.inputs[0].bridge.spans == pytest.approx((30.0, 40.0, 30.0))
    ds = studies.load_study(studies.run_study(path, tmp_path / "out", quiet=True))
    assert ds.sizes == {"case": 5, "sample": 2, "output": 3, "time": ds.sizes["time"]}
    assert list(ds["quantity"].values) == ["displacement", "moment", "moment"]
    assert np.all(np.isfinite(ds["daf"].values)) and np.all(ds["daf"].values > 0)
    import bvi_nb

    assert bvi_nb.load_study(tmp_path / "out").identical(ds)  # the package face's alias
    _the_speed_sweep_figure_draws_the_summary(ds, tmp_path / "out" / "summary.csv")


def _the_speed_sweep_figure_draws_the_summary(ds, summary_csv):
    """examples/plot_study.py's figure: its mean lines are the summary table's DAF means
    (written independently by studies.results), its band edges the samples' extremes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from bvi_nb import plots

    ax = plots.plot_study_dafs(ds, band=(0.0, 1.0))
    with summary_csv.open() as handle:
        rows = list(csv.DictReader(handle))
    means = [line for line in ax.get_lines() if str(line.get_label()).endswith("(n=2)")]
    assert len(means) == 3
    for o, line in enumerate(means):
        expected = [float(r["daf_mean"]) for r in rows][o::3]  # rows: case by case, 3 outputs
        np.testing.assert_allclose(line.get_ydata(), expected, rtol=1e-12)  # observed 0
    band = ax.collections[0].get_paths()[0].vertices[:, 1]
    assert band.max() == ds["daf"].isel(output=0).max() and band.min() == pytest.approx(
        float(ds["daf"].isel(output=0).min()))
    with pytest.raises(ValueError, match="repeat a speed"):
        plots.plot_study_dafs(ds.isel(case=[0, 0]))
    with pytest.raises(ValueError, match="band must be"):
        plots.plot_study_dafs(ds, band=(0.9, 0.1))
    plt.close("all")


def test_the_paper_study_file_gives_bvi_nb_papers_table1(tmp_path):
    """Every DAF column of ``bvi-nb paper``'s table1.csv (mean, SD, the 95 and 99 %
    fractiles and their bootstrap intervals), as it writes them (4 decimals), from the
    study's summary.csv: the same strings (the DAF samples themselves are bitwise equal,
    test_the_paper_study_file_gives_the_paper_pipelines_numbers)."""
    path = reduced("paper_study.toml", tmp_path, 6)
    studies.run_study(path, tmp_path / "study", quiet=True)
    paper.run_paper(tmp_path / "paper", samples=6, executor="none", exact=False, quiet=True)
    with (tmp_path / "study" / "summary.csv").open() as handle:
        ours = list(csv.DictReader(handle))
    with (tmp_path / "paper" / "table1.csv").open() as handle:
        table1 = list(csv.DictReader(handle))
    assert len(ours) == len(table1) == 12
    columns = ("daf_mean", "daf_std", "daf_p95", "daf_p95_low", "daf_p95_high", "daf_p99",
               "daf_p99_low", "daf_p99_high")
    for row, theirs in zip(ours, table1, strict=True):
        assert row["road"] == theirs["pavement"] and row["vehicle"] == (
            f"paper-{theirs['vehicle']}")
        assert row["output"] == f"node {theirs['node']}"
        for column in columns:
            assert f"{float(row[column]):.4f}" == theirs[column], column
    # and load_effects.csv: the midspan girder moment of one case, run on its own
    from bvi_nb.outputs import Output

    with (tmp_path / "paper" / "load_effects.csv").open() as handle:
        effects = {(r["pavement"], r["vehicle"], r["node"]): r for r in csv.DictReader(handle)}
    bridge = paper.bridge()
    x38 = bridge.node_xy(38)[0]
    alone = paper_study.run_case("normal", "II", n_samples=6, progress=False,
                                 outputs=[Output("moment", line=3, x=x38),
                                          Output("displacement", node=38)])
    row = effects[("normal", "II", "38")]
    assert float(row["section_x_m"]) == pytest.approx(x38, abs=1e-9)
    assert float(row["daf_moment"]) == pytest.approx(alone.daf[:, 0].mean(), rel=1e-5)
    assert float(row["daf_deflection"]) == pytest.approx(alone.daf[:, 1].mean(), rel=1e-5)


def test_the_measured_profile_example_runs(tmp_path):
    ds = studies.load_study(studies.run_study(EXAMPLES / "measured_profile.toml",
                                              tmp_path / "out", quiet=True))
    assert ds.sizes["case"] == 3 and ds.sizes["sample"] == 1
    assert list(ds["speed"].values) == pytest.approx([10.0, 15.0, 20.0])
    assert np.all(ds["daf"].values > 1.0)  # the rough road amplifies (observed 1.06-1.13)


def test_the_drive_by_campaign_example_runs_and_sees_the_loss(tmp_path):
    """examples/driveby_campaign.toml with 6 passes a case: the residual's peak is the
    intact bridge's f1 and the damaged one's, near the beam's first frequencies."""
    text = (EXAMPLES / "driveby_campaign.toml").read_text().replace(
        "n_passes = 20", "n_passes = 6")
    path = tmp_path / "driveby_campaign.toml"
    path.write_text(text)
    plan = studies.plan_study(path)
    assert [round(ci.speed * 3.6, 9) for ci in plan.inputs] == [10, 20, 30]
    assert all(e["passes"] == 12 for e in plan.estimates)
    intact = plan.inputs[0].intact.frequencies(1)[0]  # 3.554 Hz
    damaged = plan.inputs[0].bridge.frequencies(1)[0]  # 3.278 Hz
    ds = studies.load_study(studies.run_study(path, tmp_path / "out", quiet=True))
    assert ds.sizes == {"case": 3, "pass": 6, "decision": 4}
    mean = ds["frequency"].mean("pass").values
    mean_damaged = ds["frequency_damaged"].mean("pass").values
    # observed within 0.047 Hz (intact) and 0.053 Hz (damaged) of f1, 6 passes a case
    assert np.all(np.abs(mean - intact) < 0.16), (mean, intact)
    assert np.all(np.abs(mean_damaged - damaged) < 0.16), (mean_damaged, damaged)
    # a 0.28 Hz shift against 0.08-0.18 Hz of pass scatter: 20 passes detect it (observed
    # 1.0 at every speed; one pass 0.54-0.99)
    assert np.all(ds["detection_probability"].values[:, -1] > 0.9)
