"""One figure style for every notebook, and reproducible export.

Figures are sized for a paper's column (3.5 in) or full width (7.2 in), use
one font size, and are written as PNG and PDF with no timestamps in their
metadata, so re-running a notebook changes no committed byte it need not.
"""

from __future__ import annotations

import matplotlib as mpl
import numpy as np
import pandas as pd

from .. import paths

__all__ = [
    "COLUMN", "FULL", "COLORS", "LINESTYLES", "KIND_FACES", "set_style", "savefig", "tfn", "tfn_ticks", "possibility", "hierarchy",
    "world", "world_key", "path", "compare_paths", "mark_end", "differing_region", "zoom", "scan", "robot", "lrf_frame",
    "subgoal_safety", "threshold_curve", "potential_map", "boxplots", "failure_title", "speed_kind",
    "speed_bars", "SUMMARY_METRICS", "summary", "paths_figure", "safety_figure",
]

COLUMN = 3.5  #: [in] one column of a two-column paper
FULL = 7.2  #: [in] full text width

#: One colour per method, used by every figure that compares methods.
COLORS = {
    "AHP_dist": "#1f77b4",
    "AHP_safety": "#d62728",
    "FAHP_dist": "#17becf",
    "FAHP_safety": "#ff7f0e",
    "APF": "#2ca02c",
    "unicycle": "#9467bd",
    "DWA": "#8c564b",
    "FAHP_safe": "#e377c2",
    "APF-LRF": "#98df8a",
    "FAHP+route": "#bcbd22",
    "AHP+route": "#393b79",
    "DWA+route": "#c49c94",
    "DWA_safe": "#5a3a2e",
    "AHP_safe": "#ff9896",
    "obstacle": "#7f7f7f",
    "route": "#555555",
}

#: One line style per method, so overlapping paths stay distinguishable in grey print too.
LINESTYLES = {
    "AHP_dist": "-",
    "AHP_safety": (0, (5, 2)),
    "FAHP_dist": (0, (1, 1)),
    "FAHP_safety": (0, (6, 2, 1, 2)),
    "APF": (0, (3, 1, 1, 1, 1, 1)),
    "unicycle": (0, (2, 2)),
    "DWA": (0, (8, 2)),
    "FAHP_safe": "-",
    "APF-LRF": (0, (3, 1, 1, 1)),
    "FAHP+route": "-",
    "AHP+route": (0, (5, 2)),
    "DWA+route": (0, (1, 1)),
}

#: Faces of the obstacle kinds in :func:`world` (and its key, :func:`world_key`).
KIND_FACES = {"station": "0.7", "person": "0.25", "box": "#b08850"}

_STYLE = {
    "figure.dpi": 110,
    "savefig.dpi": 200,
    "font.size": 8,
    "axes.titlesize": 8,
    "axes.labelsize": 8,
    "legend.fontsize": 7,
    "xtick.labelsize": 7,
    "ytick.labelsize": 7,
    "lines.linewidth": 1.2,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "figure.constrained_layout.use": True,
    "pdf.fonttype": 42,  # embed TrueType so text stays editable in the PDF
    "svg.hashsalt": "fahp",
}


def set_style() -> None:
    """Apply the project's figure style (call once at the top of a notebook)."""
    mpl.rcParams.update(_STYLE)


def savefig(fig, name: str) -> list:
    """Write ``figures/<name>.png`` and ``figures/<name>.pdf`` without timestamps.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    name : str
        File stem, e.g. ``"fig04-tfn"``.

    Returns
    -------
    list of str
        The written paths, relative to the project root (none in quick mode,
        :data:`fahp.paths.QUICK`, where the figures come from a subset).
    """
    if paths.QUICK:
        return []
    paths.FIGURES.mkdir(parents=True, exist_ok=True)
    out = []
    meta = {"png": {"Software": None}, "pdf": {"CreationDate": None, "ModDate": None, "Producer": None}}
    for ext in ("png", "pdf"):
        p = paths.FIGURES / f"{name}.{ext}"
        fig.savefig(p, metadata=meta[ext])
        out.append(paths.relative(p))
    return out


def tfn(ax, m, label=None, color=None, **kw):
    """Draw a triangular fuzzy number ``(l, m, u)`` (Eq. 18, Figure 4) on ``ax``."""
    l, mid, u = np.asarray(m, dtype=float)
    (line,) = ax.plot([l, mid, u], [0, 1, 0], label=label, color=color, **kw)
    ax.set_ylim(0, 1.08)
    ax.set_ylabel(r"membership $\mu_M(x)$ [-]")
    ax.set_xlabel(r"$x$ [-]")
    return ax


def tfn_ticks(ax, m, names="lmu"):
    """Label the x-axis ticks of a triangular fuzzy number ``(l, m, u)`` with their names (Figure 4).

    The names become the tick labels (``l = 3.5``), so they never print over a number.
    """
    m = np.asarray(m, dtype=float)
    ax.set_xticks(m, [f"${n}$ = {v:g}" for n, v in zip(names, m)])
    return ax


def possibility(ax, m2, m1, v, x):
    """Mark the intersection of M2's falling and M1's rising side (Figure 5)."""
    ax.plot([x, x], [0, v], ls=":", color="k")
    ax.plot([x], [v], "ko", ms=3)
    ax.annotate(rf"$V(M_2\geq M_1)={v:.2f}$", (x, v), xytext=(6, 4), textcoords="offset points")
    return ax


