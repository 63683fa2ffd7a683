"""The interactive page on Panel: the same object in a Jupyter notebook and served (``hemospice serve``).

    import generator as hs, panel as pn
    pn.extension()
    hs.explore("physiological")          # a Panel layout: the last value of a cell shows it

How it works (docs/serve.md). A control's change makes a model (``settings.model_of``; a value the
model refuses is a message on the page) and submits it to the page's ``Runner``, which cancels the
stale job and simulates on its own threads; their ``Update``s wait in a queue that a periodic
callback of the page (every ``POLL_MS``) drains on the page's own thread, where the figures change.
The first beat is drawn as "transient", each run of the steady solve as it ends, then the steady
state; the baseline (the model unchanged) is drawn dashed under it. The page reads no path from the
browser: the downloads are made in private folders from the solution shown.
"""

from __future__ import annotations

import html
import io
import queue
import time

import numpy as np
import panel as pn
from bokeh.models import ColumnDataSource
from bokeh.palettes import Category10_10
from bokeh.plotting import figure

from generator.app import numbers, runner, settings
from generator.errors import HemospiceError

POLL_MS = 50
DRAW_POINTS = 600  # instants a drawn beat has (1.4 ms apart in a beat of 0.82 s)
DEFAULT_SITES = ("left_ventricle", "asc_aorta", "r_radial", "r_femoral")
STAGE_TEXT = {"transient": "first beat after the change (transient, not yet steady)",
              "run": "converging to the periodic steady state", "steady": "periodic steady state",
              "error": "not simulated", "running": "running"}


def _figure(title: str, x: str, y: str, height: int = 260):
    f = figure(title=title, height=height, sizing_mode="stretch_width", x_axis_label=x, y_axis_label=y,
               toolbar_location="right", tools="pan,wheel_zoom,box_zoom,reset,save")
    f.title.text_font_size = "11pt"
    return f


