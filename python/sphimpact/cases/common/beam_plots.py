"""Figures of a ``parkes-beam`` run (PNG files in the run directory), against Parkes' theory."""
from __future__ import annotations

import numpy as np

from . import cantilever_plots as cp

FIGURES = ("hinge_travel.png", "tip_deflection.png", "final_shape.png", "bending_moment.png", "energies.png",
           "residual_curvature.png")


def plot_all(out_dir: str, series: dict, a: dict, p: dict, th, centres: np.ndarray) -> list[str]:
    plt = cp._plt()
    t = series["time"]
    paths = []
    save = cp.figure_saver(out_dir, plt, paths)

    fig, panels = cp.hinge_travel_figure(plt, th)
    cp.hinge_travel(panels, th, a, "beam")
    cp.finish_hinge_travel(panels, t[-1], th, [a["hinge_arrival_time"]])
    save(fig, "hinge_travel.png")

    fig, ax = plt.subplots(figsize=(6, 4))
    cp.tip_deflection(ax, th, t, series["tip_deflection"], a["final_tip_deflection"], "beam model")
    ax.legend()
    save(fig, "tip_deflection.png")

    fig, ax = plt.subplots(figsize=(6, 3.5))
    cp.final_shape(ax, th, centres, a["final_profile"], "beam")
    ax.legend()
    save(fig, "final_shape.png")

    fig, ax = plt.subplots(figsize=(6, 4))
    cp.bending_moment(ax, th, t, centres, series["bending_moment"])
    save(fig, "bending_moment.png")

    fig, ax = plt.subplots(figsize=(6, 4))
    cp.energies(ax, th, series, (("kinetic_energy", "kinetic"), ("elastic_energy", "elastic"),
                                 ("plastic_work", "plastic work")))
    save(fig, "energies.png")

    save(cp.residual_record_figure(plt, th, p, [("beam model", a["record"], "C3")], t[-1]), "residual_curvature.png")
    return paths
