"""Figures for the notebooks and the ``bvi-nb paper`` command.

Every function takes plain numpy arrays or package objects, draws on a matplotlib
``Axes`` (created when not given) and returns it, with labelled axes in SI units.
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np

# --- roughness figures ---


def _positive(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``x``, ``y`` with NaN where a log-log plot cannot show them (x <= 0 or y <= 0)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    keep = (x > 0) & (y > 0)
    return np.where(keep, x, np.nan), np.where(keep, y, np.nan)


#: An estimated spectrum: frequencies [cycle/m] and one-sided PSD values [m^3/cycle].
_Spectrum = tuple[np.ndarray, np.ndarray]


def plot_psd(
    psds: dict,
    ax: plt.Axes | None = None,
    f: np.ndarray | None = None,
    estimate: _Spectrum | dict[str, _Spectrum] | None = None,
    **line_kw,
) -> plt.Axes:
    """Log-log plot of one-sided roughness PSDs ``G(f)`` (paper eq. 1).

    Parameters
    ----------
    psds : dict of str to HondaPSD or ISO8608PSD
        PSDs to draw as lines, labelled by their key; any callable ``G(f)`` [m^3/cycle] of
        ``f`` [cycle/m] with ``f_min`` and ``f_max`` attributes works.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure is created when None.
    f : ndarray, optional
        Spatial frequencies [cycle/m] at which to evaluate the PSDs. Default: 400
        log-spaced points from the lowest ``f_min`` to the highest ``f_max``. Points where
        ``G(f) = 0`` (outside a PSD's band) are not drawn.
    estimate : tuple (f, G) or dict of str to (f, G), optional
        Estimated PSD(s), e.g. from :func:`scipy.signal.welch`, with ``f`` [cycle/m] and
        one-sided ``G`` [m^3/cycle], drawn as markers. A tuple is labelled "estimate"; a
        dict is labelled by its keys, and an estimate whose key is also a key of ``psds``
        takes that line's colour. Points with ``f <= 0`` or ``G <= 0`` are not drawn.
    **line_kw
        Passed to :meth:`~matplotlib.axes.Axes.plot` for the PSD lines (e.g. ``ls="--"``).

    Returns
    -------
    matplotlib.axes.Axes
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4.5))
    if f is None:
        lo = min(float(p.f_min) for p in psds.values())
        hi = max(float(p.f_max) for p in psds.values())
        f = np.geomspace(lo, hi, 400)
    f = np.asarray(f, dtype=float)
    colours = {}
    for label, psd in psds.items():
        (line,) = ax.plot(*_positive(f, psd(f)), label=label, **line_kw)
        colours[label] = line.get_color()
    if estimate is not None:
        if not isinstance(estimate, dict):
            estimate = {"estimate": estimate}
        for label, (f_est, g_est) in estimate.items():
            kw = {"color": colours[label]} if label in colours else {}
            name = f"{label} (estimate)" if label in colours else label
            ax.plot(*_positive(f_est, g_est), "o", ms=3, mfc="none", mew=0.8, label=name, **kw)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("spatial frequency f [cycle/m]")
    ax.set_ylabel("one-sided PSD G(f) [m$^3$/cycle]")
    ax.grid(True, which="major", color="0.85", lw=0.6)
    ax.legend(fontsize=8)
    return ax


def plot_profiles(
    profiles, ax: plt.Axes | None = None, n: int = 3, label: str | None = None
) -> plt.Axes:
    """Elevation [mm] against position [m] for the first ``n`` profiles of a set.

    Parameters
    ----------
    profiles : bvi_nb.roughness.Profiles
        Profiles with ``x`` [m] and ``elevation`` [m], shape (n_samples, M).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure is created when None.
    n : int
        Number of profiles to draw (at most ``profiles.n_samples``).
    label : str, optional
        Legend prefix: lines are labelled ``"{label} #k"`` (``"sample #k"`` when None),
        ``k`` counting from 0.

    Returns
    -------
    matplotlib.axes.Axes
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(9, 3.5))
    prefix = "sample" if label is None else label
    x = np.asarray(profiles.x, dtype=float)
    elevation = np.atleast_2d(np.asarray(profiles.elevation, dtype=float))
    for k in range(min(int(n), elevation.shape[0])):
        ax.plot(x, 1e3 * elevation[k], lw=1.0, label=f"{prefix} #{k}")
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.set_xlim(x[0], x[-1])
    ax.set_xlabel("x [m]")
    ax.set_ylabel("elevation r [mm]")
    ax.legend(fontsize=8)
    return ax


# --- bridge figures ---


def plot_mesh(bridge, ax=None, lane_y: float | None = None, nodes=None):
    """Draw a bridge mesh like the paper's Fig. 2.

    Plate elements are thin lines, beam members (girders, cross-beams, or the beam
    bridge itself) heavy lines, supported end lines are hatched, nodes are numbered
    with the paper's 1-based numbering and the lane is a dashed line.

    Parameters
    ----------
    bridge : bvi_nb.bridges.Bridge
        The model.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on.
    lane_y : float, optional
        Transverse position of the vehicle path [m].
    nodes : sequence of int, optional
        Node numbers to label (and mark); all nodes when None.

    Returns
    -------
    matplotlib.axes.Axes
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(9, 4))
    xs, ys = np.asarray(bridge.x_nodes), np.asarray(bridge.y_nodes)
    length = float(xs[-1])
    thin = dict(color="0.6", lw=0.7, zorder=1)
    heavy = dict(color="k", lw=2.6, zorder=2)
    if bridge.kind == "beam":
        ax.plot([0.0, length], [0.0, 0.0], **heavy)
    else:
        for x in xs:
            ax.plot([x, x], [ys[0], ys[-1]], **thin)
        for y in ys:
            ax.plot([xs[0], xs[-1]], [y, y], **thin)
        for j in bridge.girder_lines:
            ax.plot([xs[0], xs[-1]], [ys[j], ys[j]], **heavy)
        for i in bridge.cross_beam_lines:
            ax.plot([xs[i], xs[i]], [ys[0], ys[-1]], **heavy)
    pad = 0.03 * length
    for x in (xs[0], xs[-1]):  # supports
        lo, hi = (ys[0], ys[-1]) if bridge.kind != "beam" else (-pad, pad)
        ax.plot([x, x], [lo, hi], color="tab:blue", lw=4, alpha=0.4, solid_capstyle="butt")
    numbers = range(1, bridge.n_nodes + 1) if nodes is None else nodes
    for k in numbers:
        x, y = bridge.node_xy(k)
        if nodes is not None:
            ax.plot(x, y, "o", color="tab:red", ms=6, zorder=3)
        ax.annotate(
            str(k), (x, y), xytext=(3, 3), textcoords="offset points",
            fontsize=7 if nodes is None else 10, color="tab:red" if nodes is not None else "k",
            zorder=4,
        )  # fmt: skip
    if lane_y is not None:
        ax.plot([xs[0], xs[-1]], [lane_y, lane_y], "--", color="tab:orange", lw=1.5,
                label=f"lane y = {lane_y:.3f} m", zorder=3)  # fmt: skip
        ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8, frameon=False)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    top = ys[-1] if bridge.kind != "beam" else pad
    ax.set_xlim(-pad, length + pad)
    ax.set_ylim(ys[0] - 2 * pad if bridge.kind == "beam" else -pad, top + pad)
    return ax