def hierarchy(ax, objectives=("distance $O_1$", "rotation $O_2$", "safety $O_3$"), n_alternatives=5):
    """Draw the three-level AHP hierarchy (Figure 1): goal, objectives, alternatives."""
    box = dict(boxstyle="round,pad=0.3", fc="white", ec="k", lw=0.8)
    goal = (0.5, 0.88)
    objs = [((k + 0.5) / len(objectives), 0.52) for k in range(len(objectives))]
    alts = [((k + 0.5) / n_alternatives, 0.14) for k in range(n_alternatives)]
    for o in objs:
        ax.annotate("", goal, o, arrowprops=dict(arrowstyle="-", lw=0.6))
        for a in alts:
            ax.annotate("", o, a, arrowprops=dict(arrowstyle="-", lw=0.4, color="0.5"))
    ax.text(*goal, "goal: best sub-goal on the sensing boundary", ha="center", va="center", bbox=box)
    for o, name in zip(objs, objectives):
        ax.text(*o, name, ha="center", va="center", bbox=box)
    for k, a in enumerate(alts):
        label = "$P_{501}$" if k == n_alternatives - 1 else f"$P_{k + 1}$"
        ax.text(*a, "..." if k == n_alternatives - 2 else label, ha="center", va="center", bbox=box)
    for y, name in ((0.88, "level 1"), (0.52, "level 2"), (0.14, "level 3")):
        ax.text(-0.02, y, name, ha="right", va="center", fontsize=7, color="0.4")
    ax.set_xlim(-0.15, 1.02)
    ax.set_ylim(0, 1)
    ax.axis("off")
    return ax


