"""A live explorer of a system and a gait in Drake's Meshcat, on localhost.

Controls (Meshcat's panel): a slider per shape variable poses the robot and
shows the local connection and metric there; ``phase`` scrubs the gait, ``Play`` and
``Pause`` run and hold it, the body moving as the reconstruction equation says
(6th-order Magnus along the gait) with the body frame's trail and the cBVI's
end pose beside the exact one; ``amplitude k`` and ``phase offset k`` scale
and shift harmonic k of the gait, the displacement and efficiency updated as
they move; ``Optimise`` runs the gait optimiser from the current gait in a
background thread (``Stop optimising`` keeps its best gait), ``Save gait``
writes the gait JSON, ``Quit`` ends the session. For two shape variables the
forward CCF height function is drawn beside the robot with the gait on it.

``Explorer.step()`` reads the controls once and redraws what changed;
``Explorer.run()`` calls it until quit, a duration, or Ctrl-C.
"""

from __future__ import annotations

import dataclasses as dc
import time
from pathlib import Path
from typing import Optional

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from ..errors import UserError
from ..geometry.displacement import bvi, cone_bracket_integral, efficiency, net_coords, sample_gait
from ..geometry.gait import Gait
from ..mechanics.system_config import COMPONENT_LABELS
from .animation import camera_framing
from .explorer_optimisation import Optimisation
from .explorer_scene import CcfSurface, RobotScene, draw_end_poses, draw_trail
from .text_panel import TextPanel

PLAY, PAUSE, SAVE, OPTIMISE, STOP, QUIT = "Play", "Pause", "Save gait", "Optimise", "Stop optimising", "Quit"
PHASE = "phase"
STEPS = 32  # Magnus steps per period for the trail and the exact displacement (~1e-10 relative)
CYCLE_SECONDS = 4.0  # wall time of one period while playing
# Cone quadrature of the cBVI (phases x radial points): lighter than the reports' so sliders stay quick.
CONE_T, CONE_S = 24, 3
MAX_AMPLITUDE = 3.0
RESEND_AFTER_S = 0.5


def modulated(gait: Gait, amplitude, offset) -> Gait:
    """Harmonic k scaled by amplitude[k] and shifted in phase by offset[k]: r_k(t) -> amplitude r_k(t + offset / k)."""
    a, b = gait.a.copy(), gait.b.copy()
    c, s = np.cos(offset), np.sin(offset)
    a_new = amplitude * (a * c + b * s)
    b_new = amplitude * (b * c - a * s)
    return Gait(gait.system, gait.a0, a_new, b_new)


@dc.dataclass
class GaitSummary:
    """One period of the gait from g = identity: the body path, exact and cBVI end poses, efficiencies."""

    path: np.ndarray  # (STEPS + 1, 3, 3)
    exact: np.ndarray  # (3,) group coordinates of the end pose
    cbvi: np.ndarray  # (3,)
    efficiency_exact: float
    efficiency_cbvi: float
    error: str = ""


def summarise(system, gait: Gait) -> GaitSummary:
    """The exact (Magnus) and cBVI displacement of one period and their efficiencies in the system's direction."""
    try:
        samples = sample_gait(system, gait, STEPS, derivatives=system.config.cost_metric == "inertia")
        G, exact, path = net_coords(system.group, samples, return_path=True)  # the net turn without wrap
        cb = bvi(samples) + cone_bracket_integral(system, gait, CONE_T, CONE_S)
        k = system.direction_index
        eff = efficiency(system, exact[k], samples)
        cost = eff["efficiency"] and exact[k] / eff["efficiency"]
        return GaitSummary(path, exact, cb, eff["efficiency"], float(cb[k] / cost) if cost else 0.0)
    except UserError as e:
        nan = np.full(3, np.nan)
        return GaitSummary(np.repeat(np.eye(3)[None], STEPS + 1, axis=0), nan, nan, np.nan, np.nan, str(e))


