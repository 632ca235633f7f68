"""A small AST mutation-testing driver for bvi_nb (a stand-in for mutmut).

mutmut 3.8 copies only the mutated files into ``mutants/`` and relies on its own
trampolines seeing the tests' calls; with this project's editable install the tests import
the rest of the package from elsewhere and mutmut reports "no test covers any mutant". This
driver is deliberately plain instead:

1. parse one module, enumerate mutation sites (operators, comparisons, numbers, ``and/or``,
   ``True/False``, unary minus), skipping the text of ``raise`` / ``assert`` statements,
   f-strings, annotations and docstrings;
2. for each mutant (in a seeded random order, so a time-bounded run is a fair sample),
   write the mutated module into a private copy of the package and run a fast test
   selection on it in a forked child (numpy, scipy and pytest are imported once by the
   parent), stopping at the first failure;
3. count killed (a test failed or the module did not import), survived (all passed) and
   timed out (counted as killed, listed apart), and list every survivor with its line.

Usage (from the repository root; CPU-heavy, so under ``nice``)::

    OMP_NUM_THREADS=1 nice -n 19 python tests/mutation/mutate.py simulate roughness beam \\
        --max-seconds 1800 --out /tmp/mutation.json

``--list`` only counts the mutants; ``--limit N`` caps the mutants per module; ``--only
3,7`` reruns the mutants printed as ``#3`` and ``#7``; ``--extra test_x.py`` adds slower
test files to the selection (for reruns of the survivors). See ``tests/README.md``.
"""

from __future__ import annotations

import argparse
import ast
import copy
import json
import os
import random
import shutil
import signal
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

#: fast test selection per module, fastest first (no notebooks, no browser); entries are
#: files under tests/ or further pytest arguments. test_simulate's two slowest tests (the
#: stiff-oscillator limit and the dt-convergence order) are left out of the per-mutant run;
#: rerun the survivors with ``--full`` to include them.
SELECTION = {
    "simulate": ["test_ref_plate_contact.py", "test_time_step.py", "test_ref_road_input.py",
                 "test_simulate.py", "-k", "not stiff_oscillator and not second_order"],
    # the assembly and the reference march (mutants run with BVI_NB_BACKEND=numpy: a
    # private package copy would otherwise recompile the numba kernel for every mutant)
    "coupling": ["test_ref_plate_contact.py", "test_time_step.py", "test_ref_road_input.py",
                 "test_simulate.py", "test_vehicle_coupling.py", "-k",
                 "not stiff_oscillator and not second_order"],
    "_numpy_march": ["test_ref_plate_contact.py", "test_ref_road_input.py", "test_simulate.py",
                     "test_vehicle_coupling.py", "-k", "not stiff_oscillator and not second_order"],
    "roughness": ["test_roughness.py", "test_plots_roughness.py", "test_ref_road_input.py"],
    "beam": ["test_beam.py", "test_ref_members.py"],
    "plate": ["test_plate.py", "test_ref_members.py"],
    "bridges": ["test_beam.py", "test_bridges.py", "test_plate.py", "test_ref_members.py"],
    "fitting": ["test_fitting.py"],
    "montecarlo": ["test_montecarlo.py"],
    "calibration": ["test_calibration.py"],
}

BINOP_SWAP = {ast.Add: ast.Sub, ast.Sub: ast.Add, ast.Mult: ast.Div, ast.Div: ast.Mult,
              ast.Pow: ast.Mult, ast.FloorDiv: ast.Div}
CMP_SWAP = {ast.Lt: ast.LtE, ast.LtE: ast.Lt, ast.Gt: ast.GtE, ast.GtE: ast.Gt,
            ast.Eq: ast.NotEq, ast.NotEq: ast.Eq, ast.Is: ast.IsNot, ast.IsNot: ast.Is,
            ast.In: ast.NotIn, ast.NotIn: ast.In}
BOOL_SWAP = {ast.And: ast.Or, ast.Or: ast.And}


@dataclass
class Mutant:
    index: int  # position of the node in ast.walk order
    kind: str
    line: int
    description: str
    status: str = "pending"
    seconds: float = 0.0
    source_line: str = ""


def _skipped_nodes(tree: ast.AST) -> set[int]:
    """ids of nodes whose mutation only changes messages, annotations or docstrings."""
    skip: set[int] = set()

    def mark(node):
        for sub in ast.walk(node):
            skip.add(id(sub))

    for node in ast.walk(tree):
        if isinstance(node, ast.Raise | ast.Assert | ast.JoinedStr):
            mark(node)
        elif isinstance(node, ast.AnnAssign):
            mark(node.annotation)
        elif isinstance(node, ast.FunctionDef):
            for arg in node.args.args + node.args.kwonlyargs + node.args.posonlyargs:
                if arg.annotation is not None:
                    mark(arg.annotation)
            if node.returns is not None:
                mark(node.returns)
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and \
                node.func.attr in ("warn",):
            mark(node)
        elif isinstance(node, ast.Assign) and any(
                isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets):
            mark(node)
    return skip