def _mode_field(bridge, index: int, n_points: int = 41):
    """Mode ``index`` (0-based) interpolated on a grid, scaled to max |w| = 1."""
    phi = bridge.modes(index + 1)[:, index]
    x = np.linspace(0.0, bridge.length, 2 * n_points - 1)
    if bridge.kind == "beam":
        w = bridge.contact_matrix(x) @ phi
        return x, None, w / np.max(np.abs(w))
    y = np.linspace(0.0, bridge.width, n_points)
    gx, gy = np.meshgrid(x, y)
    w = (bridge.contact_matrix(gx.ravel(), gy.ravel()) @ phi).reshape(gx.shape)
    return gx, gy, w / np.max(np.abs(w))


def plot_mode(bridge, index: int, ax=None, kind: str = "contour"):
    """Draw mode shape ``index`` (0-based, the column of ``bridge.modes()``).

    The vertical displacement ``w`` interpolated with the element shape functions is
    scaled to a maximum magnitude of 1; the title gives the mode number (1-based) and
    its natural frequency [Hz].

    Parameters
    ----------
    bridge : bvi_nb.bridges.Bridge
        The model.
    index : int
        0-based mode index.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (a 3-D axes for ``kind="surface"``).
    kind : {"contour", "surface"}
        Filled contours of ``w`` over the deck, or a 3-D deck surface (plates only).

    Returns
    -------
    matplotlib.axes.Axes
    """
    if kind not in ("contour", "surface"):
        raise ValueError(f"kind must be 'contour' or 'surface', got {kind!r}")
    freq = bridge.frequencies(index + 1)[index]
    title = f"mode {index + 1}: f = {freq:.2f} Hz"
    x, y, w = _mode_field(bridge, index)
    if bridge.kind == "beam":
        if ax is None:
            _, ax = plt.subplots(figsize=(7, 2.5))
        ax.plot(x, w, color="k")
        ax.axhline(0.0, color="0.7", lw=0.8)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("w (normalised)")
        ax.set_title(title)
        return ax
    if kind == "surface":
        if ax is None:
            fig = plt.figure(figsize=(7, 4))
            ax = fig.add_subplot(projection="3d")
        ax.plot_surface(x, y, w, cmap="coolwarm", vmin=-1, vmax=1, linewidth=0, antialiased=True)
        ax.set_zlim(-1.05, 1.05)
        ax.set_yticks([0.0, round(bridge.width, 1)])
        ax.set_zticks([-1.0, 0.0, 1.0])
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("w")
        ax.set_box_aspect((bridge.length, bridge.width, 0.35 * bridge.length))
        ax.set_title(title)
        return ax
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 3.5))
    filled = ax.contourf(x, y, w, levels=np.linspace(-1, 1, 21), cmap="coolwarm")
    ax.contour(x, y, w, levels=[0.0], colors="k", linewidths=0.8)
    ax.figure.colorbar(filled, ax=ax, label="w (normalised)", shrink=0.8)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    ax.set_title(title)
    return ax


# --- response figures ---


def plot_crossing_samples(result, samples: dict | None = None, axes=None, static: bool = True,
                          title: str | None = None):
    """Displacement histories [mm] of chosen samples of one crossing, one panel per output.

    Parameters
    ----------
    result : bvi_nb.simulate.Crossing
    samples : dict, optional
        ``{label: sample index}``, e.g. ``{"smooth": 0, "damaged #0": 1}`` for a crossing
        that carried a zero profile and a rough one; default every sample as ``"#k"``.
        Labels named like the paper's pavements ("smooth", "normal", "damaged") get the
        paper's line styles (dotted, dashed, solid).
    axes : array of Axes (1, n_outputs), optional
    static : bool
        Also draw the quasi-static curve (thin grey).
    title : str, optional
        Figure title.

    Returns
    -------
    ndarray of Axes (1, n_outputs)
    """
    if samples is None:
        samples = {f"#{k}": k for k in range(result.n_samples)}
    n_out = len(result.output_labels)
    axes = _axes_grid(axes, 1, n_out, height=3.0)
    for o, name in enumerate(result.output_labels):
        ax = axes[0, o]
        if static:
            ax.plot(result.t, _MM * result.static[:, o], color="0.5", lw=0.9, label="static")
        for c, (label, k) in enumerate(samples.items()):
            style = _PAVEMENT_STYLE.get(str(label).split()[0], "-")
            ax.plot(result.t, _MM * result.displacement[k, :, o], style, color=f"C{c}",
                    lw=1.2, label=label)
        ax.set_title(name)
        ax.set_xlabel("time t [s]")
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("displacement w [mm] (up +)")
    axes[0, 0].legend(fontsize="small")
    if title:
        axes[0, 0].figure.suptitle(title)
    return axes