def world(ax, w, route=True, labels=True):
    """Draw a world: walls, stations (grey), people (dark circles), boxes, route (dashed), start, goal.

    Parameters
    ----------
    ax : matplotlib Axes
    w : fahp.sim.shapes.World
    route : bool
        Draw the manufacturing route (dashed) if the world has one.
    labels : bool
        Mark the start (upper circle) and the target (lower circle) as in Figure 13.
    """
    from matplotlib.patches import Circle as CirclePatch
    from matplotlib.patches import Polygon as PolygonPatch
    from matplotlib.patches import Rectangle

    from ..sim.shapes import Circle, Polygon, Rect

    face = KIND_FACES
    for o in w.obstacles:
        fc = face.get(o.kind or "", "0.55")
        if isinstance(o, Rect):
            ax.add_patch(Rectangle((o.x, o.y), o.width, o.height, fc=fc, ec="0.3", lw=0.5))
        elif isinstance(o, Circle):
            ax.add_patch(CirclePatch((o.x, o.y), o.radius, fc=fc, ec="none"))
        elif isinstance(o, Polygon):
            ax.add_patch(PolygonPatch(np.asarray(o.vertices), closed=True, fc=fc, ec="0.3", lw=0.5))
    x0, y0, x1, y1 = w.bounds
    ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color="k", lw=1.0)
    if route and len(w.route):
        r = np.asarray(w.route)
        ax.plot(r[:, 0], r[:, 1], ls="--", color=COLORS["route"], lw=0.7, label="manufacturing route")
    if labels:
        ax.plot(*w.start[:2], "o", ms=6, mfc="none", mec="k", mew=1.2)
        ax.plot(*w.goal, "o", ms=6, mfc="k", mec="k")
        ax.annotate("start", w.start[:2], xytext=(6, 2), textcoords="offset points", fontsize=6)
        ax.annotate("target", w.goal, xytext=(6, 2), textcoords="offset points", fontsize=6)
    ax.set_xlim(x0 - 0.5, x1 + 0.5)
    ax.set_ylim(y0 - 0.5, y1 + 0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("$x$ [m]")
    ax.set_ylabel("$y$ [m]")
    return ax


def world_key(include=("station", "person", "box", "wall", "start", "target")) -> list:
    """Legend handles for what :func:`world` draws: obstacle kinds, start and target.

    Pass them to ``fig.legend`` or ``ax.legend`` next to the paths' handles.
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    make = {
        "station": lambda: Patch(fc=KIND_FACES["station"], ec="0.3", lw=0.5, label="work station"),
        "person": lambda: Line2D([], [], ls="", marker="o", ms=3, color=KIND_FACES["person"], label="person"),
        "box": lambda: Line2D([], [], ls="", marker="o", ms=4, color=KIND_FACES["box"], label="box"),
        "wall": lambda: Patch(fc="0.55", ec="0.3", lw=0.5, label="wall"),
        "start": lambda: Line2D([], [], ls="", marker="o", ms=5, mfc="none", mec="k", mew=1.2, label="start"),
        "target": lambda: Line2D([], [], ls="", marker="o", ms=5, color="k", label="target"),
    }
    return [make[k]() for k in include]


def path(ax, p, label=None, color=None, **kw):
    """Draw a path ``(N, 2+)`` as a polyline."""
    p = np.asarray(p)
    ax.plot(p[:, 0], p[:, 1], color=color, label=label, lw=kw.pop("lw", 1.0), **kw)
    return ax


def mark_end(ax, result, label: bool = True, color="k"):
    """Mark where a run that did not reach its target stopped (an ``x`` and its status)."""
    if result.status == "reached":
        return ax
    x, y = np.asarray(result.path)[-1, :2]
    ax.plot([x], [y], "X", ms=6, mfc=color, mec="white", mew=0.6, zorder=7)
    if label:
        ax.annotate(result.status, (x, y), xytext=(5, -3), textcoords="offset points", fontsize=6, color=color,
                    bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.8), zorder=7)
    return ax


#: [pt] how much wider each run is than the next one in a stacked :func:`compare_paths`
STACK_STEP = 0.4


def compare_paths(ax, runs: dict, lw: float = 1.0, ends: bool = True, stack: bool = False):
    """Draw several runs (``{name: NavigationResult}``), each in its colour and line style.

    Runs that did not reach the target get their end marked (:func:`mark_end`),
    e.g. the unicycle baseline's protective stop. ``stack=True`` draws them
    solid and nested instead, for paths that coincide: the shortest path widest
    (``lw`` + (n - 1) :data:`STACK_STEP`), each longer one :data:`STACK_STEP`
    narrower and on top, so every run sharing a stretch shows as a band and
    the long detours stay thin.
    """
    n = len(runs)
    length = [float(np.hypot(*np.diff(np.asarray(r.path)[:, :2], axis=0).T).sum()) for r in runs.values()]
    rank = np.argsort(np.argsort(length, kind="stable"), kind="stable")  # 0: the shortest
    for i, (name, r) in enumerate(runs.items()):
        style = dict(ls="-", lw=lw + (n - 1 - rank[i]) * STACK_STEP, zorder=2 + rank[i] / n,
                     solid_capstyle="butt") if stack else dict(ls=LINESTYLES.get(name, "-"), lw=lw)
        ax.plot(r.path[:, 0], r.path[:, 1], color=COLORS.get(name), label=name, **style)
        if ends:
            mark_end(ax, r, color=COLORS.get(name, "k"))
    return ax


def _polyline_distance(points: np.ndarray, line: np.ndarray) -> np.ndarray:
    """Distance of each point ``(n, 2)`` to the polyline ``(m, 2)`` [m]."""
    if len(line) == 1:
        return np.hypot(*(points - line[0]).T)
    a, b = line[:-1], line[1:]
    ab = b - a
    t = np.einsum("ijk,jk->ij", points[:, None, :] - a[None], ab) / np.maximum(np.einsum("jk,jk->j", ab, ab), 1e-300)
    foot = a[None] + np.clip(t, 0.0, 1.0)[..., None] * ab[None]
    return np.hypot(*(points[:, None, :] - foot).transpose(2, 0, 1)).min(axis=1)


def differing_region(path_list, tol: float = 0.3, pad: float = 1.5, spacing: float = 0.25, size: float = 16.0):
    """The box ``(x0, x1, y0, y1)`` around where the paths differ [m], at most ``size`` on a side.

    A point of one path (resampled every ``spacing`` m) differs if it lies
    more than ``tol`` from some other path. The box around all differing
    points, grown by ``pad``, is used if it fits in ``size``; otherwise the
    ``size`` square centred where the first path first parts from the others
    (the paths may differ over the whole hall: a zoom of everything shows
    nothing). Identical paths give the box around them all.
    """
    from ..experiments.metrics import resample

    lines = [np.asarray(p)[:, :2] for p in path_list]
    dense = [np.vstack((resample(p, spacing), p)) if len(p) > 1 else p for p in lines]  # vertices too
    odd = [d[_polyline_distance(d, other) > tol] for i, d in enumerate(dense) for j, other in enumerate(lines) if i != j]
    pts = np.concatenate(odd) if odd and sum(map(len, odd)) else np.concatenate(lines)
    (x0, y0), (x1, y1) = pts.min(axis=0) - pad, pts.max(axis=0) + pad
    if max(x1 - x0, y1 - y0) <= size or not (odd and sum(map(len, odd))):
        return float(x0), float(x1), float(y0), float(y1)
    along = resample(lines[0], spacing) if len(lines[0]) > 1 else lines[0]  # in order along the first path
    apart = np.zeros(len(along), dtype=bool)
    for other in lines[1:]:
        apart |= _polyline_distance(along, other) > tol
    first = along[np.argmax(apart)] if apart.any() else next(o[0] for o in odd if len(o))
    return (float(first[0] - size / 2), float(first[0] + size / 2), float(first[1] - size / 2),
            float(first[1] + size / 2))


def zoom(ax, main, w, runs: dict, region=None, lw: float = 1.4, stack: bool = False):
    """Draw ``runs`` on ``ax`` enlarged to ``region`` and mark that region on the ``main`` axes.

    Parameters
    ----------
    ax, main : matplotlib Axes
        The zoom and the full view (which gets a rectangle and connectors).
    w : World
    runs : dict
        ``{name: NavigationResult}``.
    region : (x0, x1, y0, y1), optional
        Default :func:`differing_region` of the runs' paths.
    lw, stack : float, bool
        As :func:`compare_paths`.
    """
    region = differing_region([r.path for r in runs.values()]) if region is None else region
    world(ax, w, route=False, labels=True)
    compare_paths(ax, runs, lw=lw, stack=stack)
    ax.set_xlim(region[:2])
    ax.set_ylim(region[2:])
    main.indicate_inset((region[0], region[2], region[1] - region[0], region[3] - region[2]), inset_ax=ax,
                        edgecolor="0.2", lw=0.6)
    return ax


def scan(ax, pose, angles, ranges, free=None):
    """Draw the LRF rays of a scan from ``pose``: free beams light, blocked beams dark."""
    pose = np.asarray(pose, dtype=float)
    ends = pose[:2] + np.asarray(ranges)[:, None] * np.column_stack((np.cos(angles), np.sin(angles)))
    free = np.ones(len(angles), bool) if free is None else np.asarray(free)
    for mask, c, a in ((free, "#9ecae1", 0.5), (~free, "#de2d26", 0.6)):
        segs = np.stack([np.broadcast_to(pose[:2], ends[mask].shape), ends[mask]], axis=1)
        from matplotlib.collections import LineCollection

        ax.add_collection(LineCollection(segs, colors=c, lw=0.3, alpha=a))
    ax.plot(ends[~free, 0], ends[~free, 1], ".", color="#a50f15", ms=1.5)
    return ax


def robot(ax, pose, radius, color="k"):
    """Draw the robot as a circle with a heading arrow."""
    from matplotlib.patches import Circle as CirclePatch

    x, y, th = pose
    ax.add_patch(CirclePatch((x, y), radius, fc="white", ec=color, lw=1.0, zorder=5))
    ax.annotate("", (x + 1.8 * radius * np.cos(th), y + 1.8 * radius * np.sin(th)), (x, y),
                arrowprops=dict(arrowstyle="->", color=color, lw=1.0), zorder=6)
    return ax


def subgoal_safety(ax, path, safety, sm_max=1.0, label=None, line: bool = True):
    """Draw a sub-goal path with each chosen sub-goal coloured by its safety margin (Figures 9, 11).

    Returns the scatter (for a colour bar); ``line=False`` draws the sub-goals only.
    """
    p = np.asarray(path)
    if line:
        ax.plot(p[:, 0], p[:, 1], color="0.3", lw=0.6, label=label)
    sc = ax.scatter(p[1:1 + len(safety), 0], p[1:1 + len(safety), 1], c=np.asarray(safety) / sm_max,
                    cmap="RdYlGn", vmin=0, vmax=1, s=6, zorder=4, edgecolors="none")
    return sc


def threshold_curve(ax, results: dict, spacing: float, thresholds=None, used=None, paper=None):
    """Steep-turn count against the threshold for several paths (``{label: path}``).

    Parameters
    ----------
    spacing : float
        [m] the length of the pieces between which turns are taken
        (:func:`fahp.experiments.metrics.steep_turns`; the tables use the robot's sensing range).
    used : float, optional
        The threshold the tables use [deg], marked by a vertical line
        (default :data:`fahp.model.STEEP_TURN_DEG`).
    paper : mapping, optional
        ``{label: count}``: the paper's counts (data/paper/table8.csv), drawn as
        thin horizontal lines across every threshold: the paper states none, so
        its count belongs to no point of the axis.
    """
    from ..experiments.metrics import steep_turns
    from ..model import STEEP_TURN_DEG

    thresholds = np.arange(5, 91, 5) if thresholds is None else thresholds
    used = STEEP_TURN_DEG if used is None else used
    for label, p in results.items():
        ax.plot(thresholds, [steep_turns(p, t, spacing=spacing) for t in thresholds], marker=".", label=label,
                color=COLORS.get(label), ls=LINESTYLES.get(label, "-"))
    ax.axvline(used, color="0.3", lw=0.7, ls=":")
    ax.annotate(f"{used:g}\N{DEGREE SIGN} used in the tables", (used, 0.42), xycoords=("data", "axes fraction"),
                xytext=(8, 0), textcoords="offset points", fontsize=6, color="0.3",
                bbox=dict(boxstyle="square,pad=0.1", fc="white", ec="none", alpha=0.8))
    for label, count in ({} if paper is None else paper).items():
        if label in results and np.isfinite(count):
            ax.axhline(count, color=COLORS.get(label), lw=0.8, ls=(0, (1, 2)),
                       label=f"{label}, paper (no threshold stated)")
    ax.set_xlabel("steep-turn threshold [deg]")
    ax.set_ylabel("steep turns [-]")
    ax.set_ylim(-0.5, ax.get_ylim()[1] * 1.5)  # room for the legend above the curves
    ax.legend(fontsize=6, ncol=2, loc="upper right")
    return ax


def onset_gaps(ax, ds, gaps: dict, bracket=None):
    """The gap ``l_best - u_j`` between two synthetic extents against ``d``, one curve per normalisation
    (``{label: gaps}``, :func:`fahp.experiments.readings.overlap_gaps`); above 0 the extents are disjoint
    and the objective's weight is 0. ``bracket`` ``(d0, d1)``: the paper's implied onset, shaded."""
    if bracket is not None:
        ax.axvspan(*bracket, color="0.85", lw=0, label="paper: onset between these d")
    for k, (label, g) in enumerate(gaps.items()):
        ax.plot(ds, g, color=f"C{k}", ls=("-", "--", "-.", ":")[k % 4], label=label)
    ax.axhline(0, color="0.3", lw=0.7)
    ax.set_xlabel("fuzzification factor $d$ [-]")
    ax.set_ylabel("$l_{best} - u_j$ [-]")
    return ax


def lrf_frame(ax, pose, sensor_range: float, beam_angle=None):
    """Annotate the robot's frame as in the paper's Figure 2: ``(x_r, y_r)``, ``theta_r`` and ``r_s``.

    ``theta_r`` is drawn as an arc from the world's x-axis to the heading;
    ``r_s`` along the ray at ``beam_angle`` [rad, absolute] (default 45 deg
    right of the heading).
    """
    from matplotlib.patches import Arc

    x, y, th = (float(v) for v in pose)
    arm = 0.45 * sensor_range
    ax.plot([x, x + arm], [y, y], color="0.4", lw=0.6, ls="--")
    lo, hi = sorted((0.0, np.rad2deg(th)))
    ax.add_patch(Arc((x, y), 1.4 * arm, 1.4 * arm, theta1=lo, theta2=hi, color="C3", lw=0.9))
    mid = np.deg2rad((lo + hi) / 2)
    ax.annotate(r"$\theta_r$", (x + 0.7 * arm * np.cos(mid), y + 0.7 * arm * np.sin(mid)), color="C3",
                xytext=(3, 0), textcoords="offset points", fontsize=7, va="center")
    ax.annotate(r"$(x_r, y_r)$", (x, y), xytext=(-12, 10), textcoords="offset points", ha="right", fontsize=7)
    b = th + np.pi / 4 if beam_angle is None else beam_angle
    half = (x + 0.55 * sensor_range * np.cos(b), y + 0.55 * sensor_range * np.sin(b))
    ax.annotate(r"$r_s$", half, xytext=(4, 2), textcoords="offset points", fontsize=7, color="C0")
    return ax


def potential_map(ax, field, values, label: str, log: bool = True, floor: float = 1e-3, q_star: bool = True,
                  colorbar: bool = True):
    """One potential of a :class:`fahp.planners.apf.PotentialField` as a 2-D map (Figure 13a–c).

    A log colour scale shows both the steep rise at the obstacles and the
    gentle slope far from them; values below ``floor`` (the repulsive
    potential is zero beyond Q*) are drawn white. ``q_star`` draws the
    contour where the robot's surface is Q* from an obstacle, the edge of
    the repulsive potential's influence.
    """
    from matplotlib.colors import LogNorm, Normalize

    v = np.ma.masked_less(np.asarray(values, dtype=float), floor) if log else np.asarray(values, dtype=float)
    cmap = mpl.colormaps["viridis"].with_extremes(bad="white")
    top = float(np.nanmax(v))
    norm = LogNorm(vmin=max(floor, float(v.min())), vmax=top) if log else Normalize(vmin=float(v.min()), vmax=top)
    dx = field.xs[1] - field.xs[0]
    extent = (field.xs[0] - dx / 2, field.xs[-1] + dx / 2, field.ys[0] - dx / 2, field.ys[-1] + dx / 2)
    im = ax.imshow(v, origin="lower", extent=extent, cmap=cmap, norm=norm, interpolation="nearest")
    if q_star:
        ax.contour(field.xs, field.ys, field.distance - field.radius, levels=[field.apf.q_star], colors="C3",
                   linewidths=0.6, linestyles="--")
        ax.plot([], [], color="C3", lw=0.6, ls="--", label=f"$Q^*$ = {field.apf.q_star:g} m from the robot's surface")
    ax.set_aspect("equal")
    ax.set_xlabel("$x$ [m]")
    ax.set_ylabel("$y$ [m]")
    ax.grid(False)
    if colorbar:
        ax.figure.colorbar(im, ax=ax, orientation="horizontal", label=label, shrink=0.9, pad=0.02, aspect=15)
    return ax


def boxplots(ax, data: dict, label: str, log: bool = False):
    """Horizontal boxplots of ``{name: values}``, each labelled with its number of values.

    A name that already says ``(n=...)`` (:func:`fahp.experiments.benchmark.ratio_groups`)
    is used as it is; any other gets `` (n=<count>)``: the count sits in the
    tick label, off the data. ``log=True`` uses a log axis (the distance
    ratio: most runs sit in 1–2, a few reach 10). Empty groups are shown as
    ``n=0``.
    """
    from matplotlib.ticker import FuncFormatter

    names = list(data)
    vals = [np.asarray(data[n], dtype=float) for n in names]
    labels = [n if "(n=" in n else f"{n} (n={v.size})" for n, v in zip(names, vals)]
    ax.boxplot([v if v.size else [np.nan] for v in vals], orientation="horizontal", tick_labels=labels,
               showfliers=True, flierprops={"markersize": 2})
    if log:
        ax.set_xscale("log")
        ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x:g}"))
        ax.xaxis.set_minor_formatter(FuncFormatter(lambda x, _: f"{x:g}" if x in (1.2, 1.5, 3, 5) else ""))
    ax.set_xlabel(label)
    return ax


def _nearest_kind(w, xy) -> tuple[str, float]:
    """Kind and distance [m] of the obstacle (or hall wall) nearest to ``xy``."""
    import dataclasses

    from ..sim.clearance import clearance

    x0, y0, x1, y1 = w.bounds
    best = ("hall wall", float(min(xy[0] - x0, x1 - xy[0], xy[1] - y0, y1 - xy[1])))
    for o in w.obstacles:
        d = float(clearance(dataclasses.replace(w, obstacles=(o,)), np.asarray([xy]))[0])
        if d < best[1]:
            best = (o.kind or "obstacle", d)
    return best


def failure_title(w, result, name: str) -> str:
    """A panel title that says what the drawing shows: status, where the run ended and next to what.

    E.g. ``"APF: local_minimum 15.2 m from the target, 0.4 m from a person"``
    (the world's kind names how it was generated, not what stopped the run).
    """
    end = np.asarray(result.path)[-1, :2]
    gap = float(np.hypot(*(np.asarray(w.goal) - end)))
    kind, d = _nearest_kind(w, end)
    return f"{name}: {result.status}\n{gap:.1f} m from target, {max(d, 0):.1f} m from a {kind}"


def speed_kind(quantity: str) -> str:
    """How often a timed quantity of ``speed.csv`` is paid: per cycle, per run or once."""
    if quantity.startswith("factory navigation"):
        return "per run"
    if "grid build" in quantity or "map load" in quantity:
        return "one-off"
    return "per cycle"


def speed_bars(axes, timing, period: float = 25e-3):
    """Timings on three axes: per decision cycle [µs], per run [ms] and one-off [ms].

    Parameters
    ----------
    axes : sequence of 3 Axes
    timing : DataFrame
        Columns ``quantity`` and ``seconds``.
    period : float
        LRF scan period [s], marked on the per-cycle axis.
    """
    groups = (("per cycle", 1e6, "µs"), ("per run", 1e3, "ms"), ("one-off", 1e3, "ms"))
    kinds = timing.quantity.map(speed_kind)
    for ax, (kind, scale, unit) in zip(axes, groups):
        t = timing[kinds == kind]
        ax.barh(t.quantity, t.seconds * scale, color={"per cycle": "C0", "per run": "C1", "one-off": "C2"}[kind])
        for q, sec in zip(t.quantity, t.seconds):
            v = sec * scale
            ax.annotate(f"{v:,.0f}" if v >= 100 else f"{v:.3g}", (v, q), xytext=(2, 0), textcoords="offset points",
                        va="center", fontsize=6)
        if kind == "per cycle":  # spans three decades
            ax.set_xscale("log")
        ax.set_xlabel(f"time {kind} [{unit}]" + (" (log)" if kind == "per cycle" else ""))
        ax.invert_yaxis()
        ax.margins(x=0.25)
    axes[0].axvline(period * 1e6, color="C3", ls="--", lw=0.8)
    axes[0].annotate(f"LRF period {period * 1e3:g} ms", (period * 1e6, 0), xytext=(-4, 0), textcoords="offset points",
                     ha="right", va="center", fontsize=6, color="C3")
    return axes


#: The metrics of the summary figure: column of table8.csv, label.
SUMMARY_METRICS = (("distance_m", "distance [m]"), ("safety_score", "safety score [-]"),
                   ("steep_turns", "steep turns [-]"))


def summary(fig, w, runs: dict, ours, paper, placements=None):
    """The one-page summary: Table 8 paper vs ours (bars) and the paper's four paths in the factory.

    Parameters
    ----------
    fig : Figure
    w : World
    runs : dict
        ``{name: NavigationResult}`` of the paths to draw.
    ours : DataFrame
        data/results/table8.csv indexed by method (``ideal_<metric>`` columns).
    paper : DataFrame
        data/paper/table8.csv indexed by method.
    placements : DataFrame, optional
        One row per method x placement with ``method`` and ``ideal_<metric>``
        or ``<metric>`` columns (data/results/table8_placements.csv, once it
        exists): each bar gets the interquartile range over the placements
        that reached (a ``reached`` column; every row if there is none) and the
        median as a dot, and each method's label says how many reached.

    A placement-0 run that did not reach (``ideal_status`` of ``ours``) is drawn hatched, its
    value followed by its status: it is not a Table 8 value of a run that arrived.

    Returns
    -------
    dict of Axes
        ``{"distance_m": ..., "safety_score": ..., "steep_turns": ..., "paths": ..., "zoom": ...}``.
    """
    methods = [m for m in paper.index if m in ours.index]
    gs = fig.add_gridspec(len(SUMMARY_METRICS), 3, width_ratios=(1.6, 0.75, 0.75))
    axes = {}
    y = np.arange(len(methods))
    interval = None  # the legend handle of the placements' median and IQR, once one is drawn
    status = (ours["ideal_status"].reindex(methods).fillna("reached") if "ideal_status" in ours
              else pd.Series("reached", index=methods))
    missed = (status != "reached").to_numpy()
    ticks = list(methods)
    if placements is not None:
        ok = placements["reached"].astype(bool) if "reached" in placements else pd.Series(True, index=placements.index)
        count = ok.groupby(placements["method"]).agg(["sum", "size"]).reindex(methods)
        ticks = [f"{m} ({int(c['sum'])}/{int(c['size'])})" if not pd.isna(c["size"]) else m
                 for m, (_, c) in zip(methods, count.iterrows())]
        placements = placements[ok]
    for k, (col, label) in enumerate(SUMMARY_METRICS):
        ax = fig.add_subplot(gs[k, 0])
        p = paper.reindex(methods)[col].to_numpy(dtype=float)
        o = ours.reindex(methods)[f"ideal_{col}"].to_numpy(dtype=float)
        ax.barh(y - 0.2, np.nan_to_num(p), height=0.38, color="0.75")
        colors = [COLORS.get(m, "C0") for m in methods]
        bars = ax.barh(y + 0.2, np.nan_to_num(o), height=0.38, color=colors)
        for bar, c, miss in zip(bars, colors, missed):
            if miss:  # a run that did not reach: its outline and a hatch, not a filled bar
                bar.set(facecolor="white", edgecolor=c, hatch="/////", linewidth=0.8)
        hi = o.copy()  # ours is labelled beyond its bar and its interquartile range, whichever ends later
        iqr = None
        if placements is not None:
            src = f"ideal_{col}" if f"ideal_{col}" in placements else col
            if src in placements:
                q = placements.groupby("method")[src].quantile([0.25, 0.5, 0.75]).unstack().reindex(methods)
                iqr = ax.errorbar(q[0.5], y + 0.2, xerr=[q[0.5] - q[0.25], q[0.75] - q[0.5]], fmt="o", ms=2.5,
                                  color="k", elinewidth=0.8, capsize=1.5,
                                  label="ours: median and IQR over the placements that reached (count by the name)")
                hi = np.fmax(hi, q[0.75].to_numpy(dtype=float))
                interval = iqr
        for off, vals, at, fmt, c, st in ((-0.2, p, p, "{:g}", "0.35", [""] * len(methods)),
                                          (0.2, o, hi, "{:.4g}", "k", [f" ({s})" if s != "reached" else "" for s in status])):
            for yy, v, x, note in zip(y + off, vals, at, st):
                ax.annotate("n/a" if np.isnan(v) else fmt.format(v) + note, (0 if np.isnan(x) else x, yy), xytext=(3, 0),
                            textcoords="offset points", va="center", fontsize=5.5, color=c)
        ax.set_yticks(y, ticks)
        ax.invert_yaxis()
        ax.set_xlabel(label)
        ax.margins(x=0.2)
        axes[col] = ax
    axes["distance_m"].set_title("Table 8: paper (grey) against ours (coloured: placement 0)")
    ax = fig.add_subplot(gs[:, 1])
    world(ax, w, route=False)
    compare_paths(ax, runs, lw=0.9)
    ax.set_title("the runs in the factory")
    axz = fig.add_subplot(gs[:, 2])
    zoom(axz, ax, w, runs)
    axz.set_title("where they differ")
    axz.set_ylabel("")
    extra = [interval] if interval is not None else []
    if missed.any():
        from matplotlib.patches import Patch

        extra.append(Patch(facecolor="white", edgecolor="0.3", hatch="/////", lw=0.8,
                                       label="placement 0 did not reach (its status after the value)"))
    fig.legend(handles=ax.get_legend_handles_labels()[0] + world_key(("station", "person", "box")) + extra,
               loc="outside lower right", ncol=4, fontsize=6)
    axes["paths"], axes["zoom"] = ax, axz
    return axes


def _legend_below(fig, handles, ncol=4):
    fig.legend(handles=handles, loc="outside lower center", ncol=ncol, fontsize=6)


def paths_figure(w, panels: dict, height: float = 6.2, key=("station", "person", "box", "start", "target"),
                 stack: bool = False):
    """Figures 10, 12, 14: one hall per panel of runs, then a zoom where the first panel's paths differ.

    Parameters
    ----------
    w : World
    panels : dict
        ``{title: {name: NavigationResult}}``; the zoom shows the last panel's
        runs over :func:`differing_region` of the first panel's.
    height : float
        [in]
    key : tuple
        Obstacle kinds etc. for the legend (:func:`world_key`), drawn below the
        axes with the runs' lines, off the hall.
    stack : bool
        Draw every panel's runs as nested bands (:func:`compare_paths`), for
        runs that share stretches of path.

    Returns
    -------
    Figure
    """
    import matplotlib.pyplot as plt

    n = len(panels)
    fig, axes = plt.subplots(1, n + 1, figsize=(min(FULL, 1.9 * (n + 1) + 0.4), height))
    for k, (ax, (title, runs)) in enumerate(zip(axes, panels.items())):
        world(ax, w, route=False)
        compare_paths(ax, runs, lw=0.6 if stack else 0.9, stack=stack)
        ax.set_title(title)
        if k:
            ax.set_ylabel("")
    first, last = next(iter(panels.values())), list(panels.values())[-1]
    zoom(axes[-1], axes[-2], w, last, region=differing_region([r.path for r in first.values()]),
         lw=1.0 if stack else 1.4, stack=stack)
    axes[-1].set_title(f"({'abcdefg'[n]}) zoom where they differ" if n > 1 else "zoom where they differ")
    axes[-1].set_ylabel("")
    _legend_below(fig, axes[-2].get_legend_handles_labels()[0] + world_key(key), ncol=4 if n > 1 else 3)
    return fig


def safety_figure(w, runs: dict, height: float = 6.2):
    """Figures 9, 11: each run's sub-goals coloured by their safety margin, then a zoom with both runs.

    ``runs`` is ``{name: NavigationResult}`` (two runs in the paper).

    Returns
    -------
    Figure
    """
    import matplotlib.pyplot as plt

    n = len(runs)
    fig, axes = plt.subplots(1, n + 1, figsize=(FULL * 0.8, height))
    for k, (ax, (name, r)) in enumerate(zip(axes, runs.items())):
        world(ax, w, route=False)
        sc = subgoal_safety(ax, r.path, r.subgoal_safety, r.sm_max)
        ax.set_title(f"({'abcdefg'[k]}) {name}")
        if k:
            ax.set_ylabel("")
    ax = axes[-1]
    zoom(ax, axes[-2], w, runs, region=differing_region([r.path for r in runs.values()]), lw=1.1)
    for r in runs.values():
        subgoal_safety(ax, r.path, r.subgoal_safety, r.sm_max, line=False).set_sizes([14])
    ax.set_title(f"({'abcdefg'[n]}) zoom where they differ")
    ax.set_ylabel("")
    fig.colorbar(sc, ax=axes, orientation="horizontal", shrink=0.5, aspect=30,
                 label="safety margin of the sub-goal $SM/SM_{max}$ [-]")
    _legend_below(fig, axes[-1].get_legend_handles_labels()[0][-n:] + world_key(("station", "person", "box")),
                  ncol=n + 3)
    return fig


def robustness_figure(summary, runs, level: str = "typical", radius: float = 0.3):
    """Notebook 11's figure: (a) the collision rate [%] of every planner at each noise level, with its
    interval by world; (b) the minimum clearance of every run at ``level``, the robot's radius dashed.

    ``summary`` is :func:`fahp.experiments.robustness.summary`, ``runs`` the rows it summarises.
    """
    import matplotlib.pyplot as plt

    levels = list(dict.fromkeys(summary["level"]))
    planners = list(dict.fromkeys(summary["planner"]))
    fig, (a, b) = plt.subplots(1, 2, figsize=(FULL, 3.6), width_ratios=(1.25, 1.0), layout="constrained")
    x = np.arange(len(levels))
    width = 0.8 / len(planners)
    for k, p in enumerate(planners):
        g = summary[summary.planner == p].set_index("level").reindex(levels)
        rate = g["collision rate [%]"].to_numpy()
        err = np.clip(np.vstack([rate - g["collision CI low [%]"].to_numpy(),
                                 g["collision CI high [%]"].to_numpy() - rate]), 0.0, None)
        a.bar(x + (k - (len(planners) - 1) / 2) * width, rate, width, yerr=err, capsize=1.5, label=p,
              color=COLORS.get(p, f"C{k % 10}"), error_kw={"elinewidth": 0.6})
    a.set_xticks(x, levels)
    a.set(xlabel="noise level", ylabel="collision rate [%] (95 % interval by world)",
          title="(a) collisions by noise level")
    a.legend(fontsize=6, ncol=2, loc="upper left", frameon=False)
    at = runs[runs.level == level]
    data = {p: at.loc[at.planner == p, "min_clearance_m"].to_numpy() for p in planners}
    boxplots(b, data, "minimum clearance of the path [m]")
    b.axvline(radius, color="k", ls="--", lw=0.8)
    b.annotate("radius", (radius, 1.0), xycoords=("data", "axes fraction"), xytext=(3, -10),
               textcoords="offset points", fontsize=6)
    b.set_title(f"(b) closest approach, {level} noise")
    return fig


def replay_figure(replay, k: int | None = None, on=None):
    """A replayed bag (:func:`fahp.bags.replay`): (a) the poses of its scans, the sub-goals chosen and the
    goal; (b) one decision: the scan's rays, the candidates coloured by score and the chosen sub-goal.

    ``k`` is the scan shown in (b); default the first whose decision refused some candidate (else the
    first decision). ``on``, a World, is drawn under (a) if given.
    """
    import matplotlib.pyplot as plt

    decided = [i for i, ev in enumerate(replay.evaluations) if ev is not None and ev.choice is not None]
    if not decided:
        raise ValueError("the replay made no sub-goal decision to show")
    if k is None:
        k = next((i for i in decided if len(replay.evaluations[i].alternatives) < replay.evaluations[i].lrf.beams),
                 decided[0])
    ev = replay.evaluations[k]
    if ev is None or ev.choice is None:
        raise ValueError(f"scan {k} made no sub-goal decision")
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(FULL, 0.55 * FULL), layout="constrained",
                                   gridspec_kw={"width_ratios": (1.0, 1.5)})
    if on is not None:
        world(ax0, on, route=False, labels=False)
    p = replay.poses
    ax0.plot(p[:, 0], p[:, 1], color="0.3", lw=0.9, label="poses of the scans (odometry)")
    goals = np.array([e.subgoal[:2] for e in replay.evaluations if e is not None and e.choice is not None])
    ax0.plot(goals[:, 0], goals[:, 1], ".", color="C3", ms=3, label="chosen sub-goals")
    ax0.plot(*replay.goal, "*", ms=10, mfc="gold", mec="k", mew=0.5, label="goal")
    ax0.plot(*p[k, :2], "o", ms=6, mfc="none", mec="C0", mew=1.2, label=f"scan {k} (b)")
    ax0.set(xlabel="x [m]", ylabel="y [m]", title="(a) the bag's scans replayed")
    ax0.set_aspect("equal", adjustable="box" if on is not None else "datalim")
    ax0.legend(loc="upper left", bbox_to_anchor=(0.0, -0.14), ncol=2, fontsize=7, frameon=False)
    scan(ax1, ev.pose, ev.angles, ev.ranges, ev.free)
    robot(ax1, ev.pose, ev.radius)
    score = np.full(ev.lrf.beams, np.nan)
    score[ev.alternatives] = ev.scores
    refused = ev.alternatives.size < ev.lrf.beams
    if refused:
        ax1.scatter(*ev.points[ev.refused != ""].T, s=3, color="0.6", zorder=4, edgecolors="none",
                    label="refused candidates")
    sc = ax1.scatter(*ev.points[ev.alternatives].T, c=ev.scores, cmap="viridis", s=5, zorder=5, edgecolors="none")
    ax1.plot(*ev.points[ev.choice], "*", ms=11, mfc="C3", mec="k", mew=0.5, zorder=7, label="chosen sub-goal")
    bar = fig.colorbar(sc, ax=ax1, location="bottom", shrink=0.7, aspect=30)
    bar.ax.xaxis.set_major_locator(mpl.ticker.MaxNLocator(4))
    bar.ax.xaxis.set_major_formatter(mpl.ticker.FormatStrFormatter("%.4f"))
    bar.set_label("score of the alternative (Eq. 10); the colours span the scores of this scan")
    ax1.set(xlabel="x [m]", ylabel="y [m]",
            title=f"(b) scan {k}: {len(ev.alternatives)} of {ev.lrf.beams} candidates, beam {ev.choice}")
    ax1.set_aspect("equal", adjustable="datalim")
    ax1.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7, frameon=False)
    return fig


def people_run(ax, world, crowd, result, every: float = 2.0):
    """A run among people on ``ax``: each person's path (thin, its body drawn every ``every`` s, lighter
    early), the robot's path and body at the same times, its start and goal, and where it ended."""
    from matplotlib.patches import Circle as CirclePatch

    end = float(result.clock[-1])
    times = np.arange(0.0, end + 1e-9, every)
    P = np.array([crowd.at(t) for t in np.unique(np.concatenate([crowd.times, [end]])) if t <= end])
    path = result.path
    for k in range(len(crowd)):
        ax.plot(P[:, k, 0], P[:, k, 1], color="0.45", lw=0.6, zorder=2)
        for j, t in enumerate(times):
            x, y = crowd.at(t)[k]
            ax.add_patch(CirclePatch((x, y), crowd.radii[k], fc="0.55", ec="none",
                                     alpha=0.15 + 0.6 * j / max(len(times) - 1, 1), zorder=2))
    ax.plot(path[:, 0], path[:, 1], color=COLORS.get(result.planner, "C3"), lw=1.4, zorder=4)
    for j, t in enumerate(times):
        x, y = np.interp(t, result.clock, path[:, 0]), np.interp(t, result.clock, path[:, 1])
        ax.add_patch(CirclePatch((x, y), world.robot.radius, fc="none", ec="C3", lw=0.8,
                                 alpha=0.25 + 0.7 * j / max(len(times) - 1, 1), zorder=5))
    ax.plot(*world.start[:2], "o", ms=5, color="k", zorder=6)
    ax.plot(*world.goal, "*", ms=10, mfc="gold", mec="k", mew=0.5, zorder=6)
    if result.contact is not None:
        ax.plot(*result.contact.point, "x", ms=8, mew=1.5, color="k", zorder=7)
    ax.set(xlabel="x [m]", ylabel="y [m]")
    ax.set_aspect("equal", adjustable="box")
    return ax
