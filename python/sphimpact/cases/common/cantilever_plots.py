"""Figures of a struck-cantilever run (PNG files in the run directory), against Parkes' theory and,
when given, the fibre beam model of the same cantilever (``fibre_beam.reference``)."""
from __future__ import annotations

import os

import numpy as np

from ... import plotting
from .cantilever_model import depth_scale

FIGURES = ("hinge_travel.png", "tip_deflection.png", "final_shape.png", "bending_moment.png",
           "shear_strain.png", "energies.png", "plastic_strain_map.png", "residual_curvature.png")


def _plt():
    return plotting.pyplot()


def figure_saver(out_dir: str, plt, paths: list):
    """save(fig, name): lay out, write out_dir/name at 120 dpi, close, and append the path to paths."""
    def save(fig, name):
        path = os.path.join(out_dir, name)
        fig.tight_layout()
        fig.savefig(path, dpi=120)
        plt.close(fig)
        paths.append(path)
    return save


# Figure pieces shared by the SPH cantilever (``plot_all`` here) and the beam model (``beam_plots``):
# each draws what both show, labelled by the model; the caller adds its overlays and saves.
def hinge_travel_figure(plt, th):
    """The hinge-travel figure: the whole run against t/T (left) and, readable, the travelling phase
    against t/t1 (right; it fills only t1/T of the left panel's axis). Returns (fig, panels), a
    panel being (axes, the time it divides t by)."""
    fig, (full, travel) = plt.subplots(1, 2, figsize=(11, 4))
    return fig, ((full, th.response_time), (travel, th.hinge_arrival_time))


def hinge_path(panels, t, xi, L: float, *fmt, **kw) -> None:
    """Plot the hinge distance from the tip xi/L at times t on every panel, in its time unit."""
    for ax, scale in panels:
        ax.plot(np.asarray(t) / scale, np.asarray(xi) / L, *fmt, **kw)


def hinge_travel(panels, th, a: dict, model: str) -> None:
    """Parkes' hinge path and the model's (peak section plastic strain rate), xi/L on every panel."""
    ts = np.linspace(0, th.hinge_arrival_time, 400)
    hinge_path(panels, ts, th.hinge_position(ts), th.L, "k-", label="Parkes (rigid-plastic)")
    hinge_path(panels, a["hinge_time"], a["hinge_xi"], th.L, ".", ms=3, label=f"{model}: peak plastic strain rate")


def finish_hinge_travel(panels, t_end: float, th, arrivals=()) -> None:
    """Axes, limits and legend. The travelling-phase panel spans 2 t1, or past the latest of the
    models' measured hinge arrivals (``arrivals``, s; NaN: none) when that is later (an arrested or
    late hinge), never past t_end."""
    (full, T), (travel, t1) = panels
    late = max([t for t in arrivals if np.isfinite(t)], default=0.0)
    full.set_xlim(0, min(1.2, t_end / T))
    full.set_xlabel("t / T   (T = G V0 L / M0: Parkes' response time)")
    full.axvline(t1 / T, color="0.6", lw=0.8, ls=":")
    full.set_title("whole run (dotted: t1)", fontsize=10)
    travel.set_xlim(0, min(max(2.0, 1.25 * late / t1), t_end / t1))
    travel.set_xlabel("t / t1   (t1: Parkes' hinge reaches the root)")
    travel.axvline(1.0, color="0.6", lw=0.8, ls=":")
    travel.set_title("travelling phase", fontsize=10)
    for ax, _ in panels:
        ax.axhline(1.0, color="0.6", lw=0.8)
        ax.set_ylim(0, 1.05)
        ax.set_ylabel("hinge distance from tip  xi / L")
    travel.legend(loc="lower right", fontsize=8)


def tip_deflection(ax, th, t, w, w_final: float, model: str) -> None:
    """The model's tip deflection W(t), Parkes' and the model's permanent value, mm against ms."""
    ax.plot(t * 1e3, w * 1e3, label=model)
    ax.plot(t * 1e3, th.tip_deflection(t) * 1e3, "k--", label="Parkes")
    ax.axhline(w_final * 1e3, color="C0", ls=":", lw=1, label=f"{model} permanent")
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("tip deflection W (mm)")


def final_shape(ax, th, s, profile, model: str) -> None:
    """Permanent centreline (s from the root) against Parkes' final profile, mm."""
    ax.plot(s * 1e3, profile * 1e3, label=f"{model} permanent centreline")
    ax.plot(s * 1e3, th.final_profile(np.clip(s, 0, th.L)) * 1e3, "k--", label="Parkes final profile")
    ax.set_xlabel("distance from root (mm)")
    ax.set_ylabel("deflection (mm)")


