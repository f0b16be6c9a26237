"""Screenshots of the live explorer's page (``drake-geomp explore``) in headless Chromium.

For each system, the page is served on a free localhost port with the
system's optimal gait from ``results/gaits``; it is opened in headless
Chromium, the gait's readouts and constraint checks are awaited, the gait
is played for a moment and paused, and the page is saved as
``explorer_SYSTEM.png``.

    python studies/explorer_screenshots.py --out out/explorer_screenshots
"""

import dataclasses as dc
import time
from pathlib import Path
from typing import List

from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.app import gait_files, open_meshcat, study_main
from drake_geomp.files import path_in, write_provenance
from drake_geomp.geometry import Gait
from drake_geomp.mechanics import cached_system
from drake_geomp.visualization import Explorer, ExplorerServer, HeadlessBrowser, free_port

REPO = Path(__file__).resolve().parents[1]


@dc.dataclass
class Config:
    # Systems to show, each with results/gaits/SYSTEM.json (or gaits_folder's).
    systems: List[str] = dc.field(default_factory=lambda: ["swimmer_12", "cassie_full"])
    gaits_folder: str = "results/gaits"
    # Browser window [px].
    width: int = 1760
    height: int = 1000
    # Seconds of play before the pause and the screenshot.
    play_seconds: float = 1.3
    random_seed: int = 0


def screenshot(explorer: Explorer, path: Path, config: Config) -> Path:
    """Serve ``explorer``'s page, play its gait for a moment in headless Chromium, pause and save the page."""
    source = f"gait: {config.gaits_folder}/{explorer.system.name}.json"
    server = ExplorerServer(explorer, free_port(), source=source)
    doc = "Bokeh.documents[0]"

    def click(browser, name):
        browser.evaluate(f"Bokeh.index.find_one({doc}.get_model_by_name('{name}')).click()")

    def browse():
        with HeadlessBrowser(config.width, config.height, timeout=120) as browser:
            browser.open(server.url, settle=0.0)
            done = f"{doc}.get_model_by_name('constraints').text"
            browser.wait_for(f"window.Bokeh && {doc} && {doc}.get_model_by_name('constraints') != null && "
                             f"({done}.includes('every constraint') || {done}.includes('breaks a constraint'))",
                             timeout=600)
            click(browser, "play")
            time.sleep(config.play_seconds)
            click(browser, "pause")
            time.sleep(3.0)  # the last poses reach the page and Meshcat
            return browser.screenshot(path)

    return server.run_beside(browse, duration=900.0, join_s=30.0)


def run(config: Config, output_dir: Path):
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    folder = REPO / config.gaits_folder
    meshcat = open_meshcat(free_port())
    written = []
    for name in config.systems:
        system = cached_system(name)
        explorer = Explorer(system, Gait.load(path_in(folder, name, ".json")), meshcat,
                            path_in(output_dir, f"{name}_explored", ".json"), system_source=name)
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
