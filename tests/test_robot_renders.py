"""Renders of Cassie from its geometry (studies/cassie_renders.py): the pose follows the gait, and a rendered
view shows the robot."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from drake_geomp.geometry import Gait, integrate_samples, sample_gait
from drake_geomp.visualization import chromium_available, robot_renders
from drake_geomp.visualization.robot_renders import PIXELS_PER_METRE

ROOT = Path(__file__).resolve().parents[1]
GAIT = ROOT / "results" / "gaits" / "cassie_full.json"
_spec = importlib.util.spec_from_file_location("cassie_renders", ROOT / "studies" / "cassie_renders.py")
cassie_renders = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(cassie_renders)


@pytest.fixture(scope="module")
def cassie(systems):
    system = systems("cassie_full")
    return system, Gait.load(GAIT), cassie_renders.CassieScene(system)


def test_quarter_point_pose_follows_the_gait(cassie):
    system, gait, scene = cassie
    poses, so_far, _, _ = cassie_renders.cassie_render_data(system, gait, steps=64)
    name, r, R = poses[2]  # t = T/4: step 16 of 64
    phase = 2 * np.pi * 16 / 64
    np.testing.assert_allclose(r, gait(phase), atol=1e-12)
    scene.pose(r, R)
    plant, ctx = scene.plant, scene.context
    for k, shape_name in enumerate(system.shape_names):  # each joint driven by a shape variable alone
        joint = system.config.shape[k].joints
        if len(joint) == 1:
            (joint_name, coefficient), = joint.items()
            assert plant.GetJointByName(joint_name).get_angle(ctx) == pytest.approx(coefficient * r[k], abs=1e-12)
    # The pelvis orientation is the reconstruction's g at that step, computed here on its own.
    _, path = integrate_samples(system.group, sample_gait(system, gait, 64), return_path=True)
    R_WP = scene.pelvis_pose().rotation().matrix()
    np.testing.assert_allclose(R_WP, path[16], atol=1e-9)
    assert not np.allclose(R_WP, np.eye(3), atol=1e-2)  # the robot has turned by then
    assert abs(so_far[2]) > 1.0
    np.testing.assert_allclose(plant.CalcCenterOfMassPositionInWorld(ctx), 0.0, atol=1e-12)


@pytest.mark.skipif(not chromium_available(), reason="needs chromium and websocket-client")
def test_rendered_view_is_not_blank(cassie, tmp_path):
    import matplotlib.pyplot as plt

    system, gait, _ = cassie
    poses, *_ = cassie_renders.cassie_render_data(system, gait, steps=64)
    written, boxes = cassie_renders.render_poses(system, poses[:1], tmp_path, settle=1.0)
    image = plt.imread(written[(poses[0][0], "side")])[..., :3]
    centre, width, height = boxes["side"]
    assert image.shape[:2] == (round(height * PIXELS_PER_METRE), round(width * PIXELS_PER_METRE))
    background = np.all(image > 0.97, axis=-1)
    assert background.mean() > 0.5  # mostly white page
    assert (~background).mean() > 0.01  # and the robot on it
    blue = (image[..., 2] > image[..., 0] + 0.25)  # the left leg
    orange = (image[..., 0] > image[..., 2] + 0.4)  # the right leg
    assert blue.sum() > 100 and orange.sum() > 100


def test_without_chromium_the_figure_is_skipped_with_a_message(cassie, tmp_path, monkeypatch, capsys):
    system, gait, _ = cassie
    monkeypatch.setattr(robot_renders, "find_chromium", lambda: None)
    assert cassie_renders.plot_cassie_renders([system], [gait], tmp_path, tmp_path / "renders") is None
    out = capsys.readouterr().out
    assert out.count("\n") == 1 and "chromium" in out
    assert not list(tmp_path.glob("*.png"))
