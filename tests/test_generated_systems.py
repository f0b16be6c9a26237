"""swimmer_N for any N: built by the chain builder, identical to the shipped files where they exist."""

import numpy as np
import pytest

from drake_geomp.app import main
from drake_geomp.mechanics import generated_swimmer, load_system

# Both routes build the same plant from the same numbers: only round-off may differ.
SAME_TOL = 1e-12


@pytest.mark.parametrize("links", [3, 6])
def test_generated_swimmer_is_the_shipped_one(systems, links):
    shipped, generated = systems(f"swimmer_{links}"), generated_swimmer(links)
    assert generated.shape_names == shipped.shape_names
    rng = np.random.default_rng(links)
    r = rng.uniform(-1.0, 1.0, size=(5, links - 1))
    a, b = shipped.evaluate(r), generated.evaluate(r)
    for name in ("A", "dA", "metric"):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), atol=SAME_TOL, err_msg=name)


def test_any_length_loads_and_its_connection_is_symmetric():
    dut = load_system("swimmer_30")
    assert dut.n == 29 and dut.planar
    # Mirror symmetry of an even chain about its middle joint: reversing the shape
    # mirrors the forward connection row (A_x(reverse r) = -reverse(A_x(r))).
    r = np.random.default_rng(0).uniform(-0.3, 0.3, size=29)
    A = dut.local_connection(r)
    A_rev = dut.local_connection(r[::-1])
    np.testing.assert_allclose(A_rev[0], -A[0][::-1], atol=1e-10)


@pytest.mark.parametrize("name", ["swimmer_2", "swimmer_202"])
def test_out_of_range_lengths_are_one_line(capsys, name):
    code = main(["connection", name, "--shape", "0.1"])
    err = capsys.readouterr().err.strip()
    assert code == 1 and name in err and "3 to 201" in err and len(err.splitlines()) == 1
