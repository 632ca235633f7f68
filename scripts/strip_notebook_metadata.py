"""Strip volatile metadata from executed notebooks, keeping their outputs.

Usage (from the repository root, after re-executing notebooks)::

    python scripts/strip_notebook_metadata.py notebooks/*.ipynb
    python scripts/strip_notebook_metadata.py --check notebooks/*.ipynb   # exit 1 if any

Removed: per-cell execution timestamps (``metadata.execution``, written by nbclient /
``jupyter nbconvert --execute``; ``--ExecutePreprocessor.record_timing=False`` avoids
them in the first place), JupyterLab's ``ExecuteTime`` and papermill's records. Outputs,
execution counts, tags and widget state stay: nbval compares the outputs, and the course
site renders them.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import nbformat

#: Cell-metadata keys that change on every execution.
VOLATILE_CELL_KEYS = ("execution", "ExecuteTime", "papermill")
#: Notebook-metadata keys that change on every execution.
VOLATILE_NOTEBOOK_KEYS = ("papermill",)


def volatile_metadata(nb: nbformat.NotebookNode) -> list[str]:
    """Where ``nb`` carries volatile metadata, as ``"cell 3: execution"`` strings."""
    found = [f"notebook: {k}" for k in VOLATILE_NOTEBOOK_KEYS if k in nb.metadata]
    for i, cell in enumerate(nb.cells):
        found += [f"cell {i}: {k}" for k in VOLATILE_CELL_KEYS if k in cell.metadata]
    return found


def strip(nb: nbformat.NotebookNode) -> int:
    """Remove the volatile metadata from ``nb`` in place; return how many entries went."""
    n = 0
    for key in VOLATILE_NOTEBOOK_KEYS:
        n += nb.metadata.pop(key, None) is not None
    for cell in nb.cells:
        for key in VOLATILE_CELL_KEYS:
            n += cell.metadata.pop(key, None) is not None
    return n


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("notebooks", nargs="+", type=Path)
    parser.add_argument("--check", action="store_true",
                        help="only report notebooks with volatile metadata (exit 1 if any)")
    args = parser.parse_args(argv)
    dirty = 0
    for path in args.notebooks:
        nb = nbformat.read(path, as_version=4)
        if args.check:
            found = volatile_metadata(nb)
            if found:
                dirty += 1
                print(f"{path}: {len(found)} volatile entries ({found[0]}, ...)")
        elif strip(nb):
            nbformat.write(nb, path)
            print(f"{path}: stripped")
    return 1 if dirty else 0


if __name__ == "__main__":
    sys.exit(main())
