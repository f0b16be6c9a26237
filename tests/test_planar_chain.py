"""The planar-chain recursions against the general path (Drake's frame Jacobians), and their coverage.

Every quantity the chain path returns (A, the cost metric and its trace,
d(A v)/dr, d(v^T M v)/dr, M v, the pullback through A) is compared with the
same system's general path, at random shapes and velocities, over chains of
several lengths, odd and even (the even ones turn their body frame with the
shape), with the body frame in the middle and at one end.
"""

import dataclasses as dc

import numpy as np
import pytest

from drake_geomp.mechanics import BodyFrameConfig, LocomotionSystem, chain_urdf, load_system, swimmer_config

CHAINS = ["swimmer_3", "swimmer_6", "swimmer_13", "swimmer_30", "end_frame_7", "inertial_swimmer_3"]
# Relative agreement of the two paths (round-off of sums over up to 30 frames).
PATH_TOL = 1e-10


def _end_frame_swimmer(links):
    """A drag chain whose body frame sits on the first link, turned and offset: every joint on one side of it."""
    config = swimmer_config(links, urdf="end_frame.urdf")
    config = dc.replace(config, name=f"end_frame_{links}",
                        body_frame=BodyFrameConfig(body="link_1", xyz=[0.03, 0.01, 0.0], rpy=[0.0, 0.0, 0.3]))
    return LocomotionSystem(config, source=config.name, model_text=chain_urdf("end_frame", links))


@pytest.fixture(scope="module")
def pairs():
    """name -> (system, a copy of it that takes the general path), built once for the module."""
    out = {}
    for name in CHAINS:
        def build(name=name):
            return _end_frame_swimmer(7) if name.startswith("end_frame") else load_system(name)

        fast, general = build(), build()
        general.planar_chain = None
        out[name] = (fast, general)
    return out


def _close(a, b):
    np.testing.assert_allclose(a, b, rtol=0, atol=PATH_TOL * max(1.0, np.abs(b).max()))


def _random(system, rng, count=6):
    lo, hi = system.shape_box
    return rng.uniform(0.4 * lo, 0.4 * hi, (count, system.n)), rng.normal(size=(count, system.n))


@pytest.mark.parametrize("name", CHAINS)
def test_chain_path_equals_the_general_path(pairs, name):
    fast, general = pairs[name]
    assert fast.planar_chain is not None
    r, v = _random(fast, np.random.default_rng(len(name)))
    a, b = fast.evaluate(r, derivatives=False), general.evaluate(r, derivatives=False)
    _close(a.A, b.A)
    _close(a.metric, b.metric)
    _close(a.metric_scale, b.metric_scale)
    along, reference = fast.evaluate_along(r, v), general.evaluate_along(r, v)
    for field in ("A", "dA_along", "dmetric_along", "metric_v"):
        _close(getattr(along, field), getattr(reference, field))
    L = np.random.default_rng(3).normal(size=(len(r), 3, fast.n))
    (A1, pull1), (A2, pull2) = fast.connection_and_pullback(r), general.connection_and_pullback(r)
    _close(A1, A2)
    _close(pull1(L), pull2(L))


def test_chain_path_derivatives_match_finite_differences(pairs):
    """d(A v)/dr and d(v^T M v)/dr of the chain path against central differences of its own A and M v."""
    fast, _ = pairs["swimmer_13"]
    r, v = _random(fast, np.random.default_rng(11), 2)
    along = fast.evaluate_along(r, v)
    h = 1e-6
    for b in range(fast.n):
        e = np.zeros(fast.n)
        e[b] = h
        plus, minus = fast.evaluate(r + e, derivatives=False), fast.evaluate(r - e, derivatives=False)
        dAv = np.einsum("pdn,pn->pd", plus.A - minus.A, v) / (2 * h)
        dq = np.einsum("pi,pij,pj->p", v, plus.metric - minus.metric, v) / (2 * h)
        np.testing.assert_allclose(along.dA_along[:, :, b], dAv, atol=1e-7 * max(1.0, np.abs(dAv).max()))
        np.testing.assert_allclose(along.dmetric_along[:, b], dq, atol=1e-7 * max(1e-3, np.abs(dq).max()))


@pytest.mark.parametrize("name", ["kinematic_snake_5", "diff_drive_3wheel", "cassie_reduced"])
def test_systems_it_does_not_cover_keep_the_general_path(systems, name):
    """Kinematic constraints, wheels on another body's material point, 3-D trees: no chain path."""
    assert systems(name).planar_chain is None
