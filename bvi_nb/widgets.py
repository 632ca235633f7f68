"""Interactive explorer of a crossing of the paper's bridge (ipywidgets).

>>> from bvi_nb.widgets import Explorer
>>> ex = Explorer()          # doctest: +SKIP
>>> ex.widget                # display in Jupyter  # doctest: +SKIP

Changing a control recomputes one crossing on the **modal** model (``n_modes`` modes,
default 40, with the static correction of the modes left out) for the smooth surface and
one rough sample together (a single batched march: the smooth surface is carried as a zero
profile), then redraws the histories at the output nodes -- the deflection, or with the
"output" control the bending moment there (:meth:`Explorer.outputs`) -- on the DAF's scale
``w / max |w_s|`` (``M / max |M_s|``) against the vehicle's position, the deck with the lane
(:func:`bvi_nb.plots.plot_mesh`) and a line with the DAFs. The rough sample is sample 0 of
the chosen seed, the same profile :func:`bvi_nb.montecarlo.run` uses first, with the same
time step, so its DAF equals the Monte Carlo run's ``daf[0]``.

The figures stay live on a busy machine: they are drawn once, and an update only gives
their curves new data and redraws those over the cached pixels of the axes (the blitting
of matplotlib's animations); the axes themselves are redrawn only when their limits or the
legend change. ``benchmarks/bench_explorer.py`` times it.

The heavier Monte Carlo (``n`` samples, :func:`bvi_nb.montecarlo.run` with a tqdm bar) runs
only from the "Run Monte Carlo" button; it shows the DAF histograms with double log-normal
fits (:func:`bvi_nb.fitting.fit_double_lognormal`, for ``n >= 10``). The "Speed sweep" tab
runs :func:`bvi_nb.sweep.speed_sweep` and plots :func:`bvi_nb.plots.plot_speed_sweep` (mean
DAF with bars of ±2 standard errors, and the smooth-surface DAF).

Everything is reachable without a browser: :attr:`Explorer.controls` (the widgets),
:meth:`Explorer.state`, :meth:`Explorer.update`, :meth:`Explorer.run_monte_carlo`,
:meth:`Explorer.run_speed_sweep` and the ``last_*`` attributes. Invalid input (a negative
mass, a lane off the deck, ...) is shown as a message in the UI and the last good result
is kept.

Vehicles
--------
"Vehicle I" / "Vehicle II" are :data:`bvi_nb.paper.VEHICLE_I` / ``VEHICLE_II``
(:data:`PRESET_VEHICLES`): their mass [kg], damping [kg/s] and stiffness [N/m] fields show
the preset's values, read-only, and choosing another vehicle brings back the values typed
before. "custom oscillator" uses the three fields; "moving mass" uses the mass; "moving
force" a force of weight ``mass * g`` [N]. A note under the fields gives an oscillator's
natural frequency ``sqrt(k/m) / 2 pi`` [Hz] and damping ratio ``c / (2 sqrt(k m))`` [-], or
the weight [kN] of the others. "HS20 truck" and
"two-axle truck" are :func:`bvi_nb.vehicles.hs20_truck` and
:func:`bvi_nb.vehicles.two_axle_truck`. The "tyre contact" control chooses the paper's
linear contact or wheels that lift off (``contact="unilateral"``).
"""

from __future__ import annotations

import base64
import html
import io
import time

import ipywidgets as W
import numpy as np
from IPython.display import display
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator
from PIL import Image

from . import fitting, montecarlo, paper, plots, roughness, simulate, sweep
from .outputs import Output
from .simulate import march
from .vehicles import GRAVITY, MovingForce, MovingMass, Oscillator, hs20_truck, two_axle_truck

__all__ = ["Explorer", "OUTPUT_OPTIONS", "PAVEMENT_OPTIONS", "PRESET_VEHICLES", "VEHICLE_OPTIONS",
           "pavement_psd"]

#: Pavement choices: (label, key); keys are "smooth", "paper:<name>", "honda:<condition>",
#: "iso:<class>".
PAVEMENT_OPTIONS: tuple[tuple[str, str], ...] = (
    ("smooth", "smooth"),
    *((f"paper: {name}", f"paper:{name}") for name in paper.PAVEMENTS),
    *((f"Honda: {c}", f"honda:{c}") for c in roughness.HONDA_CONDITIONS),
    *((f"ISO 8608 {c}", f"iso:{c}") for c in roughness.ISO8608_CLASSES),
)
#: Vehicle choices.
VEHICLE_OPTIONS = ("Vehicle I", "Vehicle II", "custom oscillator", "moving force",
                   "moving mass", "HS20 truck", "two-axle truck")

#: Output choices: (label, quantity) -- the deflection at the output nodes, or the bending
#: moment there (:meth:`Explorer.outputs`).
OUTPUT_OPTIONS = (("deflection", "displacement"), ("bending moment", "moment"))

#: The preset vehicles whose mass/damping/stiffness fields show (read-only) their own values.
PRESET_VEHICLES = {"Vehicle I": paper.VEHICLE_I, "Vehicle II": paper.VEHICLE_II}
_FIELDS = ("mass", "damping", "stiffness")
_MASS_VEHICLES = ("custom oscillator", "moving force", "moving mass")  # use the mass field
_ERROR_STYLE = "color:#b00020;font-weight:bold"