def plot_speed_sweep(sweep, ax=None, smooth: bool = True, peaks: bool = True,
                     title: str | None = None, error_bars: float = 2.0):
    """Mean DAF per output against speed [m/s], with the speed parameter alpha on top.

    Parameters
    ----------
    sweep : bvi_nb.sweep.SpeedSweep
        ``speeds`` [m/s], ``alpha = v / (2 f_1 L)`` [-], ``mean_daf`` and ``smooth_daf``
        (n_speeds, n_outputs), ``output_labels``, ``n_samples``.
    ax : matplotlib Axes, optional
    smooth : bool
        Also draw the smooth-surface DAF (dashed, same colour) when the sweep has samples.
    peaks : bool
        Mark the interior local maxima (resonance peaks) of each curve with triangles
        (open on the mean, filled on the smooth curve).
    title : str, optional
    error_bars : float
        Bars of ``± error_bars`` standard errors ``std_daf / sqrt(n_samples)`` on the means
        when the sweep carries ``std_daf`` and has at least 2 samples (2: about a 95 %
        interval); 0 draws none.

    Returns
    -------
    matplotlib.axes.Axes
        The speed axes; the alpha axis is its ``secondary_xaxis("top")``.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    v = np.asarray(sweep.speeds, dtype=float)
    mean = np.asarray(sweep.mean_daf, dtype=float)
    rough = int(getattr(sweep, "n_samples", 0)) > 0
    for o, name in enumerate(sweep.output_labels):
        color = f"C{o}"
        label = f"{name}, mean (n={sweep.n_samples})" if rough else f"{name}, smooth"
        if _sweep_error_bars(ax, sweep, o, color, error_bars):
            label = f"{name}, mean ± {error_bars:g} SE (n={sweep.n_samples})"
        ax.plot(v, mean[:, o], "o-", ms=3, color=color, label=label)
        curves = [(mean[:, o], dict(ms=8, mfc="none", mew=1.4))]
        if smooth and rough:
            ax.plot(v, sweep.smooth_daf[:, o], "--", lw=1.0, color=color,
                    label=f"{name}, smooth")
            curves.append((np.asarray(sweep.smooth_daf[:, o], dtype=float), dict(ms=5)))
        if peaks and v.size >= 3:
            for y, style in curves:
                top = np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:])) + 1
                ax.plot(v[top], y[top], "v", color=color, **style)
    return _speed_axes(ax, v, sweep.alpha, "DAF [-]", title)


def _speed_axes(ax, speeds: np.ndarray, alpha: np.ndarray, ylabel: str, title: str | None):
    """Label a curve-against-speed axes, with the speed parameter alpha [-] on top."""
    ratio = float(alpha[0] / speeds[0])  # alpha = ratio * v
    sec = ax.secondary_xaxis("top", functions=(lambda s: s * ratio, lambda a: a / ratio))
    sec.set_xlabel(r"speed parameter $\alpha = v / (2 f_1 L)$ [-]")
    ax.set_xlabel("speed v [m/s]")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    if title:
        ax.set_title(title)
    return ax

_PAVEMENT_STYLE = {"smooth": ":", "normal": "--", "damaged": "-"}
_MM = 1e3  # m -> mm


def _axes_grid(axes, n_rows: int, n_cols: int, width: float = 4.0, height: float = 2.8):
    if axes is None:
        fig, axes = plt.subplots(n_rows, n_cols, figsize=(width * n_cols, height * n_rows),
                                 squeeze=False, constrained_layout=True)
    return np.asarray(axes).reshape(n_rows, n_cols)


def plot_crossing(result, ax=None, sample: int = 0, static: bool = True, label: str = ""):
    """Bridge displacement histories [mm] of one crossing at every output.

    Parameters
    ----------
    result : bvi_nb.simulate.Crossing
    ax : matplotlib Axes, optional
    sample : int
        Which roughness sample to draw.
    static : bool
        Also draw the quasi-static curves (thin grey).
    label : str
        Prefix for the legend entries.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3.5), constrained_layout=True)
    for o, name in enumerate(result.output_labels):
        line, = ax.plot(result.t, _MM * result.displacement[sample, :, o],
                        label=f"{label}{name}".strip())
        if static:
            ax.plot(result.t, _MM * result.static[:, o], color=line.get_color(), lw=0.8,
                    ls=":", alpha=0.8)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("displacement w [mm] (up +)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    return ax


def plot_statistics(results: dict, axes=None, title: str | None = None,
                    exact: dict | None = None):
    """Mean and standard deviation of the displacement [mm] per node, as the paper's Figs 3-4.

    Parameters
    ----------
    results : dict
        ``{pavement name: MonteCarloResult}`` for one vehicle (e.g. "normal", "damaged").
        The smooth-surface history (dotted) is taken from the first result; pavements
        named "normal" are dashed and "damaged" solid, as in the paper.
    axes : array of Axes (2, n_outputs), optional
    title : str, optional
        Figure title.
    exact : dict, optional
        ``{pavement name: ResponseStatistics}`` (:func:`bvi_nb.moments.response_statistics`
        on the same outputs): the exact SD is drawn (thick, light) with the Monte Carlo SD
        as a thin line over it.

    Returns
    -------
    ndarray of Axes (2, n_outputs): means on top, SDs below.
    """
    first = next(iter(results.values()))
    n_out = len(first.output_labels)
    axes = _axes_grid(axes, 2, n_out)
    for o, name in enumerate(first.output_labels):
        top, bottom = axes[0, o], axes[1, o]
        top.plot(first.t, _MM * first.smooth[:, o], ":", color="k", label="no roughness")
        for pavement, res in results.items():
            style = _PAVEMENT_STYLE.get(pavement, "-")
            line, = top.plot(res.t, _MM * res.mean[:, o], style, label=f"mean, {pavement}")
            if exact and pavement in exact:
                bottom.plot(exact[pavement].t, _MM * exact[pavement].std[:, o], style,
                            color=line.get_color(), lw=4, alpha=0.35,
                            label=f"SD exact, {pavement}")
                bottom.plot(res.t, _MM * res.std[:, o], style, color=line.get_color(), lw=0.8,
                            label=f"SD Monte Carlo, {pavement}")
            else:
                bottom.plot(res.t, _MM * res.std[:, o], style, label=f"SD, {pavement}")
        top.set_title(name)
        top.set_ylabel("mean w [mm]")
        bottom.set_ylabel("SD of w [mm]")
        bottom.set_xlabel("time t [s]")
        for ax in (top, bottom):
            ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize="small")
    axes[1, 0].legend(fontsize="small")
    if title:
        axes[0, 0].figure.suptitle(title)
    return axes


