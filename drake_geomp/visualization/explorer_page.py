"""The explorer's page: a Bokeh document with Drake's Meshcat view of the robot beside the shape-space views,
the readouts, the constraint status and the controls, every one linked to the ``Explorer``'s state.

Python callbacks on the server's thread do the quick work at once (pose the robot, move the dots, redraw
the gait's loop); the measurements of a new gait run on the ``explorer_worker`` thread and arrive stage by
stage. Each control and source has a ``name`` (``Bokeh.documents[0].get_model_by_name``), for tests and
the benchmark.
"""

from __future__ import annotations

import functools
import time

import numpy as np
from bokeh.layouts import column, gridplot, row
from bokeh.models import Button, Div, RadioButtonGroup, Range1d, Select, Slider, TabPanel, Tabs

from ..mechanics.system_config import COMPONENT_LABELS
from . import explorer_html as text
from .explorer import LOOP_POINTS, MAX_AMPLITUDE, loop_phases
from .explorer_echoes import Echoes
from .explorer_fields import plane_choices, plane_extent, shape_plane
from .explorer_plots import (
    ShapeView,
    convergence_plot,
    cycle_data,
    cycle_plot,
    gait_curve_data,
    held,
    loop_points_data,
    plan_path_data,
    predictions_data,
    world_path_data,
    world_plot,
    world_points,
)
from .explorer_readouts import OPTIMAL, ORIGINAL
from .explorer_worker import Request, Worker

TICK_MS = 50
# The controls that follow the pose are sent this long after it: the robot's pose and the plots reach the
# browser first (a dozen slider widgets take it longer to redraw than the plots).
CONTROLS_DELAY_MS = 60
FRAMES = (ORIGINAL, OPTIMAL)


