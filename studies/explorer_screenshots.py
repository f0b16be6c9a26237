"""Screenshots of the live explorer (``drake-geomp explore``) in headless Chromium.

For each system, the explorer is served on a free localhost port with the
system's optimal gait from ``results/gaits``; the page is opened in headless
Chromium, its control panel opened, the gait played for a moment and paused,
and the view saved as ``explorer_SYSTEM.png``.

    python studies/explorer_screenshots.py --out out/explorer_screenshots
"""

import dataclasses as dc
import threading
import time
from pathlib import Path
from typing import List

from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.app import gait_files, open_meshcat, study_main
from drake_geomp.files import path_in, write_provenance
from drake_geomp.geometry import Gait
from drake_geomp.mechanics import cached_system
from drake_geomp.visualization import (
    PAUSE,
    PLAY,
    Explorer,
    HeadlessBrowser,
    free_port,
    js_click_button,
    js_has_controls,
)

REPO = Path(__file__).resolve().parents[1]


@dc.dataclass
class Config:
    # Systems to show, each with results/gaits/SYSTEM.json (or gaits_folder's).
    systems: List[str] = dc.field(default_factory=lambda: ["swimmer_12", "cassie_full"])
    gaits_folder: str = "results/gaits"
    # Browser window [px].
    width: int = 1500
    height: int = 900
    # Seconds of play before the pause and the screenshot.
    play_seconds: float = 1.3
    random_seed: int = 0


def screenshot(explorer: Explorer, path: Path, config: Config) -> Path:
    """Serve ``explorer``, play its gait for a moment in headless Chromium, pause and save the view."""
    url, outcome = explorer.meshcat.web_url(), {}

    def browse():
        try:
            with HeadlessBrowser(config.width, config.height) as browser:
                browser.open(url, settle=2.0)
                browser.wait_for(js_has_controls([PLAY, PAUSE]))
                browser.evaluate("viewer.gui.open()")
                browser.evaluate(js_click_button(PLAY))
                time.sleep(config.play_seconds)
                browser.evaluate(js_click_button(PAUSE))
                time.sleep(4.0)  # the last poses and the card (sent again once settled) reach the page
                outcome["path"] = browser.screenshot(path)
        except BaseException as e:
            outcome["error"] = e
        finally:
            explorer.quit = True

    thread = threading.Thread(target=browse, daemon=True)
    thread.start()
    explorer.run(duration=120.0)  # Meshcat is served from this thread
    thread.join(10)
    if "error" in outcome:
        raise outcome["error"]
    return outcome["path"]


def run(config: Config, output_dir: Path):
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    folder = REPO / config.gaits_folder
    meshcat = open_meshcat(free_port())
    written = []
    for name in config.systems:
        system = cached_system(name)
        explorer = Explorer(system, Gait.load(path_in(folder, name, ".json")), meshcat, path_in(output_dir, f"{name}_explored", ".json"))
        written.append(screenshot(explorer, path_in(output_dir, f"explorer_{name}", ".png"), config))
        print(f"wrote {written[-1]}", flush=True)
    return written


def inputs(config: Config) -> list:
    """The files the study reads."""
    return gait_files(REPO / config.gaits_folder)


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/explorer_screenshots", publishes=False, options={"--gaits": dict(dest="gaits_folder", help="folder of the gaits SYSTEM.json (default: results/gaits)")}, inputs=inputs)


if __name__ == "__main__":
    main()
