"""Figures of a ``parkes-beam`` run (PNG files in the run directory), against Parkes' theory."""
from __future__ import annotations

import numpy as np

FIGURES = ("hinge_travel.png", "tip_deflection.png", "final_shape.png", "bending_moment.png", "energies.png")


def plot_all(out_dir: str, series: dict, a: dict, p: dict, th, centres: np.ndarray) -> list[str]:
    from .cantilever_plots import _plt, figure_saver
    plt = _plt()
    T, L, M0 = th.response_time, p["L"], th.M0
    t = series["time"]
    paths = []
    save = figure_saver(out_dir, plt, paths)

    fig, ax = plt.subplots(figsize=(6, 4))
    ts = np.linspace(0, th.hinge_arrival_time, 400)
    ax.plot(ts / T, th.hinge_position(ts) / L, "k-", label="Parkes (rigid-plastic)")
    ax.plot(a["hinge_time"] / T, a["hinge_xi"] / L, ".", ms=3, label="beam: peak plastic strain rate")
    ax.axhline(1.0, color="0.6", lw=0.8)
    ax.set_xlim(0, min(1.2, t[-1] / T))
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("t / T")
    ax.set_ylabel("hinge distance from tip  xi / L")
    ax.legend(loc="lower right")
    save(fig, "hinge_travel.png")

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(t * 1e3, series["tip_deflection"] * 1e3, label="beam model")
    ax.plot(t * 1e3, th.tip_deflection(t) * 1e3, "k--", label="Parkes")
    ax.axhline(a["final_tip_deflection"] * 1e3, color="C0", ls=":", lw=1, label="beam permanent")
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("tip deflection W (mm)")
    ax.legend()
    save(fig, "tip_deflection.png")

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(centres * 1e3, a["final_profile"] * 1e3, label="beam permanent centreline")
    ax.plot(centres * 1e3, th.final_profile(centres) * 1e3, "k--", label="Parkes final profile")
    ax.set_xlabel("distance from root (mm)")
    ax.set_ylabel("deflection (mm)")
    ax.legend()
    save(fig, "final_shape.png")

    fig, ax = plt.subplots(figsize=(6, 4))
    for f in (0.02, 0.05, 0.1, 0.2, 0.4, 0.8):
        k = int(np.argmin(np.abs(t - f * T)))
        ax.plot((L - centres) / L, series["bending_moment"][k] / M0, label=f"t/T = {t[k] / T:.2f}")
    for m in (1, -1):
        ax.axhline(m, color="k", lw=0.8, ls="--")
    ax.set_xlabel("distance from tip / L")
    ax.set_ylabel("M / M0")
    ax.legend(fontsize=8)
    save(fig, "bending_moment.png")

    fig, ax = plt.subplots(figsize=(6, 4))
    E0 = th.input_energy
    for key, label in (("kinetic_energy", "kinetic"), ("elastic_energy", "elastic"), ("plastic_work", "plastic work")):
        ax.plot(t / T, series[key] / E0, label=label)
    ax.plot(t / T, (series["total_energy"] - series["total_energy"][0]) / E0, "k:", label="balance error")
    ax.set_xlabel("t / T")
    ax.set_ylabel("energy / input energy")
    ax.legend(fontsize=8)
    save(fig, "energies.png")
    return paths
