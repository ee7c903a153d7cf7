"""The workspace figure of a run: the path of the platform's origin (and the reference's)
in 3-D over the base, and in three views against the reachable workspace.

The reachable workspace drawn is the translational one at zero attitude (every jack
within ``jack_length_min_m … jack_length_max_m``), as its sections through the neutral
pose: a run that tilts the platform reaches less far. Frames as in
:mod:`hydrohex.report.animate`: the model's x forward, y right, z down, with z drawn up
(the y and z axes reversed in 3-D; in the views, z reversed).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from hydrohex.report.animate import BASE_COLOUR, GHOST_COLOUR, PLATFORM_COLOUR, _angular_order
from hydrohex.report.scene import Scene

REACHABLE_COLOUR = "#e4ecd9"
GRID_POINTS = 241
VIEWS = (  # (horizontal, vertical, the section's fixed coordinate, title)
    (1, 0, 2, "seen from above (section z = 0)"),
    (0, 2, 1, "seen from the right (section y = 0)"),
    (1, 2, 0, "seen from behind (section x = 0)"),
)
LABELS = ("x (m), forward", "y (m), right", "z (m), down")


def reachable(scene: Scene, h: int, v: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A grid of coordinates ``h`` and ``v`` (the third zero) and whether each platform
    position there, at zero attitude, keeps every jack in its stroke. The grid spans
    1.5 strokes about neutral each way (the SRS reaches less than one)."""
    reach = 1.5 * (scene.jack_length_max_m - scene.jack_length_min_m)
    ha, vb = np.meshgrid(*[np.linspace(-reach, reach, GRID_POINTS)] * 2)
    centre = np.zeros((*ha.shape, 3))
    centre[..., h], centre[..., v] = ha, vb
    legs = centre[..., None, :] + scene.upper_local - scene.lower  # (..., 6, 3)
    length = np.linalg.norm(legs, axis=-1)
    ok = np.all((length >= scene.jack_length_min_m) & (length <= scene.jack_length_max_m),
                axis=-1)
    return ha, vb, ok


def workspace_figure(scene: Scene, path: str | Path, title: str = "") -> Path:
    """Draw the figure of ``scene`` (every record sample of the window: see
    :func:`hydrohex.report.scene.record_times`) and save it (PNG, PDF or SVG by suffix)."""
    fig = Figure(figsize=(11, 8.6), dpi=110)
    FigureCanvasAgg(fig)
    paths = [scene.pose[:, :3]] + ([scene.pose_ref[:, :3]] if scene.pose_ref is not None
                                   else [])
    _three_d(fig.add_axes((-0.04, 0.44, 0.60, 0.50), projection="3d"), scene, paths)
    boxes = ((0.60, 0.50, 0.37, 0.38), (0.07, 0.10, 0.40, 0.34), (0.58, 0.10, 0.40, 0.34))
    for box, (h, v, _, name) in zip(boxes, VIEWS, strict=True):
        ax = _view(fig.add_axes(box), scene, paths, h, v, name)
    fig.legend(*ax.get_legend_handles_labels(), loc="lower center", ncol=5, fontsize=9,
               frameon=False, bbox_to_anchor=(0.5, 0.02))
    fig.text(0.02, 0.975, title, fontsize=11, weight="bold", va="top")
    fig.text(0.02, 0.945, _summary(scene), fontsize=9, va="top", color="#333333")
    fig.text(0.02, 0.008, "Path of the platform's origin (the centroid of the upper gimbals). "
             "z drawn up: the model's z points down, so its axis is drawn reversed (in 3-D "
             "the y axis too: turned, not mirrored).", fontsize=8, color="#444444")
    path = Path(path)
    fig.savefig(path)
    return path


