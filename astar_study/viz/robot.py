"""Figures of notebook 08: a ROS map in metres with paths on it, and the clearance-length
trade-off. The numbers come from :mod:`astar_study.study.robot_maps`."""

from __future__ import annotations

import numpy as np

__all__ = ["plot_ros_map", "plot_tradeoff"]


def _world_xy(rosmap, cells) -> tuple[np.ndarray, np.ndarray]:
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    x, y = rosmap.cell_to_world(cells[:, 0], cells[:, 1])
    return np.asarray(x, float), np.asarray(y, float)


def plot_ros_map(rosmap, paths=None, places=None, layer=None, ax=None, title=None):
    """A ROS map drawn in its own frame (x right, y up, metres), with paths and places.

    Parameters
    ----------
    rosmap : RosMap
        From :func:`~astar_study.maps.ros.read_ros_map`: free cells white, occupied
        black, unknown grey.
    paths : dict, optional
        Label -> path (k x 2 cells, as :func:`~astar_study.search` returns it).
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
        _, ax = plt.subplots(figsize=(9, 9 * rosmap.grid.shape[0] / rosmap.grid.shape[1]))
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
    for label, path in (paths or {}).items():
        if len(path):
            x, y = _world_xy(rosmap, path)
            ax.plot(x, y, lw=1.8, label=label)
    for name, (px, py) in (places or {}).items():
        ax.plot(px, py, "o", ms=7, mfc="white", mec="black", zorder=5)
        ax.annotate(name, (px, py), xytext=(5, 5), textcoords="offset points", fontsize=9,
                    bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="none", alpha=0.8))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    if paths:
        ax.legend(loc="best", fontsize=8, framealpha=0.9)
    if title:
        ax.set_title(title)
    return ax


def plot_tradeoff(table, ax=None):
    """Path length against minimum clearance, one line per cost scaling factor, one
    point per inflation radius (annotated): :func:`clearance_tradeoff`'s table.

    Returns
    -------
    matplotlib Axes
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(6.5, 4.5))
    for k, part in table.groupby("cost_scaling_factor"):
        part = part.sort_values("inflation_radius_m")
        ax.plot(part.min_clearance_m, part.length_m, "o-", label=f"k = {k:g} / m")
        for r, c, length in zip(part.inflation_radius_m, part.min_clearance_m,
                                part.length_m):
            ax.annotate(f"{r:g} m", (c, length), xytext=(4, -10), textcoords="offset points",
                        fontsize=7, color="0.35")
    ax.set_xlabel("minimum clearance along the path (m)")
    ax.set_ylabel("path length (m)")
    ax.set_title("Clearance bought with length (labels: inflation radius)")
    ax.legend(title="cost scaling factor", fontsize=8)
    ax.grid(alpha=0.3)
    return ax
