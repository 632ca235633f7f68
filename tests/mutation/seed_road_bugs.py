"""Seed the road-input bugs of issue 11 one at a time and check the reference tests fail.

Run from the repository root::

    OMP_NUM_THREADS=1 nice -n 19 python tests/mutation/seed_road_bugs.py [--with-old]

Each bug is a textual patch of ``bvi_nb/simulate.py`` applied to the working tree, the
reference tests (with ``--with-old`` also ``tests/test_simulate.py``) are run, and the file
is restored (also on Ctrl-C). Prints the failing tests under each bug.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TARGET = ROOT / "bvi_nb" / "simulate.py"
TESTS = ["tests/test_ref_road_input.py", "tests/test_ref_plate_contact.py"]
if "--with-old" in sys.argv:  # also the solver tests that existed before issue 11
    TESTS.append("tests/test_simulate.py")

BUGS = {
    "wrong sign of c v r'": [(
        "rhs[:, osc_index[i]] += (veh.damping * speed * road[1, :, step, i]",
        "rhs[:, osc_index[i]] += (-veh.damping * speed * road[1, :, step, i]")],
    "missing v in c v r'": [(
        "rhs[:, osc_index[i]] += (veh.damping * speed * road[1, :, step, i]",
        "rhs[:, osc_index[i]] += (veh.damping * road[1, :, step, i]")],
    "u'(0) = 0 instead of v r'(0)": [(
        "zd[:, osc_index[i]] = speed * road[1, :, 0, i]",
        "zd[:, osc_index[i]] = 0.0 * road[1, :, 0, i]")],
    "profile read from x = 0 instead of profile.x[0]": [(
        "s = profile.x[0] + travelled[:, i]", "s = travelled[:, i]")],
    "profile read from each vehicle's own start": [(
        "s = profile.x[0] + travelled[:, i]",
        "s = profile.x[0] + travelled[:, i] - (start_x[i] - rear)")],
    "dropped m v^2 N^T N_xx": [
        ("terms[\"k\"][1].append(veh.mass * speed**2 * nxx)",
         "terms[\"k\"][1].append(0.0 * nxx)"),
        ("veh.mass * (a0 * n + 2 * a1 * speed * nx\n" + " " * 51 + "+ speed**2 * nxx)",
         "veh.mass * (a0 * n + 2 * a1 * speed * nx)")],
    "flipped sign of the moving mass road-curvature load": [(
        "rhs -= (veh.mass * speed**2 * road[2, :, step, i])",
        "rhs += (veh.mass * speed**2 * road[2, :, step, i])")],
}


def run(tests: list[str]) -> list[str]:
    """Names of the failing tests (``file::test``)."""
    failed = []
    for test in tests:
        proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-rf", test], cwd=ROOT,
                              capture_output=True, text=True)
        if proc.returncode == 1:  # tests failed
            failed += [line.split()[1].split("/")[-1].split("[")[0]
                       for line in proc.stdout.splitlines() if line.startswith("FAILED")]
        elif proc.returncode != 0:
            raise SystemExit(f"pytest could not run {test}:\n{proc.stdout}\n{proc.stderr}")
    return sorted(set(failed))


def main() -> None:
    original = TARGET.read_text()
    try:
        for name, patches in BUGS.items():
            text = original
            for old, new in patches:
                if old not in text:
                    raise SystemExit(f"patch for {name!r} does not apply: {old!r}")
                text = text.replace(old, new)
            TARGET.write_text(text)
            failed = run(TESTS)
            print(f"{name}:\n    " + ("\n    ".join(failed) or "NONE (escaped)"), flush=True)
    finally:
        TARGET.write_text(original)


if __name__ == "__main__":
    main()