def pavement_psd(key: str):
    """Roughness PSD for a :data:`PAVEMENT_OPTIONS` key (``None`` for ``"smooth"``).

    The paper's "normal"/"damaged" come from :func:`bvi_nb.paper.pavement`, the Honda
    conditions from :func:`bvi_nb.roughness.honda`, ISO classes from
    :func:`bvi_nb.roughness.iso8608`.
    """
    if key == "smooth":
        return None
    family, _, name = key.partition(":")
    if family == "paper":
        return paper.pavement(name)
    if family == "honda":
        return roughness.honda(name)
    if family == "iso":
        return roughness.iso8608(name)
    raise ValueError(f"unknown pavement {key!r}")


def _fit_mixtures(daf: np.ndarray) -> dict:
    """Double log-normal fit of each output's DAFs ``(n_samples, n_outputs)``, by output
    index; none below :data:`bvi_nb.fitting.MIN_SAMPLES_MIXTURE` samples, and none for an
    output whose fit fails (e.g. identical samples of a moving force)."""
    fits = {}
    if daf.shape[0] >= fitting.MIN_SAMPLES_MIXTURE:
        for o in range(daf.shape[1]):
            try:
                fits[o] = fitting.fit_double_lognormal(daf[:, o])
            except ValueError:
                pass
    return fits


def _label_of(key: str) -> str:
    return dict((v, k) for k, v in PAVEMENT_OPTIONS)[key]


# ---------------------------------------------------------------------- live figures
#: mantissas of the axis limits of the live histories (x 10^k)
_NICE = (1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0)


def _nice_ceiling(value: float) -> float:
    """The smallest ``m 10^k`` (``m`` in :data:`_NICE`) not below ``value`` (> 0)."""
    scale = 10.0 ** np.floor(np.log10(value))
    return next(round(m * scale, 12) for m in _NICE if m * scale >= value * (1.0 - 1e-12))


def _nice_limits(low: float, high: float, current: tuple | None) -> tuple[float, float]:
    """Axis limits holding ``[low, high]`` and zero, rounded outwards to :data:`_NICE`
    values with a margin (each side at least a quarter of the other); ``current`` is kept
    while it holds the data and is at most 2.5 times the new span, so that small changes of
    the data (a slider dragged) leave the axes, and their cached pixels, alone."""
    down, up = max(-1.1 * min(low, 0.0), 1e-9), max(1.1 * max(high, 0.0), 1e-9)
    new = (-_nice_ceiling(max(down, 0.25 * up)), _nice_ceiling(max(up, 0.25 * down)))
    low, high = min(low, 0.0), max(high, 0.0)
    if (current is not None and current[0] <= low and current[1] >= high
            and current[1] - current[0] <= 2.5 * (new[1] - new[0])):
        return current
    return new


class _LiveFigure:
    """A figure shown as PNG whose moving ``artists`` are redrawn over cached pixels.

    Drawing the axes (ticks, labels, legend: text, most of matplotlib's time) happens
    only when the ``key`` given to :meth:`png` changes (new limits, new labels); otherwise
    the background pixels are restored and only the artists drawn on them (the blitting
    of matplotlib's animations), then the canvas is encoded as PNG. The figure itself
    always holds the visible artists, so ``fig.savefig`` draws it whole.
    """

    def __init__(self, fig: Figure, artists):
        self.fig, self.artists = fig, list(artists)
        FigureCanvasAgg(fig)
        self._key, self._background = None, None
        self.full_draws = 0

    def png(self, key) -> bytes:
        canvas = self.fig.canvas
        key = (key, canvas.get_width_height(), self.fig.dpi)
        if self._background is None or key != self._key:
            shown = [a.get_visible() for a in self.artists]
            for a in self.artists:
                a.set_visible(False)
            canvas.draw()
            self._background = canvas.copy_from_bbox(self.fig.bbox)
            for a, visible in zip(self.artists, shown, strict=True):
                a.set_visible(visible)
            self._key = key
            self.full_draws += 1
        else:
            canvas.restore_region(self._background)
        for a in self.artists:
            if a.get_visible():
                self.fig.draw_artist(a)
        rgb = np.asarray(canvas.buffer_rgba())[..., :3]
        buf = io.BytesIO()
        Image.fromarray(rgb).save(buf, format="png", compress_level=1)
        return buf.getvalue()


