"""Describing a deck's modes: bending, torsion or other, and their half-waves."""

from __future__ import annotations

import numpy as np

from .. import validation
from .model import Bridge

__all__ = ["classify_mode"]


def classify_mode(model: Bridge, index: int, n_points: int = 41) -> str:
    """Describe mode ``index`` (0-based) of a deck as bending, torsion or other.

    The mode's ``w`` is sampled on a grid and compared with its mirror image across the
    deck's centre line ``y = width/2``: a symmetric mode with no sign change across the
    width is ``"bending"``, an antisymmetric one with a single sign change across the
    width is ``"torsion"``, anything else (transverse bending of the slab, higher
    transverse modes) is ``"other"``. The number of longitudinal half-waves ``n`` (sign
    changes along the line of largest ``|w|``, plus one) is appended, e.g.
    ``"bending (n=1)"``. A beam's modes are all ``"bending"``.
    """
    validation.bridge("model", model)
    index = validation.count("index", index, minimum=0, maximum=model.n_dof - 1)
    n_points = validation.count("n_points", n_points, minimum=2)
    phi = model.modes(index + 1)[:, index]
    x = np.linspace(0.0, model.length, 2 * n_points - 1)
    if model.kind == "beam":
        w = model.contact_matrix(x) @ phi
        return f"bending (n={_sign_changes(w) + 1})"
    y = np.linspace(0.0, model.width, n_points)
    gx, gy = np.meshgrid(x, y)  # rows: y, columns: x
    w = (model.contact_matrix(gx.ravel(), gy.ravel()) @ phi).reshape(gx.shape)
    w /= np.max(np.abs(w))
    mirrored = w[::-1, :]
    symmetric = np.max(np.abs(w - mirrored)) < 1e-6
    antisymmetric = np.max(np.abs(w + mirrored)) < 1e-6
    row, col = np.unravel_index(np.argmax(np.abs(w)), w.shape)
    n_long = _sign_changes(w[row, :]) + 1
    n_trans = _sign_changes(w[:, col])
    if symmetric and n_trans == 0:
        name = "bending"
    elif antisymmetric and n_trans == 1:
        name = "torsion"
    else:
        name = "other"
    return f"{name} (n={n_long})"


def _sign_changes(values: np.ndarray, tol: float = 1e-3) -> int:
    """Sign changes along a sampled line, ignoring near-zero samples."""
    v = np.asarray(values, dtype=float)
    v = v[np.abs(v) > tol * np.max(np.abs(v))]
    return int(np.sum(np.sign(v[1:]) != np.sign(v[:-1])))

