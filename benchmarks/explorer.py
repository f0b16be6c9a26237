"""How quickly the explorer's page answers a slider, measured in the browser.

For each system the page is served on localhost and opened in headless
Chromium (with web security off, so that the page's script can watch the
Meshcat view in its frame). A slider is moved as a drag moves it (its
value set in the page, which sends it to the server), and the time is
taken in the page from that input to

- the plots' data changing (the shape's dot on the shape-space views), and
- Meshcat receiving the robot's new pose (its set_transform messages);

the answer is the later of the two. Each answer is checked: the dot the page
shows when the time is taken must be the new pose's (the slider's shape, or
the gait's shape at the new phase, projected on the view's plane), so that an
earlier update arriving late is never timed as this one. ``--moves`` moves of a shape slider and
of the gait's phase slider, one after another with a pause between them;
and moves of harmonic 1's amplitude, whose answer is the gait's loop
redrawn and the robot posed (the new gait's readouts follow from the
worker; their time is printed too). Prints the median and worst of each
and writes ``explorer.md`` with the targets: swimmer_12 <= 0.2 s median
and <= 0.5 s worst, cassie_full <= 0.5 s median (shape and phase sliders).

    python benchmarks/explorer.py [--systems swimmer_12 cassie_full] [--moves 30] [--out results/benchmarks]
"""

import argparse
import json
import sys
import time
from pathlib import Path

import _common as common  # first: it pins the BLAS threads
import numpy as np

from drake_geomp.app import open_meshcat, starting_gait
from drake_geomp.mechanics import load_system
from drake_geomp.visualization import Explorer, ExplorerServer, HeadlessBrowser, free_port

TARGETS = {"swimmer_12": (0.2, 0.5), "cassie_full": (0.5, None)}  # median, worst [s]
PAUSE_S = 0.25
DOC = "Bokeh.documents[0]"

# Watches the plots' sources and Meshcat's messages; moves a slider and resolves with the delays [ms].
FRAME = """
window.__frame = () => {
  const view = Bokeh.index.find_one(Bokeh.documents[0].get_model_by_name("robot view"));
  return (view.shadow_el || view.el.shadowRoot || view.el).querySelector("iframe");
};
"""
WATCH = """
(() => {
  const doc = Bokeh.documents[0];
  window.__t = {};  // name -> [[time, what the dot showed], ...]: every change, in order
  const note = (name, what) => (window.__t[name] = window.__t[name] || []).push([performance.now(), what]);
  const dot = doc.get_model_by_name("shape dot");
  for (const name of ["shape dot", "gait curve", "cycle exact 0"]) {
    const s = doc.get_model_by_name(name);
    // The cycle readout is first cleared for a new gait: its time is that of the new gait's values.
    s.properties.data.change.connect(() => {
      if (name !== "cycle exact 0" || s.data.value.length > 0) note(name, [dot.data.x[0], dot.data.y[0]]);
    });
  }
  const viewer = window.__frame().contentWindow.viewer;
  const handle = viewer.handle_command.bind(viewer);
  viewer.handle_command = (cmd) => { if (cmd.type === "set_transform") note("meshcat", null); handle(cmd); };
  // The first change of each after the move: [delays [ms] (NaN: none within the wait), the dot then].
  window.__move = (slider, value, plot, also) => new Promise((resolve) => {
    const t0 = performance.now();
    doc.get_model_by_name(slider).value = value;
    const first = (k) => (window.__t[k] || []).find((e) => e[0] > t0);
    const wait = () => {
      const now = performance.now(), answered = [plot, "meshcat"].every((k) => first(k));
      const all = answered && also.every((k) => first(k));
      if (all || (answered && now - t0 > ALSO_WAIT_MS) || now - t0 > 20000) {
        if (!answered) { resolve(null); return; }
        const delay = (k) => (first(k) ? first(k)[0] - t0 : NaN);
        resolve([[delay(plot), delay("meshcat"), ...also.map(delay)], first(plot)[1]]);
      } else setTimeout(wait, 2);
    };
    wait();
  });
  return true;
})()
""".replace("ALSO_WAIT_MS", "10000")