class _HistoryFigure:
    """The crossing tab's histories: per output, ``w / max |w_s|`` [-] against the
    vehicle's position [m] for the quasi-static, smooth and rough responses (the DAF is
    the deepest point of a curve on this scale)."""

    STYLES = (("static", dict(color="0.5", lw=0.9)), ("smooth", dict(ls=":", color="C0", lw=1.3)),
              ("rough", dict(ls="-", color="C1", lw=1.2)))

    def __init__(self, labels, dpi: float, quantity: str = "displacement"):
        fig = Figure(figsize=(12, 3.2), dpi=dpi)
        # fixed margins: a layout engine would triple the drawing time of this live figure
        fig.subplots_adjust(left=0.06, right=0.99, bottom=0.15, top=0.80, wspace=0.18)
        self.axes = fig.subplots(1, len(labels), squeeze=False)[0]
        self.lines = [[ax.plot([], [], **style)[0] for _, style in self.STYLES]
                      for ax in self.axes]
        for ax, label in zip(self.axes, labels, strict=True):
            ax.set_title(label)
            ax.set_xlabel("vehicle position x [m]")
            ax.grid(alpha=0.3)
            for axis in (ax.xaxis, ax.yaxis):  # few ticks: their text is the drawing's cost
                axis.set_major_locator(MaxNLocator(5))
        self.axes[0].set_ylabel(r"$w\,/\,\max|w_s|$ [-]" if quantity == "displacement"
                                else r"$M\,/\,\max|M_s|$ [-]")
        self.key = (tuple(labels), quantity)
        self.n_outputs, self.legend, self.limits = len(labels), None, [None] * len(labels)
        self.live = _LiveFigure(fig, [line for row in self.lines for line in row])

    def show(self, res, rough: str | None) -> bytes:
        """PNG of crossing ``res`` (sample 0 smooth, sample 1 rough labelled ``rough``)."""
        x = res.vehicle_position[:, 0]
        static, response = res.static_response, res.response
        scale = np.max(np.abs(static), axis=0)
        for o, (ax, lines) in enumerate(zip(self.axes, self.lines, strict=True)):
            curves = [static[:, o], response[0, :, o]]
            curves += [response[1, :, o]] if rough else []
            for line, curve in zip(lines, curves, strict=False):
                line.set_data(x, curve / scale[o])
            lines[2].set_visible(rough is not None)
            low = min(float(c.min()) for c in curves) / scale[o]
            high = max(float(c.max()) for c in curves) / scale[o]
            self.limits[o] = _nice_limits(low, high, self.limits[o])
            ax.set_ylim(*self.limits[o])
            ax.set_xlim(float(x[0]), float(x[-1]))
        names = ("quasi-static", "smooth surface") + ((rough,) if rough else ())
        if self.legend is None or [t.get_text() for t in self.legend.get_texts()] != list(names):
            if self.legend is not None:
                self.legend.remove()
            self.legend = self.live.fig.legend(self.lines[0][:len(names)], names, ncol=3,
                                               loc="upper right", frameon=False)
        return self.live.png((tuple(self.limits), float(x[0]), float(x[-1]), names))


class _DeckFigure:
    """The deck with the output nodes (:func:`bvi_nb.plots.plot_mesh`) and the lane, the
    one artist that moves."""

    def __init__(self, bridge, nodes, dpi: float):
        fig = Figure(figsize=(9, 3.6), dpi=dpi, layout="constrained")
        ax = fig.subplots()
        plots.plot_mesh(bridge, ax=ax, nodes=nodes)
        self.lane = None
        if bridge.kind != "beam":
            self.lane, = ax.plot([0.0, float(bridge.length)], [0.0, 0.0], "--", lw=1.5,
                                 color="tab:orange", zorder=3)
            ax.legend([self.lane], ["lane (y on the slider)"], loc="upper left",
                      bbox_to_anchor=(1.0, 1.0), fontsize=8, frameon=False)
        self.live = _LiveFigure(fig, [] if self.lane is None else [self.lane])

    def show(self, lane_y: float | None) -> bytes:
        if self.lane is not None:
            self.lane.set_ydata([lane_y, lane_y])
        return self.live.png(None)