def _sites(tree: ast.AST) -> list[Mutant]:
    skip = _skipped_nodes(tree)
    sites = []
    for index, node in enumerate(ast.walk(tree)):
        if id(node) in skip:
            continue
        line = getattr(node, "lineno", 0)
        if isinstance(node, ast.BinOp) and type(node.op) in BINOP_SWAP:
            new = BINOP_SWAP[type(node.op)].__name__
            sites.append(Mutant(index, "binop", line, f"{type(node.op).__name__} -> {new}"))
        elif isinstance(node, ast.AugAssign) and type(node.op) in BINOP_SWAP:
            new = BINOP_SWAP[type(node.op)].__name__
            sites.append(Mutant(index, "augassign", line, f"{type(node.op).__name__}= -> {new}="))
        elif isinstance(node, ast.Compare) and type(node.ops[0]) in CMP_SWAP:
            new = CMP_SWAP[type(node.ops[0])].__name__
            sites.append(Mutant(index, "compare", line, f"{type(node.ops[0]).__name__} -> {new}"))
        elif isinstance(node, ast.BoolOp):
            new = BOOL_SWAP[type(node.op)].__name__
            sites.append(Mutant(index, "boolop", line, f"{type(node.op).__name__} -> {new}"))
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.Not):
            sites.append(Mutant(index, "unary", line, f"drop {type(node.op).__name__}"))
        elif isinstance(node, ast.Constant) and type(node.value) in (int, float):
            sites.append(Mutant(index, "number", line, f"{node.value!r} -> {node.value + 1!r}"))
        elif isinstance(node, ast.Constant) and type(node.value) is bool:
            sites.append(Mutant(index, "bool", line, f"{node.value} -> {not node.value}"))
    return sites


class _Apply(ast.NodeTransformer):
    def __init__(self, target: int):
        self.target = target
        self.count = -1
        self.nodes = {}

    def mutate(self, tree: ast.AST) -> ast.AST:
        for index, node in enumerate(ast.walk(tree)):
            self.nodes[id(node)] = index
        return self.visit(tree)

    def generic_visit(self, node):
        node = super().generic_visit(node)
        return node

    def visit(self, node):
        index = self.nodes.get(id(node))
        node = self.generic_visit(node)
        if index != self.target:
            return node
        if isinstance(node, ast.BinOp | ast.AugAssign):
            node.op = BINOP_SWAP[type(node.op)]()
        elif isinstance(node, ast.Compare):
            node.ops[0] = CMP_SWAP[type(node.ops[0])]()
        elif isinstance(node, ast.BoolOp):
            node.op = BOOL_SWAP[type(node.op)]()
        elif isinstance(node, ast.UnaryOp):
            return node.operand
        elif isinstance(node, ast.Constant):
            node.value = (not node.value) if type(node.value) is bool else node.value + 1
        return node


def mutated_source(tree: ast.AST, target: int) -> str:
    return ast.unparse(ast.fix_missing_locations(_Apply(target).mutate(copy.deepcopy(tree))))


