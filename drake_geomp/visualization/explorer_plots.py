"""The explorer page's plots (Bokeh figures) and the data their sources hold.

Every plot reads a ``ColumnDataSource``; the page replaces a source's ``data`` with what the functions
here return, so that a test can compare a source's values with the library's own computation.

- ``ShapeView``: one direction k in the plane of shape space: the curvature D(-A)_k as a heat map, the
  vector field -A_k as arrows, the gait's loop (with its draggable points) and the current shape's dot;
  the metric view draws the metric's ellipses instead.
- the cycle plot: x, y, theta (or the rotation vector) over the cycle, exact (solid) beside the BVI
  (dashed), with the net cBVI and Magnus order-3 predictions at the period's end;
- the world plot: the body frame's path over three cycles (or a plan's predicted path), the body now;
- the convergence plot: efficiency and constraint violation per evaluation of an optimisation.
"""

from __future__ import annotations

import contextlib

import numpy as np
from bokeh.models import (
    Arrow,
    ColorBar,
    ColumnDataSource,
    LinearAxis,
    LinearColorMapper,
    PointDrawTool,
    Range1d,
    Span,
    VeeHead,
)
from bokeh.palettes import RdBu11
from bokeh.plotting import figure

from .explorer_fields import arrow_segments, colour_bound, metric_ellipses, outside_cells

COLOURS = ("#1f77b4", "#d62728", "#2ca02c")  # the three directions of the group
GAIT_COLOUR, DOT_COLOUR = "#111111", "#ff7f0e"
CURVE_POINTS = 200
PLOT_TOOLS = "pan,wheel_zoom,box_zoom,reset,save"


@contextlib.contextmanager
def held(doc):
    """The document's changes within sent to the browser as one message (one render there, not one per change)."""
    doc.hold("combine")
    try:
        yield
    finally:
        doc.unhold()


def _figure(title: str, width: int, height: int, x_label: str, y_label: str, **kw):
    p = figure(title=title, width=width, height=height, tools=PLOT_TOOLS, toolbar_location="above", **kw)
    p.xaxis.axis_label, p.yaxis.axis_label = x_label, y_label
    p.title.text_font_size = "11pt"
    p.axis.axis_label_text_font_size = "9pt"
    p.axis.axis_label_text_font_style = "normal"
    p.toolbar.logo = None
    return p


class ShapeView:
    """A plot of the plane of shape space for direction k (or the metric, k = None), sharing the gait's sources."""

    def __init__(self, title: str, labels, k, gait_source, loop_source, dot_source, size=(330, 300), x_range=None,
                 y_range=None):
        self.k = k
        kw = {"x_range": x_range, "y_range": y_range} if x_range is not None else {"match_aspect": True}
        p = _figure(title, size[0], size[1], f"{labels[0]} [rad]", f"{labels[1]} [rad]",
                    name=f"view {'metric' if k is None else k}", **kw)
        self.figure = p
        if k is not None:
            self.mapper = LinearColorMapper(palette=RdBu11, low=-1.0, high=1.0, nan_color=(0, 0, 0, 0))
            self.heat = ColumnDataSource({"image": [np.zeros((2, 2))], "x": [0.0], "y": [0.0], "dw": [1.0], "dh": [1.0]},
                                         name=f"curvature {k}")
            self.heat_renderer = p.image("image", x="x", y="y", dw="dw", dh="dh", source=self.heat,
                                         color_mapper=self.mapper, alpha=0.85)
            bar = ColorBar(color_mapper=self.mapper, width=8, label_standoff=4, major_label_text_font_size="8pt",
                           title="D(-A)", title_text_font_size="8pt", title_text_font_style="normal")
            p.add_layout(bar, "right")
            self.arrows = ColumnDataSource({"x0": [], "y0": [], "x1": [], "y1": []}, name=f"field {k}")
            self.arrow_layer = Arrow(end=VeeHead(size=5, fill_color="#333333", line_color="#333333"),
                                     x_start="x0", y_start="y0", x_end="x1", y_end="y1", source=self.arrows,
                                     line_color="#333333", line_width=1.2)
            p.add_layout(self.arrow_layer)
        else:
            self.ellipses = ColumnDataSource({"x": [], "y": [], "width": [], "height": [], "angle": []},
                                             name="metric ellipses")
            p.ellipse("x", "y", width="width", height="height", angle="angle", source=self.ellipses,
                      fill_color="#9ecae1", fill_alpha=0.5, line_color="#3182bd")
        self.outside = ColumnDataSource({"x": [], "y": [], "width": [], "height": []},
                                        name=f"outside {'metric' if k is None else k}")
        p.rect("x", "y", width="width", height="height", source=self.outside, fill_color="#bdbdbd",
               fill_alpha=0.35, line_alpha=0.0, hatch_pattern="/", hatch_color="#969696", hatch_alpha=0.6,
               hatch_scale=8, legend_label="outside the joint limits")
        p.line("x", "y", source=gait_source, line_color=GAIT_COLOUR, line_width=2.5, legend_label="gait")
        points = p.scatter("x", "y", source=loop_source, size=8, fill_color="white", line_color=GAIT_COLOUR,
                           line_width=1.5)
        p.scatter("x", "y", source=dot_source, size=13, fill_color=DOT_COLOUR, line_color="black")
        self.points = points
        drag = PointDrawTool(renderers=[points], add=False, description="Drag the gait's loop points")
        p.add_tools(drag)
        p.toolbar.active_drag = drag
        p.legend.location, p.legend.label_text_font_size, p.legend.background_fill_alpha = "top_left", "8pt", 0.6
        # The hatch's entry only when there is a hatch (it would cover the field for nothing).
        self.outside_item = next(i for i in p.legend[0].items if i.label.value == "outside the joint limits")
        self.outside_item.visible = False

    def show_fields(self, fields, k, gait_box=None) -> None:
        """Fill the heat map and arrows (direction k) or the ellipses from ``fields`` (a FieldGrid), and mark the
        cells outside the joint limits."""
        self.outside.data = {key: np.asarray(v).tolist() for key, v in outside_cells(fields).items()}
        self.outside_item.visible = bool(self.outside.data["x"])
        if self.k is None:
            self.ellipses.data = {key: np.asarray(v).tolist() for key, v in metric_ellipses(fields).items()}
            return
        z1, z2 = fields.z1, fields.z2
        dz1, dz2 = z1[1] - z1[0], z2[1] - z2[0]
        self.heat.data = {"image": [fields.curvature[:, :, k]], "x": [z1[0] - dz1 / 2], "y": [z2[0] - dz2 / 2],
                          "dw": [z1[-1] - z1[0] + dz1], "dh": [z2[-1] - z2[0] + dz2]}
        bound = colour_bound(fields, k, gait_box)
        self.mapper.low, self.mapper.high = -bound, bound
        self.arrows.data = {key: np.asarray(v).tolist() for key, v in arrow_segments(fields, k).items()}