def plot_daf_histograms(results: dict, fits: dict | None = None, axes=None,
                        title: str | None = None, bins: int = 40):
    """DAF histograms (density) with fitted PDFs per node, as the paper's Figs 5-6.

    Parameters
    ----------
    results : dict
        ``{pavement name: MonteCarloResult}`` for one vehicle.
    fits : dict, optional
        ``{(pavement name, output index): fitted distribution with .pdf}``, e.g. from
        :func:`bvi_nb.fitting.fit_double_lognormal`; drawn as curves.
    axes : array of Axes (1, n_outputs), optional
    title : str, optional
    bins : int
        Histogram bins.
    """
    first = next(iter(results.values()))
    n_out = len(first.output_labels)
    axes = _axes_grid(axes, 1, n_out, height=3.2)
    for o, name in enumerate(first.output_labels):
        ax = axes[0, o]
        lo = min(res.daf[:, o].min() for res in results.values())
        hi = max(res.daf[:, o].max() for res in results.values())
        edges = np.linspace(lo, hi, bins + 1)
        grid = np.linspace(lo, hi, 400)
        for pavement, res in results.items():
            hist = ax.hist(res.daf[:, o], bins=edges, density=True, alpha=0.35,
                           label=f"{pavement} (n={res.n_samples})")
            color = hist[2][0].get_facecolor()[:3]
            if fits is not None and (pavement, o) in fits:
                ax.plot(grid, fits[(pavement, o)].pdf(grid), color=color,
                        ls=_PAVEMENT_STYLE.get(pavement, "-"), lw=1.8,
                        label=f"double log-normal, {pavement}")
        ax.set_title(name)
        ax.set_xlabel("DAF [-]")
        ax.set_ylabel("probability density [-]")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize="small")
    if title:
        axes[0, 0].figure.suptitle(title)
    return axes


# --- calibration figures ---


