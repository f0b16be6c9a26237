"""The live explorer: its views and readouts against the library's own computations, and the page driven
in headless Chromium as a user would (a slider, a dragged loop point, the frame toggle, Optimise and Stop,
Save), its plots' data checked against the library and a screenshot looked at."""

import json

import numpy as np
import pytest

from drake_geomp.analysis import displacement_report, optimal_displacement_report
from drake_geomp.app import open_meshcat, starting_gait
from drake_geomp.geometry import Gait, optimize_coordinates
from drake_geomp.visualization import (
    Explorer,
    ExplorerServer,
    HeadlessBrowser,
    dragged,
    field_grid,
    find_chromium,
    frame_readout,
    free_port,
    modulated,
    plane_choices,
    shape_plane,
)
from drake_geomp.visualization.explorer import loop_phases
from drake_geomp.visualization.explorer_fields import PLANE_MARGIN, outside_cells, plane_extent

try:
    import bokeh  # noqa: F401
    import websocket  # noqa: F401
    HAVE_PAGE = True
except ImportError:
    HAVE_PAGE = False

# Where a sum of Drake's floating-point Jacobians is compared with the same quantity by another path.
ALGEBRA_TOL = 1e-9


def test_modulated_harmonic_is_a_time_shift_and_a_scale():
    rng = np.random.default_rng(0)
    gait = Gait("g", rng.normal(size=3), rng.normal(size=(3, 1)), rng.normal(size=(3, 1)))
    t = np.linspace(0, 2 * np.pi, 17)
    shifted = modulated(gait, np.array([1.5]), np.array([0.7]))
    expected = gait.a0 + 1.5 * (gait(t + 0.7) - gait.a0)
    np.testing.assert_allclose(shifted(t), expected, atol=1e-12)


def test_dragging_a_loop_point_refits_the_gait_through_the_moved_points(systems):
    system = systems("swimmer_6")
    gait, _ = starting_gait(system, None)
    plane = shape_plane(system, gait)  # the principal plane
    t = loop_phases()
    z = plane.to_plane(gait(t))
    same = dragged(gait, plane, z)  # points not moved: the same gait (it is its own fit)
    np.testing.assert_allclose(same.coefficients(), gait.coefficients(), atol=1e-12)
    z[3] += [0.2, -0.1]
    moved = gait(t) + (z - plane.to_plane(gait(t))) @ plane.basis.T
    np.testing.assert_allclose(moved[3] - gait(t[3]), plane.basis @ [0.2, -0.1], atol=1e-12)
    np.testing.assert_allclose(dragged(gait, plane, z).coefficients(), Gait.fit(gait.system, moved).coefficients(),
                               atol=1e-12)


def test_fields_are_the_connection_curvature_and_metric_at_the_grid_shapes(systems):
    system = systems("swimmer_3")
    gait, _ = starting_gait(system, None)
    plane = shape_plane(system, gait)
    lo, hi = plane_extent(system, gait, plane)
    fields = field_grid(system, plane, lo, hi, grid=5)
    for row, col in ((0, 0), (2, 3), (4, 1)):
        r = np.array([fields.z1[col], fields.z2[row]])
        np.testing.assert_allclose(fields.arrows[row, col], -system.local_connection(r), atol=ALGEBRA_TOL)
        np.testing.assert_allclose(fields.curvature[row, col], system.constraint_curvature(r)[:, 0, 1], atol=ALGEBRA_TOL)
        np.testing.assert_allclose(fields.metric[row, col], system.metric(r), atol=ALGEBRA_TOL)


def test_fields_in_a_plane_of_a_larger_shape_space_restrict_the_forms_to_it(systems):
    system = systems("swimmer_6")
    gait, _ = starting_gait(system, None)
    assert len(plane_choices(system)) == 1 + 5 * 4 // 2
    for choice in plane_choices(system)[:2]:
        plane = shape_plane(system, gait, choice)
        np.testing.assert_allclose(plane.basis.T @ plane.basis, np.eye(2), atol=1e-12)
        lo, hi = plane_extent(system, gait, plane)
        fields = field_grid(system, plane, lo, hi, grid=3)
        r = plane.to_shape([fields.z1[1], fields.z2[2]])[0]
        u, v = plane.basis.T
        D = system.constraint_curvature(r)
        np.testing.assert_allclose(fields.curvature[2, 1], np.einsum("i,kij,j->k", u, D, v), atol=ALGEBRA_TOL)
        np.testing.assert_allclose(fields.arrows[2, 1], -system.local_connection(r) @ plane.basis, atol=ALGEBRA_TOL)


