"""Property: every malformed input exits 1 with one line, no traceback, and writes nothing.

Hypothesis feeds ``drake_geomp.app.cli.main`` system files, gait files and
argument lists that are wrong in one way each (the strategies only make
inputs an independent rule says are invalid), always with an output folder
that must stay unwritten. Malformed inputs must fail before any work, so no
example optimises anything.
"""

import contextlib
import io
import json
import math
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from drake_geomp.app import main
from drake_geomp.mechanics import systems_dir

SWIMMER = (systems_dir() / "swimmer_3.yaml").read_text()
GOOD_GAIT = {"system": "swimmer_3", "order": 1, "a0": [0.0, 0.0], "a": [[0.5], [0.0]], "b": [[0.0], [0.5]]}
# Bounded and reproducible: a few dozen examples a property, under a minute in all.
PROPERTY = settings(max_examples=40, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


# The command line's load_system memoised for shipped names, in every test of the module (conftest.py).
pytestmark = pytest.mark.usefixtures("shipped_systems_loaded_once")


def refused(argv, out: Path):
    """Run the command line; assert it exits 1 with one error line and leaves ``out`` unwritten."""
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main([str(a) for a in argv])
    err = stderr.getvalue()
    lines = err.strip().splitlines()
    assert code == 1, (argv, err)
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in err, (argv, err)
    assert not out.exists() or (out.is_dir() and not any(out.iterdir())), argv


def folder():
    return tempfile.TemporaryDirectory(prefix="drake_geomp_cli_")


# ---------------------------------------------------------- system files
def yaml_scalar(value) -> str:
    if isinstance(value, float) and not math.isfinite(value):
        return ".nan" if math.isnan(value) else (".inf" if value > 0 else "-.inf")
    return json.dumps(value)  # strings quoted: never read as numbers


not_a_number = st.one_of(st.text(min_size=0, max_size=8), st.booleans(), st.none(),
                         st.lists(st.integers(), max_size=2))
not_positive = st.one_of(st.floats(max_value=0.0), st.just(math.nan), st.just(math.inf))
IDENTIFIER = st.from_regex(r"[a-z][a-z_]{0,10}", fullmatch=True)
KNOWN_KEYS = {"name", "description", "urdf", "group", "body_frame", "constraint_frames", "shape",
              "nominal_joint_positions", "cost_metric", "direction"}


@st.composite
def malformed_system(draw):
    """(file bytes, what is wrong) for a swimmer_3 file with one mistake."""
    kind = draw(st.sampled_from(["type", "range", "duplicate", "unknown", "bytes", "tag", "gain", "joint",
                                 "group", "missing"]))
    text = SWIMMER
    if kind == "type":
        key = draw(st.sampled_from(["length", "drag_ratio", "drag_coefficient"]))
        text = text.replace("  length: 0.3333333333333333", f"  {key}: {yaml_scalar(draw(not_a_number))}", 1)
    elif kind == "range":
        key = draw(st.sampled_from(["length", "drag_ratio", "drag_coefficient"]))
        text = text.replace("  length: 0.3333333333333333", f"  length: 0.3\n  {key}: {yaml_scalar(draw(not_positive))}", 1)
        text = text.replace("  length: 0.3\n  length:", "  length:", 1)
    elif kind == "duplicate":
        text += f"{draw(st.sampled_from(sorted(KNOWN_KEYS)))}: {yaml_scalar(draw(st.text(max_size=5)))}\n"
    elif kind == "unknown":
        text += f"{draw(IDENTIFIER.filter(lambda k: k not in KNOWN_KEYS))}: 1\n"
    elif kind == "bytes":
        cut = draw(st.integers(0, len(text)))
        bad = draw(st.sampled_from([b"\xff", b"\xc3", b"\xe9", b"\x80\x80"]))
        return text[:cut].encode() + bad + text[cut:].encode(), kind
    elif kind == "tag":
        text = text.replace("description:", f"description: !!python/{draw(st.sampled_from(['name:os.system', 'object:list']))}\nx:", 1)
    elif kind == "gain":
        text = text.replace("joint_1: 1.0", f"joint_1: {yaml_scalar(draw(st.sampled_from([0.0, -0.0, math.nan, math.inf])))}")
    elif kind == "joint":
        text = text.replace("joint_2: 1.0", f"joint_1: {draw(st.floats(0.1, 2.0))}")
    elif kind == "group":
        text = text.replace("group: SE2", f"group: {yaml_scalar(draw(st.text(max_size=6).filter(lambda g: g not in ('SE2', 'SO3'))))}")
    else:
        key = draw(st.sampled_from(["name", "urdf", "group", "cost_metric"]))
        text = "\n".join(line for line in text.splitlines() if not line.startswith(f"{key}:"))
    return text.encode(), kind


@PROPERTY
@given(malformed_system())
def test_malformed_system_files_are_refused(case):
    data, _kind = case
    with folder() as tmp:
        tmp = Path(tmp)
        (tmp / "mine.yaml").write_bytes(data)
        (tmp / "gait.json").write_text(json.dumps(GOOD_GAIT))
        refused(["plot", "connection", tmp / "mine.yaml", "--gait", tmp / "gait.json", "--out", tmp / "out"], tmp / "out")


# ------------------------------------------------------------ gait files
def wrong_shape(rows, cols):
    """Lists of numbers whose shape is not (rows, cols)."""
    sizes = st.tuples(st.integers(0, 3), st.integers(0, 3)).filter(lambda s: s != (rows, cols))
    return sizes.flatmap(lambda s: st.lists(st.lists(st.floats(-1, 1), min_size=s[1], max_size=s[1]),
                                            min_size=s[0], max_size=s[0]))


not_numbers = st.one_of(st.text(max_size=4), st.booleans(), st.none(), st.integers(), st.dictionaries(st.text(max_size=2), st.integers(), max_size=2))


@st.composite
def malformed_gait(draw):
    """Gait file text with one mistake."""
    gait = json.loads(json.dumps(GOOD_GAIT))
    kind = draw(st.sampled_from(["order", "coefficients", "entries", "keys", "truncated", "system", "non_finite", "degenerate", "limits"]))
    if kind == "order":
        gait["order"] = draw(st.one_of(st.integers(max_value=0), st.integers(65, 10**6), st.booleans(),
                                       st.floats(), st.text(max_size=3), st.none()))
    elif kind == "coefficients":
        key = draw(st.sampled_from(["a", "b"]))
        gait[key] = draw(wrong_shape(2, 1))
    elif kind == "entries":
        key = draw(st.sampled_from(["a0", "a", "b"]))
        gait[key] = draw(not_numbers) if draw(st.booleans()) else [draw(not_numbers), 0.0]
    elif kind == "keys":
        if draw(st.booleans()):
            del gait[draw(st.sampled_from(sorted(gait)))]
        else:
            gait[draw(st.text(max_size=5).filter(lambda k: k not in GOOD_GAIT))] = 1
    elif kind == "truncated":  # every proper prefix of a JSON object is invalid JSON
        text = json.dumps(gait)
        return text[: draw(st.integers(0, len(text) - 1))]
    elif kind == "system":
        gait["system"] = draw(st.text(max_size=10).filter(lambda s: s != "swimmer_3"))
    elif kind == "non_finite":
        gait[draw(st.sampled_from(["a", "b"]))][0][0] = draw(st.sampled_from([math.nan, math.inf, -math.inf]))
    elif kind == "degenerate":  # a point, or a segment traced back and forth
        gait["a"], gait["b"] = [[draw(st.sampled_from([0.0, 0.3]))], [0.0]], [[0.0], [0.0]]
    else:  # outside the limits [-2.5, 2.5]
        gait["a0"] = [draw(st.floats(3.0, 1e300)) * draw(st.sampled_from([-1, 1])), 0.0]
    return json.dumps(gait)


@PROPERTY
@given(malformed_gait())
def test_malformed_gait_files_are_refused(text):
    with folder() as tmp:
        tmp = Path(tmp)
        (tmp / "gait.json").write_text(text)
        refused(["plot", "connection", "swimmer_3", "--gait", tmp / "gait.json", "--out", tmp / "out"], tmp / "out")


# -------------------------------------------------------- argument lists
def _number(text, kind):
    try:
        value = kind(text)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


def valid_value(option, text):
    """The rule each number option follows, written independently of the parser."""
    if option in ("--max-iterations", "--cycles", "--grid"):
        value = _number(text, int)
        low, high = {"--max-iterations": (1, math.inf), "--cycles": (1, 100), "--grid": (2, 200)}[option]
        return value is not None and low <= value <= high
    value = _number(text, float)  # --time-limit
    return value is not None and value >= 0


NUMBER_TEXT = st.one_of(st.integers(-10**6, 10**6).map(str), st.floats(allow_nan=True, allow_infinity=True).map(repr),
                        st.text(alphabet="0123456789.-+eE,nainf ", max_size=8))


def shape_is_valid(text):
    parts = text.split(",")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        return False
    return "" not in parts and len(values) == 2 and all(math.isfinite(v) and -2.5 <= v <= 2.5 for v in values)


@st.composite
def bad_arguments(draw, out, gait, afile):
    """An argument list with one mistake; out must stay unwritten."""
    kind = draw(st.sampled_from(["number", "unknown", "choice", "shape", "missing", "out"]))
    base = {"optimize": ["optimize", "swimmer_3", "--out", out],
            "animate": ["animate", "swimmer_3", "--gait", gait, "--out", out / "a.html"],
            "plot": ["plot", "connection", "swimmer_3", "--gait", gait, "--out", out]}
    if kind == "number":
        command, option = draw(st.sampled_from([("optimize", "--max-iterations"), ("optimize", "--time-limit"),
                                                ("animate", "--cycles"), ("plot", "--grid")]))
        value = draw(NUMBER_TEXT.filter(lambda v: not valid_value(option, v)))
        tail = [f"{option}={value}"] if draw(st.booleans()) else [option, value]
        return base[command] + tail
    if kind == "unknown":
        command = draw(st.sampled_from(sorted(base)))
        known = ("--out", "--gait", "--grid", "--cycles", "--direction", "--init", "--solver", "--max-iterations",
                 "--time-limit", "--json", "--help", "--debug")
        name = draw(IDENTIFIER.map(lambda s: "--" + s.replace("_", "-")).filter(lambda o: not any(k.startswith(o) for k in known)))
        return base[command] + [name]
    if kind == "choice":
        option = draw(st.sampled_from(["--solver", "--coordinates", "--integrator", "kind"]))
        value = draw(st.text(max_size=8).filter(lambda v: v not in ("snopt", "ipopt", "original", "optimal", "simulator", "fast", "connection", "subspace")))
        if option == "kind":  # a positional: a leading "-" would make it an option (-h is help)
            value = value.lstrip("-") or "x"
            return ["plot", value, "swimmer_3", "--gait", gait, "--out", out]
        if option == "--solver":
            return base["optimize"] + [f"--solver={value}"]
        return ["displacement", "swimmer_3", "--gait", gait, f"{option}={value}"]
    if kind == "shape":
        value = draw(NUMBER_TEXT.filter(lambda v: not shape_is_valid(v)))
        return ["connection", "swimmer_3"] + ([f"--shape={value}"] if draw(st.booleans()) else ["--shape", value])
    if kind == "missing":
        argv = draw(st.sampled_from(sorted(base)))
        full = base[argv]
        drop = draw(st.sampled_from([i for i, a in enumerate(full) if str(a).startswith("--")]))
        return full[:drop] + full[drop + 2:]
    command = draw(st.sampled_from(sorted(base)))
    argv = list(base[command])
    argv[argv.index("--out") + 1] = draw(st.sampled_from(["", afile if command != "animate" else out.parent, afile / "below"]))
    return argv


@PROPERTY
@given(st.data())
def test_bad_argument_lists_are_refused(data):
    with folder() as tmp:
        tmp = Path(tmp)
        (tmp / "gait.json").write_text(json.dumps(GOOD_GAIT))
        (tmp / "afile").write_text("keep")
        out = tmp / "out"
        refused(data.draw(bad_arguments(out, tmp / "gait.json", tmp / "afile")), out)
        assert (tmp / "afile").read_text() == "keep"