def plan_path_data(planar: bool, poses, goal):
    """The world plot's data for a plan: its predicted path, its goal, and the x range holding both."""
    px, py, _, _ = world_points(planar, poses)
    gx, gy, _, _ = world_points(planar, goal[None])
    span = (float(min(px.min(), gx[0])), float(max(px.max(), gx[0])))
    return {"x": px.tolist(), "y": py.tolist()}, {"x": gx.tolist(), "y": gy.tolist()}, span


def gait_curve_data(plane, gait) -> dict:
    z = plane.to_plane(gait(np.linspace(0, 2 * np.pi, CURVE_POINTS + 1)))
    return {"x": z[:, 0].tolist(), "y": z[:, 1].tolist()}


def loop_points_data(plane, gait, phases) -> dict:
    z = plane.to_plane(gait(phases))
    return {"x": z[:, 0].tolist(), "y": z[:, 1].tolist()}


def cycle_plot(labels, units, size=(430, 260)):
    """x, y, theta over the cycle: per component an exact and a BVI line, and the predictions at the end."""
    p = _figure("over one cycle", size[0], size[1], "phase [rad]", units)
    sources = {}
    for i, (label, colour) in enumerate(zip(labels, COLOURS)):
        exact = ColumnDataSource({"phase": [], "value": []}, name=f"cycle exact {i}")
        bvi = ColumnDataSource({"phase": [], "value": []}, name=f"cycle bvi {i}")
        p.line("phase", "value", source=exact, line_color=colour, line_width=2.2, legend_label=f"{label} exact")
        p.line("phase", "value", source=bvi, line_color=colour, line_width=1.2, line_dash="dashed",
               legend_label=f"{label} BVI")
        sources[f"exact {i}"], sources[f"bvi {i}"] = exact, bvi
    ends = ColumnDataSource({"phase": [], "cbvi": [], "magnus3": [], "colour": []}, name="cycle predictions")
    p.scatter("phase", "cbvi", source=ends, marker="square", size=9, fill_color="colour", line_color="black",
              legend_label="cBVI (net)")
    p.scatter("phase", "magnus3", source=ends, marker="triangle", size=10, fill_color="white", line_color="colour",
              line_width=2, legend_label="Magnus order 3 (net)")
    sources["ends"] = ends
    marker = Span(location=0.0, dimension="height", line_color=DOT_COLOUR, line_width=2)
    p.add_layout(marker)
    p.x_range = Range1d(0.0, 2 * np.pi * 1.06)
    legend = p.legend[0]
    legend.label_text_font_size, legend.spacing, legend.padding, legend.margin = "7pt", 0, 2, 2
    legend.orientation, legend.ncols, legend.click_policy = "horizontal", 3, "hide"
    legend.glyph_width, legend.label_height, legend.glyph_height = 16, 12, 12
    p.add_layout(legend, "below")
    return p, sources, marker


