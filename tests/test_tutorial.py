"""The README's "your own robot" walk-through, run as a new user would."""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


@pytest.mark.slow
def test_your_own_robot_tutorial(tmp_path):
    text = README.read_text()
    block = re.search(r"<!-- tutorial:start -->\s*```sh\n(.*?)```\s*<!-- tutorial:end -->", text, re.S).group(1)
    env = dict(os.environ, PATH=str(Path(sys.executable).parent) + os.pathsep + os.environ.get("PATH", ""),
               MPLBACKEND="Agg")
    run = subprocess.run(["bash", "-euo", "pipefail", "-c", block], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr[-2000:]
    connection = json.loads((tmp_path / "connection.json").read_text())
    assert connection["system"] == "swimmer4" and len(connection["A"]) == 3 and len(connection["A"][0]) == 3
    result = json.loads((tmp_path / "run" / "result.json").read_text())
    assert result["success"] and result["efficiency_exact"] > 0
    displacement = json.loads((tmp_path / "displacement.json").read_text())
    assert abs(displacement["cbvi"][0] - displacement["exact"][0]) < 0.05 * abs(displacement["exact"][0])
    assert "oscillation over the cycle" in run.stdout
