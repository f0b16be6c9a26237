"""Re-orienting free-floating robots: the motion-planning study's SO(3) systems and its tumbling Cassie.

``studies/motion_planning.py`` with cassie_full and space_snake_20 (20
random goal orientations each, open and closed loop under model error) and
the tumbling case (cassie_full turning at the start, upright at a given
time) as its defaults, published under its own record so the planar run
keeps its own. Every option is motion_planning's.

    python studies/rotation_planning.py --out out/rotation_planning [--publish results]
"""

import dataclasses as dc
from pathlib import Path
from typing import List

from drake_geomp.app import module_from_file, study_main

planning = module_from_file(Path(__file__).with_name("motion_planning.py"), "motion_planning")


@dc.dataclass
class Config(planning.Config):
    systems: List[str] = dc.field(default_factory=lambda: ["space_snake_20", "cassie_full"])
    tumbling_system: str = "cassie_full"


def main(argv=None):
    return study_main(argv, __doc__, Config, planning.run, out="out/rotation_planning", inputs=planning.inputs)


if __name__ == "__main__":
    main()
