"""The build tool of the generated model and system files: rewrites them in models/ and systems/.

    python models/build_models.py [--root REPO] [--cassie-facts cassie_model_facts.json]

The shipped swimmers, the inertial swimmer and the kinematic snakes are the
library's parametrised chains (drake_geomp.mechanics.chain_models) at the
shipped sizes; the differential-drive car, the space snake and Cassie are
built by the robot-specific builders beside this file (models/builders/).
Cassie's URDF is rewritten only given its facts JSON. The tests check that
the shipped files are what this tool writes (tests/test_models.py,
tests/test_space_snake.py).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from builders import GENERATED_BY
from builders.cassie import cassie_urdf
from builders.diff_drive import diff_drive_config, diff_drive_urdf
from builders.space_snake import space_snake_models

from drake_geomp.mechanics.chain_models import chain_urdf, inertial_swimmer_config, snake_config, swimmer_config
from drake_geomp.mechanics.models import model_url
from drake_geomp.mechanics.system_config import dump_config

REPO = Path(__file__).resolve().parents[1]
# Inertial swimmer: semi-axes of each ellipse link (3 links, total length 1).
INERTIAL_SWIMMER_AXES = (1.0 / 6.0, 1.0 / 30.0)


def shipped_chain_models():
    """(file name, text) of every generated model and system file but the space snake's and Cassie's."""
    out = []
    for N in (3, 6, 9, 12):
        name = f"swimmer_{N}"
        out.append((f"models/{name}.urdf", chain_urdf(name, N, comment=f"{N}-link low-Reynolds swimmer, total length 1",
                                                      generator=GENERATED_BY)))
        out.append((f"systems/{name}.yaml", dump_config(swimmer_config(N, model_url(f"{name}.urdf")))))
    name = "inertial_swimmer_3"
    out.append((f"models/{name}.urdf", chain_urdf(name, 3, ellipse=INERTIAL_SWIMMER_AXES, generator=GENERATED_BY,
                                                  comment="3-link swimmer of neutrally buoyant ellipses")))
    out.append((f"systems/{name}.yaml", dump_config(inertial_swimmer_config(3, model_url(f"{name}.urdf"), INERTIAL_SWIMMER_AXES))))
    for N in (3, 5):
        name = f"kinematic_snake_{N}"
        out.append((f"models/{name}.urdf", chain_urdf(name, N, comment=f"{N}-link kinematic snake", generator=GENERATED_BY)))
        out.append((f"systems/{name}.yaml", dump_config(snake_config(N, model_url(f"{name}.urdf")))))
    out.append(("models/diff_drive_3wheel.urdf", diff_drive_urdf()))
    out.append(("systems/diff_drive_3wheel.yaml", dump_config(diff_drive_config(model_url("diff_drive_3wheel.urdf")))))
    return out


def main(argv=None):
    """Rewrite the generated models and systems (and Cassie, given its facts)."""
    parser = argparse.ArgumentParser(description=main.__doc__)
    parser.add_argument("--root", default=str(REPO), help="repository root to write into (default: this tool's)")
    parser.add_argument("--cassie-facts", help="path of cassie_model_facts.json to rewrite models/cassie.urdf")
    args = parser.parse_args(argv)
    root = Path(args.root)
    for rel, text in shipped_chain_models() + space_snake_models():
        (root / rel).write_text(text)
    if args.cassie_facts:
        facts = json.loads(Path(args.cassie_facts).read_text())
        (root / "models/cassie.urdf").write_text(cassie_urdf(facts))


if __name__ == "__main__":
    main()