def _preload() -> None:
    """Import the heavy dependencies once in the parent; children inherit them by fork."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ["PYTEST_DISABLE_PLUGIN_AUTOLOAD"] = "1"
    # the numpy march (a private package copy would recompile the numba kernel per mutant)
    os.environ.setdefault("BVI_NB_BACKEND", "numpy")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401
    import numpy  # noqa: F401
    import pytest  # noqa: F401
    import scipy.fft  # noqa: F401
    import scipy.integrate  # noqa: F401
    import scipy.interpolate  # noqa: F401
    import scipy.linalg  # noqa: F401
    import scipy.optimize  # noqa: F401
    import scipy.signal  # noqa: F401
    import scipy.sparse.linalg  # noqa: F401
    import scipy.stats  # noqa: F401


def run_tests(workdir: Path, tests: list[str], timeout: float) -> str:
    """Run ``tests`` against the package in ``workdir`` in a forked child."""
    pid = os.fork()
    if pid == 0:  # child
        code = 3
        try:
            os.chdir(workdir)
            sys.path.insert(0, str(workdir))
            import pytest

            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, 1)
            os.dup2(devnull, 2)
            code = int(pytest.main(["-x", "-q", "-p", "no:cacheprovider", "-o", "addopts=",
                                    *[f"tests/{t}" if t.endswith(".py") else t
                                      for t in tests]]))
        finally:
            os._exit(code)
    start = time.monotonic()
    try:
        while True:
            done, status = os.waitpid(pid, os.WNOHANG)
            if done:
                pid = 0
                code = os.waitstatus_to_exitcode(status)
                return "survived" if code == 0 else "killed"
            if time.monotonic() - start > timeout:
                return "timeout"
            time.sleep(0.05)
    finally:
        if pid:  # timed out or interrupted: stop the child
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)


def _summary(generated: int, mutants: list[Mutant], base_time: float) -> dict:
    done = [m for m in mutants if m.status != "pending"]
    counts = {s: sum(m.status == s for m in done) for s in ("killed", "survived", "timeout")}
    return {"generated": generated, "run": len(done), **counts,
            "baseline_seconds": round(base_time, 1),
            "survivors": [asdict(m) for m in done if m.status == "survived"],
            "timeouts": [asdict(m) for m in done if m.status == "timeout"]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("modules", nargs="+", choices=sorted(SELECTION))
    parser.add_argument("--max-seconds", type=float, default=1800.0,
                        help="stop starting new mutants after this wall time [s]")
    parser.add_argument("--limit", type=int, default=None, help="mutants per module at most")
    parser.add_argument("--seed", type=int, default=11, help="order of the mutants")
    parser.add_argument("--list", action="store_true", help="only count the mutants")
    parser.add_argument("--full", action="store_true",
                        help="run the selection's files whole (no -k filter)")
    parser.add_argument("--only", type=str, default=None,
                        help="comma-separated mutant ids (the #N printed) to rerun")
    parser.add_argument("--extra", type=str, default=None,
                        help="comma-separated test files added to the selection (e.g. to "
                             "rerun the survivors with slower tests: --extra test_reliability.py)")
    parser.add_argument("--tests", type=str, default=None,
                        help="comma-separated pytest arguments replacing the selection (e.g. "
                             "test_reliability.py,-k,not slow)")
    parser.add_argument("--out", type=Path, default=None, help="JSON file for the results")
    args = parser.parse_args()

    _preload()
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(1))  # clean the temporary copy
    began = time.monotonic()
    report = {}
    with tempfile.TemporaryDirectory(prefix="bvi-mutants-") as tmp:
        work = Path(tmp)
        shutil.copytree(ROOT / "bvi_nb", work / "bvi_nb",
                        ignore=shutil.ignore_patterns("__pycache__"))
        shutil.copytree(ROOT / "tests", work / "tests",
                        ignore=shutil.ignore_patterns("__pycache__", "mutation"))
        for name in args.modules:
            path = work / "bvi_nb" / f"{name}.py"
            original = path.read_text()
            tree = ast.parse(original)
            lines = original.splitlines()
            plain = ast.unparse(tree)
            mutants = _sites(tree)
            generated = len(mutants)
            random.Random(args.seed).shuffle(mutants)
            if args.only is not None:
                wanted = {int(i) for i in args.only.split(",")}
                mutants = [m for m in mutants if m.index in wanted]
            if args.limit is not None:
                mutants = mutants[:args.limit]
            tests = SELECTION[name] if args.tests is None else args.tests.split(",")
            if args.full:
                tests = [t for t in tests if t.endswith(".py")]
            if args.extra is not None:
                files = [t for t in tests if t.endswith(".py")]
                tests = files + args.extra.split(",") + tests[len(files):]
            print(f"{name}: {generated} mutants; tests {', '.join(tests)}", flush=True)
            if args.list:
                report[name] = {"generated": generated}
                continue
            path.write_text(plain)
            t0 = time.monotonic()
            baseline = run_tests(work, tests, timeout=600.0)
            base_time = time.monotonic() - t0
            if baseline != "survived":
                raise SystemExit(f"{name}: the unmutated selection fails ({baseline})")
            timeout = 3 * base_time + 20
            for m in mutants:
                if time.monotonic() - began > args.max_seconds:
                    break
                m.source_line = lines[m.line - 1].strip() if m.line else ""
                source = mutated_source(tree, m.index)
                if source == plain:
                    m.status = "equivalent (same code)"
                    continue
                path.write_text(source)
                t0 = time.monotonic()
                m.status = run_tests(work, tests, timeout)
                m.seconds = round(time.monotonic() - t0, 2)
                print(f"  {m.status:9s} {m.seconds:6.1f}s #{m.index} {name}.py:{m.line} "
                      f"{m.description}: {m.source_line}", flush=True)
                if args.out is not None:  # partial results survive an interrupted run
                    report[name] = _summary(generated, mutants, base_time)
                    args.out.write_text(json.dumps(report, indent=1))
            path.write_text(original)
            report[name] = _summary(generated, mutants, base_time)
            summary = {k: v for k, v in report[name].items() if k != "survivors"}
            print(f"{name}: {summary}", flush=True)
    if args.out is not None:
        args.out.write_text(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