class Explorer:
    """The explorer's scene, controls and state on one Meshcat; poll it with ``step``."""

    def __init__(self, system, gait: Gait, meshcat, save_path, system_source: str = "", optimise_options=None):
        self.system, self.meshcat = system, meshcat
        self.save_path = Path(save_path)
        self._source = system_source or system.name
        self.optimise_options = optimise_options
        meshcat.Delete()
        meshcat.DeleteAddedControls()
        self.robot = RobotScene(system, meshcat)
        self.base_gait = gait
        self.amplitude = np.ones(gait.order)
        self.offset = np.zeros(gait.order)
        self.gait = gait
        self.shape = gait(0.0)
        self.phase = 0.0
        self.playing = False
        self.mode = "gait"
        self.status = "ready"
        self.optimisation: Optional[Optimisation] = None
        self.quit = False
        self.last_update_s = 0.0
        self.summary = summarise(system, gait)
        self._layout()
        self._add_controls()
        self._clicks = {name: 0 for name in (PLAY, PAUSE, SAVE, OPTIMISE, STOP, QUIT)}
        self._last_time = time.monotonic()
        self._redraw_gait()
        self._draw_pose()

    # ------------------------------------------------------------------ setup
    def _layout(self) -> None:
        """Place the card (and the CCF) beside the robot's region over the cycle; aim the camera at all of it."""
        system, t = self.system, np.linspace(0, 2 * np.pi, 24, endpoint=False)
        poses = [self.summary.path[int(round(x / (2 * np.pi) * STEPS))] for x in t]
        lo, hi = self.robot.extent(self.gait(t), poses)
        size = float(max(np.max(hi - lo), 0.2))
        self.size = size
        chars = max(56, 8 + 8 * system.n)
        width = min(1.2, chars / 60) * size if system.planar else 1.1 * size
        self.panel = TextPanel(self.meshcat, "/explorer/panel", width, chars, 12 + system.n, vertical=False)
        self.meshcat.SetProperty("/Axes", "visible", False)
        if system.planar:  # below the robot's region, seen from above
            corner = np.array([0.5 * (lo[0] + hi[0] - self.panel.width), lo[1] - 0.1 * size - self.panel.height,
                               0.003 * size])
        else:  # below the robot, facing the camera on the -y side
            corner = np.array([0.5 * (lo[0] + hi[0] - self.panel.width), lo[1] - 0.05 * size,
                               lo[2] - 0.05 * size - self.panel.height])
        # The card is drawn flat (x-y plane); for free fall it is stood up, facing the camera on the -y side.
        top = [0, self.panel.height, 0] if system.planar else [0, 0, self.panel.height]
        R = RotationMatrix() if system.planar else RotationMatrix.MakeXRotation(np.pi / 2)
        self.meshcat.SetTransform("/explorer/panel", RigidTransform(R, corner))
        points = [lo, hi, corner, corner + [self.panel.width, 0, 0] + np.array(top)]
        self.ccf = None
        if system.n == 2:
            X = (RigidTransform([hi[0] + 0.15 * size, lo[1], 0.0]) if system.planar else  # flat, to the right
                 RigidTransform(RotationMatrix.MakeXRotation(np.pi / 2), [lo[0] - 1.15 * size, lo[1], lo[2]]))
            self.ccf = CcfSurface(self.meshcat, system, self.gait, system.direction_index, 41, X, size)
            points += list(self.ccf.corners())
        self.trail_scale = 0.3 * size
        self.cbvi_offset = np.array([lo[0] - 0.3 * size, 0.0, 0.0]) if not system.planar else None
        if self.cbvi_offset is not None:
            points.append(self.cbvi_offset + 0.25 * size)
            points.append(self.cbvi_offset - 0.25 * size)
        points = np.array(points)
        camera, target = camera_framing(points, system.planar, aspect=1.3, fill=1.0)
        # Meshcat's control panel covers the right of the window: look a little to the right of the scene
        # (screen right is +x from above and from the -y side) so that the scene sits in the free part.
        shift = np.array([0.1 * np.ptp(points[:, 0]), 0.0, 0.0])
        camera, target = camera + shift, target + shift
        if not system.planar:  # free fall has no ground: the grid would only cross the card edge-on
            self.meshcat.SetProperty("/Grid", "visible", False)
        self.meshcat.SetCameraPose(camera, target)

    def _add_controls(self) -> None:
        m, lo, hi = self.meshcat, *self.system.shape_box
        for i, name in enumerate(self.system.shape_names):
            m.AddSlider(name, float(lo[i]), float(hi[i]), 1e-3, float(np.clip(self.shape[i], lo[i], hi[i])))
        m.AddSlider(PHASE, 0.0, 2 * np.pi, 1e-3, 0.0)
        m.AddButton(PLAY)
        m.AddButton(PAUSE)
        for k in range(self.gait.order):
            m.AddSlider(f"amplitude {k + 1}", 0.0, MAX_AMPLITUDE, 1e-3, 1.0)
            m.AddSlider(f"phase offset {k + 1}", -np.pi, np.pi, 1e-3, 0.0)
        for name in (OPTIMISE, STOP, SAVE, QUIT):
            m.AddButton(name)
        self._slider_seen = {name: m.GetSliderValue(name) for name in m.GetSliderNames()}

    # ------------------------------------------------------------------ loop
    def _moved(self, name: str, tol: float = 5e-4) -> Optional[float]:
        """The slider's value if someone moved it since we last looked (or set it), else None."""
        value = self.meshcat.GetSliderValue(name)
        if abs(value - self._slider_seen[name]) > tol:
            self._slider_seen[name] = value
            return value
        return None

    def _set_slider(self, name: str, value: float) -> None:
        self.meshcat.SetSliderValue(name, value)
        self._slider_seen[name] = self.meshcat.GetSliderValue(name)

    def _pressed(self, name: str) -> int:
        clicks = self.meshcat.GetButtonClicks(name)
        new, self._clicks[name] = clicks - self._clicks[name], clicks
        return new

    def step(self) -> None:
        """Read the controls once and redraw what they changed."""
        start = time.monotonic()
        dt, self._last_time = start - self._last_time, start
        changed = self._read_buttons()
        changed |= self._read_gait_sliders()
        moved = [self._moved(name) for name in self.system.shape_names]
        if any(v is not None for v in moved):
            self.shape = np.array([self.meshcat.GetSliderValue(n) for n in self.system.shape_names])
            self.mode, self.playing, changed = "shape", False, True
        phase = self._moved(PHASE)
        if phase is not None:
            self.phase, self.mode, changed = phase, "gait", True
        if self.playing:
            self.phase = (self.phase + 2 * np.pi * dt / CYCLE_SECONDS) % (2 * np.pi)
            self._set_slider(PHASE, self.phase)
            changed = True
        changed |= self._poll_optimisation()
        if changed:
            self._draw_pose()
            self.last_update_s = time.monotonic() - start
            self.panel.settled = False
        elif not self.panel.settled and start - self.panel.sent_at > RESEND_AFTER_S:
            # A card replaced while the page was still fetching the one before may never arrive: send it again.
            self.panel.show(self.panel.text, force=True)
            self.panel.settled = True

    def _read_buttons(self) -> bool:
        changed = False
        # A click may count twice (the panel's row and its button both fire), so play and pause are apart.
        if self._pressed(PLAY):
            self.playing, self.mode, changed = True, "gait", True
        if self._pressed(PAUSE):
            self.playing, changed = False, True
        if self._pressed(SAVE):
            self.gait.save(self.save_path)
            self.status, changed = f"saved {self.save_path}", True
        if self._pressed(OPTIMISE) and (self.optimisation is None or self.optimisation.done):
            self.start_optimisation()
            changed = True
        if self._pressed(STOP) and self.optimisation is not None:
            self.optimisation.stop()
            self.status, changed = "stopping the optimiser (the best gait is kept)", True
        if self._pressed(QUIT):
            self.quit = True
        return changed

    def _read_gait_sliders(self) -> bool:
        moved = False
        for k in range(self.gait.order):
            a = self._moved(f"amplitude {k + 1}")
            p = self._moved(f"phase offset {k + 1}")
            if a is not None:
                self.amplitude[k], moved = a, True
            if p is not None:
                self.offset[k], moved = p, True
        if moved:
            self.set_gait(modulated(self.base_gait, self.amplitude, self.offset), keep_base=True)
        return moved

    def set_gait(self, gait: Gait, keep_base: bool = False) -> None:
        """Use ``gait`` (and, unless ``keep_base``, make it the base of the harmonic sliders, reset to 1 and 0)."""
        if not keep_base:
            self.base_gait = gait
            self.amplitude, self.offset = np.ones(gait.order), np.zeros(gait.order)
            for k in range(gait.order):
                self._set_slider(f"amplitude {k + 1}", 1.0)
                self._set_slider(f"phase offset {k + 1}", 0.0)
        self.gait = gait
        self.summary = summarise(self.system, gait)
        self.mode = "gait"
        self._redraw_gait()

    def start_optimisation(self) -> None:
        from ..optimization.gait_options import GaitOptimizationOptions, SolverOptions

        options = self.optimise_options or GaitOptimizationOptions(solver=SolverOptions(progress_every=1.0))
        if self.summary.error:
            self.status = "! the gait cannot be optimised from here: " + self.summary.error
            return
        self.optimisation = Optimisation(self._source, self.gait.with_order(self.gait.order), options)
        self.status = "optimising (Stop optimising keeps the best gait)"

    def _poll_optimisation(self) -> bool:
        job = self.optimisation
        if job is None:
            return False
        if not job.done:
            text = f"optimising: {job.message}"
            changed, self.status = text != self.status, text
            return changed
        self.optimisation = None
        if job.result is not None:
            self.set_gait(job.result.gait)
            self.status = (f"optimiser: {job.result.outcome}, efficiency {job.result.efficiency_exact:.5g} "
                           "(exact, optimal coordinates)")
        else:
            self.status = f"! optimiser failed: {job.error}"
        return True

    def run(self, duration: float = 0.0, period: float = 0.02) -> None:
        """Poll until Quit, ``duration`` seconds (0: no limit) or Ctrl-C; Ctrl-C while optimising stops the
        optimiser first (keeping its best gait), a second one ends the session."""
        end = time.monotonic() + duration if duration > 0 else np.inf
        while not self.quit and time.monotonic() < end:
            try:
                self.step()
                time.sleep(period)
            except KeyboardInterrupt:
                if self.optimisation is None or self.optimisation.done:
                    raise
                self.optimisation.stop()
                self.optimisation.join()
                self._poll_optimisation()
                self._draw_pose()
        if self.optimisation is not None:
            self.optimisation.stop()
            self.optimisation.join()
            self._poll_optimisation()

    # ------------------------------------------------------------------ drawing
    def pose_now(self):
        """(shape, body pose g) shown now."""
        if self.mode == "shape":
            return self.shape, np.eye(3)
        u = self.phase / (2 * np.pi) * STEPS
        k = int(u) % STEPS
        G, path = self.system.group, self.summary.path
        step = G.log(np.linalg.solve(path[k], path[k + 1]))  # within the step: along its one-parameter subgroup
        return self.gait(self.phase), path[k] @ G.exp((u - int(u)) * step)

    def _redraw_gait(self) -> None:
        s = self.summary
        draw_trail(self.meshcat, self.system, s.path, self.trail_scale)
        if not s.error:
            draw_end_poses(self.meshcat, self.system, s.path[-1], self.system.group.from_coords(s.cbvi), 0.25 * self.size,
                           self.cbvi_offset)
        if self.ccf is not None:
            self.ccf.draw_gait(self.gait, self.system.direction_index)

    def _draw_pose(self) -> None:
        r, g = self.pose_now()
        self.robot.pose(r, g)
        if self.ccf is not None:
            self.ccf.mark(r, self.system.direction_index)
        self.panel.show(self.readout(r))

    def readout(self, r) -> list:
        """The card's lines: the state, A and the metric at r, the gait's displacement and efficiency."""
        system = self.system
        rows = COMPONENT_LABELS[system.config.group]
        where = "shape sliders" if self.mode == "shape" else f"gait phase {self.phase:5.2f} rad" + (
            " (playing)" if self.playing else "")
        lines = [f"{system.name}: {where}", "r  " + _numbers(r)]
        try:
            data = system.evaluate(np.atleast_2d(r), derivatives=False)
            lines.append("local connection A (xi = -A r_dot), body frame:")
            lines += [f"{name:>5s} " + _numbers(row) for name, row in zip(rows, data.A[0])]
            lines.append("metric M:")
            lines += [f"{'':5s} " + _numbers(row) for row in data.metric[0][:system.n]]
        except UserError as e:
            lines.append("! " + " ".join(str(e).split()))
        s = self.summary
        lines.append(f"one period, original frame ({', '.join(rows)}):")
        if s.error:
            lines.append("! " + s.error)
        else:
            lines.append("exact " + _numbers(s.exact) + f"   efficiency {s.efficiency_exact:.4g}")
            lines.append("cBVI  " + _numbers(s.cbvi) + f"   efficiency {s.efficiency_cbvi:.4g}")
        lines.append(self.status)
        return lines

    def state(self) -> dict:
        """What the explorer shows, for tests and scripts."""
        r, g = self.pose_now()
        return {"mode": self.mode, "phase": self.phase, "playing": self.playing, "shape": np.asarray(r).tolist(),
                "pose": np.asarray(g).tolist(), "exact": self.summary.exact.tolist(),
                "cbvi": self.summary.cbvi.tolist(), "efficiency_exact": self.summary.efficiency_exact,
                "status": self.status}


def _numbers(values, width: int = 7) -> str:
    return " ".join(f"{v: .{width - 3}f}"[:width].rjust(width) for v in np.asarray(values, float))
