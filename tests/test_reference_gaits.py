"""Reference gaits: the values declared in the system files reproduce the stored gaits exactly."""

import json
from pathlib import Path

import numpy as np
import pytest

from drake_geomp.mechanics import shipped_system_names
from drake_geomp.optimization import reference_gait

STORED = json.loads((Path(__file__).parent / "data" / "reference_gaits.json").read_text())


@pytest.mark.parametrize("name", shipped_system_names())
def test_reference_gait_is_unchanged(systems, name):
    dut = systems(name)
    for key, stored in STORED.items():
        system, scale, order = key.split("|")
        if system != name:
            continue
        gait = reference_gait(dut, float(scale), int(order))
        for part in ("a0", "a", "b"):
            np.testing.assert_array_equal(getattr(gait, part), np.array(stored[part]), err_msg=f"{key} {part}")
