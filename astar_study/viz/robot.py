"""Figures of notebook 08: a ROS map in metres with paths on it, and the clearance-length
trade-off. The numbers come from :mod:`astar_study.study.robot_maps`."""

from __future__ import annotations

import numpy as np

from .style import PAGE_WIDTH, algorithm_color, algorithm_label, styled

__all__ = ["plot_ros_map", "plot_tradeoff"]


def _world_xy(rosmap, cells) -> tuple[np.ndarray, np.ndarray]:
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    x, y = rosmap.cell_to_world(cells[:, 0], cells[:, 1])
    return np.asarray(x, float), np.asarray(y, float)


@styled
def plot_ros_map(rosmap, paths=None, places=None, layer=None, ax=None, title=None):
    """A ROS map drawn in its own frame (x right, y up, metres), with paths and places.

    Parameters
    ----------
    rosmap : RosMap
        From :func:`~astar_study.maps.ros.read_ros_map`: free cells white, occupied
        black, unknown grey.
    paths : dict, optional
        Label -> path (k x 2 cells, as :func:`~astar_study.search` returns it); an
        algorithm's name as label is drawn in its colour and named in words.
    places : dict, optional
        Name -> (x, y) in metres, marked and labelled.
    layer : array of uint8, optional
        A costmap layer (:func:`~astar_study.maps.costmap.inflation_layer`) drawn over the
        map, 0 transparent.
    ax : matplotlib Axes, optional
    title : str, optional

    Returns
    -------
    matplotlib Axes
    """
    import matplotlib.pyplot as plt

    if ax is None:
        rows, cols = rosmap.grid.shape
        _, ax = plt.subplots(figsize=(PAGE_WIDTH, PAGE_WIDTH * min(1.4, rows / cols) + 0.6))
    rows, cols = rosmap.grid.shape
    res = float(rosmap.resolution)
    x0, y0 = float(rosmap.origin[0]), float(rosmap.origin[1])
    extent = (x0, x0 + cols * res, y0, y0 + rows * res)  # row 0 is the top (image order)
    occ = np.asarray(rosmap.occupancy)
    shade = np.where(occ < 0, 0.75, 1.0 - np.clip(occ, 0, 100) / 100.0)
    ax.imshow(shade, cmap="gray", vmin=0, vmax=1, extent=extent, interpolation="nearest")
    if layer is not None:
        masked = np.ma.masked_equal(np.asarray(layer), 0)
        ax.imshow(masked, cmap="magma_r", vmin=0, vmax=255, alpha=0.45, extent=extent,
                  interpolation="nearest")
    for i, (label, path) in enumerate((paths or {}).items()):
        if len(path):
            x, y = _world_xy(rosmap, path)
            # an algorithm in its colour and words; other labels as given, next colour
            # each line well thinner than the one before, so that where two paths share
            # a stretch the earlier one shows as a border around the later one
            ax.plot(x, y, lw=max(0.9, 3.6 - 1.3 * i), color=algorithm_color(label, default=None),
                    label=algorithm_label(label), solid_capstyle="butt")
    for name, (px, py) in (places or {}).items():
        ax.plot(px, py, "o", ms=7, mfc="white", mec="black", zorder=5)
        ax.annotate(name, (px, py), xytext=(5, 5), textcoords="offset points",
                    bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="none", alpha=0.8))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    if paths:
        ax.legend(loc="best", framealpha=0.9)
    if title:
        ax.set_title(title)
    return ax


@styled
def plot_tradeoff(table, axes=None):
    """Minimum clearance and path length against the inflation radius, one line per cost
    scaling factor: :func:`~astar_study.study.robot_maps.clearance_tradeoff`'s table.

    Returns
    -------
    ndarray of matplotlib Axes
        The two panels (clearance, length).
    """
    import matplotlib.pyplot as plt

    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(PAGE_WIDTH, PAGE_WIDTH * 0.4), sharex=True)
    # a marker and a dash per factor: where two factors give the same path, both show
    looks = (("o", "-", 4.5), ("s", "--", 3.2), ("^", ":", 3.0), ("D", "-.", 2.6))
    for i, (k, part) in enumerate(table.groupby("cost_scaling_factor")):
        part = part.sort_values("inflation_radius_m")
        marker, ls, ms = looks[i % len(looks)]
        for ax, column in zip(axes, ("min_clearance_m", "length_m")):
            ax.plot(part.inflation_radius_m, part[column], marker=marker, ls=ls, ms=ms,
                    mfc="none" if i == 0 else None, label=f"{k:g} / m")
    axes[0].set_ylabel("minimum clearance along the path (m)")
    axes[1].set_ylabel("path length (m)")
    for ax in axes:
        ax.set_xlabel("inflation radius (m)")
        ax.grid(alpha=0.3)
    axes[0].legend(title="cost scaling factor", loc="upper left")
    axes[0].figure.suptitle("Clearance bought with length: A* on Nav2 inflation layers")
    return axes