def test_cells_outside_the_joint_limits_are_marked_and_hold_no_field(systems):
    system = systems("swimmer_6")
    gait, _ = starting_gait(system, None)
    plane = shape_plane(system, gait, plane_choices(system)[1])
    reach = 1.5 * float(np.max(np.abs(system.shape_upper)))
    fields = field_grid(system, plane, (-reach, -reach), (reach, reach), grid=9)
    cells = outside_cells(fields)
    shapes = plane.to_shape(np.column_stack([cells["x"], cells["y"]]))
    assert len(shapes) and len(shapes) < 81
    beyond = np.maximum(system.shape_lower - shapes, shapes - system.shape_upper).max(axis=1)
    assert np.all(beyond > 0)
    # Every grid shape not marked is inside the box and has its field; every marked one has none.
    Z1, Z2 = np.meshgrid(fields.z1, fields.z2, indexing="xy")
    marked = np.zeros(Z1.shape, bool)
    for x, y in zip(cells["x"], cells["y"]):
        marked |= (Z1 == x) & (Z2 == y)
    assert np.array_equal(marked, ~fields.inside)
    assert np.all(np.isnan(fields.curvature[marked])) and np.all(np.isfinite(fields.curvature[~marked]))


def test_cells_where_a_coupled_joint_leaves_its_limits_are_marked_too(systems):
    from drake_geomp.errors import ShapeError
    from drake_geomp.visualization.plotting import connection_and_ccf

    system = systems("cassie_full")
    gait, _ = starting_gait(system, None)
    plane = shape_plane(system, gait)
    lo, hi = plane_extent(system, gait, plane)
    fields = field_grid(system, plane, lo, hi, grid=15)
    cells = outside_cells(fields)
    shapes = plane.to_shape(np.column_stack([cells["x"], cells["y"]]))
    in_box = np.all((shapes >= system.shape_lower) & (shapes <= system.shape_upper), axis=1)
    assert in_box.any(), "the optimum's plane holds shapes inside the box whose coupled joints are not"
    for r in shapes[in_box]:
        with pytest.raises(ShapeError, match="coupled"):
            connection_and_ccf(system, r[None], None)
    assert np.all(np.isfinite(fields.curvature[fields.inside]))


def test_a_plane_of_a_larger_shape_space_is_framed_closer_to_the_gait(systems):
    system = systems("swimmer_6")
    gait, _ = starting_gait(system, None)
    plane = shape_plane(system, gait)
    z = plane.to_plane(gait(np.linspace(0, 2 * np.pi, 256, endpoint=False)))
    lo, hi = plane_extent(system, gait, plane)
    span = float(np.ptp(z, axis=0).max())
    np.testing.assert_allclose(np.max(hi - lo), span * (1 + 2 * PLANE_MARGIN), rtol=1e-12)
    assert np.all(lo <= z.min(axis=0)) and np.all(hi >= z.max(axis=0))


