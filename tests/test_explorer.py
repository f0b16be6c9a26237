"""The live explorer: its numbers against the library's own reports, and the page driven in headless Chromium."""

import signal
import subprocess
import sys
import threading
import time
import urllib.request

import numpy as np
import pytest

from drake_geomp.analysis import displacement_report
from drake_geomp.app import open_meshcat, starting_gait
from drake_geomp.geometry import Gait
from drake_geomp.visualization import (
    PAUSE,
    PLAY,
    Explorer,
    HeadlessBrowser,
    find_chromium,
    free_port,
    js_click_button,
    js_has_controls,
)
from drake_geomp.visualization.explorer import PHASE, SAVE, modulated, summarise
from drake_geomp.visualization.headless_browser import js_set_slider

try:
    import websocket  # noqa: F401
    HAVE_WEBSOCKET = True
except ImportError:
    HAVE_WEBSOCKET = False


@pytest.fixture(scope="module")
def explorer(systems, tmp_path_factory):
    system = systems("swimmer_3")
    gait, _ = starting_gait(system, None)
    meshcat = open_meshcat(free_port())
    return Explorer(system, gait, meshcat, tmp_path_factory.mktemp("explore") / "gait.json")


def test_modulated_harmonic_is_a_time_shift_and_a_scale():
    rng = np.random.default_rng(0)
    gait = Gait("g", rng.normal(size=3), rng.normal(size=(3, 1)), rng.normal(size=(3, 1)))
    t = np.linspace(0, 2 * np.pi, 17)
    shifted = modulated(gait, np.array([1.5]), np.array([0.7]))
    expected = gait.a0 + 1.5 * (gait(t + 0.7) - gait.a0)
    np.testing.assert_allclose(shifted(t), expected, atol=1e-12)


def test_summary_agrees_with_the_displacement_report(explorer):
    system, gait = explorer.system, explorer.gait
    report = displacement_report(system, gait, exact="fast")
    s = summarise(system, gait)
    np.testing.assert_allclose(s.exact, report["exact"], rtol=1e-6, atol=1e-9)
    # The explorer's lighter cone quadrature: the cBVI to a few parts in a thousand of the forward step.
    np.testing.assert_allclose(s.cbvi, report["cbvi"], atol=3e-3 * abs(report["exact"][0]))
    assert s.efficiency_exact == pytest.approx(report["efficiency"], rel=1e-6)


def test_readout_shows_the_local_connection_at_the_shape(explorer):
    r = np.array([0.3, -0.4])
    A = explorer.system.local_connection(r)
    lines = explorer.readout(r)
    start = lines.index("local connection A (xi = -A r_dot), body frame:") + 1
    shown = np.array([[float(v) for v in line.split()[1:]] for line in lines[start:start + 3]])
    np.testing.assert_allclose(shown, A, atol=1e-4)


def test_slider_poses_the_robot_at_its_shape(explorer):
    explorer.meshcat.SetSliderValue(explorer.system.shape_names[0], 0.25)
    explorer.step()
    r, g = explorer.pose_now()
    assert explorer.mode == "shape" and r[0] == pytest.approx(0.25, abs=1e-3)
    # The drawn plant's joint positions (after the floating base's 7) are the system's for that shape.
    q = explorer.robot.plant.GetPositions(explorer.robot.plant_context)
    np.testing.assert_allclose(q[7:], explorer.system.joint_positions(r)[7:], atol=1e-12)
    np.testing.assert_allclose(q[7:], [0.25, r[1]], atol=1e-12)  # swimmer_3: the joints are the shape


# Generous deadlines: every wait ends as soon as its condition holds, so only a hung run takes this long.
DEADLINE_S = 120.0


def _drive(explorer, actions, duration=300.0):
    """Run ``actions(browser)`` in a thread while the explorer polls on this (Meshcat's) thread."""
    url, outcome = explorer.meshcat.web_url(), {}

    def work():
        try:
            with HeadlessBrowser(1200, 800) as browser:
                browser.open(url, settle=0.0)
                outcome["value"] = actions(browser)
        except BaseException as e:  # reported on the test's thread
            outcome["error"] = e
        finally:
            explorer.quit = True

    thread = threading.Thread(target=work, daemon=True)
    thread.start()
    explorer.quit = False
    explorer.run(duration=duration)
    thread.join(DEADLINE_S)
    if "error" in outcome:
        raise outcome["error"]
    return outcome.get("value")


class Steps:
    """Wakes whoever waits on the explorer after each of its steps (it steps on the test's thread)."""

    def __init__(self, explorer, monkeypatch):
        self.changed = threading.Condition()
        step = explorer.step

        def stepped():
            step()
            with self.changed:
                self.changed.notify_all()

        monkeypatch.setattr(explorer, "step", stepped)

    def wait_for(self, condition, timeout=DEADLINE_S) -> bool:
        """True once ``condition()`` holds after a step, False if it does not within ``timeout`` seconds."""
        with self.changed:
            return self.changed.wait_for(condition, timeout)


def _robot_in_view(path) -> bool:
    from PIL import Image

    pixels = np.asarray(Image.open(path).convert("RGB")).astype(int)
    # Meshcat's default robot colour is blue; the links must cover part of the view.
    return ((pixels[..., 2] > 150) & (pixels[..., 0] < 120)).mean() > 0.002


