"""Sphinx helpers for the bvi_nb course site (imported by ``docs/conf.py``).

``read_course_notebook`` is registered as myst-nb's reader for ``.ipynb`` files
(``nb_custom_formats``). It reads the notebook as myst-nb's own reader does and then folds
every code cell tagged ``solution``: it adds myst-nb's ``hide-cell`` tag (code and output
behind one toggle) and sets the toggle's labels, so an exercise's solution stays executed
and nbval-checked in the notebook while the page shows it only on request. It also turns
markdown links between chapters, ``[chapter 09](09_vehicles.ipynb)``, which JupyterLab
follows as they are, into Sphinx document references (``link_chapters``).
"""

from __future__ import annotations

import re

import nbformat

SOLUTION_TAG = "solution"
SHOW_PROMPT = "Show solution"
HIDE_PROMPT = "Hide solution"


def fold_solutions(nb: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """Tag every ``solution`` code cell ``hide-cell`` with solution prompts (in place)."""
    for cell in nb.cells:
        tags = list(cell.metadata.get("tags", []))
        if cell.cell_type != "code" or SOLUTION_TAG not in tags:
            continue
        if "hide-cell" not in tags:
            tags.append("hide-cell")
        cell.metadata["tags"] = tags
        options = dict(cell.metadata.get("mystnb", {}))
        options.setdefault("code_prompt_show", SHOW_PROMPT)
        options.setdefault("code_prompt_hide", HIDE_PROMPT)
        cell.metadata["mystnb"] = options
    return nb


CHAPTER_LINK = re.compile(r"\[([^\]`]+)\]\(([\w-]+)\.ipynb(?:#[^)\s]*)?\)")


def link_chapters(nb: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """Rewrite links to sibling notebooks in markdown cells as ``{doc}`` roles (in place).

    ``[text](name.ipynb)`` (an anchor ``#...`` is dropped) becomes ``{doc}`text <name>```.
    A plain link would make MyST resolve the file through the ``docs/notebooks`` symlink
    (Sphinx's ``relfn2path`` resolves symlinks), outside the source directory, and warn;
    the ``doc`` role resolves the name relative to the page instead.
    """
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            cell.source = CHAPTER_LINK.sub(r"{doc}`\1 <\2>`", cell.source)
    return nb


def read_course_notebook(text: str) -> nbformat.NotebookNode:
    """Read an ``.ipynb`` string (nbformat 4) with its solutions folded and its links to
    other chapters made document references."""
    return link_chapters(fold_solutions(nbformat.reads(text, as_version=4)))