class Explorer:
    """One page: its controls, figures, numbers, downloads and ``Runner``."""

    def __init__(self, model_name: str = "physiological"):
        self.base = settings.base_model(model_name)
        self.updates: queue.Queue = queue.Queue()
        self.runner = runner.Runner(self.updates.put)
        self.shown: runner.Update | None = None  # the steady result shown (its downloads)
        self.baseline: runner.Update | None = None
        self.submitted_at: dict[int, float] = {}
        self.times: dict[str, float] = {}
        self._quiet = False  # True while the controls are set by the page itself
        self._controls()
        self._figures()
        self._layout()
        self._submit(self.base)

    # --- controls ------------------------------------------------------------------

    def _controls(self) -> None:
        w = pn.widgets
        d = settings.defaults(self.base)
        self.model_select = w.Select(name="model", options=list(settings.MODELS), value=self.base.variant.name)
        self.heart_rate = w.EditableFloatSlider(name="heart rate (beats per minute)", start=30, end=210, step=1,
                                                value=d.heart_rate_bpm)
        self.stiffness = w.EditableFloatSlider(name="aortic stiffness (x Young's modulus of the aorta)", start=0.5,
                                               end=4.0, step=0.1, value=1.0)
        self.stenosis_vessel = w.Select(name="stenosis: vessel", options=settings.stenosis_vessels(self.base),
                                        value=settings.NONE)
        self.stenosis_percent = w.EditableFloatSlider(name="stenosis: area reduction (%)", start=0, end=95, step=5,
                                                      value=0.0)
        self.valve = w.Select(name="valve lesion: valve", options=settings.valves(), value=settings.NONE)
        self.lesion = w.RadioButtonGroup(name="lesion", options=list(settings.VALVE_LESIONS), value="stenosis")
        self.valve_r = w.FloatInput(name="lesion: resistance (Pa s/ml; stenosis in series, regurgitation: leak)",
                                    value=settings.LESION_DEFAULT_PA_S_PER_ML["stenosis"], start=0.01, end=1e6)
        self.peripheral = w.EditableFloatSlider(name="peripheral resistance (x)", start=0.3, end=3.0, step=0.05,
                                                value=1.0)
        self.contractility = w.EditableFloatSlider(name="left ventricular contractility (x Ees)", start=0.3,
                                                   end=2.5, step=0.05, value=1.0)
        self.contractility_note = pn.pane.Markdown("", styles={"font-size": "9pt", "color": "#555"})
        self.sites = w.MultiChoice(name="pressures at", options=[], value=[])
        self.reset = w.Button(name="reset to the model", button_type="default")
        self.reset.on_click(lambda event: self._reset())
        for c in (self.heart_rate, self.stiffness, self.stenosis_vessel, self.stenosis_percent, self.valve,
                  self.valve_r, self.peripheral, self.contractility):
            c.param.watch(self._changed, "value")
        for key, c in vars(self).copy().items():  # a class to find each control by (the browser test)
            if isinstance(c, pn.widgets.Widget):
                c.css_classes = [*c.css_classes, f"hs-{key.replace('_', '-')}"]
        self.lesion.param.watch(self._lesion_changed, "value")
        self.model_select.param.watch(self._model_changed, "value")
        self.sites.param.watch(lambda event: self._redraw(), "value")
        self._contractility_for(self.base)

    def _contractility_for(self, base) -> None:
        on = settings.has_contractility(base)
        self.contractility.disabled = not on
        self.contractility_note.object = "" if on else settings.CONTRACTILITY_NOTE

    def settings(self) -> settings.Settings:
        return settings.Settings(self.heart_rate.value, self.stiffness.value, self.stenosis_vessel.value,
                                 self.stenosis_percent.value, self.valve.value, self.lesion.value,
                                 self.valve_r.value, self.peripheral.value, self.contractility.value)

    def _set_controls(self, s: settings.Settings) -> None:
        self._quiet = True
        try:
            self.heart_rate.value, self.stiffness.value = s.heart_rate_bpm, s.stiffness_factor
            self.stenosis_vessel.options = settings.stenosis_vessels(self.base)
            self.stenosis_vessel.value, self.stenosis_percent.value = s.stenosis_vessel, s.stenosis_percent
            self.valve.value, self.lesion.value, self.valve_r.value = s.valve, s.valve_lesion, s.valve_resistance_pa_s_per_ml
            self.peripheral.value, self.contractility.value = s.peripheral_resistance_factor, s.contractility_factor
        finally:
            self._quiet = False

    def _lesion_changed(self, event) -> None:
        """Another lesion: its own default severity, then one run (not one for each of the two values)."""
        if self._quiet:
            return
        self._quiet = True
        try:
            self.valve_r.value = settings.LESION_DEFAULT_PA_S_PER_ML[event.new]
        finally:
            self._quiet = False
        self._changed(event)

    def _reset(self) -> None:
        self._set_controls(settings.defaults(self.base))
        self._changed(None)

    def _model_changed(self, event) -> None:
        try:
            self.base = settings.base_model(event.new)
        except HemospiceError as exc:
            return self._message(str(exc))
        self.baseline = self.shown = None
        self._contractility_for(self.base)
        self._set_controls(settings.defaults(self.base))
        self._submit(self.base)

    def _changed(self, event) -> None:
        if self._quiet:
            return
        try:
            model = settings.model_of(self.base, self.settings())
        except HemospiceError as exc:  # a value the model refuses: said on the page, nothing run
            self.runner.cancel()
            self._message(str(exc))
            self._status("error", "")
            return
        self._submit(model)

    def _submit(self, model) -> None:
        self._message("")
        start = dict(self.shown.solution.final_state) if self.shown is not None else None
        generation = self.runner.submit(model, start)
        self.submitted_at[generation] = time.monotonic()
        self.generation, self.submitted = generation, model  # the model of the newest job
        self.times = {}
        self._status("running", "")
        self.downloads_enabled(False)

    # --- figures and numbers --------------------------------------------------------

    def _figures(self) -> None:
        self.pressure_fig = _figure("pressures (dashed: baseline)", "time in the beat (s)", "pressure (mmHg)", 300)
        self.flow_fig = _figure("aortic valve flow", "time in the beat (s)", "flow (ml/s)")
        self.pv_fig = _figure("left ventricle: pressure-volume loop", "stressed volume (ml)", "pressure (mmHg)")
        empty = {"xs": [], "ys": [], "color": [], "label": []}
        self.p_src, self.p_base = ColumnDataSource(dict(empty)), ColumnDataSource(dict(empty))
        self.pressure_fig.multi_line("xs", "ys", color="color", source=self.p_base, line_dash="dashed", alpha=0.5,
                                     line_width=1.2)
        self.pressure_fig.multi_line("xs", "ys", color="color", legend_field="label", source=self.p_src, line_width=2)
        self.pressure_fig.legend.location, self.pressure_fig.legend.label_text_font_size = "top_right", "8pt"
        self.f_src, self.f_base = ColumnDataSource({"x": [], "y": []}), ColumnDataSource({"x": [], "y": []})
        self.flow_fig.line("x", "y", source=self.f_base, color="gray", line_dash="dashed", legend_label="baseline")
        self.flow_fig.line("x", "y", source=self.f_src, color=Category10_10[3], line_width=2, legend_label="shown")
        self.pv_src, self.pv_base = ColumnDataSource({"x": [], "y": []}), ColumnDataSource({"x": [], "y": []})
        self.pv_fig.line("x", "y", source=self.pv_base, color="gray", line_dash="dashed", legend_label="baseline")
        self.pv_fig.line("x", "y", source=self.pv_src, color=Category10_10[0], line_width=2, legend_label="shown")
        for f in (self.flow_fig, self.pv_fig):
            f.legend.label_text_font_size = "8pt"
        self.numbers = pn.pane.HTML(numbers.table_html(self.base.variant.name, None, None), sizing_mode="stretch_width")
        self.status = pn.pane.HTML("", sizing_mode="stretch_width")
        self.alert = pn.pane.Alert("", alert_type="danger", visible=False, sizing_mode="stretch_width")
        self.results_download = pn.widgets.FileDownload(callback=self._results_file, filename="hemospice_results.zip",
                                                        label="results set (zip)", button_type="primary", disabled=True)
        self.deck_download = pn.widgets.FileDownload(callback=self._deck_file, filename="hemospice_deck.zip",
                                                     label="SPICE deck (zip, with diodes.lib)", disabled=True)

    def downloads_enabled(self, on: bool) -> None:
        self.results_download.disabled = self.deck_download.disabled = not on

    def _results_file(self):
        if self.shown is None:
            return None
        return io.BytesIO(runner.results_zip(self.shown.solution))

    def _deck_file(self):
        if self.shown is None:
            return None
        return io.BytesIO(runner.deck_zip(self.shown.solution))

    def _layout(self) -> None:
        controls = pn.Column(
            "### Model", self.model_select, "### Heart and vessels", self.heart_rate, self.stiffness,
            self.peripheral, self.contractility, self.contractility_note, "### Stenosis", self.stenosis_vessel,
            self.stenosis_percent, "### Valve lesion", self.valve, self.lesion, self.valve_r,
            "### Show", self.sites, self.reset, "### Download what is shown", self.results_download,
            self.deck_download, width=330)
        figures = pn.Column(pn.Row(self.status), self.alert, pn.pane.Bokeh(self.pressure_fig),
                            pn.Row(pn.pane.Bokeh(self.flow_fig), pn.pane.Bokeh(self.pv_fig)),
                            "### Key numbers against their reference bands", self.numbers, sizing_mode="stretch_width")
        title = pn.pane.Markdown("## hemospice: the circulation as a SPICE circuit\nChange a control: the first "
                                 "beat after the change is drawn at once (transient), then the periodic steady state.")
        self.layout = pn.Column(title, pn.Row(controls, figures, sizing_mode="stretch_width"),
                                sizing_mode="stretch_width")
        self.callback = pn.state.add_periodic_callback(self.poll, period=POLL_MS)

    def _message(self, text: str) -> None:
        self.alert.object = f"<div id='hs-message'>{html.escape(text)}</div>" if text else ""
        self.alert.visible = bool(text)

    def _status(self, stage: str, detail: str) -> None:
        running = stage in ("running", "transient", "run")
        t = self.times
        attrs = " ".join(f"data-{k.replace('_', '-')}='{v:.3f}'" for k, v in t.items())
        # a still mark, not an animated spinner: a spinner's repainting took a core of this 2-core machine
        # in headless Chromium (the steady state drawn after 9.7 s with it, 4.4 s without)
        color = "#b26a00" if running else "#c62828" if stage == "error" else "#1a7f37"
        self.status.object = (f"<span id='hs-status' data-generation='{self.generation}' data-stage='{stage}' {attrs}>"
                              f"<span style='color:{color}'>&#9679;</span> "
                              f"<b>{'running: ' if running else ''}{STAGE_TEXT[stage]}</b> {detail}</span>")

    def poll(self) -> None:
        """Apply the queued updates of the current job (on the page's thread)."""
        latest = None
        while True:
            try:
                u = self.updates.get_nowait()
            except queue.Empty:
                break
            if u.generation == self.generation:
                latest = u if latest is None or STAGE_ORDER[u.stage] >= STAGE_ORDER[latest.stage] else latest
        if latest is not None:
            self.apply(latest)

    def apply(self, u: runner.Update) -> None:
        since = time.monotonic() - self.submitted_at.get(u.generation, time.monotonic())
        if u.stage == "error":
            self._message(u.message)
            self._status("error", "")
            return
        key = {"transient": "first_beat_s", "run": "first_beat_s", "steady": "steady_s"}[u.stage]
        self.times.setdefault(key, since)
        if u.stage == "steady":
            self.times.setdefault("first_beat_s", since)
            self.shown = u
            if self.baseline is None or self.baseline.solution.model.variant is not u.solution.model.variant:
                self.baseline = u
            self.downloads_enabled(True)
        self.current = u
        self._redraw()
        detail = (f"(run {u.run} of the steady solve)" if u.stage == "run" else
                  f"after {u.solution.summary['beats_simulated']} beats in {u.elapsed_s:.2f} s; "
                  f"{'; '.join(u.solution.model.changes) or 'the model unchanged'}" if u.stage == "steady" else
                  f"in {u.elapsed_s:.2f} s")
        self._status(u.stage, detail)

    def _redraw(self) -> None:
        u = getattr(self, "current", None)
        if u is None:
            return
        beat, base = u.beat, self.baseline.beat if self.baseline is not None else None
        sites = [s for s in beat.sites()]
        if not self.sites.options or set(self.sites.options) != set(sites):
            self.sites.options = sites
            self.sites.value = [s for s in DEFAULT_SITES if s in sites]
        chosen = [s for s in self.sites.value if s in sites]
        colors = [Category10_10[i % 10] for i in range(len(chosen))]
        self._draw(beat, chosen, colors, self.p_src, self.f_src, self.pv_src)
        if base is not None:
            on = [(s, c) for s, c in zip(chosen, colors) if s in base.sites()]
            self._draw(base, [s for s, _ in on], [c for _, c in on], self.p_base, self.f_base, self.pv_base)
        summary = u.solution.summary if u.solution is not None else None
        baseline = self.baseline.solution.summary if self.baseline is not None else None
        self.numbers.object = numbers.table_html(self.base.variant.name, summary, baseline)

    @staticmethod
    def _draw(beat: runner.Beat, sites, colors, pressures, flow, pv) -> None:
        """A beat into the figures' sources, on DRAW_POINTS instants (the simulator's own points are
        thousands a beat: sent to the browser and drawn each time, they slowed the page)."""
        t = np.linspace(beat.time_s[0], beat.time_s[-1], DRAW_POINTS)

        def on(y):
            return np.interp(t, beat.time_s, y)

        pressures.data = {"xs": [t] * len(sites), "ys": [on(beat.pressure_mmhg(s)) for s in sites],
                          "color": list(colors), "label": list(sites)}
        flow.data = {"x": t, "y": on(beat.aortic_flow_ml_s())}
        pv.data = {"x": on(beat.lv_volume_ml()), "y": on(beat.pressure_mmhg("left_ventricle"))}

    def close(self) -> None:
        self.runner.cancel()
        self.callback.stop()


STAGE_ORDER = {"transient": 0, "run": 1, "steady": 2, "error": 3}


def explorer(model_name: str = "physiological") -> pn.viewable.Viewable:
    """The interactive page of ``model_name`` (``paper`` or ``physiological``) as a Panel layout."""
    page = Explorer(model_name)
    try:
        pn.state.on_session_destroyed(lambda context: page.close())
    except Exception:  # a notebook has no session to end
        pass
    page.layout.explorer = page  # the page object behind the layout (tests, a notebook's own use)
    return page.layout
