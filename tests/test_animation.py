"""Meshcat HTML recordings open in headless Chromium without script errors."""

import shutil
import subprocess

import pytest

from drake_geomp.optimization import reference_gait
from drake_geomp.visualization import record_gait_html

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (.ci/run installs Debian's chromium)")
def test_recording_loads_in_headless_chromium(systems, tmp_path):
    dut = systems("swimmer_3")
    html = tmp_path / "swimmer_3.html"
    record_gait_html(dut, reference_gait(dut, 0.8), html, cycles=1, frames_per_cycle=12)
    text = html.read_text()
    assert "<html" in text.lower() and "three" in text.lower()
    shot = tmp_path / "shot.png"
    run = subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         f"--user-data-dir={tmp_path / 'profile'}", "--enable-logging=stderr", "--v=0",
         "--virtual-time-budget=4000", "--window-size=800,600", f"--screenshot={shot}", html.as_uri()],
        capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    console = [line for line in run.stderr.splitlines() if "CONSOLE" in line]
    errors = [line for line in console if "Uncaught" in line or "Error" in line]
    assert not errors, errors
    assert shot.stat().st_size > 5000  # a rendered scene, not a blank page


def test_animate_and_plot_commands(tmp_path, capsys):
    from pathlib import Path

    from drake_geomp.app import main

    gait = str(Path(__file__).resolve().parents[1] / "results" / "gaits" / "swimmer_3.json")
    assert main(["animate", "swimmer_3", "--gait", gait, "--out", str(tmp_path / "a.html"), "--cycles", "1"]) == 0
    assert (tmp_path / "a.html").stat().st_size > 100000
    assert main(["plot", "connection", "swimmer_3", "--gait", gait, "--out", str(tmp_path), "--grid", "9"]) == 0
    assert (tmp_path / "connection_ccf_swimmer_3.png").is_file()
    gait9 = gait.replace("swimmer_3", "swimmer_9")
    assert main(["plot", "connection", "swimmer_9", "--gait", gait9, "--out", str(tmp_path)]) == 1
    assert "needs 2" in capsys.readouterr().err


def test_camera_frames_the_points():
    """From above for planar systems, the points' box filling most of the view's height at the default field of view."""
    import numpy as np

    from drake_geomp.visualization.animation import camera_framing

    points = np.array([[-1.0, -0.5, 0.0], [2.0, 0.5, 0.0]])
    camera, target = camera_framing(points, planar=True)
    np.testing.assert_allclose(target, [0.5, 0.0, 0.0])
    height = camera[2] - target[2]
    assert camera[2] > 5 * abs(camera[1] - target[1])  # close to straight down
    half_view = height * np.tan(np.radians(37.5))
    assert 1.5 / (4 / 3) < half_view < 1.5 / (4 / 3) / 0.8  # the 3 m width fills 80-100 % of the 4:3 view
    camera, target = camera_framing(points, planar=False)
    assert camera[1] < target[1] and camera[2] == target[2]  # from the -y side, level


def test_free_fall_camera_holds_the_reach_about_the_centre_of_mass():
    """The disc a robot sweeps turning about its pitch axis fills 95 % of the view's height, centred on the COM."""
    import numpy as np

    from drake_geomp.visualization.animation import reach_framing

    angles = np.linspace(0, 2 * np.pi, 9)
    centre = np.array([0.1, 0.0, -0.2])
    points = centre + np.column_stack([np.cos(angles), np.zeros(9), np.sin(angles)])  # reach 1 in the x-z plane
    camera, target = reach_framing(points, centre)
    np.testing.assert_allclose(target, centre)
    assert camera[1] < target[1] and camera[0] == target[0] and camera[2] == target[2]  # from the -y side
    half_view = (target[1] - camera[1]) * np.tan(np.radians(37.5))
    assert abs(half_view - 1.0 / 0.95) < 1e-9
    nearer = np.vstack([points, centre + [0.0, -0.3, 0.9]])  # a point nearer the camera looks larger
    camera_near, _ = reach_framing(nearer, centre)
    assert camera_near[1] < camera[1]
