"""Shared checks of the study-file tests."""

import pytest

from bvi_nb import cli


@pytest.fixture
def assert_refused(tmp_path, capsys):
    """``assert_refused(path, key, reason, check=True)``: ``bvi-nb check`` (unless
    ``check=False``: a refusal of the plan), ``run`` and ``run --dry-run`` of the study file
    ``path`` exit with code 2 and a message naming the file, the key path and the reason,
    before any results folder or lock exists."""
    def refused(path, key, reason, *, check=True):
        out = tmp_path / "out"
        runs = [["run", str(path), "--out", str(out)],
                ["run", str(path), "--out", str(out), "--dry-run"]]
        for argv in ([["check", str(path)]] if check else []) + runs:
            assert cli.main(argv) == 2
            err = capsys.readouterr().err
            assert str(path) in err and f": {key}:" in err, err
            assert reason in err, err
            assert not out.exists() and not (tmp_path / ".out.lock").exists()
    return refused
