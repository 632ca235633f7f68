"""Seed the road-input bugs of issue 11 one at a time and check the reference tests fail.

Run from the repository root (a few minutes; on a shared machine under the heavy lock)::

    flock /tmp/bvi_heavy.lock nice -n 10 python tests/mutation/seed_road_bugs.py \
        [--with-old] [--extra tests/test_x.py ...] [--backend numpy|compiled]
    python tests/mutation/seed_road_bugs.py --anchors   # only check that the patches apply

Each bug is a textual patch of the solver in ``bvi_nb/simulate/`` applied to the working
tree; the reference tests (``test_ref_road_input.py``, ``test_ref_plate_contact.py``; with
``--with-old`` also ``test_simulate.py``, with ``--extra`` any other files, each found by
name anywhere under ``tests/``) are run and the files are restored, byte for byte and with
their modification times (also on Ctrl-C). Prints the failing tests under each bug.

Where the patches apply (every anchor must occur exactly once in its file; all anchors
are checked before any test runs, so a refactor that moves one stops the script at once
and names it):

* ``simulate/coupling.py`` -- ``road_input`` (the line ``s = track.x[0] + travelled[:,
  ci]``: where a contact reads its track) and ``initial_state`` (``zd[:, n_q:] =
  _columns(v * road[:, 0, :, 1], quasi_static)``: the vehicles' initial velocity);
* ``simulate/_numpy_march.py`` -- ``_right_hand_side``: the tyre's road input ``tau =
  ... - (k * road[:, s, c, 0] + damping * v * road[:, s, c, 1])`` and the moving mass's
  ``- m * v**2 * road[:, s, c, 2]``;
* ``simulate/_kernel.py`` -- the same two terms in ``_rhs`` (``tyre_c[c] * v * road[p,
  s, c, 1])`` and ``- m * v**2 * road[lanes[lane], s, c, 2])``);
* ``simulate/march.py`` -- ``_weights``: ``gamma = np.where(spring, 0.0, m * v**2)``, the
  moving mass's ``m v^2 N^T N_xx`` in the effective matrix (shared by both backends).

The tests run with ``BVI_NB_BACKEND=numpy`` by default: the numpy march is the
reference, and the compiled kernel is checked bitwise against it in
``tests/test_march.py``; its patches are then only checked, not applied (so the kernel's
numba cache stays valid). ``--backend compiled`` applies them too and runs the tests on
the kernel (numba recompiles it for every bug, 10-30 s each, into a scratch cache folder).
No bytecode of a seeded file is written (``PYTHONDONTWRITEBYTECODE``).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SIMULATE = ROOT / "bvi_nb" / "simulate"
COUPLING, NUMPY_MARCH = SIMULATE / "coupling.py", SIMULATE / "_numpy_march.py"
KERNEL, MARCH = SIMULATE / "_kernel.py", SIMULATE / "march.py"
#: Test files by name, found anywhere under ``tests/`` (the folders may be reorganised).
TESTS = ["test_ref_road_input.py", "test_ref_plate_contact.py"]
OLD_TESTS = ["test_simulate.py"]  # the solver tests that existed before issue 11

#: bug -> [(file, anchor, replacement)]
BUGS = {
    "wrong sign of c v r'": [
        (NUMPY_MARCH, "- (k * road[:, s, c, 0] + damping * v * road[:, s, c, 1])",
         "- (k * road[:, s, c, 0] - damping * v * road[:, s, c, 1])"),
        (KERNEL, "+ tyre_c[c] * v * road[p, s, c, 1])", "- tyre_c[c] * v * road[p, s, c, 1])")],
    "missing v in c v r'": [
        (NUMPY_MARCH, "- (k * road[:, s, c, 0] + damping * v * road[:, s, c, 1])",
         "- (k * road[:, s, c, 0] + damping * road[:, s, c, 1])"),
        (KERNEL, "+ tyre_c[c] * v * road[p, s, c, 1])", "+ tyre_c[c] * road[p, s, c, 1])")],
    "u'(0) = 0 instead of v r'(0)": [
        (COUPLING, "zd[:, n_q:] = _columns(v * road[:, 0, :, 1], quasi_static)",
         "zd[:, n_q:] = _columns(0.0 * road[:, 0, :, 1], quasi_static)")],
    "profile read from x = 0 instead of profile.x[0]": [
        (COUPLING, "s = track.x[0] + travelled[:, ci]", "s = travelled[:, ci]")],
    "profile read from each contact's own start": [
        (COUPLING, "s = track.x[0] + travelled[:, ci]",
         "s = track.x[0] + travelled[:, ci] - (wheel_x[0, ci] - rear)")],
    "dropped m v^2 N^T N_xx": [
        (MARCH, "gamma = np.where(spring, 0.0, m * v**2)",
         "gamma = np.where(spring, 0.0, 0.0 * m)")],
    "flipped sign of the moving mass road-curvature load": [
        (NUMPY_MARCH, "- m * v**2 * road[:, s, c, 2])", "+ m * v**2 * road[:, s, c, 2])"),
        (KERNEL, "- m * v**2 * road[lanes[lane], s, c, 2])",
         "+ m * v**2 * road[lanes[lane], s, c, 2])")],
}


def find_test(name: str) -> str:
    """``tests/.../name`` relative to the root, for a file name or a path."""
    if (ROOT / name).is_file():
        return name
    found = sorted((ROOT / "tests").rglob(Path(name).name))
    if len(found) != 1:
        raise SystemExit(f"test file {name!r}: {len(found)} matches under tests/")
    return str(found[0].relative_to(ROOT))


def _files() -> list[Path]:
    return sorted({path for patches in BUGS.values() for path, _, _ in patches})


def check_anchors(originals: dict[Path, str]) -> None:
    """Every anchor occurs exactly once in its file (else stop, naming it)."""
    problems = []
    for name, patches in BUGS.items():
        for path, old, _ in patches:
            count = originals[path].count(old)
            if count != 1:
                problems.append(f"{name!r}: {path.relative_to(ROOT)} has {count} copies of "
                                f"{old!r} (need exactly 1)")
    if problems:
        raise SystemExit("patch anchors do not apply:\n  " + "\n  ".join(problems))


def run(tests: list[str], env: dict) -> list[str]:
    """Names of the failing tests (``file::test``)."""
    failed = []
    for test in tests:
        proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-rf", "-n", "0",
                               "-p", "no:cacheprovider", test], cwd=ROOT, capture_output=True,
                              text=True, env=env)
        if proc.returncode == 1:  # tests failed
            failed += [line.split()[1].split("/")[-1].split("[")[0]
                       for line in proc.stdout.splitlines() if line.startswith("FAILED")]
        elif proc.returncode != 0:
            raise SystemExit(f"pytest could not run {test}:\n{proc.stdout}\n{proc.stderr}")
    return sorted(set(failed))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--with-old", action="store_true", help="also run " + OLD_TESTS[0])
    parser.add_argument("--extra", nargs="*", default=[],
                        help="more test files to run (names or paths)")
    parser.add_argument("--backend", choices=("numpy", "compiled"), default="numpy")
    parser.add_argument("--anchors", action="store_true",
                        help="only check that every patch applies, run no test")
    args = parser.parse_args()
    if args.anchors:
        check_anchors({path: path.read_text() for path in _files()})
        print(f"all {sum(len(p) for p in BUGS.values())} anchors of {len(BUGS)} bugs apply")
        return
    tests = [find_test(t) for t in TESTS + (OLD_TESTS if args.with_old else []) + args.extra]
    # no .pyc of a seeded file is written; the compiled kernel caches into a scratch folder
    env = {**os.environ, "BVI_NB_BACKEND": args.backend, "PYTHONDONTWRITEBYTECODE": "1"}
    if args.backend == "compiled":
        env["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="seed_road_bugs_numba_")
    try:
        _seed_each(tests, env, args.backend)
    finally:
        if args.backend == "compiled":
            shutil.rmtree(env["NUMBA_CACHE_DIR"], ignore_errors=True)


def _seed_each(tests: list[str], env: dict, backend: str) -> None:
    """Run ``tests`` clean, then under each bug; print the failing tests per bug."""
    files = _files()
    originals = {path: path.read_text() for path in files}
    stats = {path: path.stat() for path in files}
    check_anchors(originals)
    clean = run(tests, env)
    if clean:
        raise SystemExit("the tests fail without a seeded bug:\n    " + "\n    ".join(clean))
    print(f"backend {backend}; tests: {' '.join(tests)}", flush=True)
    try:
        for name, patches in BUGS.items():
            texts = dict(originals)
            for path, old, new in patches:
                texts[path] = texts[path].replace(old, new)
            for path in files:
                if texts[path] != originals[path] and (path != KERNEL or backend == "compiled"):
                    path.write_text(texts[path])
            failed = run(tests, env)
            print(f"{name}:\n    " + ("\n    ".join(failed) or "NONE (escaped)"), flush=True)
            _restore(originals, stats)
    finally:
        _restore(originals, stats)


def _restore(originals: dict[Path, str], stats: dict) -> None:
    """Write back every file that differs, with its original modification time."""
    for path, text in originals.items():
        if path.read_text() != text:
            path.write_text(text)
            os.utime(path, ns=(stats[path].st_atime_ns, stats[path].st_mtime_ns))


if __name__ == "__main__":
    main()
