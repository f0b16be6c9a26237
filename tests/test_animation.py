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


@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (.ci/run installs Debian's chromium)")
@pytest.mark.parametrize("name", ["swimmer_3", "cassie_reduced"])
def test_recording_loops_with_its_title_time_trail_and_body_frame(systems, tmp_path, name):
    """Played past its end the recording is still playing (a loop), the caption gives the title and the
    running time, and the scene holds the body frame's axes, its trail and the collision shapes."""
    from drake_geomp.visualization import HeadlessBrowser

    dut = systems(name)
    html = tmp_path / f"{name}.html"
    period, cycles = 1.0, 1
    record_gait_html(dut, reference_gait(dut, 0.5), html, cycles=cycles, frames_per_cycle=12, period=period,
                     title=f"{name} looping")
    with HeadlessBrowser(800, 600) as browser:
        browser.open(html.as_uri(), settle=0.5)
        browser.wait_for("viewer.animator.actions.length > 0")
        browser.wait_for(f"viewer.animator.mixer.time > {period * cycles + 0.5}", timeout=30)
        state = browser.evaluate("JSON.stringify({playing: viewer.animator.playing, title: document.title, "
                                 "caption: document.getElementById('geomp-caption').textContent, "
                                 "time: document.getElementById('geomp-time').textContent, "
                                 "frame: !!viewer.scene_tree.find(['body_frame', 'x']).object, "
                                 "trail: !!viewer.scene_tree.find(['body_frame_trail']).object, "
                                 "collision: !!viewer.scene_tree.find(['collision', '0']).object})")
    import json

    state = json.loads(state)
    assert state["playing"], state  # past its end: it loops
    assert state["title"] == f"{name} looping" and f"{name} looping" in state["caption"]
    assert state["time"].startswith("t = ") and "cycle 1 of 1" in state["time"]
    assert state["frame"] and state["trail"] and state["collision"], state


def test_collision_shapes_are_coloured_by_side_of_the_body_frame(systems):
    """Cassie's legs apart (one side each, the pelvis on the plane); a planar chain all on the plane."""
    from pydrake.geometry import Role
    from pydrake.systems.framework import DiagramBuilder

    from drake_geomp.visualization import PosedRobot
    from drake_geomp.visualization.animation import SIDE_RGBA, side_colours

    for name, sides in (("cassie_reduced", {1, -1, 0}), ("swimmer_3", {0})):
        robot = PosedRobot(systems(name), DiagramBuilder())
        context = robot.plant.CreateDefaultContext()
        colours = side_colours(robot, context)
        assert len(colours) == len(robot.shapes(Role.kProximity))
        assert {k for k, c in SIDE_RGBA.items() if any(c is x for x in colours)} == sides
        if name == "cassie_reduced":
            names = [body.name() for body, _, _ in robot.shapes(Role.kProximity)]
            for body, colour in zip(names, colours):
                if body.startswith(("left_", "right_")):
                    # The model's left leg on +y of the pelvis frame, its right on -y.
                    assert colour is SIDE_RGBA[1 if body.startswith("left_") else -1], body