@pytest.mark.skipif(not HAVE_PAGE, reason="needs bokeh and websocket-client")
def test_the_page_opens_a_family_member_and_plays_a_plan(systems, tmp_path, monkeypatch):
    from bokeh.document import Document

    from drake_geomp.app import main
    from drake_geomp.app.explore import shipped_families
    from drake_geomp.mechanics import models_dir
    from drake_geomp.visualization.explorer_library import load_plan
    from drake_geomp.visualization.explorer_page import ExplorerPage
    from drake_geomp.visualization.explorer_plots import gait_curve_data, world_points

    system = systems("swimmer_3")
    out = tmp_path / "plan"
    assert main(["plan", "swimmer_3", "--goal", "0.3,0.2,-0.5", "--execute", "none", "--results",
                 str(models_dir().parent / "results"), "--out", str(out)]) == 0
    plan = load_plan(out / "plan.json", system)
    families = shipped_families("swimmer_3")
    assert families, "the shipped results hold swimmer_3's families"
    gait, _ = starting_gait(system, None)
    explorer = Explorer(system, gait, open_meshcat(free_port()), tmp_path / "gait.json", system_source="swimmer_3")
    page = ExplorerPage(explorer, Document(), "about:blank", families=families, plans={"plan/plan.json": plan})
    try:
        assert page.family_select.visible and page.plan_select.visible
        # A member picked: the explorer's gait is that file's, and the views draw its loop.
        label = sorted(families)[len(families) // 2]
        page.family_select.value = label
        member = Gait.load(families[label])
        np.testing.assert_array_equal(explorer.gait(np.linspace(0, 6, 7)), member(np.linspace(0, 6, 7)))
        assert page.gait_source.data == gait_curve_data(page.plane, member)
        assert label in explorer.status
        # In gait mode the shape sliders follow the phase (sent just after the pose).
        explorer.mode = "gait"
        page.phase_slider.value = 1.3
        assert page._controls_due
        page._follow_controls()
        r = member(np.array([1.3]))[0]
        np.testing.assert_allclose([s.value for s in page.shape_sliders],
                                   [np.clip(v, s.start, s.end) for v, s in zip(r, page.shape_sliders)], atol=1e-12)
        assert not page._controls_due and explorer.mode == "gait"
        # Play runs on: the page's own updates of the sliders are not taken for the user's moves.
        page._set_playing(True)
        phase = explorer.phase
        for _ in range(3):
            page._last_tick -= 0.1
            page._tick()
            page._follow_controls()
        assert explorer.playing and explorer.mode == "gait" and explorer.phase != phase
        np.testing.assert_allclose(page.phase_slider.value, explorer.phase, atol=1e-12)
        # A user's move of a shape slider is taken: the explorer holds that shape.
        page.shape_sliders[0].value = 0.1
        assert explorer.mode == "shape" and not explorer.playing and explorer.shape[0] == 0.1
        # The plan played: its predicted path drawn, the robot along its schedule, then an end.
        posed = []
        monkeypatch.setattr(explorer.robot, "pose", lambda r, g, publish=True: posed.append((r.copy(), g.copy())))
        page._on_play_plan()
        times, poses = plan.predicted_path
        px, py, _, _ = world_points(system.planar, poses)
        np.testing.assert_allclose(page.world_sources["plan"].data["x"], px)
        np.testing.assert_allclose(page.world_sources["plan"].data["y"], py)
        _, start, _, _ = page.plan_play
        for t in (0.25 * plan.duration, 0.7 * plan.duration):
            page._plan_step(start + t)
            r, g = posed[-1]
            np.testing.assert_allclose(r, plan.schedule(t), atol=1e-12)
            i = int(np.searchsorted(times, t))
            np.testing.assert_allclose(g, poses[i], atol=1e-12)
            assert abs(times[i] - t) <= np.max(np.diff(times)) + 1e-12
        page._plan_step(start + plan.duration + 1.0)
        assert page.plan_play is None and "played" in explorer.status
    finally:
        page.worker.close()


def test_readouts_are_the_displacement_reports_in_each_frame(systems):
    system = systems("swimmer_3")
    gait, _ = starting_gait(system, None)
    original = frame_readout(system, gait)
    report = displacement_report(system, gait, exact="fast")
    for key in ("exact", "bvi", "cbvi", "magnus3"):
        np.testing.assert_allclose(getattr(original, key), report[key], atol=1e-12)
    assert original.efficiency == pytest.approx(report["efficiency"], rel=1e-12)
    # The path over the cycle ends at the net displacement; the BVI's partial sums at the BVI.
    np.testing.assert_allclose(original.path[-1], report["exact"], atol=1e-6 * abs(report["exact"][0]))
    np.testing.assert_allclose(original.bvi_path[-1], report["bvi"], atol=1e-9)
    assert original.heading_deg == pytest.approx(np.degrees(np.arctan2(report["exact"][1], report["exact"][0])))
    coords = optimize_coordinates(system, gait)
    optimal = frame_readout(system, gait, coords)
    mine = optimal_displacement_report(system, gait, exact="fast", coords=coords)
    np.testing.assert_allclose(optimal.exact, mine["exact"], atol=1e-12)
    assert optimal.efficiency == pytest.approx(mine["efficiency"], rel=1e-12)
    assert abs(optimal.heading_deg) < abs(original.heading_deg)  # the optimal frame travels along its x axis


def test_save_warns_before_it_writes_a_gait_that_breaks_a_constraint(systems, tmp_path):
    from drake_geomp.visualization.explorer_readouts import BROKEN, Check

    system = systems("swimmer_3")
    gait, _ = starting_gait(system, None)
    explorer = Explorer(system, gait, open_meshcat(free_port()), tmp_path / "g.json")
    explorer.readouts.checks = [Check("band", BROKEN, "too far off")]
    assert not explorer.save() and "not saved" in explorer.status and not explorer.save_path.exists()
    assert explorer.save() and explorer.save_path.is_file()  # the second press saves
    np.testing.assert_array_equal(Gait.load(explorer.save_path).coefficients(), gait.coefficients())


def test_explore_rejects_a_port_out_of_range(capsys):
    from drake_geomp.app import main

    assert main(["explore", "swimmer_3", "--port", "80"]) == 1
    assert "--port" in capsys.readouterr().err


# ---------------------------------------------------------------------------------- the page in Chromium
# Generous deadlines: every wait ends as soon as its condition holds, so only a hung run takes this long.
DEADLINE_S = 120.0
DOC = "Bokeh.documents[0]"


def model(name: str) -> str:
    return f"{DOC}.get_model_by_name({json.dumps(name)})"


def source_column(browser, name: str, column: str):
    return browser.evaluate(f"Array.from({model(name)}.data[{json.dumps(column)}])")


def click(browser, name: str) -> None:
    browser.evaluate(f"Bokeh.index.find_one({model(name)}).click()")


def loop_point_on_screen(browser, i: int, view: str = "view 0"):
    """Page coordinates [CSS px] of loop point i in a view."""
    return browser.evaluate(
        f"(() => {{ const v = Bokeh.index.find_one({model(view)}); const d = {model('loop points')}.data; "
        "const r = v.el.getBoundingClientRect(); "
        f"return [r.left + v.frame.x_scale.compute(d.x[{i}]), r.top + v.frame.y_scale.compute(d.y[{i}])]; }})()")


def drive(server, actions, duration: float = 300.0):
    """Run ``actions(browser)`` on a thread while the page is served on this one (Meshcat's)."""
    def work():
        with HeadlessBrowser(1800, 1000) as browser:
            browser.open(server.url, settle=0.0)
            browser.wait_for(f"window.Bokeh && Bokeh.documents.length > 0 && {model('phase')} != null",
                             timeout=DEADLINE_S)
            return actions(browser)

    return server.run_beside(work, duration=duration, join_s=DEADLINE_S)


def _page_pixels(path):
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB")).astype(int)


@pytest.mark.slow  # about 35 s: the page's scripts load slowly in software rendering
@pytest.mark.skipif(find_chromium() is None or not HAVE_PAGE,
                    reason="needs Debian's chromium (.ci/run installs it), bokeh and websocket-client")
def test_page_in_chromium_slider_drag_frame_optimise_save(systems, tmp_path):
    from drake_geomp.mechanics import load_system
    from drake_geomp.optimization import GaitOptimizationOptions, SolverOptions

    system = systems("swimmer_3")
    gait, _ = starting_gait(system, None)
    explorer = Explorer(system, gait, open_meshcat(free_port()), tmp_path / "gait.json", system_source="swimmer_3",
                        optimise_options=GaitOptimizationOptions(solver=SolverOptions(progress_every=0.0)))
    server = ExplorerServer(explorer, free_port(), source="the shipped gait")
    name = system.shape_names[1]
    seen = {}

    def measured(browser):
        return browser.wait_for(f"!{model('readouts')}.text.includes('measuring') && "
                                f"{model('constraints')}.text.includes('executable') && "
                                f"!{model('constraints')}.text.includes('>measuring<')", timeout=DEADLINE_S)

    def actions(browser):
        measured(browser)
        # A shape slider moved as a drag moves it: the robot at that shape, the dot on the views.
        browser.evaluate(f"{model('shape ' + name)}.value = -0.6")
        browser.wait_for(f"Math.abs({model('shape dot')}.data.y[0] + 0.6) < 1e-9", timeout=DEADLINE_S)
        seen["mode"], seen["shape"] = explorer.mode, explorer.shape.copy()
        seen["joints"] = server.call(lambda: explorer.robot.plant.GetPositions(explorer.robot.plant_context)[7:])
        # The curvature on the screen is the library's at the grid's shapes.
        seen["image"] = browser.evaluate(f"Array.from({model('curvature 2')}.data.image[0])")
        seen["image_box"] = [browser.evaluate(f"{model('curvature 2')}.data.{k}[0]") for k in ("x", "y", "dw", "dh")]
        # The frame toggled: the cycle plot shows the optimal coordinates' readout.
        browser.evaluate(f"{model('frame')}.active = 1")
        browser.wait_for(f"Math.abs({model('cycle exact 0')}.data.value.slice(-1)[0] - "
                         f"{float(explorer.readouts.frames['optimal'].exact[0])!r}) < 1e-12", timeout=DEADLINE_S)
        seen["optimal x"] = source_column(browser, "cycle exact 0", "value")
        # A loop point dragged in the first view: the gait refitted through it.
        before = (explorer.generation, explorer.gait)
        x0, y0 = loop_point_on_screen(browser, 4)
        browser.mouse_drag((x0, y0), (x0 + 30, y0 - 20))
        seen["dragged"] = _until_true(lambda: explorer.generation != before[0])
        # A drag may arrive as several moves (each refits the gait): the gait once they have all arrived,
        # and the page's curve once it shows that gait.
        _until_stable(lambda: explorer.generation)
        seen["old gait"], seen["new gait"] = before[1], explorer.gait
        measured(browser)
        start = seen["new gait"](0.0)
        browser.wait_for(f"Math.abs({model('gait curve')}.data.x[0] - {float(start[0])!r}) < 1e-9 && "
                         f"Math.abs({model('gait curve')}.data.y[0] - {float(start[1])!r}) < 1e-9", timeout=DEADLINE_S)
        seen["curve"] = (source_column(browser, "gait curve", "x"), source_column(browser, "gait curve", "y"))
        # Optimise, stopped after a few evaluations, its convergence plotted.
        click(browser, "optimise")
        browser.wait_for(f"{model('convergence')}.data.evaluation.length >= 3", timeout=DEADLINE_S)
        click(browser, "stop")
        seen["stopped"] = _until_true(lambda: explorer.optimisation is None and "optimiser" in explorer.status)
        seen["convergence"] = source_column(browser, "convergence", "efficiency")
        measured(browser)
        # Save: a gait that breaks a constraint is saved only at the second press.
        click(browser, "save")
        if not _until_true(lambda: explorer.save_path.is_file(), timeout=3.0):
            assert "not saved" in explorer.status
            click(browser, "save")
        seen["saved"] = _until_true(lambda: explorer.save_path.is_file())
        shot = tmp_path / "explorer.png"
        browser.screenshot(shot)
        return shot

    shot = drive(server, actions)
    assert seen["mode"] == "shape" and seen["shape"][1] == pytest.approx(-0.6)
    np.testing.assert_allclose(seen["joints"], seen["shape"], atol=1e-12)  # swimmer_3: the joints are the shape
    G = int(round(np.sqrt(len(seen["image"]))))
    image = np.array(seen["image"], float).reshape(G, G)
    x, y, dw, dh = seen["image_box"]
    z1, z2 = x + (np.arange(G) + 0.5) * dw / G, y + (np.arange(G) + 0.5) * dh / G
    fresh = load_system("swimmer_3")
    for row, col in ((3, 4), (G // 2, G // 2), (G - 2, 1)):
        r = np.array([z1[col], z2[row]])
        if np.isfinite(image[row, col]):
            assert image[row, col] == pytest.approx(fresh.constraint_curvature(r)[2, 0, 1], rel=1e-6, abs=1e-9)
    coords = optimize_coordinates(fresh, gait)
    expected = frame_readout(fresh, gait, coords).path[:, 0]
    np.testing.assert_allclose(seen["optimal x"], expected, rtol=1e-6, atol=1e-9)
    assert seen["dragged"], "the dragged loop point did not reach the explorer"
    plane = shape_plane(fresh, gait)  # swimmer_3: shape space itself
    t = np.linspace(0, 2 * np.pi, len(seen["curve"][0]))
    np.testing.assert_allclose(np.column_stack(seen["curve"]), seen["new gait"](t), atol=1e-9)
    moved = plane.to_plane(seen["new gait"](loop_phases()[4]))[0] - plane.to_plane(seen["old gait"](loop_phases()[4]))[0]
    assert moved[0] > 0 and moved[1] > 0, f"the loop moved by {moved}, not along the drag (right and up)"
    assert np.all(np.isfinite(seen["convergence"])) and len(seen["convergence"]) >= 3
    assert seen["stopped"] and seen["saved"]
    np.testing.assert_array_equal(Gait.load(explorer.save_path).coefficients(), explorer.gait.coefficients())
    pixels = _page_pixels(shot)
    assert pixels.std() > 20, "the screenshot is blank"
    reds = (pixels[..., 0] > 150) & (pixels[..., 1] < 110) & (pixels[..., 2] < 110)
    blues = (pixels[..., 2] > 120) & (pixels[..., 0] < 90)
    # The heat maps' share of red and blue depends on where the stopped optimisation left the gait.
    assert reds.mean() > 0.002 and blues.mean() > 0.005 and reds.mean() + blues.mean() > 0.01, \
        "the heat maps and the robot are not in the screenshot"


def _until_stable(value, quiet_s: float = 1.5, timeout: float = DEADLINE_S):
    """Wait until ``value()`` has not changed for ``quiet_s`` seconds; return it."""
    import time

    deadline, last, since = time.monotonic() + timeout, value(), time.monotonic()
    while time.monotonic() < deadline:
        time.sleep(0.05)
        now = value()
        if now != last:
            last, since = now, time.monotonic()
        elif time.monotonic() - since >= quiet_s:
            break
    return last


def _until_true(condition, timeout: float = DEADLINE_S) -> bool:
    import time

    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.05)
    return bool(condition())
