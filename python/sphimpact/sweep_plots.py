"""Figures of a threshold search (limit.json): the outcome against the varied parameter, and the
residual velocity against the impact velocity with the fitted Recht-Ipson curve."""
from __future__ import annotations

import os

import numpy as np

from . import ballistic, plotting


def limit_figures(doc: dict, out_dir: str, unit: str = "") -> list[str]:
    """limit_outcome.png, and residual_velocity.png when the runs report residual velocities."""
    paths = [outcome_figure(doc, os.path.join(out_dir, "limit_outcome.png"), unit)]
    if any(r["residual_velocity"] is not None for r in doc["runs"]):
        paths.append(residual_figure(doc, os.path.join(out_dir, "residual_velocity.png"), unit))
    return paths


def _label(doc: dict, unit: str) -> str:
    return f"{doc['param']} ({unit})" if unit else doc["param"]


def outcome_figure(doc: dict, out_path: str, unit: str = "") -> str:
    plt = plotting.pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 3.2))
    runs = [r for r in doc["runs"] if r["outcome"] is not None]
    failed = [r for r in doc["runs"] if r["outcome"] is None]
    v = np.array([r["value"] for r in runs])
    o = np.array([bool(r["outcome"]) for r in runs])
    ax.scatter(v[o], np.ones(o.sum()), c="C3", label="true", zorder=3)
    ax.scatter(v[~o], np.zeros((~o).sum()), c="C0", label="false", zorder=3)
    if failed:
        ax.scatter([r["value"] for r in failed], [0.5] * len(failed), c="k", marker="x", label="failed")
    if "bracket" in doc:
        lo, hi = doc["bracket"]
        ax.axvspan(lo, hi, color="0.85", label="bracket")
        ax.axvline(doc["limit"], color="k", lw=0.8, label=f"limit {doc['limit']:.4g}")
    if "recht_ipson" in doc:
        ax.axvline(doc["recht_ipson"]["v_bl"], color="C2", ls="--", lw=0.8,
                   label=f"Recht-Ipson v_bl {doc['recht_ipson']['v_bl']:.4g}")
    ax.set_yticks([0, 1], ["false", "true"])
    ax.set_ylim(-0.4, 1.4)
    return _finish(plt, fig, ax, out_path, _label(doc, unit), doc["outcome"],
                   f"{doc['case']}: {doc['outcome']} against {doc['param']}", "center left")


def residual_figure(doc: dict, out_path: str, unit: str = "") -> str:
    plt = plotting.pyplot()
    fig, ax = plt.subplots(figsize=(6, 4.2))
    runs = [r for r in doc["runs"] if r["residual_velocity"] is not None]
    v = np.array([r["value"] for r in runs])
    vr = np.array([r["residual_velocity"] for r in runs])
    o = np.array([r["outcome"] is True for r in runs])
    ax.scatter(v[o], vr[o], c="C3", label=f"{doc['outcome']}", zorder=3)
    ax.scatter(v[~o], vr[~o], c="C0", label=f"not {doc['outcome']}", zorder=3)
    fit = doc.get("recht_ipson")
    if fit:
        grid = np.linspace(min(v.min(), fit["v_bl"]) * 0.98, v.max() * 1.02, 400)
        ax.plot(grid, ballistic.recht_ipson(grid, fit["a"], fit["p"], fit["v_bl"]), "C2",
                label=f"Recht-Ipson: a = {fit['a']:.3g}, p = {fit['p']:.3g}, v_bl = {fit['v_bl']:.4g}")
    if "limit" in doc:
        ax.axvline(doc["limit"], color="k", lw=0.8, ls=":", label=f"limit (search) {doc['limit']:.4g}")
    ax.axhline(0.0, color="0.5", lw=0.5)
    return _finish(plt, fig, ax, out_path, f"impact velocity: {_label(doc, unit)}", "residual velocity (m/s)",
                   f"{doc['case']}: residual velocity", "upper left")


def _finish(plt, fig, ax, out_path: str, xlabel: str, ylabel: str, title: str, legend: str) -> str:
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=7, loc=legend)
    fig.tight_layout()
    fig.savefig(out_path, dpi=120)
    plt.close(fig)
    return out_path