class ExplorerPage:
    """One browser session's document, driving the shared ``Explorer``."""

    def __init__(self, explorer, doc, meshcat_url: str, source: str = "", families=None, plans=None):
        from bokeh.models import ColumnDataSource

        self.x, self.doc, self.meshcat_url = explorer, doc, meshcat_url
        self.system = system = explorer.system
        self.labels = COMPONENT_LABELS[system.config.group]
        self.source_text, self.families, self.plans = source, dict(families or {}), dict(plans or {})
        self.frame = ORIGINAL
        self.fields = {}  # frame -> (plane, FieldGrid)
        self.plane = shape_plane(system, explorer.gait)
        self.extent = plane_extent(system, explorer.gait, self.plane)
        self.echoes = Echoes()  # the page's own changes of its controls
        self._controls_due = False  # the controls' update is scheduled
        self.last_pose_s = 0.0  # server time of the last pose update [s]
        self._seen = 0  # optimisation evaluations already plotted
        self._last_tick = time.monotonic()
        self.plan_play = None  # (plan, start time) while a plan plays
        self.gait_source = ColumnDataSource(gait_curve_data(self.plane, explorer.gait), name="gait curve")
        self.loop_source = ColumnDataSource(loop_points_data(self.plane, explorer.gait, loop_phases()), name="loop points")
        self.dot_source = ColumnDataSource({"x": [0.0], "y": [0.0]}, name="shape dot")
        self._build()
        self.worker = Worker(explorer.source, lambda: self.x.generation, self._post)
        doc.add_root(self.layout)
        doc.title = f"drake-geomp explore {system.name}"
        doc.add_periodic_callback(self._tick, TICK_MS)
        doc.on_session_destroyed(lambda _ctx: self.worker.close())
        self._gait_changed(view=True)

    # ------------------------------------------------------------------ layout
    def _build(self) -> None:
        system, x = self.system, self.x
        lo, hi = system.shape_box
        self.shape_sliders = []
        for i, name in enumerate(system.shape_names):
            a, b = (float(lo[i]), float(hi[i])) if np.isfinite(lo[i]) and np.isfinite(hi[i]) else (-np.pi, np.pi)
            s = Slider(start=a, end=b, step=1e-3, value=float(np.clip(x.shape[i], a, b)), title=f"{name} [rad]",
                       width=245, name=f"shape {name}", format="0.000")
            s.on_change("value", functools.partial(self._on_shape, i))
            self.shape_sliders.append(s)
        self.phase_slider = Slider(start=0.0, end=2 * np.pi, step=1e-3, value=0.0, title="gait phase [rad]",
                                   width=245, name="phase", format="0.000")
        self.phase_slider.on_change("value", self._on_phase)
        self.harmonics = []
        for k in range(x.gait.order):
            amp = Slider(start=0.0, end=MAX_AMPLITUDE, step=1e-3, value=1.0, width=245, format="0.000",
                         title=f"harmonic {k + 1}: amplitude (times the base gait's)", name=f"amplitude {k + 1}")
            off = Slider(start=-np.pi, end=np.pi, step=1e-3, value=0.0, width=245, format="0.000",
                         title=f"harmonic {k + 1}: phase offset [rad]", name=f"phase offset {k + 1}")
            amp.on_change("value", functools.partial(self._on_harmonic, k, "amplitude"))
            off.on_change("value", functools.partial(self._on_harmonic, k, "offset"))
            self.harmonics += [amp, off]
        play, pause = Button(label="Play", name="play", width=80), Button(label="Pause", name="pause", width=80)
        play.on_click(lambda: self._set_playing(True))
        pause.on_click(lambda: self._set_playing(False))
        tabs = Tabs(tabs=[TabPanel(child=column(self.shape_sliders), title="shape variables"),
                        TabPanel(child=column(self.harmonics), title="gait harmonics")], width=260)
        controls = column(Div(text="<b>pose and gait</b>"), self.phase_slider, row(play, pause), tabs, width=265)

        self.frame_toggle = RadioButtonGroup(labels=["original body frame", "optimal coordinates"], active=0,
                                             name="frame", width=300)
        self.frame_toggle.on_change("active", self._on_frame)
        self.plane_select = Select(title=f"plane of shape space: {self.plane.name}", value=plane_choices(system)[0],
                                   name="plane",
                                   options=plane_choices(system), width=300, visible=system.n > 2)
        self.plane_select.on_change("value", self._on_plane)
        buttons = []
        for label, name, kind, fn in (("Optimise", "optimise", "success", self._on_optimise),
                                      ("Stop", "stop", "warning", self.x.stop_optimisation),
                                      ("Save gait", "save", "primary", self._on_save),
                                      ("Quit", "quit", "danger", self._on_quit)):
            b = Button(label=label, name=name, button_type=kind, width=100)
            b.on_click(fn)
            buttons.append(b)
        self.family_select = Select(title="published gait families", name="family", width=300,
                                    options=["(none)"] + list(self.families), value="(none)",
                                    visible=bool(self.families))
        self.family_select.on_change("value", self._on_family)
        self.plan_select = Select(title="plans", name="plan", width=220, options=list(self.plans),
                                  value=next(iter(self.plans), ""), visible=bool(self.plans))
        play_plan = Button(label="Play plan", name="play plan", width=80, visible=bool(self.plans))
        play_plan.on_click(self._on_play_plan)
        # Fixed sizes: a Div whose text changes then needs no new layout of the page.
        self.connection_div = Div(text="", width=430, height=40 + 19 * system.n, name="connection")
        meshcat = Div(text=f"<iframe src='{self.meshcat_url}' style='width:430px;height:360px;border:1px solid "
                           f"#ccc' title='robot (Drake Meshcat)'></iframe>", width=432, height=364, name="robot view")
        middle = column(meshcat, row(buttons), self.frame_toggle, self.plane_select, self.family_select,
                        row(self.plan_select, play_plan), self.connection_div, width=440)

        size = (300, 275)
        (lo, hi), self.x_range, self.y_range = self.extent, Range1d(0, 1), Range1d(0, 1)
        self.views = [
            ShapeView(title, self.plane.labels, k, self.gait_source, self.loop_source, self.dot_source, size,
                      self.x_range, self.y_range)
            for k, title in ((0, f"{self.labels[0]}: -A field, D(-A)"),
                             (1, f"{self.labels[1]}: -A field, D(-A)"),
                             (2, f"{self.labels[2]}: -A field, D(-A)"),
                             (None, "metric: unit-cost velocities"))]
        for v in self.views:
            v.figure.legend.visible = v is self.views[0]
        self.constraints_div = Div(text="", width=600, height=120, name="constraints")
        views = column(gridplot([[v.figure for v in self.views[:2]], [v.figure for v in self.views[2:]]],
                                toolbar_location=None), self.constraints_div)

        units = text.units(system)["displacement"]
        self.cycle, self.cycle_sources, self.cycle_marker = cycle_plot(self.labels, " / ".join(
            f"{a}: {b}" for a, b in zip(self.labels, units)), size=(400, 290))
        self.world, self.world_sources = world_plot(system.planar, size=(400, 240))
        self.convergence, self.convergence_source = convergence_plot(size=(400, 200))
        self.readout_div = Div(text="", width=400, height=230, name="readouts")
        right = column(self.cycle, self.readout_div, self.world, self.convergence, width=405)
        self.status_div = Div(text="", width=1700, height=24, name="status")
        self.layout = column(self.status_div, row(controls, middle, views, right))
        self.loop_source.on_change("data", self._on_drag)

    # ------------------------------------------------------------------ quick updates
    def _refresh_pose(self) -> None:
        with held(self.doc):
            self._pose_update()

    def _pose_update(self) -> None:
        start, x = time.perf_counter(), self.x
        r = x.draw_pose()
        z = self.plane.to_plane(r)[0]
        self.dot_source.data = {"x": [float(z[0])], "y": [float(z[1])]}
        self.cycle_marker.location = x.phase if x.mode == "gait" else 0.0
        _, g = x.pose_now()
        px, py, _, _ = world_points(self.system.planar, g[None])
        self.world_sources["now"].data = {"x": px.tolist(), "y": py.tolist()}
        self.last_pose_s = time.perf_counter() - start
        if not self._controls_due:  # once per burst of moves: the robot and plots are not held up by them
            self._controls_due = True
            self.doc.add_timeout_callback(self._follow_controls, CONTROLS_DELAY_MS)

    def _follow_controls(self) -> None:
        """The shape sliders (in gait mode, at the phase's shape), the phase slider and the connection table,
        CONTROLS_DELAY_MS after the pose: a burst of moves within the delay redraws them once."""
        self._controls_due = False
        x = self.x
        r, _ = x.pose_now()
        with held(self.doc):
            if x.mode == "gait":
                for s, v in zip(self.shape_sliders, r):
                    self.echoes.set(s, "value", float(np.clip(v, s.start, s.end)))
                self.echoes.set(self.phase_slider, "value", float(x.phase))
            self.connection_div.text = text.connection_table(self.system, r, x.connection_here(r), self.labels,
                                                             x.mode, x.phase)

    def _on_shape(self, i, _attr, _old, new) -> None:
        if self.echoes.mine(self.shape_sliders[i], "value", new):
            return
        self.x.set_shape([s.value for s in self.shape_sliders])
        self._refresh_pose()

    def _on_phase(self, _attr, _old, new) -> None:
        if self.echoes.mine(self.phase_slider, "value", new):
            return
        self.x.set_phase(new)
        self._refresh_pose()

    def _set_playing(self, playing: bool) -> None:
        self.x.playing = playing
        self.plan_play = None
        if playing:
            self.x.mode = "gait"

    def _on_harmonic(self, k, which, _attr, _old, new) -> None:
        if self.echoes.mine(self.harmonics[2 * k + (which != "amplitude")], "value", new):
            return
        self.x.set_harmonic(k, **{which: new})
        self._gait_changed()

    def _on_drag(self, _attr, _old, new) -> None:
        if self.echoes.mine(self.loop_source, "data", new) or len(new.get("x", ())) != LOOP_POINTS:
            return
        try:
            self.x.drag_loop(self.plane, np.column_stack([new["x"], new["y"]]))
        except Exception as e:  # a loop folded on itself cannot be fitted: say so, keep the gait
            self.x.status = f"! the dragged loop was not taken: {' '.join(str(e).split())}"
            self._show_gait()
            return
        self.x.status = "gait fitted to the dragged loop"
        self._reset_harmonics()
        self._gait_changed()

    def _reset_harmonics(self) -> None:
        for k, s in enumerate(self.harmonics):
            self.echoes.set(s, "value", 1.0 if k % 2 == 0 else 0.0)

    def _show_gait(self) -> None:
        self.gait_source.data = gait_curve_data(self.plane, self.x.gait)
        self.echoes.set(self.loop_source, "data", loop_points_data(self.plane, self.x.gait, loop_phases()))

    def _gait_changed(self, view: bool = False) -> None:
        """The gait (or the view) changed: redraw its loop now, measure it on the worker."""
        x = self.x
        if view:
            self.plane = shape_plane(self.system, x.gait, self.plane_select.value)
            self.plane_select.title = f"plane of shape space: {self.plane.name}"
            self.extent = plane_extent(self.system, x.gait, self.plane)
            lo, hi = self.extent
            self.x_range.start, self.x_range.end = float(lo[0]), float(hi[0])
            self.y_range.start, self.y_range.end = float(lo[1]), float(hi[1])
            for v in self.views:
                v.figure.xaxis.axis_label = f"{self.plane.labels[0]} [rad]"
                v.figure.yaxis.axis_label = f"{self.plane.labels[1]} [rad]"
            self.fields = {}
        self._show_gait()
        self._refresh_pose()
        frames = tuple(f for f in FRAMES if f not in self.fields or f == OPTIMAL)
        need = (self.plane, *self.extent) if (view or self.frame == OPTIMAL) else None
        self.worker.submit(Request(x.generation, x.gait, need, frames if view else (OPTIMAL,)))
        self._show_readouts()

    # ------------------------------------------------------------------ measurements arriving
    def _post(self, stage, generation, value) -> None:
        """From the worker's thread: apply on the document's."""
        self.doc.add_next_tick_callback(functools.partial(self._apply, stage, generation, value))

    def _apply(self, stage, generation, value) -> None:
        if stage.startswith("fields"):
            plane, fields = value
            frame = stage.split()[1]
            if plane is self.plane and (frame == ORIGINAL or generation == self.x.generation):
                self.fields[frame] = (plane, fields)
                if frame == self.frame:
                    self._show_fields()
            return
        if not self.x.take(stage, generation, value):
            return
        if stage == ORIGINAL:
            self.world_sources["path"].data = world_path_data(self.system.planar, self.x.path)
            self._refresh_pose()
        self._show_readouts()

    def _show_fields(self) -> None:
        entry = self.fields.get(self.frame)
        if entry is None:
            return
        _, fields = entry
        z = np.column_stack([self.gait_source.data["x"], self.gait_source.data["y"]])
        box = (z.min(axis=0), z.max(axis=0))
        for v in self.views:
            v.show_fields(fields, v.k, box)

    def _show_readouts(self) -> None:
        with held(self.doc):
            self._readouts_update()

    def _readouts_update(self) -> None:
        readouts = self.x.readouts
        shown = readouts.frames.get(self.frame)
        for i in range(3):
            exact, bvi = cycle_data(shown, i) if shown is not None else ({"phase": [], "value": []},) * 2
            self.cycle_sources[f"exact {i}"].data, self.cycle_sources[f"bvi {i}"].data = exact, bvi
        self.cycle_sources["ends"].data = predictions_data(shown) if shown is not None else {
            "phase": [], "cbvi": [], "magnus3": [], "colour": []}
        self.cycle.title.text = f"one cycle, {text.FRAME_NAMES[self.frame]}"
        self.readout_div.text = text.readout_table(self.system, readouts, self.labels, self.frame)
        self.constraints_div.text = text.constraint_status(readouts)

    def _on_frame(self, _attr, _old, new) -> None:
        self.frame = FRAMES[new]
        for v in self.views:
            v.figure.title.text = v.figure.title.text.split(", optimal")[0] + (
                ", optimal coords" if self.frame == OPTIMAL else "")
        if self.frame in self.fields:
            self._show_fields()
        else:
            self.worker.submit(Request(self.x.generation, self.x.gait, (self.plane, *self.extent), (self.frame,)))
        self._show_readouts()

    def _on_plane(self, _attr, _old, _new) -> None:
        self._gait_changed(view=True)

    # ------------------------------------------------------------------ buttons
    def _on_optimise(self) -> None:
        self.x.start_optimisation()
        self._seen = 0
        self.convergence_source.data = {"evaluation": [], "efficiency": [], "violation": [], "colour": []}

    def _on_save(self) -> None:
        self.x.save()

    def _on_quit(self) -> None:
        self.x.status = "quit: the explorer has ended (close this page)"
        self.x.quit = True

    def _on_family(self, _attr, _old, new) -> None:
        if new in self.families:
            from ..geometry.gait import Gait

            self.x.set_gait(Gait.load(self.families[new]))
            self.x.status = f"family member: {new}"
            self._reset_harmonics()
            self._gait_changed(view=True)

    def _on_play_plan(self) -> None:
        plan = self.plans.get(self.plan_select.value)
        if plan is None:
            return
        times, poses = plan.predicted_path
        self.world_sources["plan"].data, self.world_sources["goal"].data, span = plan_path_data(
            self.system.planar, poses, plan.goal)
        self.world.x_range.start, self.world.x_range.end = span
        self.x.playing = False
        self.plan_play = (plan, time.monotonic(), times, poses)
        self.x.status = f"playing the plan {self.plan_select.value}: {plan.cycles} cycles, {plan.duration:.3g} s"

    # ------------------------------------------------------------------ the clock
    def _tick(self) -> None:
        now = time.monotonic()
        dt, self._last_tick = now - self._last_tick, now
        x = self.x
        if x.playing:
            x.advance(dt)
            self._refresh_pose()
        if self.plan_play is not None:
            self._plan_step(now)
        job = x.optimisation
        if job is not None:
            new = job.evaluations_since(self._seen)
            if new:
                self._seen += len(new)
                self.convergence_source.stream({
                    "evaluation": [e["evaluation"] for e in new], "efficiency": [e["efficiency"] for e in new],
                    "violation": [e["violation"] for e in new],
                    "colour": ["#2ca02c" if e["feasible"] else "#d62728" for e in new]})
                worst = max((v for v in self.convergence_source.data["violation"] if np.isfinite(v)), default=0.0)
                self.convergence.extra_y_ranges["violation"].end = max(1e-3, 1.1 * worst)
            if x.finish_optimisation():
                self._reset_harmonics()
                self._gait_changed(view=True)
        status = text.status_line(self.system, self.source_text, x.status,
                                  f"optimiser: {job.message}" if job is not None else "")
        if status != self.status_div.text:  # every change is a message to the browser and a re-layout there
            self.status_div.text = status

    def _plan_step(self, now: float) -> None:
        plan, start, times, poses = self.plan_play
        t = now - start
        if t > plan.duration:
            self.plan_play = None
            self.x.status = "the plan has played (Play plan again to repeat)"
            return
        r = plan.schedule(t)
        i = int(np.searchsorted(times, t).clip(0, len(times) - 1))
        self.x.robot.pose(r, poses[i])
        px, py, _, _ = world_points(self.system.planar, poses[i][None])
        self.world_sources["now"].data = {"x": px.tolist(), "y": py.tolist()}