def bending_moment(ax, th, t, s, M) -> None:
    """M / M0 along the beam (s from the root) at six times t/T."""
    T, L = th.response_time, th.L
    for f in (0.02, 0.05, 0.1, 0.2, 0.4, 0.8):
        k = int(np.argmin(np.abs(t - f * T)))
        ax.plot((L - s) / L, M[k] / th.M0, label=f"t/T = {t[k] / T:.2f}")
    ax.axhline(1, color="k", lw=0.8, ls="--")
    ax.axhline(-1, color="k", lw=0.8, ls="--")
    ax.set_xlabel("distance from tip / L")
    ax.set_ylabel("M / M0")
    ax.legend(fontsize=8)


def energies(ax, th, series: dict, terms, scale: float = 1.0) -> None:
    """Energy terms (series key, label) and the balance error over the input energy, against t/T;
    ``scale`` turns the series into J (2D SPH: the width b, its energies being per metre depth)."""
    t, T, E0 = series["time"], th.response_time, th.input_energy
    for key, label in terms:
        ax.plot(t / T, series[key] * scale / E0, label=label)
    ax.plot(t / T, (series["total_energy"] - series["total_energy"][0]) * scale / E0, "k:", label="balance error")
    ax.set_xlabel("t / T")
    ax.set_ylabel("energy / input energy")
    ax.legend(fontsize=8)


def residual_record_figure(plt, th, p: dict, records, t_end: float):
    """The residual record (hinge_record) of each model against Parkes: residual curvature along the
    span (smoothed over H; the raw profile thin), plastic work per metre of span (Parkes: M0 kappa;
    his root hinge, theta_r concentrated at the root, off the panels), and the root band's plastic
    rotation in time with each root_hinge_time. ``records``: (model name, record, colour)."""
    fig, (ak, aw, ar) = plt.subplots(3, 1, figsize=(8, 9))
    L = th.L
    xs = np.linspace(0.0, L, 400)
    ak.plot(xs / L, th.curvature(xs), "k--", label="Parkes (travelling hinge)")
    aw.plot(xs / L, th.M0 * th.curvature(xs), "k--", label="Parkes: M0 kappa")
    top_k = top_w = 0.0
    inside = lambda rec: (rec["xi"] > p["H"]) & (rec["xi"] < L - p["hinge_root_band"])  # noqa: E731
    for model, rec, colour in records:
        xi, keep = rec["xi"] / L, inside(rec)
        ak.plot(xi, rec["residual_curvature"], color=colour, lw=0.5, alpha=0.5)
        ak.plot(xi, rec["residual_curvature_smoothed"], color=colour, lw=1.5, label=f"{model} (smoothed over H)")
        aw.plot(xi, rec["section_plastic_work"], color=colour, lw=1, label=model)
        top_k = max(top_k, float(np.max(rec["residual_curvature_smoothed"][keep], initial=0.0)))
        top_w = max(top_w, float(np.max(rec["section_plastic_work"][keep], initial=0.0)))
        if np.isfinite(rec["arrest_position"]):
            for ax in (ak, aw):
                ax.axvline(rec["arrest_position"], color=colour, ls=":", lw=1)
        ar.plot(np.asarray(rec["time"]) / th.hinge_arrival_time, rec["root_plastic_rotation"], color=colour,
                label=model)
        if np.isfinite(rec["root_hinge_time"]):
            ar.axvline(rec["root_hinge_time"] / th.hinge_arrival_time, color=colour, ls=":", lw=1)
    ak.set_ylim(0, 1.5 * max(top_k, float(th.curvature(L - p["hinge_root_band"]))))
    aw.set_ylim(0, 1.5 * max(top_w, float(th.M0 * th.curvature(L - p["hinge_root_band"]))))
    ak.set_ylabel("residual curvature (1/m)")
    aw.set_ylabel("plastic work (J/m)")
    for ax in (ak, aw):
        ax.set_xlabel("distance from tip / L   (dotted: arrest_position)")
        ax.set_xlim(0, 1)
        ax.legend(fontsize=8)
    ts = np.linspace(0.0, t_end, 400)
    ar.plot(ts / th.hinge_arrival_time, th.root_hinge_rotation(ts), "k--", label="Parkes")
    ar.set_xlim(0, min(t_end / th.hinge_arrival_time, 10.0))
    ar.set_ylim(0, None)
    ar.set_xlabel("t / t1   (dotted: root_hinge_time)")
    ar.set_ylabel(f"root plastic rotation (rad), over {p['hinge_root_band'] * 1e3:g} mm")
    ar.legend(fontsize=8)
    return fig