DOT_TOL = 1e-6  # [rad]: the dot shown against the new pose's (the page rounds nothing)


def moves(browser, slider, values, plot, also=(), expected_dot=None):
    """The delays [s] of each move, and how many of the timed answers showed the new pose's dot (checked
    when ``expected_dot(v)`` gives it)."""
    out, checked = [], 0
    for v in values:
        got = browser.evaluate(f"window.__move({json.dumps(slider)}, {float(v)!r}, {json.dumps(plot)}, "
                               f"{json.dumps(list(also))})")
        if got is None:
            raise RuntimeError(f"{slider} = {v}: the page did not answer within 20 s")
        delays, dot = got
        if expected_dot is not None:
            want = expected_dot(float(v))
            if np.max(np.abs(np.asarray(dot, float) - want)) > DOT_TOL:
                raise RuntimeError(f"{slider} = {v}: the answer timed showed the dot at {dot}, not the new pose's "
                                   f"{want.tolist()}: an earlier update was timed")
            checked += 1
        out.append(np.array(delays, dtype=float) / 1000.0)  # null: none within the wait
        time.sleep(PAUSE_S)
    return np.array(out), checked


def measure(name: str, count: int) -> list:
    system = load_system(name)
    gait, _ = starting_gait(system, None)
    explorer = Explorer(system, gait, open_meshcat(None), "unused.json", system_source=name)
    server = ExplorerServer(explorer, free_port())
    rows = []

    def work():
        with HeadlessBrowser(1800, 1000, timeout=120,
                             extra_args=("--disable-web-security", "--disable-site-isolation-trials")) as b:
            b.open(server.url, settle=0.0)
            b.wait_for(f"window.Bokeh && {DOC} && {DOC}.get_model_by_name('readouts') != null && "
                       f"!{DOC}.get_model_by_name('readouts').text.includes('measuring')", timeout=300)
            b.evaluate(FRAME)
            b.wait_for("(() => { try { return !!window.__frame().contentWindow.viewer; } catch (e) { return false; } })()",
                       timeout=120)
            time.sleep(2.0)  # the first measurements of the gait finish
            b.evaluate(WATCH)
            lo, hi = system.shape_box
            i = 0
            shape = np.linspace(0.7 * lo[i] + 0.3 * hi[i], 0.3 * lo[i] + 0.7 * hi[i], count)
            page = server.pages[-1]
            base = explorer.shape.copy()

            def at_shape(v):
                r = base.copy()
                r[i] = v
                return page.plane.to_plane(r)[0]

            shape_t = moves(b, f"shape {system.shape_names[i]}", shape, "shape dot", expected_dot=at_shape)
            phase_t = moves(b, "phase", np.linspace(0.2, 6.0, count), "shape dot",
                            expected_dot=lambda v: page.plane.to_plane(explorer.gait(np.array([v])))[0])
            amp_t = moves(b, "amplitude 1", np.linspace(0.9, 1.1, max(count // 3, 3)), "gait curve",
                          also=("cycle exact 0",))
            return [("shape variable " + system.shape_names[i], shape_t), ("gait phase", phase_t),
                    ("harmonic 1 amplitude", amp_t)]

    measured = server.run_beside(work, duration=900.0, join_s=60.0)
    print("server time of the last pose update [s]:", [round(p.last_pose_s, 4) for p in server.pages])
    for slider, (t, checked) in measured:
        answer = t[:, :2].max(axis=1)
        row = {"system": name, "slider": slider, "moves": len(t), "median_s": float(np.median(answer)),
               "worst_s": float(answer.max()), "answers_checked": checked, "plots_median_s": float(np.median(t[:, 0])),
               "meshcat_median_s": float(np.median(t[:, 1])),
               "readouts_median_s": float(np.nanmedian(t[:, 2])) if t.shape[1] > 2 and np.isfinite(t[:, 2]).any()
               else float("nan"), "readouts_arrived": int(np.isfinite(t[:, 2]).sum()) if t.shape[1] > 2 else 0}
        rows.append(row)
        print(f"{name:12s} {slider:32s} median {row['median_s']:.3f} s, worst {row['worst_s']:.3f} s "
              f"(plots {row['plots_median_s']:.3f} s, Meshcat {row['meshcat_median_s']:.3f} s"
              + (f", readouts {row['readouts_median_s']:.3f} s" if t.shape[1] > 2 else "") + ")", flush=True)
    return rows


def figure(rows, out_dir) -> Path:
    """Median and worst answer of each slider, with the targets: one bar pair per system and slider."""
    fig, ax = common.pyplot().subplots(figsize=(7.6, 0.55 * len(rows) + 1.6))
    labels = [f"{r['system']}: {r['slider']}" for r in rows]
    y = np.arange(len(rows))[::-1]
    ax.barh(y, [r["worst_s"] for r in rows], color="#c6dbef", label="worst move")
    ax.barh(y, [r["median_s"] for r in rows], height=0.45, color="#2171b5", label="median move")
    for yi, r in zip(y, rows):
        median, worst = TARGETS.get(r["system"], (None, None))
        if r["slider"].startswith("harmonic"):
            continue
        for value, style in ((median, "-"), (worst, "--")):
            if value is not None:
                ax.plot([value, value], [yi - 0.4, yi + 0.4], style, color="#cb181d", lw=1.6)
    ax.plot([], [], "-", color="#cb181d", label="target, median")
    ax.plot([], [], "--", color="#cb181d", label="target, worst")
    ax.set_yticks(y, labels, fontsize=8)
    ax.set_xlabel("slider input to robot and plots updated, in the browser [s]")
    ax.set_title("Explorer latency (headless Chromium)", fontsize=11)
    ax.grid(True, axis="x", alpha=0.25)
    ax.legend(fontsize=8, loc="lower right")
    return common.save_png(fig, out_dir, "explorer")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--systems", nargs="+", default=list(TARGETS))
    parser.add_argument("--moves", type=int, default=30)
    parser.add_argument("--out", default=str(common.RESULTS))
    args = parser.parse_args(argv)
    state = common.machine_state()
    rows = []
    for name in args.systems:
        rows += measure(name, args.moves)
    text = ["# Explorer latency in the browser\n", common.provenance_note(state, sys.argv[1:] if argv is None else argv),
            "\nFrom a slider's input in the page (headless Chromium) to the plots' data changing and Meshcat "
            "receiving the robot's pose, the later of the two; `answers_checked` counts the moves whose timed "
            "answer showed the dot at the new pose's shape (every shape and phase move is checked: one that "
            "does not stops the run); a pause of "
            f"{PAUSE_S} s between moves. For the harmonic amplitude the plot is the gait's loop, and "
            "`readouts_median_s` the time until the new gait's cycle readouts arrive from the worker (not their "
            "clearing when the gait changes), over the `readouts_arrived` moves whose readouts came within 10 s "
            "(a gait that leaves the joint limits has none). Each time is that of the first change after the "
            "move.\n\n",
            common.markdown_table(list(rows[0]), rows), "\n## Targets\n\n"]
    for row in rows:
        median, worst = TARGETS.get(row["system"], (None, None))
        if median is None or row["slider"].startswith("harmonic"):
            continue
        what = f"{row['system']}, {row['slider']}"
        text.append(common.check_line(f"{what}: median <= {median} s", f"{row['median_s']:.3f} s",
                                      row["median_s"] <= median))
        if worst is not None:
            text.append(common.check_line(f"{what}: worst <= {worst} s", f"{row['worst_s']:.3f} s",
                                          row["worst_s"] <= worst))
    path = common.write_markdown(Path(args.out), "explorer", "".join(text))
    print(f"wrote {path} and {figure(rows, Path(args.out))}")


if __name__ == "__main__":
    main()
