"""Figures of a fracturing run (PNG files in the run directory): the damage map at several times,
read back from results.h5 (the particles coloured by the largest damage of their bonds, in the
deformed configuration), and the crack path."""
from __future__ import annotations

import numpy as np

from ... import plotting
from ...results import read_frames


def damage_map(results_path: str, out_path: str, panels: int = 4, scale: float = 1e3, unit: str = "mm",
               window=None, times=None, axes: tuple = ("x", "y"), depth: float | None = None) -> str:
    """damage_map.png: ``panels`` frames evenly spread over the run (the last included), or the
    frames nearest ``times`` (s) when given; positions in ``unit`` (metres times ``scale``), colour
    the damage in [0, 1]; ``window`` ((x0, x1), (y0, y1)) in m: draw only the particles inside it
    (e.g. the centre of a wide plate); ``axes``: the names of the two coordinates (r, z for a body of
    revolution); ``depth`` (m, 3D): only the particles with |z| <= depth, a slice through the
    plane z = 0."""
    plt = plotting.pyplot()
    names = axes
    frames = read_frames(results_path)
    if times is not None:
        at = np.array([t for t, _ in frames])
        picks = sorted({int(np.argmin(np.abs(at - t))) for t in times})
    else:
        picks = sorted({int(round(k)) for k in np.linspace(0, len(frames) - 1, min(panels, len(frames)))})
    fig, axes = plt.subplots(1, len(picks), figsize=(3.6 * len(picks) + 1.0, 3.6), squeeze=False)
    art = None
    for ax, k in zip(axes[0], picks):
        t, f = frames[k]
        x, damage = f["position"], f["damage"]
        if depth is not None:
            near = np.abs(x[:, 2]) <= depth
            x, damage = x[near], damage[near]
        if window is not None:
            (x0, x1), (y0, y1) = window
            inside = (x[:, 0] >= x0) & (x[:, 0] <= x1) & (x[:, 1] >= y0) & (x[:, 1] <= y1)
            x, damage = x[inside], damage[inside]
        x = x * scale
        size = max(0.5, 4000.0 / max(len(x), 1))
        art = ax.scatter(x[:, 0], x[:, 1], c=damage, s=size, cmap="inferno_r", vmin=0.0, vmax=1.0,
                         linewidths=0)
        ax.set_aspect("equal")
        ax.set_title(f"t = {t * 1e6:.1f} us")
        ax.set_xlabel(f"{names[0]} ({unit})")
    axes[0][0].set_ylabel(f"{names[1]} ({unit})")
    fig.colorbar(art, ax=list(axes[0]), label="damage (largest of the bonds)")
    fig.savefig(out_path, dpi=120)
    plt.close(fig)
    return out_path


def crack_path_figure(points, out_path: str, reference=None, scale: float = 1e3, unit: str = "mm",
                      title: str = "crack path", lines=()) -> str:
    """crack_path.png: the broken bonds' midpoints (``points``, m; reference configuration), over the
    body's reference particles when given, with optional lines ((x, y) arrays in m, label)."""
    plt = plotting.pyplot()
    fig, ax = plt.subplots(figsize=(6, 6))
    if reference is not None:
        ax.scatter(reference[:, 0] * scale, reference[:, 1] * scale, s=0.3, c="0.8", linewidths=0)
    if len(points):
        ax.scatter(points[:, 0] * scale, points[:, 1] * scale, s=2, c="C3", linewidths=0, label="broken bonds")
    for (lx, ly), label in lines:
        ax.plot(np.asarray(lx) * scale, np.asarray(ly) * scale, "k--", lw=1, label=label)
    ax.set_aspect("equal")
    ax.set_xlabel(f"x ({unit})")
    ax.set_ylabel(f"y ({unit})")
    ax.set_title(title)
    if len(points) or lines:  # a legend with no labelled artist warns
        ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(out_path, dpi=120)
    plt.close(fig)
    return out_path


def final_state_figure(results_path: str, out_path: str, groups, title: str = "", scale: float = 1e3,
                       unit: str = "mm", axes: tuple = ("x", "y"), depth: float | None = None) -> str:
    """final_state.png: the last frame of results.h5, its particles drawn in groups, each
    (particle rows in storage order, colour, legend label or None), in that order; positions in
    ``unit`` (metres times ``scale``) along ``axes``; the title after the frame's time; ``depth``
    (m, 3D): only the particles with |z| <= depth."""
    plt = plotting.pyplot()
    t, f = read_frames(results_path)[-1]
    x = f["position"] * scale
    if depth is not None:
        near = np.abs(f["position"][:, 2]) <= depth
        groups = [(np.asarray(rows)[near[np.asarray(rows, dtype=np.int64)]], colour, label)
                  for rows, colour, label in groups]
    size = max(0.5, 4000.0 / max(len(x) if depth is None else int(near.sum()), 1))
    fig, ax = plt.subplots(figsize=(8, 5))
    for rows, colour, label in groups:
        rows = np.asarray(rows)
        if rows.size:
            ax.scatter(x[rows, 0], x[rows, 1], s=size, c=colour, linewidths=0, label=label)
    ax.set_aspect("equal")
    ax.set_xlabel(f"{axes[0]} ({unit})")
    ax.set_ylabel(f"{axes[1]} ({unit})")
    ax.set_title(f"t = {t * 1e6:.0f} us: {title}" if title else f"t = {t * 1e6:.0f} us")
    ax.legend(loc="best", fontsize=8, markerscale=max(1.0, 6.0 / np.sqrt(size)))
    fig.tight_layout()
    fig.savefig(out_path, dpi=120)
    plt.close(fig)
    return out_path