def plot_all(out_dir: str, series: dict, a: dict, p: dict, th, probes, final: dict,
             beam=None) -> list[str]:
    """The figures of FIGURES; ``beam``: the fibre beam reference (``fibre_beam.reference``), a
    function returning it (called once the figures without it are drawn), or None."""
    plt = _plt()
    T, L, M0 = th.response_time, p["L"], th.M0
    t = series["time"]
    paths = []
    save = figure_saver(out_dir, plt, paths)
    x = probes.sections.centres

    # M / M0 along the beam at several times.
    fig, ax = plt.subplots(figsize=(6, 4))
    bending_moment(ax, th, t, x, series["bending_moment"])
    save(fig, "bending_moment.png")

    # Shear strain: along the length (mid-thickness) at several times; across the thickness at the end.
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    for f in (0.05, 0.2, 0.5, 1.0):
        k = int(np.argmin(np.abs(t - f * T)))
        a1.plot((L - x) / p["H"], series["shear_strain_mid"][k], label=f"t/T = {t[k] / T:.2f}")
    a1.set_xlabel("distance from tip / H")
    a1.set_ylabel("engineering shear strain, mid-thickness")
    a1.set_xscale("symlog", linthresh=1.0)
    a1.legend(fontsize=8)
    for name in probes.station_index:
        g = series[f"shear_strain_{name}"][-1]
        eta = np.linspace(-0.5, 0.5, len(g) + 1)[:-1] + 0.5 / len(g)
        a2.plot(g, eta, "o-", ms=3, label=name)
    a2.set_xlabel("engineering shear strain (final)")
    a2.set_ylabel("y / H")
    a2.legend(fontsize=8)
    save(fig, "shear_strain.png")

    # Energy partition.
    fig, ax = plt.subplots(figsize=(6, 4))
    energies(ax, th, series, (("kinetic_energy", "kinetic"), ("elastic_energy", "elastic"),
                              ("plastic_work", "plastic work"), ("viscous_heat", "artificial viscosity heat"),
                              ("contact_energy", "contact"), ("artificial_stress_work", "artificial stress work"),
                              ("hourglass_work", "hourglass work")), scale=depth_scale(p))
    save(fig, "energies.png")

    # Equivalent plastic strain on the deformed beam.
    fig, ax = plt.subplots(figsize=(9, 2.8))
    pos, ep = final["position"], final["plastic_strain"]
    sc = ax.scatter(pos[:, 0] * 1e3, pos[:, 1] * 1e3, c=ep, s=4, cmap="viridis")
    fig.colorbar(sc, ax=ax, label="equivalent plastic strain")
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    save(fig, "plastic_strain_map.png")

    # The figures with the beam model last: a reference still being computed (``beam`` a function
    # that waits for it) overlaps the ones without it.
    if callable(beam):
        beam = beam()

    # Hinge travel xi/L against t/T (whole run) and t/t1 (travelling phase).
    fig, panels = hinge_travel_figure(plt, th)
    hinge_travel(panels, th, a, "SPH")
    hinge_path(panels, a["moment_time"], a["moment_xi"], L, "x", ms=3, alpha=0.5, label="SPH: |M| max, >= 0.9 M0")
    if beam is not None:
        ab = beam["analysis"]
        hinge_path(panels, ab["hinge_time"], ab["hinge_xi"], L, "+", ms=4, color="C3", label="beam model: peak rate")
    finish_hinge_travel(panels, t[-1], th, [a["hinge_arrival_time"]]
                        + ([beam["analysis"]["hinge_arrival_time"]] if beam is not None else []))
    save(fig, "hinge_travel.png")

    # Tip deflection with theory.
    fig, ax = plt.subplots(figsize=(6, 4))
    tip_deflection(ax, th, t, series["tip_deflection"], a["final_tip_deflection"], "SPH")
    if beam is not None:
        sb = beam["series"]
        ax.plot(sb["time"] * 1e3, sb["tip_deflection"] * 1e3, color="C3", lw=1, label="beam model")
    ax.legend()
    save(fig, "tip_deflection.png")

    # Final (permanent) centreline against the theoretical profile.
    fig, ax = plt.subplots(figsize=(6, 3.5))
    final_shape(ax, th, x, a["final_profile"], "SPH")
    if beam is not None:
        ax.plot(beam["centres"] * 1e3, beam["analysis"]["final_profile"] * 1e3, color="C3", lw=1,
                label="beam model permanent")
    ax.legend()
    save(fig, "final_shape.png")

    records = [("SPH", a["record"], "C0")] + ([("beam model", beam["analysis"]["record"], "C3")] if beam else [])
    save(residual_record_figure(plt, th, p, records, t[-1]), "residual_curvature.png")
    return paths