def plot_damping_profile(profile: list[dict], axes=None) -> np.ndarray:
    """The calibration objective and Vehicle I's contrast against the second frequency f2.

    Parameters
    ----------
    profile : list of dict
        Rows of :attr:`bvi_nb.paper.DampingCalibration.profile` (or of the stored record,
        :func:`bvi_nb.paper.stored_calibration`): ``f2_hz`` [Hz] (``inf`` for
        mass-proportional damping, drawn at the right edge), ``objective``, ``excess_se``,
        ``admitted``, ``contrast_normal``, ``contrast_damaged``, ``reading``.
    axes : array of two Axes, optional

    Returns
    -------
    numpy.ndarray of Axes
        Left: sum of squared ``log(DAF - 1)`` residuals over the 12 Table 1 entries, with
        +-2 bootstrap SE of its excess over the minimum; admitted points filled. Right: the
        Vehicle I node 10 / node 38 contrast with the paper's values.
    """
    from . import paper

    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(10, 3.8), constrained_layout=True)
    rows = sorted(profile, key=lambda r: r["f2_hz"])
    finite = [r["f2_hz"] for r in rows if np.isfinite(r["f2_hz"])]
    f_inf = 4.0 * max(finite)  # where f2 = inf is drawn
    f2 = np.array([r["f2_hz"] if np.isfinite(r["f2_hz"]) else f_inf for r in rows])
    objective = np.array([r["objective"] for r in rows])
    se = np.array([r["excess_se"] for r in rows])
    admitted = np.array([r["admitted"] for r in rows])
    ax = axes[0]
    ax.errorbar(f2, objective, yerr=2 * se, fmt="none", ecolor="0.6", lw=1)
    ax.plot(f2, objective, "-", color="C0", lw=1)
    ax.plot(f2[admitted], objective[admitted], "o", color="C0", label="admitted (within 2 SE)")
    ax.plot(f2[~admitted], objective[~admitted], "o", mfc="white", color="C0",
            label="excluded")
    literal = [i for i, r in enumerate(rows) if r["reading"] == "literal"]
    if literal:
        ax.annotate("literal: modes 1, 2", (f2[literal[0]], objective[literal[0]]),
                    textcoords="offset points", xytext=(8, 0), fontsize=8)
    ax.annotate("mass-prop. (f2 = inf)", (f_inf, objective[-1]), textcoords="offset points",
                xytext=(-60, 12), fontsize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("second Rayleigh frequency f2 [Hz]")
    ax.set_ylabel("sum of squared log(DAF - 1) residuals [-]")
    ax.set_title("Table 1 misfit against the damping reading")
    ax.legend(fontsize=8)
    ax = axes[1]
    for key, pavement, marker in (("contrast_normal", "normal", "s"),
                                  ("contrast_damaged", "damaged", "^")):
        ax.plot(f2, [r[key] for r in rows], marker=marker, ms=4, lw=1, label=f"ours, {pavement}")
        target = paper.TABLE1[(pavement, "I")]
        ax.axhline(target[0] / target[1], ls=":", lw=1, color=ax.lines[-1].get_color(),
                   label=f"paper, {pavement}")
    ax.set_xscale("log")
    ax.set_xlabel("second Rayleigh frequency f2 [Hz]")
    ax.set_ylabel("Vehicle I mean DAF, node 10 / node 38 [-]")
    ax.set_title("End-to-midspan contrast")
    ax.legend(fontsize=8)
    return np.asarray(axes)


def plot_sd_along_span(results: dict, span: float, speed: float, edges=None,
                       axes=None) -> np.ndarray:
    """SD of the displacement at each output against the vehicle position ``x = v t``.

    Parameters
    ----------
    results : dict of str to MonteCarloResult
        Runs to overlay, labelled by their key (same outputs in each).
    span : float
        Span [m] (x axis limit).
    speed : float
        Vehicle speed [m/s]; the position is ``speed * t`` [m].
    edges : array_like, optional
        Element-edge positions [m] to mark (vertical lines).
    axes : array of Axes, optional
        One per output.
    """
    first = next(iter(results.values()))
    n_out = len(first.output_labels)
    if axes is None:
        _, axes = plt.subplots(n_out, 1, figsize=(8, 2.2 * n_out), sharex=True,
                               constrained_layout=True)
    axes = np.atleast_1d(axes)
    for label, res in results.items():
        for o, ax in enumerate(axes):
            ax.plot(speed * res.t, 1e3 * res.std[:, o], lw=1, label=label)
    for o, ax in enumerate(axes):
        if edges is not None:
            for e in edges:
                ax.axvline(e, color="0.85", lw=0.6, zorder=0)
        ax.set_ylabel(f"SD of w [mm]\n{first.output_labels[o]}")
        ax.set_xlim(0, span)
    axes[0].legend(fontsize=8, loc="lower right")
    axes[-1].set_xlabel("vehicle position x = v t [m]")
    return axes


# --- course figures (notebooks 01, 02, 05) ---


def plot_psd_presets(ax: plt.Axes | None = None, iso_classes: str = "ABCDE") -> plt.Axes:
    """Honda's four pavement conditions (solid) against ISO 8608 classes (dashed).

    Each Honda preset ``a f^-1.94`` (:func:`bvi_nb.roughness.honda`) shares its colour with
    the ISO class it is mapped to at ``n0 = 0.1`` cycle/m; both in m^3/cycle against
    cycle/m, band 0.05-3.3 cycle/m.

    Parameters
    ----------
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure is created when None.
    iso_classes : str
        ISO 8608 classes to draw (letters A-H), in colour order.

    Returns
    -------
    matplotlib.axes.Axes
    """
    from . import roughness as rg

    if ax is None:
        _, ax = plt.subplots(figsize=(8, 5))
    for i, cond in enumerate(rg.HONDA_CONDITIONS):
        plot_psd({f"Honda {cond}": rg.honda(cond)}, ax=ax, color=f"C{i}", lw=2)
    for i, cls in enumerate(iso_classes):
        plot_psd({f"ISO {cls}": rg.iso8608(cls)}, ax=ax, color=f"C{i}", ls="--", lw=1)
    ax.legend(ncol=2, fontsize=8, loc="lower left")
    return ax


def plot_pavement_profiles(psds: dict, *, length: float, dx: float, seed: int, n: int = 3,
                           axes=None) -> np.ndarray:
    """The first ``n`` sampled profiles of each PSD, one panel per PSD, elevation in mm.

    Every PSD is sampled with the same ``seed`` (:func:`bvi_nb.roughness.sample`), so
    pavements that differ only in their level ``a`` show the same shapes, scaled.

    Parameters
    ----------
    psds : dict of str to HondaPSD or ISO8608PSD
        Pavements, labelled by their key.
    length, dx : float
        Profile length and grid step [m].
    seed : int
        Root seed of the samples.
    n : int
        Profiles per panel.
    axes : array of Axes (len(psds),), optional

    Returns
    -------
    numpy.ndarray of Axes
    """
    from . import roughness as rg

    if axes is None:
        _, axes = plt.subplots(len(psds), 1, figsize=(9, 2.6 * len(psds)), sharex=True,
                               sharey=True, constrained_layout=True)
    axes = np.atleast_1d(axes)
    for ax, (name, psd) in zip(axes, psds.items(), strict=True):
        profiles = rg.sample(psd, length=length, dx=dx, n_samples=n, seed=seed)
        plot_profiles(profiles, ax=ax, n=n, label=name)
        ax.set_title(f"{name}: sigma_r = {1e3 * psd.std():.2f} mm")
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    for ax in axes[:-1]:
        ax.set_xlabel("")
    return axes


def plot_convergence(sizes, errors: dict, order: float = 2.0, ax=None,
                     ylabel: str = "|relative error| [%]") -> plt.Axes:
    """Log-log relative errors against element size, with a reference slope.

    Parameters
    ----------
    sizes : array_like
        Element sizes ``h`` [m].
    errors : dict of str to array_like
        Relative errors [-] (any sign) per quantity, one per size; drawn as ``100 |e|`` [%].
    order : float
        Slope of the dashed reference line, through the last point of the first series.
    ax : matplotlib.axes.Axes, optional
    ylabel : str

    Returns
    -------
    matplotlib.axes.Axes
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 4))
    h = np.asarray(sizes, dtype=float)
    for (label, e), marker in zip(errors.items(), "osd^v<>", strict=False):
        ax.loglog(h, 100 * np.abs(np.asarray(e, dtype=float)), marker + "-", label=label)
    first = 100 * np.abs(np.asarray(next(iter(errors.values())), dtype=float))
    ax.loglog(h, first[-1] * (h / h[-1]) ** order, "k--", lw=0.8, label=f"slope {order:g}")
    ax.set_xlabel("element size h [m]")
    ax.set_ylabel(ylabel)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return ax


def plot_modes(bridge, n: int = 4, kind: str = "surface", n_cols: int = 2):
    """The first ``n`` mode shapes of a bridge (:func:`plot_mode`), titled with their type.

    Parameters
    ----------
    bridge : bvi_nb.bridges.Bridge
    n : int
        Number of modes.
    kind : {"surface", "contour"}
    n_cols : int
        Panels per row.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from . import bridges

    n_rows = -(-int(n) // n_cols)
    fig = plt.figure(figsize=(6 * n_cols, 3.5 * n_rows))
    for i in range(int(n)):
        kw = {"projection": "3d"} if kind == "surface" and bridge.kind != "beam" else {}
        ax = fig.add_subplot(n_rows, n_cols, i + 1, **kw)
        plot_mode(bridge, i, ax=ax, kind=kind)
        ax.set_title(f"{ax.get_title()}, {bridges.classify_mode(bridge, i)}", fontsize=10)
    fig.tight_layout()
    return fig


def plot_damping_laws(models: dict, n_modes: int = 30, ax=None) -> plt.Axes:
    """Damping ratio [%] against frequency [Hz] of Rayleigh-damped models, with their modes.

    Parameters
    ----------
    models : dict of str to bvi_nb.bridges.Bridge
        Models (same mesh, different damping), labelled by their key.
    n_modes : int
        Modes drawn as dots; the curve spans 1 Hz to the highest of them.
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 3.5))
    first = next(iter(models.values()))
    f_modes = first.frequencies(n_modes)
    f_curve = np.linspace(1.0, f_modes[-1], 400)
    for i, (name, model) in enumerate(models.items()):
        ax.plot(f_curve, 100 * model.damping_law(f_curve), color=f"C{i}", lw=1, label=name)
        ax.plot(model.frequencies(n_modes), 100 * model.damping_ratios(n_modes), "o", ms=3,
                color=f"C{i}")
    ax.set_xlabel("natural frequency f [Hz]")
    ax.set_ylabel("damping ratio [%]")
    ax.grid(alpha=0.3)
    ax.legend()
    return ax


def plot_qq(samples, models: dict, ax=None, title: str | None = None) -> plt.Axes:
    """Q-Q plot: sorted samples against each model's quantiles at ``(i - 0.5) / n``.

    Points on the dashed 1:1 line mean the model reproduces the sample's distribution; a
    bend in the tails shows where it does not.

    Parameters
    ----------
    samples : array_like
        The data, e.g. the DAFs of one case at one node [-].
    models : dict of str to distribution
        Fitted distributions with a vectorised ``ppf`` (e.g. :class:`bvi_nb.fitting.
        DoubleLogNormal`, or the ``dist`` of a :func:`bvi_nb.fitting.compare_fits` row).
    ax : matplotlib.axes.Axes, optional
    title : str, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    x = np.sort(np.asarray(samples, dtype=float).ravel())
    if x.size < 2:
        raise ValueError(f"samples must hold at least 2 values, got {x.size}")
    if ax is None:
        _, ax = plt.subplots(figsize=(4.5, 4.5))
    q = (np.arange(1, x.size + 1) - 0.5) / x.size
    for (label, dist), marker in zip(models.items(), "os^dv<>", strict=False):
        ax.plot(np.asarray(dist.ppf(q), dtype=float), x, marker, ms=2.5, mfc="none",
                mew=0.7, label=label)
    ax.plot([x[0], x[-1]], [x[0], x[-1]], "k--", lw=0.8, label="1:1")
    ax.set_xlabel("model quantile [-]")
    ax.set_ylabel("sample quantile [-]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    if title:
        ax.set_title(title)
    return ax


def plot_exact_sd_sweep(sweep, ax=None, title: str | None = None):
    """Peak exact SD of the displacement on the DAF's scale against speed [m/s].

    Parameters
    ----------
    sweep : bvi_nb.sweep.ExactSDSweep
        ``speeds`` [m/s], ``alpha = v / (2 f_1 L)`` [-], ``std_peak_ratio`` (n_speeds,
        n_outputs) = ``peak SD / max|static|`` [-], ``output_labels``.
    ax : matplotlib Axes, optional
    title : str, optional

    Returns
    -------
    matplotlib.axes.Axes
        The speed axes; the alpha axis is its ``secondary_xaxis("top")``.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    v = np.asarray(sweep.speeds, dtype=float)
    for o, name in enumerate(sweep.output_labels):
        ax.plot(v, sweep.std_peak_ratio[:, o], "o-", ms=3, color=f"C{o}", label=name)
    return _speed_axes(ax, v, sweep.alpha, r"peak SD of w / max |w$_{st}$| [-]", title)


# --------------------------------------------------------------- course chapters 03 and 09

_SURFACE_COLOUR = {"smooth": "k", "normal": "tab:blue", "damaged": "tab:red"}


def plot_vehicle_panels(runs: dict, title: str | None = None):
    """One vehicle on several surfaces: displacements (top row), tyre force and vehicle
    acceleration (bottom row).

    Parameters
    ----------
    runs : dict of str to Crossing
        ``{surface name: crossing}`` of the same vehicle (one sample each, first wheel and
        vehicle drawn); names "smooth", "normal", "damaged" get the paper's line styles.
    title : str, optional
        Figure title.

    Returns
    -------
    dict of Axes
        Keyed by surface name, ``"force"`` (tyre force [kN], compression positive) and
        ``"acc"`` (vehicle acceleration [m/s^2]).
    """
    names = list(runs)
    fig, axd = plt.subplot_mosaic([[n for n in names for _ in range(2)],
                                   ["force"] * len(names) + ["acc"] * len(names)],
                                  figsize=(4.3 * len(names), 7.5), constrained_layout=True)
    for i, name in enumerate(names):
        plot_crossing(runs[name], ax=axd[name])
        axd[name].set_title(f"{name} surface (dotted: static)")
        if i:
            axd[name].sharey(axd[names[0]])
            axd[name].set_ylabel("")
            axd[name].get_legend().remove()
    for name, res in runs.items():
        kw = dict(ls=_PAVEMENT_STYLE.get(name, "-"), color=_SURFACE_COLOUR.get(name), lw=1.0,
                  label=name)
        axd["force"].plot(res.t, res.tyre_force[0, :, 0] / 1e3, **kw)
        axd["acc"].plot(res.t, res.vehicle_acceleration[0, :, 0], **kw)
    axd["force"].axhline(0.0, color="0.5", lw=0.8)
    axd["force"].set_ylabel("tyre force [kN] (compression +)")
    axd["acc"].set_ylabel(r"vehicle acceleration $\ddot u_v$ [m/s$^2$]")
    for key in ("force", "acc"):
        axd[key].set_xlabel("time t [s]")
        axd[key].grid(alpha=0.3)
        axd[key].legend(fontsize="small", ncol=len(names))
    if title:
        fig.suptitle(title)
    return axd


def plot_model_comparison(results: dict, reference: str, output: int = 0, axes=None):
    """Displacement at one output for several vehicle models, and each minus a reference.

    Parameters
    ----------
    results : dict of str to Crossing
        ``{model name: crossing}`` (sample 0 drawn), e.g. moving force, moving mass and
        oscillators; each is interpolated onto the reference's time grid.
    reference : str
        Key of the model subtracted in the lower panel.
    output : int
        Output index.
    axes : pair of Axes, optional

    Returns
    -------
    ndarray of Axes (2,)
        Upper: ``w`` [mm] and the reference's static curve; lower: ``w - w_ref`` [mm].
    """
    if reference not in results:
        raise ValueError(f"reference must be one of {list(results)}, got {reference!r}")
    if axes is None:
        _, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True, constrained_layout=True,
                               gridspec_kw={"height_ratios": [3, 2]})
    ref = results[reference]
    w_ref = _MM * ref.displacement[0, :, output]
    for (name, res), ls in zip(results.items(), ["-", "--", "-.", ":"] * len(results),
                               strict=False):
        w = _MM * np.interp(ref.t, res.t, res.displacement[0, :, output])
        axes[0].plot(ref.t, w, ls=ls, lw=1.3, label=name)
        axes[1].plot(ref.t, w - w_ref, ls=ls, lw=1.3, label=name)
    axes[0].plot(ref.t, _MM * ref.static[:, output], color="0.5", lw=0.8, label="static")
    axes[0].set_ylabel("displacement w [mm] (up +)")
    axes[0].set_title(ref.output_labels[output])
    axes[0].legend(fontsize="small", loc="lower left")
    axes[1].set_ylabel(f"w - w({reference}) [mm]")
    axes[1].set_xlabel("time t [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    return np.asarray(axes)


def plot_fryba_check(checks: dict, axes=None):
    """FE displacement against Frýba's series, one panel per speed parameter.

    Parameters
    ----------
    checks : dict of float to (Crossing, ndarray)
        ``{alpha: (crossing, series)}`` with the series as upward displacement [m] on the
        crossing's time grid (``-`` :func:`bvi_nb.analytic.fryba_deflection`); output 0.
    axes : array of Axes, optional

    Returns
    -------
    ndarray of Axes
        Per panel: FE (thick), series (dashed), static (dotted), in mm.
    """
    if axes is None:
        _, axes = plt.subplots(1, len(checks), figsize=(4.3 * len(checks), 3.8),
                               constrained_layout=True, squeeze=False)
    axes = np.ravel(axes)
    for ax, (alpha, (res, series)) in zip(axes, checks.items(), strict=True):
        ax.plot(res.t, _MM * res.displacement[0, :, 0], lw=2.2, color="tab:blue", label="FE")
        ax.plot(res.t, _MM * np.asarray(series), "--", lw=1.2, color="k", label="Frýba series")
        ax.plot(res.t, _MM * res.static[:, 0], ":", lw=1.0, color="0.5", label="static")
        ax.set_title(f"alpha = {alpha:g}, v = {res.speed:.1f} m/s")
        ax.set_xlabel("time t [s]")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("midspan displacement w [mm] (up +)")
    axes[-1].legend(fontsize="small", loc="lower left")
    return axes


def plot_modal_convergence(dafs: dict, nodes, ax=None) -> plt.Axes:
    """``|DAF(n_modes) / DAF(full) - 1|`` [%] against the number of retained modes.

    Parameters
    ----------
    dafs : dict of (str, int or None) to ndarray
        ``{(surface, n_modes): DAF per node}``; ``n_modes=None`` (the full FE model) is the
        reference of each surface and must be present.
    nodes : sequence of int
        Node numbers, in the order of the DAF arrays (legend).
    ax : Axes, optional

    Returns
    -------
    Axes
        One line per node and surface, log-log.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
    surfaces = list(dict.fromkeys(s for s, _ in dafs))
    modes = sorted({n for _, n in dafs if n is not None})
    for o, node in enumerate(nodes):
        for surface, (ls, marker) in zip(surfaces, [(":", "o"), ("-", "s")] * len(surfaces),
                                         strict=False):
            if (surface, None) not in dafs:
                raise ValueError(f"dafs has no full-model entry ({surface!r}, None)")
            full = dafs[surface, None][o]
            rel = [100 * abs(dafs[surface, n][o] / full - 1) for n in modes]
            ax.plot(modes, rel, ls=ls, marker=marker, color=f"C{o}",
                    label=f"node {node}, {surface}")
    ax.set(xscale="log", yscale="log", xlabel="retained modes n_modes [-]",
           ylabel="|DAF(n_modes) / DAF(full) - 1| [%]")
    ax.set_xticks(modes, [str(n) for n in modes])
    ax.minorticks_off()
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize="small", ncol=2, loc="lower left")
    return ax


def plot_transmissibility(vehicles: dict, frequency_hz, *, speed: float, band=None, ax=None
                          ) -> plt.Axes:
    """``|G_w u / R|`` of the first wheel: how far each vehicle follows the road [-].

    Parameters
    ----------
    vehicles : dict of str to vehicle
        Vehicles on rigid ground (:func:`bvi_nb.analytic.body_transmissibility`).
    frequency_hz : array_like
        Temporal frequencies [Hz].
    speed : float
        Speed [m/s].
    band : (float, float), optional
        Temporal frequency band of the road input [Hz], shaded (e.g. ``v f_min, v f_max``).
    ax : Axes, optional
    """
    from .analytic import body_transmissibility

    if ax is None:
        _, ax = plt.subplots(figsize=(8, 4), constrained_layout=True)
    for name, vehicle in vehicles.items():
        h = np.abs(body_transmissibility(vehicle, frequency_hz, speed=speed)[:, 0])
        ax.loglog(frequency_hz, h, label=name)
    ax.axhline(1.0, color="0.5", lw=0.8, ls=":")
    if band is not None:
        ax.axvspan(*band, color="0.9", zorder=0, label="road input band")
    ax.set(xlabel="temporal frequency f [Hz]", ylabel="|body motion / road| [-]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize="small")
    return ax


def plot_tyre_force_spectra(vehicles: dict, psd, frequency_hz, *, speed: float, ax=None
                            ) -> plt.Axes:
    """Front tyre-force PSD per unit static load [1/Hz] on rigid ground, and the road's.

    ``|H_w(2 pi f)|^2 G_r(f/v) / v / P_w^2`` of wheel 0 per vehicle (left axis) and the
    road's temporal PSD ``G_r(f/v)/v`` [m^2/Hz] (dotted, right axis, ``ax.right``).

    Parameters
    ----------
    vehicles : dict of str to vehicle
    psd : callable
        One-sided road PSD [m^3/cycle] of spatial frequency [cycle/m].
    frequency_hz : array_like
        Temporal frequencies [Hz].
    speed : float
        Speed [m/s].
    ax : Axes, optional
    """
    from .analytic import static_loads, tyre_force_transmissibility

    if ax is None:
        _, ax = plt.subplots(figsize=(9, 4.5), constrained_layout=True)
    f = np.asarray(frequency_hz, dtype=float)
    road = psd(f / speed) / speed
    for name, vehicle in vehicles.items():
        h = np.abs(tyre_force_transmissibility(vehicle, f, speed=speed)[:, 0])
        ax.semilogy(f, h**2 * road / static_loads(vehicle)[0] ** 2, label=name)
    right = ax.twinx()
    right.semilogy(f, road, "k:", label="road $G_r(f/v)/v$")
    right.set_ylabel("road PSD [m$^2$/Hz]")
    right.legend(loc="lower left", fontsize=8)
    ax.right = right
    ax.set(xlabel="temporal frequency f [Hz]", ylabel="front tyre force PSD / $P^2$ [1/Hz]")
    ax.legend(loc="upper right", fontsize=8)
    return ax


def plot_tyre_forces(results: dict, wheel: int = 0, sample: int = 0, ax=None) -> plt.Axes:
    """Tyre-force histories [kN] of one wheel for several runs, with its static load.

    Parameters
    ----------
    results : dict of str to Crossing
        Runs to overlay (e.g. ``contact="linear"`` and ``"unilateral"``).
    wheel, sample : int
        Wheel and sample drawn.
    ax : Axes, optional

    Returns
    -------
    Axes
        Compression positive; the first run's static load dotted, zero grey.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(9, 3.5), constrained_layout=True)
    for name, res in results.items():
        ax.plot(res.t, res.tyre_force[sample, :, wheel] / 1e3, lw=0.8, label=name)
    first = next(iter(results.values()))
    ax.axhline(first.static_wheel_load[wheel] / 1e3, color="k", ls=":", label="static load")
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set(xlabel="time t [s]", ylabel="tyre force [kN] (compression +)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    return ax


# --- chapter 06 (explorer and speed sweep) ---


def _sweep_error_bars(ax, sweep, output: int, color: str, k: float) -> bool:
    """Draw ``± k`` standard errors of the mean DAF of one output of a speed sweep.

    The half-length of each bar is ``k std_daf / sqrt(n_samples)`` [-]; the container in
    ``ax.containers`` is labelled ``"_<k> SE, <output label>"`` (the ``_`` keeps it out of
    the legend). Nothing is drawn (and False returned) when ``k`` is 0, the sweep has no
    ``std_daf`` or fewer than 2 samples.
    """
    if not np.isfinite(k) or k < 0:
        raise ValueError(f"error_bars must be a finite number >= 0, got {k!r}")
    std = getattr(sweep, "std_daf", None)
    n = int(getattr(sweep, "n_samples", 0))
    if k == 0 or std is None or n < 2:
        return False
    half = k * np.asarray(std, dtype=float)[:, output] / np.sqrt(n)
    ax.errorbar(np.asarray(sweep.speeds, dtype=float),
                np.asarray(sweep.mean_daf, dtype=float)[:, output], yerr=half,
                fmt="none", ecolor=color, elinewidth=1.0, capsize=2.5,
                label=f"_{k:g} SE, {sweep.output_labels[output]}")  # "_": no legend
    return True


# --- chapter 04/07 ---


def plot_running_mean(values, *, labels: Sequence[str] | None = None,
                      reference: float | Sequence[float] | None = None, axes=None,
                      start: int = 10, ylabel: str = "mean DAF [-]") -> np.ndarray:
    """Running mean of samples in order with its ±2 standard-error band, on a log sample axis.

    Parameters
    ----------
    values : array_like (n,) or (n, m)
        Samples in the order drawn (e.g. ``MonteCarloResult.daf`` [-]); one panel per column.
    labels : sequence of str, optional
        Panel titles (e.g. ``result.output_labels``).
    reference : float or sequence of float, optional
        A value per panel drawn as a dotted line (e.g. the paper's mean DAF).
    axes : Axes or array of Axes, optional
        One per column.
    start : int
        First sample count drawn (the SE of a handful of samples is meaningless).
    ylabel : str
        Label of the value axis (the unit of ``values``).

    Returns
    -------
    ndarray of Axes (m,)
        Each with the running mean (label "running mean"), the band ("±2 SE",
        :func:`bvi_nb.montecarlo.running_mean`) and the reference ("reference").
    """
    from .montecarlo import running_mean

    mean, se = running_mean(values)  # refuses values that are not (n,) or (n, m)
    mean, se = mean.reshape(mean.shape[0], -1), se.reshape(se.shape[0], -1)
    n_samples, m = mean.shape
    if not 1 <= start <= n_samples:
        raise ValueError(f"start must be between 1 and the number of samples {n_samples}, "
                         f"got {start}")
    if labels is not None and len(labels) != m:
        raise ValueError(f"labels must name the {m} columns of values, got {len(labels)}")
    if reference is not None and np.size(reference) not in (1, m):
        raise ValueError(f"reference must be one value or one per column ({m}), "
                         f"got {np.size(reference)}")
    n = np.arange(1, n_samples + 1)
    axes = _axes_grid(axes, 1, m, height=3.0).ravel()
    refs = [None] * m if reference is None else np.broadcast_to(
        np.asarray(reference, dtype=float).ravel(), (m,))
    k = slice(start - 1, None)
    for o, ax in enumerate(axes):
        band = 2 * np.nan_to_num(se[k, o])
        ax.fill_between(n[k], mean[k, o] - band, mean[k, o] + band, alpha=0.3, label="±2 SE")
        ax.plot(n[k], mean[k, o], lw=1, label="running mean")
        if refs[o] is not None:
            ax.axhline(refs[o], color="k", ls=":", label="reference")
        ax.set_xscale("log")
        ax.set(xlabel="samples n", ylabel=ylabel)
        if labels is not None:
            ax.set_title(labels[o])
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize="small")
    return axes
