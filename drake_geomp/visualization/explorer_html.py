"""The explorer page's text: HTML tables of the readouts, the constraint status in colour, the local
connection and metric at the shape shown, and the status line. Every number names its frame and unit."""

from __future__ import annotations

import html

import numpy as np

from .explorer_readouts import BROKEN, FRAME_NAMES, OK, OPTIMAL, ORIGINAL

STYLE = ("<style>table.xp{border-collapse:collapse;font:12px/1.35 sans-serif}"
         "table.xp td,table.xp th{padding:1px 6px;text-align:right;border-bottom:1px solid #e4e4e4}"
         "table.xp th{background:#f3f3f3;font-weight:600}table.xp td.l,table.xp th.l{text-align:left}"
         ".chip{display:inline-block;min-width:62px;padding:1px 6px;border-radius:9px;color:white;"
         "font:bold 11px sans-serif;text-align:center;margin-right:6px}</style>")
STATE_COLOURS = {OK: "#2ca02c", BROKEN: "#d62728"}


def units(system) -> dict:
    """Units of the displacement components and of the efficiency."""
    if system.planar:
        displacement = ("m", "m", "rad")
    else:
        displacement = ("rad", "rad", "rad")
    if system.cost_metric == "inertia":
        eff = f"{displacement[system.direction_index]} of {system.direction} per (unit-time effort)^(1/4)"
    else:
        eff = f"{displacement[system.direction_index]} of {system.direction} per unit path length (power metric)"
    return {"displacement": displacement, "efficiency": eff}


def _numbers(values, digits: int = 4) -> str:
    return ", ".join(f"{v:.{digits}g}" for v in np.asarray(values, float))


def readout_table(system, readouts, labels, frame: str) -> str:
    """The net displacement of one period and its predictions in ``frame``; efficiency and heading in both."""
    u = units(system)
    shown = readouts.frames.get(frame)
    head = "".join(f"<th>{html.escape(name)} [{unit}]</th>" for name, unit in zip(labels, u["displacement"]))
    rows = []
    for name, key in (("exact", "exact"), ("BVI", "bvi"), ("cBVI", "cbvi"), ("Magnus series, order 3", "magnus3")):
        cells = ("<td colspan=3>measuring...</td>" if shown is None else
                 "".join(f"<td>{v:.5g}</td>" for v in getattr(shown, key)))
        rows.append(f"<tr><td class='l'>{name}</td>{cells}</tr>")
    first = (f"<table class='xp' style='width:100%'><tr><th class='l'>one period from phase 0, "
             f"{FRAME_NAMES[frame]}</th>{head}</tr>" + "".join(rows) + "</table>")
    frames = [readouts.frames.get(ORIGINAL), readouts.frames.get(OPTIMAL)]

    def row(name, get):
        cells = "".join(f"<td>{'measuring...' if f is None else get(f)}</td>" for f in frames)
        return f"<tr><td class='l'>{name}</td>{cells}</tr>"

    heading = ("heading of travel [deg], from the body x axis at phase 0" if system.planar else
               f"net rotation's angle [deg] from the body {system.direction} axis at phase 0")
    second = ("<table class='xp' style='width:100%;margin-top:4px'><tr><th class='l'>efficiency ["
              + html.escape(u["efficiency"]) + "]</th>" + "".join(f"<th>{FRAME_NAMES[k]}</th>" for k in (ORIGINAL, OPTIMAL))
              + "</tr>" + row("<b>exact</b>", lambda f: f"<b>{f.efficiency:.4f}</b>")
              + row("cBVI", lambda f: f"{f.efficiency_cbvi:.4f}") + row(heading, lambda f: f"{f.heading_deg:.2f}")
              + "</table>")
    error = f"<p style='color:#d62728'>{html.escape(readouts.error)}</p>" if readouts.error else ""
    return STYLE + first + second + error


def constraint_status(readouts) -> str:
    """Each check as a coloured chip (green ok, red broken, grey not measured yet) with its reading."""
    checks = list(readouts.checks or [])
    lines = []
    if readouts.checks is None:
        lines.append(_chip("measuring", "#999999", "band, joint limits", ""))
    for c in checks:
        lines.append(_chip(c.state, STATE_COLOURS.get(c.state, "#999999"), c.name, c.text))
    e = readouts.executable
    if e is None:
        lines.append(_chip("measuring", "#999999", "executable (self-collision, torques, speeds)", ""))
    else:
        lines.append(_chip(e.state, STATE_COLOURS.get(e.state, "#999999"), e.name, e.text))
    broken = readouts.broken
    head = ("<b style='color:#d62728'>the gait breaks a constraint: Save warns first</b>" if broken else
            "<b style='color:#2ca02c'>every constraint measured holds</b>" if readouts.checks is not None
            and e is not None else "<b>constraints</b>")
    return STYLE + "<div style='font:12px/1.4 sans-serif'>" + head + "<br>" + "<br>".join(lines) + "</div>"


def _chip(state, colour, name, text) -> str:
    detail = f": <span style='color:#444'>{html.escape(text)}</span>" if text else ""
    return f"<span class='chip' style='background:{colour}'>{html.escape(state)}</span>{html.escape(name)}{detail}"


def connection_table(system, r, data, labels, mode: str, phase: float) -> str:
    """A (xi = -A r_dot) and the metric's diagonal at the shape shown, one row per shape variable."""
    where = "at rest at the shape of the sliders" if mode == "shape" else f"on the gait at phase {phase:.3f} rad"
    if data is None:
        return STYLE + f"<p>{where}: the connection is undefined here (a singular shape)</p>"
    A, M = data
    head = "".join(f"<th>A<sub>{html.escape(x)}</sub></th>" for x in labels)
    rows = "".join(f"<tr><td class='l'>{html.escape(name)}</td><td>{r[i]:.4f}</td>"
                   + "".join(f"<td>{A[k, i]:.4f}</td>" for k in range(3)) + f"<td>{M[i, i]:.4g}</td></tr>"
                   for i, name in enumerate(system.shape_names))
    return (STYLE + f"<div style='font:12px sans-serif;margin-bottom:2px'>local connection (body frame, "
            f"xi = -A r_dot) and metric, {where}</div><table class='xp'><tr><th class='l'>shape variable</th>"
            f"<th>r [rad]</th>{head}<th>M<sub>ii</sub></th></tr>{rows}</table>")


def status_line(system, source: str, status: str, optimising: str = "") -> str:
    colour = "#d62728" if status.startswith("!") else "#222222"
    text = html.escape(status.lstrip("! "))
    extra = f" &nbsp; <span style='color:#555'>{html.escape(optimising)}</span>" if optimising else ""
    return (f"<div style='font:15px sans-serif'><b>{html.escape(system.name)}</b> ({system.n} shape variables, "
            f"group {system.config.group}, direction {system.direction}) &middot; {html.escape(source)} &middot; "
            f"<span style='color:{colour}'>{text}</span>{extra}</div>")