class Explorer:
    """An ipywidgets explorer of one crossing of ``bridge`` (default the paper's bridge).

    Parameters
    ----------
    bridge : Bridge, optional
        Default :func:`bvi_nb.paper.bridge`.
    n_modes : int
        Modes of the modal model used everywhere in the explorer.
    nodes : sequence of int
        Output nodes (default the paper's 10, 38, 59).
    dx : float
        Roughness grid [m].
    progress : bool
        Show tqdm progress bars for the Monte Carlo and the sweep.
    auto_update : bool
        Compute the first crossing on construction.
    dpi : float
        Resolution of the PNG figures shown.
    backend : {"auto", "numpy", "compiled"}
        The march of every crossing and Monte Carlo run (:func:`bvi_nb.simulate.crossing`);
        with the compiled one the speed slider redraws while it is dragged.
    static_correction : bool
        Add the quasi-static response of the modes left out to the displacements (the
        mode-acceleration method of :func:`bvi_nb.simulate.crossing`), in every crossing,
        Monte Carlo run and sweep: the modal model's DAF then tends to 1 at low speed, as
        the full FE model's does. ``False`` shows the bare modal model.

    Attributes
    ----------
    controls : dict of str to ipywidgets.Widget
        ``pavement, vehicle, mass, damping, stiffness, output, contact, speed, lane_y, seed,
        n_samples, run_monte_carlo, sweep_speeds, sweep_count, sweep_samples, run_sweep,
        run_exact_sweep``.
    vehicle_note : ipywidgets.HTML
        The line under the vehicle fields (frequency and damping ratio, or weight).
    widget : ipywidgets.Widget
        The top-level container to display.
    last_crossing : Crossing or None
        Last good single crossing: sample 0 smooth, sample 1 rough (only sample 0 for the
        smooth pavement).
    last_daf : ndarray (n_outputs,) or None
        DAF of the rough sample shown (the smooth DAF for the smooth pavement).
    last_smooth_daf : ndarray (n_outputs,) or None
    last_monte_carlo : MonteCarloResult or None
    last_fits : dict of int to DoubleLogNormal
        Fits of the last Monte Carlo per output index.
    last_sweep : SpeedSweep or None
    last_exact_sweep : ExactSDSweep or None
        Last :meth:`run_exact_sd_sweep` (:func:`bvi_nb.sweep.exact_sd_sweep`).
    last_error : str or None
        Message of the last failed action (cleared by a successful one).
    last_update_seconds : float
        Wall time of the last :meth:`update` (crossing, drawing and PNG rendering).
    last_crossing_seconds : float
        The part of it spent computing the crossing (the rest is drawing).
    last_full_redraw : bool
        Whether the last update redrew the histories' axes (new limits or legend) rather
        than only their curves over the cached axes.
    figures : dict of str to matplotlib.figure.Figure
        Last figures drawn: ``deck``, ``histories``, ``histogram``, ``sweep``.
    """

    def __init__(self, bridge=None, *, n_modes: int = 40, nodes=paper.OUTPUT_NODES,
                 dx: float = 0.05, progress: bool = True, auto_update: bool = True,
                 dpi: float = 80.0, backend: str = "auto", static_correction: bool = True):
        self.bridge = paper.bridge() if bridge is None else bridge
        self.n_modes = min(int(n_modes), self.bridge.n_dof)
        self.nodes = tuple(int(k) for k in nodes)
        self.dx = float(dx)
        self.progress = bool(progress)
        self.dpi = float(dpi)
        self.backend = march.resolve_backend(backend)
        self.static_correction = bool(static_correction)
        self.last_crossing = None
        self.last_daf = None
        self.last_smooth_daf = None
        self.last_monte_carlo = None
        self.last_fits: dict = {}
        self.last_sweep = None
        self.last_exact_sweep = None
        self.last_error: str | None = None
        self.last_update_seconds = self.last_crossing_seconds = float("nan")
        self.last_full_redraw = False
        self.figures: dict[str, Figure] = {}
        self._deck_lane = None
        self._histories: _HistoryFigure | None = None
        self._deck: _DeckFigure | None = None
        self._profile = None  # (pavement, seed, length, dx) and its rough sample
        self._hold = False
        # the user's own mass [kg], damping [kg/s], stiffness [N/m], kept while a preset shows
        self._custom = {name: float(getattr(paper.VEHICLE_II, name)) for name in _FIELDS}
        self._build()
        if auto_update:
            self.update()

    # ------------------------------------------------------------------ layout
    def _build(self) -> None:
        wide, lay = {"description_width": "110px"}, W.Layout(width="330px")
        self.controls = {**self._input_controls(wide, lay), **self._run_controls(wide, lay)}
        self._make_outputs()
        self._connect()
        self._sync_custom_fields()
        self.widget = self._layout()

    def _input_controls(self, wide: dict, lay: W.Layout) -> dict:
        """The controls of one crossing (each change recomputes it)."""
        width = float(self.bridge.width)
        field = dict(style=wide, layout=lay)
        c = {
            "pavement": W.Dropdown(options=list(PAVEMENT_OPTIONS), value="smooth",
                                   description="pavement", **field),
            "vehicle": W.Dropdown(options=list(VEHICLE_OPTIONS), value="Vehicle I",
                                  description="vehicle", **field),
            "mass": W.FloatText(value=self._custom["mass"], description="mass [kg]", **field),
            "damping": W.FloatText(value=self._custom["damping"],
                                   description="damping [kg/s]", **field),
            "stiffness": W.FloatText(value=self._custom["stiffness"],
                                     description="stiffness [N/m]", **field),
            "output": W.Dropdown(options=list(OUTPUT_OPTIONS), value="displacement",
                                 description="output", **field),
            "contact": W.Dropdown(options=[("linear (paper)", "linear"),
                                           ("lift-off", "unilateral")], value="linear",
                                  description="tyre contact", **field),
            "speed": W.FloatSlider(value=paper.SPEED, min=1.0, max=40.0, step=0.5,
                                   description="speed [m/s]", continuous_update=True, **field),
            "lane_y": W.FloatSlider(value=min(paper.LANE_Y, width) if width else 0.0,
                                    min=0.0, max=width, step=0.05, readout_format=".3f",
                                    description="lane y [m]", continuous_update=False,
                                    disabled=width == 0.0, **field),
            "seed": W.BoundedIntText(value=paper.SEED, min=0, max=2**31 - 1,
                                     description="seed", **field),
        }
        c["pavement"].add_class("bvi-pavement")
        c["vehicle"].add_class("bvi-vehicle")
        return c

    @staticmethod
    def _run_controls(wide: dict, lay: W.Layout) -> dict:
        """The controls of the Monte Carlo and speed-sweep tabs (run by their buttons)."""
        return {
            "n_samples": W.BoundedIntText(value=100, min=1, max=100000,
                                          description="samples n", style=wide, layout=lay),
            "run_monte_carlo": W.Button(description="Run Monte Carlo", button_style="primary",
                                        icon="play"),
            "sweep_speeds": W.FloatRangeSlider(value=(2.5, 40.0), min=1.0, max=60.0, step=0.5,
                                               description="speeds [m/s]",
                                               continuous_update=False, style=wide,
                                               layout=W.Layout(width="420px")),
            "sweep_count": W.BoundedIntText(value=16, min=2, max=200,
                                            description="speeds", style=wide, layout=lay),
            "sweep_samples": W.BoundedIntText(value=10, min=0, max=10000,
                                              description="samples/speed", style=wide,
                                              layout=lay),
            "run_sweep": W.Button(description="Run speed sweep", button_style="primary",
                                  icon="play"),
            "run_exact_sweep": W.Button(description="Exact SD sweep", icon="play",
                                        tooltip="peak SD from the PSD (no sampling; linear "
                                                "contact)"),
        }

    def _make_outputs(self) -> None:
        """The message lines and figure outputs of the three tabs."""
        self.message = W.HTML(value="").add_class("bvi-message")
        self.vehicle_note = W.HTML(value="").add_class("bvi-vehicle-note")
        self.daf_text = W.HTML(value="").add_class("bvi-daf")
        self.timing_text = W.HTML(value="")
        self.deck_out = W.Output().add_class("bvi-deck")
        self.history_out = W.Output().add_class("bvi-histories")
        self.mc_progress_out = W.Output()
        self.mc_out = W.Output()
        self.mc_text = W.HTML(value="Press <b>Run Monte Carlo</b> for the DAF distribution "
                                    "over n roughness samples.")
        self.sweep_progress_out = W.Output()
        self.sweep_out = W.Output()
        self.sweep_text = W.HTML(value="Press <b>Run speed sweep</b> for mean DAF against "
                                       "speed, with bars of &plusmn;2 standard errors "
                                       "(samples/speed = 0: smooth surface only).")

    def _connect(self) -> None:
        """Observers: a crossing control recomputes; the buttons run their tab."""
        c = self.controls
        for name in ("pavement", "mass", "damping", "stiffness", "output", "contact", "speed",
                     "lane_y", "seed"):
            c[name].observe(self._on_change, names="value")
        c["vehicle"].observe(self._on_vehicle, names="value")
        c["run_monte_carlo"].on_click(lambda _b: self.run_monte_carlo())
        c["run_sweep"].on_click(lambda _b: self.run_speed_sweep())
        c["run_exact_sweep"].on_click(lambda _b: self.run_exact_sd_sweep())

    def _layout(self) -> W.Widget:
        """The control panel on the left, the tabs on the right."""
        c = self.controls
        panel = W.VBox([
            W.HTML("<b>Crossing of the paper's bridge</b> "
                   f"({self.n_modes} modes"
                   + (" with the static correction)" if self.static_correction else ")")),
            c["pavement"], c["vehicle"], c["mass"], c["damping"], c["stiffness"],
            self.vehicle_note, c["output"], c["contact"], c["speed"], c["lane_y"], c["seed"],
            self.message,
        ], layout=W.Layout(min_width="340px"))
        crossing_tab = W.VBox([self.daf_text, self.timing_text, self.history_out,
                               self.deck_out])
        mc_tab = W.VBox([W.HBox([c["n_samples"], c["run_monte_carlo"]]),
                         self.mc_progress_out, self.mc_text, self.mc_out])
        sweep_tab = W.VBox([W.HBox([c["sweep_speeds"], c["sweep_count"]]),
                            W.HBox([c["sweep_samples"], c["run_sweep"],
                                    c["run_exact_sweep"]]),
                            self.sweep_progress_out, self.sweep_text, self.sweep_out])
        self.tabs = W.Tab(children=[crossing_tab, mc_tab, sweep_tab])
        self.tabs.titles = ("Crossing", "Monte Carlo", "Speed sweep")
        return W.HBox([panel, self.tabs]).add_class("bvi-explorer")

    def _ipython_display_(self):  # pragma: no cover - notebook only
        display(self.widget)

    # ------------------------------------------------------------------ vehicle fields
    def _fields(self) -> dict:
        return {name: float(self.controls[name].value) for name in _FIELDS}

    def _write_fields(self, values: dict) -> None:
        """Set the mass/damping/stiffness fields without recomputing."""
        held, self._hold = self._hold, True
        try:
            for name in _FIELDS:
                self.controls[name].value = float(values[name])
        finally:
            self._hold = held

    def _on_vehicle(self, change) -> None:
        """A preset shows its own m, c, k; leaving it restores the user's values."""
        old, new = change["old"], change["new"]
        if old not in PRESET_VEHICLES and new in PRESET_VEHICLES:
            self._custom = self._fields()
        elif old in PRESET_VEHICLES and new not in PRESET_VEHICLES:
            self._write_fields(self._custom)
        self._on_change()

    def _sync_custom_fields(self) -> None:
        """Enable the fields the vehicle uses, show a preset's values and the vehicle note."""
        vehicle = self.controls["vehicle"].value
        preset = PRESET_VEHICLES.get(vehicle)
        if preset is not None:
            self._write_fields({name: getattr(preset, name) for name in _FIELDS})
        self.controls["mass"].disabled = vehicle not in _MASS_VEHICLES
        for name in ("damping", "stiffness"):
            self.controls[name].disabled = vehicle != "custom oscillator"
        self.vehicle_note.value = self._vehicle_note()

    def _vehicle_note(self) -> str:
        """One line on the chosen vehicle: frequency and damping ratio, or its weight."""
        try:
            veh = self.vehicle()
        except ValueError:  # invalid custom fields: the error line says why
            return ""
        return f"<small>{html.escape(veh.summary())}</small>"

    # ------------------------------------------------------------------ inputs
    def state(self) -> dict:
        """The current parameters (plain Python values, SI units)."""
        c = self.controls
        return {
            "pavement": c["pavement"].value,
            "vehicle": c["vehicle"].value,
            "mass": float(c["mass"].value),
            "damping": float(c["damping"].value),
            "stiffness": float(c["stiffness"].value),
            "output": c["output"].value,
            "contact": c["contact"].value,
            "speed": float(c["speed"].value),
            "lane_y": None if self.bridge.kind == "beam" else float(c["lane_y"].value),
            "n_samples": int(c["n_samples"].value),
            "seed": int(c["seed"].value),
            "n_modes": self.n_modes,
            "nodes": self.nodes,
        }

    def vehicle(self, state: dict | None = None):
        """The vehicle object of ``state`` (default the current one); raises ValueError."""
        s = self.state() if state is None else state
        name = s["vehicle"]
        if name == "Vehicle I":
            return paper.VEHICLE_I
        if name == "Vehicle II":
            return paper.VEHICLE_II
        if name == "custom oscillator":
            return Oscillator(mass=s["mass"], damping=s["damping"], stiffness=s["stiffness"])
        if name == "moving force":
            if not np.isfinite(s["mass"]) or s["mass"] <= 0:
                raise ValueError(f"mass must be > 0 kg, got {s['mass']}")
            return MovingForce(weight=s["mass"] * GRAVITY)
        if name == "moving mass":
            return MovingMass(mass=s["mass"])
        if name == "HS20 truck":
            return hs20_truck()
        if name == "two-axle truck":
            return two_axle_truck()
        raise ValueError(f"unknown vehicle {name!r}")

    def outputs(self, state: dict | None = None) -> dict:
        """Where the crossing, the Monte Carlo and the sweeps record, as their keywords: the
        deflection at the output nodes (``nodes=``), or the bending moment [N m] there
        (``outputs=``: the beam's, or on a deck the girder's nearest each node)."""
        s = self.state() if state is None else state
        if s.get("output", "displacement") == "displacement":
            return {"nodes": self.nodes}
        chosen = []
        for k in self.nodes:
            x, y = self.bridge.node_xy(k)
            if self.bridge.kind == "beam":
                chosen.append(Output("moment", x=float(x)))
                continue
            if not self.bridge.girder_lines:
                raise ValueError("a girder moment needs a deck with girders: this one has "
                                 "none (choose output = deflection)")
            ys = np.asarray(self.bridge.y_nodes)[list(self.bridge.girder_lines)]
            line = self.bridge.girder_lines[int(np.argmin(np.abs(ys - y)))]
            chosen.append(Output("moment", line=int(line) + 1, x=float(x)))
        return {"outputs": chosen}

    def psd(self, state: dict | None = None):
        """Roughness PSD of the chosen pavement (``None`` = smooth)."""
        s = self.state() if state is None else state
        return pavement_psd(s["pavement"])

    # ------------------------------------------------------------------ messages
    def _show_error(self, action: str, exc: Exception) -> None:
        text = f"{action} failed: {exc}" if str(exc) else f"{action} failed: {type(exc).__name__}"
        self.last_error = text
        self.message.value = (f'<span style="{_ERROR_STYLE}">&#9888; {html.escape(text)}</span>'
                              "<br><i>showing the last valid result</i>")

    def _run_button(self, action: str, button, text, progress_out, work):
        """Run ``work()`` behind ``button`` (disabled meanwhile), its progress shown in
        ``progress_out``; an exception is reported in ``text`` and the error line and
        ``None`` returned."""
        button.disabled = True
        try:
            with progress_out:
                progress_out.clear_output()
                return work()
        except Exception as exc:  # reported in the UI
            self._show_error(action, exc)
            text.value = f'<span style="{_ERROR_STYLE}">{html.escape(self.last_error)}</span>'
            return None
        finally:
            button.disabled = False

    def _clear_error(self) -> None:
        self.last_error = None
        self.message.value = ""

    def _on_change(self, _change=None) -> None:
        if self._hold:
            return
        self._sync_custom_fields()
        self.update()

    def set(self, **values) -> bool:
        """Set several controls (by :attr:`controls` name) and update once.

        Returns what :meth:`update` returns. A preset vehicle (:data:`PRESET_VEHICLES`)
        fixes its mass, damping and stiffness: a different value for one of them is refused
        with a ``ValueError`` rather than silently replaced by the preset's.
        """
        unknown = sorted(set(values) - set(self.controls))
        if unknown:
            raise KeyError(f"unknown controls {unknown}; choose from {sorted(self.controls)}")
        name = values.get("vehicle", self.controls["vehicle"].value)
        preset = PRESET_VEHICLES.get(name)
        fixed = [f for f in _FIELDS if preset is not None and f in values
                 and float(values[f]) != float(getattr(preset, f))]
        if fixed:
            raise ValueError(f"{', '.join(fixed)} of {name!r} are the preset's; choose "
                             "vehicle='custom oscillator' to set them")
        self._hold = True
        try:  # the vehicle first: choosing it fills the fields, which values= may then set
            for name in sorted(values, key=lambda n: n != "vehicle"):
                self.controls[name].value = values[name]
        finally:
            self._hold = False
        self._sync_custom_fields()
        return self.update()

    # ------------------------------------------------------------------ single crossing
    def _compute(self, s: dict):
        veh = self.vehicle(s)
        psd = self.psd(s)
        self.bridge.check_lane(0.0 if s["lane_y"] is None else s["lane_y"])
        kwargs = dict(speed=s["speed"], lane_y=s["lane_y"], n_modes=self.n_modes,
                      contact=s.get("contact", "linear"), backend=self.backend,
                      static_correction=self.static_correction, **self.outputs(s))
        if psd is None:
            res = simulate.crossing(self.bridge, veh, **kwargs)
            return res, res.daf()[0], res.daf()[0]
        # as montecarlo.run: profile sample 0 of the seed over the path, dt for the PSD cut-off
        # the road from the rearmost wheel's start (multi-axle vehicles start behind x = 0)
        length = simulate.path_length(self.bridge, veh, lane_y=s["lane_y"])
        key = (s["pavement"], s["seed"], length, self.dx)  # a speed does not change it
        if self._profile is None or self._profile[0] != key:
            self._profile = key, roughness.sample(psd, length=length, dx=self.dx,
                                                  n_samples=1, seed=s["seed"])
        rough = self._profile[1]
        both = roughness.Profiles(
            rough.x, np.vstack([np.zeros_like(rough.elevation), rough.elevation]),
            np.vstack([np.zeros_like(rough.slope), rough.slope]), f_max=rough.f_max)
        dt = simulate.default_dt(self.bridge, veh, speed=s["speed"], lane_y=s["lane_y"],
                                 f_road=psd.f_max)
        res = simulate.crossing(self.bridge, veh, profile=both, dt=dt, **kwargs)
        daf = res.daf()
        return res, daf[1], daf[0]

    def update(self) -> bool:
        """Recompute the single crossing and redraw; return False (and show why) on error."""
        t0 = time.perf_counter()
        s = self.state()
        try:
            res, daf, smooth_daf = self._compute(s)
        except Exception as exc:  # any failure is reported in the UI
            self._show_error("crossing", exc)
            return False
        self.last_crossing, self.last_daf, self.last_smooth_daf = res, daf, smooth_daf
        self.last_crossing_seconds = time.perf_counter() - t0
        self._clear_error()
        self._draw_crossing(s)
        self.last_update_seconds = time.perf_counter() - t0
        self.timing_text.value = (f"<small>{res.t.size} time steps, dt = {res.dt * 1e3:.3f} ms,"
                                  f" updated in {self.last_update_seconds:.2f} s</small>")
        return True

    def _daf_line(self, s: dict) -> str:
        what = "DAF" if s.get("output", "displacement") == "displacement" else "moment DAF"
        head = f"{what} at node " + " / ".join(str(k) for k in self.nodes)
        smooth = " / ".join(f"{d:.3f}" for d in self.last_smooth_daf)
        line = f"<b>{head}</b>: smooth {smooth}"
        if s["pavement"] != "smooth":
            rough = " / ".join(f"{d:.3f}" for d in self.last_daf)
            line += f"; {html.escape(_label_of(s['pavement']))} sample #0: <b>{rough}</b>"
        return line + f" &nbsp; ({html.escape(s['vehicle'])}, v = {s['speed']:g} m/s)"

    def _draw_crossing(self, s: dict) -> None:
        """Redraw the crossing tab: new data on the kept figures (:class:`_LiveFigure`)."""
        res = self.last_crossing
        self.daf_text.value = self._daf_line(s)
        quantity = s.get("output", "displacement")
        if self._histories is None or self._histories.key != (tuple(res.output_labels),
                                                               quantity):
            self._histories = _HistoryFigure(res.output_labels, self.dpi, quantity)
            self.figures["histories"] = self._histories.live.fig
        rough = f"{_label_of(s['pavement'])}, sample #0" if res.n_samples > 1 else None
        before = self._histories.live.full_draws
        self._show_png(self.history_out, self._histories.show(res, rough),
                       self._histories.live.fig)
        self.last_full_redraw = self._histories.live.full_draws > before
        fresh = self._deck is None
        if fresh:
            self._deck = _DeckFigure(self.bridge, self.nodes, self.dpi)
            self.figures["deck"] = self._deck.live.fig
        if fresh or self._deck_lane != s["lane_y"]:  # the deck only depends on the lane
            self._show_png(self.deck_out, self._deck.show(s["lane_y"]), self._deck.live.fig)
            self._deck_lane = s["lane_y"]

    def _show(self, out: W.Output, fig: Figure) -> None:
        """Render ``fig`` to PNG (any matplotlib backend) and show it in ``out``."""
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=self.dpi, pil_kwargs={"compress_level": 1})
        self._show_png(out, buf.getvalue(), fig)

    def _show_png(self, out: W.Output, data: bytes, fig: Figure) -> None:
        """Make the PNG ``data`` of ``fig`` the content of ``out``.

        The PNG is set as the widget's ``outputs`` state, not displayed inside ``with out``:
        a display message would land in the calling cell's own outputs wherever no widget
        front end routes it (plain kernels, notebook tests), so a cell that calls
        :meth:`set` would show every redraw.
        """
        png = base64.b64encode(data).decode("ascii")
        width, height = (fig.get_size_inches() * self.dpi).round().astype(int)
        out.outputs = ({"output_type": "display_data", "metadata": {},
                        "data": {"image/png": png,
                                 "text/plain": f"<Figure {width}x{height} px>"}},)

    # ------------------------------------------------------------------ Monte Carlo
    def monte_carlo_kwargs(self, state: dict | None = None) -> dict:
        """Arguments of the :func:`bvi_nb.montecarlo.run` call made by the button."""
        s = self.state() if state is None else state
        n = s["n_samples"]
        return dict(n_samples=n, seed=s["seed"], speed=s["speed"], lane_y=s["lane_y"],
                    **self.outputs(s), n_modes=self.n_modes, dx=self.dx,
                    contact=s.get("contact", "linear"), backend=self.backend,
                    static_correction=self.static_correction,
                    # about 10 progress steps; results do not depend on the chunk size
                    chunk_size=max(25, -(-n // 10)))

    def run_monte_carlo(self) -> bool:
        """Run the Monte Carlo for the current inputs and draw the DAF histograms + fits."""
        s = self.state()

        def work():
            veh, psd = self.vehicle(s), self.psd(s)
            if psd is None:
                raise ValueError("the smooth pavement has no randomness: choose a rough one")
            self.mc_text.value = f"running {s['n_samples']} samples ..."
            return montecarlo.run(self.bridge, veh, psd, progress=self.progress,
                                  **self.monte_carlo_kwargs(s))

        res = self._run_button("Monte Carlo", self.controls["run_monte_carlo"], self.mc_text,
                               self.mc_progress_out, work)
        if res is None:
            return False
        self.last_monte_carlo = res
        self._clear_error()
        self.last_fits = fits = _fit_mixtures(res.daf)
        label = _label_of(s["pavement"])
        means = " / ".join(f"{d:.3f}" for d in res.daf_mean())
        note = "" if fits else (f" (no fit: needs >= {fitting.MIN_SAMPLES_MIXTURE} "
                                "distinct samples)")
        self.mc_text.value = (f"<b>{label}</b>, {s['vehicle']}, v = {s['speed']:g} m/s, "
                              f"n = {res.n_samples}, seed {s['seed']}: mean DAF "
                              f"{means}; smooth "
                              + " / ".join(f"{d:.3f}" for d in res.smooth_daf) + note)
        self._draw_histograms(label, res, fits)
        return True

    def _draw_histograms(self, label: str, res, fits: dict) -> None:
        fig = Figure(figsize=(12, 3.4))  # fixed margins: constrained layout costs 0.3 s here
        fig.subplots_adjust(left=0.06, right=0.99, bottom=0.15, top=0.85, wspace=0.2)
        axes = fig.subplots(1, res.daf.shape[1], squeeze=False)
        plots.plot_daf_histograms({label: res}, {(label, o): f for o, f in fits.items()},
                                  axes=axes, bins=min(40, max(5, res.n_samples // 5)))
        self.figures["histogram"] = fig
        self._show(self.mc_out, fig)

    # ------------------------------------------------------------------ speed sweep
    def sweep_speeds(self) -> np.ndarray:
        """The speeds [m/s] of the sweep controls (evenly spaced)."""
        lo, hi = self.controls["sweep_speeds"].value
        return np.linspace(lo, hi, int(self.controls["sweep_count"].value))

    def run_speed_sweep(self) -> bool:
        """Run :func:`bvi_nb.sweep.speed_sweep` for the current vehicle and pavement."""
        s = self.state()

        def work():
            veh, psd = self.vehicle(s), self.psd(s)
            n = int(self.controls["sweep_samples"].value) if psd is not None else 0
            self.sweep_text.value = "sweeping ..."
            return sweep.speed_sweep(self.bridge, veh, psd, self.sweep_speeds(), n_samples=n,
                                     seed=s["seed"], n_modes=self.n_modes, **self.outputs(s),
                                     lane_y=s["lane_y"], dx=self.dx, progress=self.progress,
                                     static_correction=self.static_correction)

        res = self._run_button("speed sweep", self.controls["run_sweep"], self.sweep_text,
                               self.sweep_progress_out, work)
        if res is None:
            return False
        self.last_sweep = res
        self._clear_error()
        table = res.table()
        self.sweep_text.value = html.escape(f"{s['vehicle']}, {_label_of(s['pavement'])}: "
                                            f"{table.caption()}; {table.peaks()[0]}")
        self._show_sweep("sweep", plots.plot_speed_sweep, res, s)
        return True

    def run_exact_sd_sweep(self) -> bool:
        """Peak exact SD against speed (:func:`bvi_nb.sweep.exact_sd_sweep`): no sampling,
        one set of harmonic marches per speed; linear contact and a rough pavement only."""
        s = self.state()

        def work():
            veh, psd = self.vehicle(s), self.psd(s)
            if psd is None:
                raise ValueError("the smooth pavement has no randomness: choose a rough one")
            if s.get("contact", "linear") != "linear":
                raise ValueError("the exact SD needs contact='linear' (superposition of "
                                 "responses); choose the linear contact")
            self.sweep_text.value = "exact SD sweep ..."
            return sweep.exact_sd_sweep(self.bridge, veh, psd, self.sweep_speeds(),
                                        n_modes=self.n_modes, **self.outputs(s),
                                        lane_y=s["lane_y"], dx=self.dx,
                                        static_correction=self.static_correction)

        res = self._run_button("exact SD sweep", self.controls["run_exact_sweep"],
                               self.sweep_text, self.sweep_progress_out, work)
        if res is None:
            return False
        self.last_exact_sweep = res
        self._clear_error()
        o = int(np.argmax(res.std_peak_ratio.max(axis=0)))
        k = int(np.argmax(res.std_peak_ratio[:, o]))
        self.sweep_text.value = (
            f"{s['vehicle']}, {_label_of(s['pavement'])}: largest peak SD "
            f"{res.std_peak_ratio[k, o]:.3f} of the static peak at {res.output_labels[o]}, "
            f"v = {res.speeds[k]:g} m/s ({int(res.n_marches.sum())} marches, no sampling)")
        self._show_sweep("exact_sweep", plots.plot_exact_sd_sweep, res, s)
        return True

    def _show_sweep(self, key: str, plot, res, s: dict) -> None:
        """Draw a sweep result with ``plot`` into the sweep tab, kept as ``figures[key]``."""
        fig = Figure(figsize=(9, 4.2), layout="constrained")
        plot(res, ax=fig.subplots(), title=f"{s['vehicle']}, {_label_of(s['pavement'])}")
        self.figures[key] = fig
        self._show(self.sweep_out, fig)
