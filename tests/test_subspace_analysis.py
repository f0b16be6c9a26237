"""PCA subspace, capture rate and isometric embedding."""

import numpy as np

from drake_geomp.gait import Gait
from drake_geomp.gait_library import reference_gait
from drake_geomp.subspace_analysis import isometric_embedding, principal_subspace, subspace_maps, summary


def test_pca_of_a_planar_gait_keeps_everything():
    gait = Gait.ellipse("s", 5, plane=(1, 3), center=[0.1, 0, 0.2, 0, 0], radii=(0.5, 0.2), angle=0.4)
    sub = principal_subspace(gait)
    assert abs(sub.fraction - 1.0) < 1e-12
    np.testing.assert_allclose(np.abs(sub.basis[[0, 2, 4]]), 0.0, atol=1e-12)


def test_isometric_embedding_of_a_flat_metric_keeps_distances():
    z = np.linspace(0, 1, 9)
    G = np.broadcast_to(np.diag([4.0, 1.0]), (9, 9, 2, 2))  # stretch z1 by 2
    E = isometric_embedding(z, z, G)
    # Isomap on a 9 x 9 grid graph: distances within 2 % (graph paths zig-zag).
    for a, b, length in (((-1, 0), (0, 0), 2.0), ((0, -1), (0, 0), 1.0), ((-1, -1), (0, 0), np.sqrt(5.0))):
        assert abs(np.linalg.norm(E[a] - E[b]) - length) < 0.02 * length


def test_capture_rate_is_between_zero_and_one_and_one_in_two_dimensions(systems):
    dut = systems("swimmer_6")
    gait = reference_gait(dut, 0.6)
    sub = principal_subspace(gait)
    maps = subspace_maps(dut, gait, sub, 0, grid=9)
    assert maps.capture_rate.min() >= 0.0 and maps.capture_rate.max() <= 1.0
    s = summary(maps, sub)
    assert 0.9 < s["pca_fraction"] <= 1.0
    # With two shape variables every plane is the shape space: capture rate 1.
    dut2 = systems("swimmer_3")
    g2 = reference_gait(dut2, 0.6)
    maps2 = subspace_maps(dut2, g2, principal_subspace(g2), 0, grid=7)
    np.testing.assert_allclose(maps2.capture_rate, 1.0, atol=1e-9)