def _summary(scene: Scene) -> str:
    lengths = scene.lengths
    margin = np.minimum(lengths - scene.jack_length_min_m, scene.jack_length_max_m - lengths)
    n, leg = np.unravel_index(int(np.argmin(margin)), margin.shape)
    span = 1e3 * (scene.pose[:, :3].max(axis=0) - scene.pose[:, :3].min(axis=0))
    return (f"{scene.times_s[0]:.2f} … {scene.times_s[-1]:.2f} s; the origin moves over "
            f"x {span[0]:.0f}, y {span[1]:.0f}, z {span[2]:.0f} mm; smallest margin to a "
            f"stroke limit {1e3 * margin[n, leg]:.0f} mm (leg {leg + 1} at "
            f"{scene.times_s[n]:.2f} s)")


def _three_d(ax, scene: Scene, paths: list) -> None:
    ax.computed_zorder = False
    ax.add_collection3d(Poly3DCollection([scene.lower[_angular_order(scene.lower)]],
                                         facecolor=BASE_COLOUR, edgecolor="#8a8a8a"))
    upper_neutral = scene.upper_local
    ring = upper_neutral[_angular_order(upper_neutral)]
    ring = np.vstack([ring, ring[:1]])
    ax.plot(*ring.T, color="#777777", lw=1.0, ls=":", label="platform at neutral")
    _paths(ax, paths, (0, 1, 2))
    points = np.concatenate([scene.lower, upper_neutral, *paths])
    lo, hi = points.min(axis=0), points.max(axis=0)
    pad = 0.08 * float(np.max(hi - lo))
    lo, hi = lo - pad, hi + pad
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(hi[1], lo[1])
    ax.set_zlim(hi[2], lo[2])
    ax.set_box_aspect(tuple(hi - lo), zoom=1.1)
    ax.view_init(elev=18, azim=-125)
    for axis, label in zip((ax.xaxis, ax.yaxis, ax.zaxis), LABELS, strict=True):
        axis.set_pane_color((0.96, 0.96, 0.96, 1.0))
        axis.set_label_text(label, fontsize=9)
    ax.tick_params(labelsize=8)


def _paths(ax, paths: list, dims: tuple) -> None:
    styles = [{"color": PLATFORM_COLOUR, "lw": 1.4, "label": "platform origin (run)",
               "zorder": 3},
              {"color": GHOST_COLOUR, "lw": 2.2, "ls": (0, (4, 3)), "label": "reference",
               "alpha": 0.8, "zorder": 2}]
    for xyz, style in zip(paths, styles, strict=False):  # the run on top (zorder)
        cols = [xyz[:, d] for d in dims]
        ax.plot(*cols, **style)
    first = [p[0] for p in paths[0][:1].T[list(dims)]]
    last = [p[-1] for p in paths[0][-1:].T[list(dims)]]
    ax.plot(*[[c] for c in first], "o", color="black", ms=4, label="start")
    ax.plot(*[[c] for c in last], "s", color="black", ms=4, label="end")


def _view(ax, scene: Scene, paths, h: int, v: int, name: str):
    ha, vb, ok = reachable(scene, h, v)
    ax.contourf(ha, vb, ok.astype(float), levels=[0.5, 1.5], colors=[REACHABLE_COLOUR])
    ax.contour(ha, vb, ok.astype(float), levels=[0.5], colors=["#7a9a5a"], linewidths=0.8)
    ax.plot([], [], color=REACHABLE_COLOUR, lw=6,
            label="reachable at zero attitude\n(section through neutral)")
    _paths(ax, paths, (h, v))
    inside = [ha[ok], vb[ok]]
    lo = [min(inside[i].min(), *(p[:, d].min() for p in paths)) for i, d in enumerate((h, v))]
    hi = [max(inside[i].max(), *(p[:, d].max() for p in paths)) for i, d in enumerate((h, v))]
    pad = 0.06 * max(b - a for a, b in zip(lo, hi, strict=True))
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal")
    ax.set_xlabel(LABELS[h], fontsize=9)
    ax.set_ylabel(LABELS[v], fontsize=9)
    if v == 2:
        ax.invert_yaxis()  # z down, drawn up
    ax.set_title(name, fontsize=9)
    ax.tick_params(labelsize=8)
    ax.grid(alpha=0.3)
    return ax