def _until(condition, timeout=DEADLINE_S):
    """Call ``condition`` until it returns a true value or ``timeout`` seconds pass; returns its last value."""
    deadline = time.monotonic() + timeout
    while not (value := condition()) and time.monotonic() < deadline:
        pass
    return value


@pytest.mark.slow
@pytest.mark.skipif(find_chromium() is None or not HAVE_WEBSOCKET,
                    reason="needs Debian's chromium (.ci/run installs it) and websocket-client")
def test_browser_moves_a_slider_and_plays_the_gait(explorer, tmp_path, monkeypatch):
    name = explorer.system.shape_names[1]
    steps = Steps(explorer, monkeypatch)
    seen = {}

    def actions(browser):
        browser.wait_for(js_has_controls([name, PLAY, PHASE]), timeout=DEADLINE_S)
        browser.evaluate("viewer.gui.open()")
        assert browser.evaluate(js_set_slider(name, -0.6)) == pytest.approx(-0.6)
        seen["shape"] = steps.wait_for(lambda: explorer.mode == "shape" and abs(explorer.shape[1] + 0.6) < 1e-3)
        seen["phase_before"] = explorer.phase
        browser.evaluate(js_click_button(PLAY))
        seen["played"] = steps.wait_for(lambda: explorer.playing and explorer.phase > seen["phase_before"] + 0.3)
        browser.evaluate(js_click_button(PAUSE))
        seen["paused"] = steps.wait_for(lambda: not explorer.playing)
        browser.evaluate(js_click_button(SAVE))
        seen["saved"] = steps.wait_for(lambda: explorer.save_path.is_file())
        shot = tmp_path / "explorer.png"
        seen["robot_in_view"] = _until(lambda: _robot_in_view(browser.screenshot(shot)))
        return shot

    shot = _drive(explorer, actions)
    assert seen["shape"], "the shape slider moved in the browser did not reach the explorer"
    assert seen["played"], "Play did not advance the gait's phase"
    assert seen["paused"] and seen["saved"]
    saved = Gait.load(explorer.save_path)
    np.testing.assert_array_equal(saved.coefficients(), explorer.gait.coefficients())
    # The robot was posed at the gait's shape at the new phase.
    r, _ = explorer.pose_now()
    np.testing.assert_allclose(r, explorer.gait(explorer.phase), atol=1e-12)
    assert seen["robot_in_view"] and _robot_in_view(shot), "no robot in the screenshot"


@pytest.mark.slow
def test_explore_command_serves_its_page(tmp_path):
    port = free_port()
    process = subprocess.Popen([sys.executable, "-m", "drake_geomp.cli", "explore", "swimmer_3", "--port", str(port),
                                "--duration", "20", "--save", str(tmp_path / "g.json")],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               # A runner started in the background ignores SIGINT, and its children inherit that.
                               preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        line = process.stdout.readline()
        assert f"http://localhost:{port}" in line
        with urllib.request.urlopen(f"http://localhost:{port}/", timeout=10) as page:
            assert "MeshCat" in page.read().decode()
        process.send_signal(signal.SIGINT)  # Ctrl-C ends the session with the shell's status for it
        assert process.wait(30) == 130
    finally:
        if process.poll() is None:
            process.kill()
            process.wait(30)


@pytest.mark.slow
def test_optimise_runs_in_the_background_and_its_gait_is_taken(explorer):
    from drake_geomp.optimization import GaitOptimizationOptions, SolverOptions

    before = explorer.gait
    explorer.optimise_options = GaitOptimizationOptions(solver=SolverOptions(max_iterations=5, rounds=1, progress_every=0.0))
    try:
        explorer.start_optimisation()
        job = explorer.optimisation
        job.join(DEADLINE_S)
        assert job.done, f"the optimiser did not finish within {DEADLINE_S} s"
        explorer.step()  # takes the result
    finally:
        explorer.optimise_options = None
    assert explorer.optimisation is None and job.result is not None
    np.testing.assert_array_equal(explorer.gait.coefficients(), job.result.gait.coefficients())
    assert not np.array_equal(explorer.gait.coefficients(), before.coefficients())
    # The card's efficiency is the new gait's, in the original body frame.
    assert explorer.summary.efficiency_exact == pytest.approx(
        displacement_report(explorer.system, explorer.gait, exact="fast")["efficiency"], rel=1e-6)
    explorer.set_gait(before)


def test_explore_rejects_a_port_out_of_range(capsys):
    from drake_geomp.app import main

    assert main(["explore", "swimmer_3", "--port", "80"]) == 1
    assert "--port" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.skipif(find_chromium() is None or not HAVE_WEBSOCKET,
                    reason="needs Debian's chromium (.ci/run installs it) and websocket-client")
def test_screenshot_study_writes_a_view_of_the_robot(tmp_path):
    import importlib.util
    from pathlib import Path

    from PIL import Image

    path = Path(__file__).resolve().parents[1] / "studies" / "explorer_screenshots.py"
    spec = importlib.util.spec_from_file_location("explorer_screenshots", path)
    study = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(study)
    (written,) = study.run(study.Config(systems=["swimmer_3"], width=900, height=600, play_seconds=0.5), tmp_path)
    pixels = np.asarray(Image.open(written).convert("RGB")).astype(int)
    assert pixels.shape[:2] == (600, 900)
    assert ((pixels[..., 2] > 150) & (pixels[..., 0] < 120)).mean() > 0.002  # the blue links
    assert (tmp_path / "provenance.json").is_file()
