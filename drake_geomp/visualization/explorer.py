"""The live explorer's state: a system, the gait being edited, the robot posed in Drake's Meshcat.

The page (``explorer_page``) shows it and calls it; this module knows nothing of the page. The state:

- ``mode`` "shape" (the shape sliders pose the robot at rest) or "gait" (the gait's phase poses it,
  the body moving as the reconstruction equation says, its path from the exact displacement);
- the gait: the base gait with each harmonic k scaled by ``amplitude[k]`` and shifted by ``offset[k]``
  (``modulated``), or a loop dragged in a plane of shape space and fitted (``dragged``);
- the readouts of the gait (``explorer_readouts``), measured by the page off its own thread;
- the optimiser started from the gait (``explorer_optimisation``), and the gait's file (``save``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import numpy as np

from ..errors import UserError
from ..geometry.gait import Gait
from .explorer_optimisation import Optimisation
from .explorer_readouts import OPTIMAL, ORIGINAL, GaitReadouts
from .explorer_scene import RobotScene, draw_trail, frame_camera

CYCLE_SECONDS = 4.0  # wall time of one period while playing
MAX_AMPLITUDE = 3.0
LOOP_POINTS = 16  # the dragged loop's points (uniform in phase); the fit of order K needs 2 K + 1


def modulated(gait: Gait, amplitude, offset) -> Gait:
    """Harmonic k scaled by amplitude[k] and shifted in phase by offset[k]: r_k(t) -> amplitude r_k(t + offset / k)."""
    a, b = gait.a.copy(), gait.b.copy()
    c, s = np.cos(offset), np.sin(offset)
    a_new = amplitude * (a * c + b * s)
    b_new = amplitude * (b * c - a * s)
    return Gait(gait.system, gait.a0, a_new, b_new)


def loop_phases(points: int = LOOP_POINTS) -> np.ndarray:
    return np.linspace(0.0, 2 * np.pi, points, endpoint=False)


def dragged(gait: Gait, plane, z_points, pairs=()) -> Gait:
    """The gait refitted (same order) through its loop points moved in ``plane`` to ``z_points`` (P, 2).

    Each point is the gait's shape at phase 2 pi i / P, moved within the plane (its component off the
    plane kept); the Fourier series of the gait's order is fitted to them by least squares
    (``Gait.fit``) and made symmetric again if the system declares pairs.
    """
    from ..geometry.gait import symmetric

    t = loop_phases(len(z_points))
    r = gait(t)
    moved = r + (np.asarray(z_points, float) - plane.to_plane(r)) @ plane.basis.T
    fitted = Gait.fit(gait.system, moved, order=gait.order)
    return symmetric(fitted, pairs) if pairs else fitted


class Explorer:
    """The explorer's state on one Meshcat; the page calls its methods and reads its fields."""

    def __init__(self, system, gait: Gait, meshcat, save_path, system_source: str = "", optimise_options=None):
        from ..optimization.gait_optimization import symmetry_parametrization

        self.system, self.meshcat = system, meshcat
        self.meshcat_url = meshcat.web_url()
        self.save_path = Path(save_path)
        self.source = system_source or system.name
        self.optimise_options = optimise_options
        self.pairs = symmetry_parametrization(system, gait.order, None).pairs
        meshcat.Delete()
        meshcat.DeleteAddedControls()
        self.robot = RobotScene(system, meshcat)
        self.base_gait = gait
        self.amplitude, self.offset = np.ones(gait.order), np.zeros(gait.order)
        self.gait = gait
        self.generation = 0  # counts gait changes: readouts measured for an older gait are dropped
        self.readouts = GaitReadouts()
        self.shape = gait(0.0)
        self.phase = 0.0
        self.mode = "gait"
        self.playing = False
        self.status = "ready"
        self.optimisation: Optional[Optimisation] = None
        self.quit = False
        self.save_confirm = -1  # the generation whose broken constraints a Save was warned about
        self.path = None  # (S + 1, 3, 3) the body frame over the cycle, original frame
        self._framed = False

    # ------------------------------------------------------------------ gait
    def set_gait(self, gait: Gait, keep_base: bool = False) -> None:
        """Use ``gait`` (and, unless ``keep_base``, make it the base of the harmonic sliders, reset to 1 and 0)."""
        if not keep_base:
            self.base_gait = gait
            self.amplitude, self.offset = np.ones(gait.order), np.zeros(gait.order)
        self.gait = gait
        self.generation += 1
        self.readouts = GaitReadouts()
        self.mode = "gait"

    def set_harmonic(self, k: int, amplitude: Optional[float] = None, offset: Optional[float] = None) -> None:
        if amplitude is not None:
            self.amplitude[k] = amplitude
        if offset is not None:
            self.offset[k] = offset
        self.set_gait(modulated(self.base_gait, self.amplitude, self.offset), keep_base=True)

    def drag_loop(self, plane, z_points) -> None:
        """The loop's points moved in ``plane``: the fitted gait becomes the base of the harmonic sliders."""
        self.set_gait(dragged(self.gait, plane, z_points, self.pairs))

    def take(self, stage: str, generation: int, value) -> bool:
        """A measurement of the gait of ``generation`` (``explorer_worker``): kept (True) unless the gait changed since."""
        if generation != self.generation:
            return False
        r = self.readouts
        if stage == ORIGINAL:
            r.frames[ORIGINAL] = value
            self.path = self.system.group.from_coords(value.path)
            if not self._framed:
                frame_camera(self.meshcat, self.robot, self.system, self.gait, self.path)
                self._framed = True
            draw_trail(self.meshcat, self.system, self.path, 0.3 * self.robot.size)
        elif stage == OPTIMAL:
            r.coords, r.frames[OPTIMAL] = value
        elif stage == "checks":
            r.checks = value
        elif stage == "executable":
            r.executable = value
        elif stage == "error":
            r.error = value
        return True

    # ------------------------------------------------------------------ pose
    def set_shape(self, r) -> None:
        self.shape = np.asarray(r, float)
        self.mode, self.playing = "shape", False

    def set_phase(self, phase: float) -> None:
        self.phase, self.mode = float(phase) % (2 * np.pi), "gait"

    def advance(self, dt: float) -> None:
        """Move the phase on by ``dt`` seconds of play."""
        self.set_phase(self.phase + 2 * np.pi * dt / CYCLE_SECONDS)

    def pose_now(self):
        """(shape, body pose g (3, 3)) shown now: at rest in shape mode, along the cycle in gait mode."""
        if self.mode == "shape":
            return self.shape, np.eye(3)
        r = self.gait(self.phase)
        if self.path is None:
            return r, np.eye(3)
        steps = len(self.path) - 1
        u = self.phase / (2 * np.pi) * steps
        k = min(int(u), steps - 1)
        G = self.system.group
        step = G.log(np.linalg.solve(self.path[k], self.path[k + 1]))  # within the step: along its subgroup
        return r, self.path[k] @ G.exp((u - k) * step)

    def draw_pose(self):
        """Pose the robot in Meshcat as ``pose_now`` says; returns the shape."""
        r, g = self.pose_now()
        self.robot.pose(r, g)
        return r

    def connection_here(self, r):
        """(A (3, n), M (n, n)) at shape r, or None where the connection is undefined."""
        try:
            data = self.system.evaluate(np.atleast_2d(r), derivatives=False)
        except UserError:
            return None
        return data.A[0], data.metric[0]

    # ------------------------------------------------------------------ save and optimise
    def save(self, confirmed: bool = False) -> bool:
        """Write the gait to ``save_path``; a gait that breaks a constraint is saved only when confirmed
        (a second Save of the same gait). Returns whether it was written."""
        broken = self.readouts.broken
        if broken and not confirmed and self.save_confirm != self.generation:
            self.save_confirm = self.generation
            self.status = ("! not saved: the gait breaks " + ", ".join(c.name.split(":")[0] for c in broken)
                           + "; press Save gait again to save it anyway")
            return False
        if self.readouts.checks is None and not confirmed and self.save_confirm != self.generation:
            self.save_confirm = self.generation
            self.status = "! not saved: the constraints are still being measured; press Save gait again to save anyway"
            return False
        self.gait.save(self.save_path)
        self.status = f"saved {self.save_path}" + (" (it breaks a constraint)" if broken else "")
        self.save_confirm = -1
        return True

    def start_optimisation(self) -> None:
        from ..optimization.gait_options import GaitOptimizationOptions, SolverOptions

        if self.optimisation is not None and not self.optimisation.done:
            return
        options = self.optimise_options or GaitOptimizationOptions(solver=SolverOptions(progress_every=1.0))
        self.optimisation = Optimisation(self.source, self.gait, options)
        self.status = "optimising (Stop keeps the best gait so far)"

    def stop_optimisation(self) -> None:
        if self.optimisation is not None and not self.optimisation.done:
            self.optimisation.stop()
            self.status = "stopping the optimiser (the best gait so far is kept)"

    def finish_optimisation(self) -> bool:
        """Take a finished run's gait (True if one finished)."""
        job = self.optimisation
        if job is None or not job.done:
            return False
        self.optimisation = None
        result = job.result
        if result is None:
            self.status = f"! optimiser failed: {job.error}"
            return True
        self.set_gait(result.gait)
        text = (f"optimiser: {result.outcome} after {result.evaluations} evaluations, efficiency "
                f"{result.efficiency_exact:.5g} (exact, optimal coordinates)")
        if result.violations:
            text = "! " + text + "; it breaks " + "; ".join(v.message for v in result.violations)
        self.status = text
        return True