def cycle_data(readout, i: int) -> tuple:
    """(exact, BVI) line data of component i of a FrameReadout."""
    return ({"phase": readout.phases.tolist(), "value": readout.path[:, i].tolist()},
            {"phase": readout.phases.tolist(), "value": readout.bvi_path[:, i].tolist()})


def predictions_data(readout) -> dict:
    """The net cBVI and Magnus order-3 predictions of each component, drawn just past the period's end."""
    return {"phase": [2 * np.pi * 1.025] * 3, "cbvi": readout.cbvi.tolist(), "magnus3": readout.magnus3.tolist(),
            "colour": list(COLOURS)}


def world_plot(planar: bool, size=(430, 260)):
    """The body frame's path in the world: from above (x, y) for planar systems, the tips of its x and z axes
    seen from the -y side (x, z) for free fall."""
    if planar:
        p = _figure("body frame in the world, 3 cycles, from above", size[0], size[1], "x [m]", "y [m]",
                    match_aspect=True)
    else:
        p = _figure("body axes in the world, 3 cycles, seen from -y", size[0], size[1], "world x", "world z",
                    match_aspect=True)
    path = ColumnDataSource({"x": [], "y": [], "x2": [], "y2": []}, name="world path")
    now = ColumnDataSource({"x": [], "y": []}, name="world now")
    plan = ColumnDataSource({"x": [], "y": []}, name="plan path")
    goal = ColumnDataSource({"x": [], "y": []}, name="plan goal")
    p.line("x", "y", source=path, line_color=COLOURS[0], line_width=2,
           legend_label="body origin" if planar else "tip of the body x axis")
    if not planar:
        p.line("x2", "y2", source=path, line_color=COLOURS[2], line_width=2, legend_label="tip of the body z axis")
    p.line("x", "y", source=plan, line_color="#9467bd", line_width=2)
    p.scatter("x", "y", source=goal, marker="star", size=14, fill_color="#9467bd", line_color="black")
    p.scatter("x", "y", source=now, size=11, fill_color=DOT_COLOUR, line_color="black")
    p.legend.label_text_font_size, p.legend.location, p.legend.background_fill_alpha = "7pt", "top_left", 0.6
    return p, {"path": path, "now": now, "plan": plan, "goal": goal}


def world_points(planar: bool, poses) -> tuple:
    """(x, y) and the second line's (x2, y2) of body poses (P, 3, 3) in the world plot's axes."""
    poses = np.asarray(poses)
    if planar:
        return poses[:, 0, 2], poses[:, 1, 2], poses[:, 0, 2], poses[:, 1, 2]
    return poses[:, 0, 0], poses[:, 2, 0], poses[:, 0, 2], poses[:, 2, 2]


def world_path_data(planar: bool, path, cycles: int = 3) -> dict:
    """The body frame over ``cycles`` repeats of one cycle's path (S + 1, 3, 3)."""
    poses, g = [], np.eye(3)
    for _ in range(cycles):
        poses.append(np.einsum("ij,pjk->pik", g, path[:-1]))
        g = g @ path[-1]
    poses.append(g[None])
    x, y, x2, y2 = world_points(planar, np.concatenate(poses))
    return {"x": x.tolist(), "y": y.tolist(), "x2": x2.tolist(), "y2": y2.tolist()}


def convergence_plot(size=(430, 220)):
    """Efficiency (left axis) and constraint violation (right axis) per evaluation of an optimisation."""
    p = _figure("optimisation: each evaluation", size[0], size[1], "evaluation", "efficiency (exact, own frame)")
    source = ColumnDataSource({"evaluation": [], "efficiency": [], "violation": [], "colour": []}, name="convergence")
    p.scatter("evaluation", "efficiency", source=source, size=5, fill_color="colour", line_color=None,
              legend_label="efficiency (green: feasible, red: breaks a constraint)")
    p.extra_y_ranges = {"violation": Range1d(0.0, 1.0)}
    p.add_layout(LinearAxis(y_range_name="violation", axis_label="constraint violation (relative)",
                            axis_label_text_font_size="9pt", axis_label_text_font_style="normal"), "right")
    p.line("evaluation", "violation", source=source, y_range_name="violation", line_color="#7f7f7f",
           line_dash="dotted", legend_label="violation")
    p.legend.label_text_font_size, p.legend.location, p.legend.background_fill_alpha = "7pt", "bottom_right", 0.6
    return p, source
