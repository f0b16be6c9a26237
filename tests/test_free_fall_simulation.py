"""Drake's multibody dynamics of Cassie in free fall against the kinematic prediction."""

import pytest

from drake_geomp.optimization import reference_gait
from drake_geomp.simulation import simulate_free_fall

# The simulator's accuracy is 1e-8; tracking is computed-torque exact.
ROTATION_TOL = 1e-6


class CountingRecording:
    """What a simulation calls on a recording: attach before the diagram is built, finish at the end."""

    def __init__(self, inner):
        self.inner, self.calls = inner, []

    def attach(self, builder, scene_graph):
        self.calls.append(("attach", builder.already_built()))
        self.inner.attach(builder, scene_graph)

    def finish(self, plant, plant_context):
        self.calls.append(("finish", plant_context.get_time()))
        self.inner.finish(plant, plant_context)


def test_cassie_free_fall_matches_the_reconstruction(systems, tmp_path):
    from drake_geomp.visualization import MeshcatRecording

    dut = systems("cassie_reduced")
    recording = CountingRecording(MeshcatRecording(tmp_path / "run.html"))
    result = simulate_free_fall(dut, reference_gait(dut, 0.3), periods=1, recording=recording)
    assert abs(result.rotation_predicted[1]) > 0.01  # it does pitch
    assert result.relative_error < ROTATION_TOL
    assert result.max_tracking_error < 1e-6
    assert result.max_momentum < 1e-6
    # The simulation knows no Meshcat: the recording it was given attached once, finished at the end.
    assert recording.calls == [("attach", False), ("finish", pytest.approx(1.0))]
    html = (tmp_path / "run.html").read_text()
    assert "<html" in html.lower() and "animation" in html and len(html) > 100000


def test_free_fall_needs_an_so3_system(systems):
    with pytest.raises(ValueError, match="SO\\(3\\)"):
        simulate_free_fall(systems("swimmer_3"), reference_gait(systems("swimmer_3"), 0.3))


@pytest.mark.slow
def test_swimmer_in_a_drag_field_tends_to_the_kinematic_prediction(systems):
    from drake_geomp.simulation import simulate_in_drag

    dut = systems("swimmer_3")
    result = simulate_in_drag(dut, reference_gait(dut, 0.6), eps=1e-2)
    # Measured: relative error 3e-2 at eps = 0.1, 9e-4 at 0.01, 2e-5 at 0.001.
    assert result.error < 2e-3
    assert result.max_tracking_error < 1e-6


def test_plant_velocities_balance_drag_on_an_even_swimmer(systems):
    """With the body moving as the connection says, the drag wrenches on all links sum to zero."""
    import numpy as np
    from pydrake.multibody.tree import JacobianWrtVariable

    from drake_geomp.simulation.drag_field_simulation import drag_wrenches

    dut = systems("swimmer_6")
    plant, ctx = dut.plant, dut.context
    rng = np.random.default_rng(0)
    r, r_dot = rng.uniform(-0.5, 0.5, dut.n), rng.normal(size=dut.n)
    v = dut.plant_velocities(r, r_dot)
    plant.SetVelocities(ctx, v)
    frames = [(moving, frame.GetFixedPoseInBodyFrame()) for _, moving, _, frame in dut.constraint_frames]
    total = np.zeros(6)
    for body, p_B, F_W in drag_wrenches(plant, ctx, frames, list(dut.W)):
        J = plant.CalcJacobianSpatialVelocity(ctx, JacobianWrtVariable.kV, body.body_frame(), p_B,
                                              plant.world_frame(), plant.world_frame())
        total += (J.T @ F_W.get_coeffs())[:6]
    scale = np.abs(r_dot).max() * 0.1
    np.testing.assert_allclose(total, 0.0, atol=1e-12 * max(scale, 1.0))


def test_a_gait_outside_the_limits_is_refused_before_simulating(systems):
    import numpy as np

    from drake_geomp.errors import ShapeError
    from drake_geomp.geometry import Gait

    dut = systems("cassie_reduced")
    gait = reference_gait(dut, 0.3)
    wild = Gait(dut.name, gait.a0, gait.a * 0 + np.where(gait.a != 0, 3.0, 0.0), gait.b)
    with pytest.raises(ShapeError, match="outside its limits"):
        simulate_free_fall(dut, wild)


def test_untracked_runs_are_reported(systems):
    from drake_geomp.errors import GaitError
    from drake_geomp.simulation.free_fall_simulation import check_tracking

    with pytest.raises(GaitError, match="cannot be tracked"):
        check_tracking(systems("cassie_reduced"), 0.2)
    check_tracking(systems("cassie_reduced"), 1e-9)
