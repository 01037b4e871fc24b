"""The figure of docs/validation.md, section Elastic-plastic regime: where the fibre beam model puts
the arrest kink of ``parkes-steel`` (hinge_record.arrest_position) and when its root hinge forms,
against the striker's rotary inertia (0: Parkes' point mass), with the SPH runs of the study when
their directories are given.

    python docs/studies/hinge_arrest.py [SPH_RUN_DIR ...]     # beam scan: about a minute

Writes docs/figures/hinge_arrest_striker_inertia.png and prints the table it plots. Each SPH run
directory holds a summary.json of a parkes-steel run (``sphimpact run`` or ``sphimpact sweep``).
"""
from __future__ import annotations

import json
import os
import sys

import numpy as np

from sphimpact import plotting
from sphimpact.cases import get_case

HERE = os.path.dirname(os.path.abspath(__file__))
SHORT = {"preset": "parkes-steel", "t_end": 0.001, "series": 100, "frames": 1}


def beam_scan(inertias) -> list[dict]:
    out = []
    for J in inertias:
        import tempfile
        with tempfile.TemporaryDirectory() as d:
            s = get_case("parkes-beam").run({**SHORT, "striker_rotary_inertia": float(J)}, d)["results"]
        out.append({"J": float(J), "arrest": s["arrest_position"], "kink": s["arrest_curvature"],
                    "root": s["root_hinge_time"] / s["hinge_arrival_time_theory"]})
        print(f"beam  J {J:9.3g} kg m^2: arrest {s['arrest_position']}, kink {s['arrest_curvature']}, root hinge "
              f"{out[-1]['root']:.3f} t1", flush=True)
    return out


def sph_points(dirs) -> list[dict]:
    from sphimpact.cases.common import cantilever
    out = []
    for d in dirs:
        r = json.load(open(os.path.join(d, "summary.json")))
        p, s = r["parameters"], r["results"]
        J = cantilever.striker_rotary_inertia(cantilever.particles(p), p)
        out.append({"J": J, "arrest": s["arrest_position"], "root": s["root_hinge_time"] / s["hinge_arrival_time_theory"],
                    "striker": p.get("striker_spread", "section") if p["striker"] == "lumped" else "body",
                    "resolution": int(round(p["H"] / p["dx"])),
                    "label": f"H/dx {p['H'] / p['dx']:.0f}, {p['striker']}"
                             + (f" ({p.get('striker_spread', 'section')})" if p["striker"] == "lumped" else "")
                             + (f", av_alpha {p['av_alpha']:g}" if p["av_alpha"] != 1.0 else "")})
        print(f"SPH   J {J:9.3g} kg m^2: arrest {s['arrest_position']}, root hinge {out[-1]['root']:.3f} t1 "
              f"({out[-1]['label']})")
    return out


def main(dirs) -> None:
    beam = beam_scan(np.linspace(0.0, 2e-5, 41))
    sph = sph_points(dirs)
    plt = plotting.pyplot()
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6.5), sharex=True)
    J = np.array([b["J"] for b in beam]) * 1e6
    a1.plot(J, [np.nan if b["arrest"] is None else b["arrest"] for b in beam], "o-", ms=3, color="C3",
            label="beam model")
    a2.plot(J, [b["root"] for b in beam], "o-", ms=3, color="C3", label="beam model")
    for s in sph:
        # colour by striker, marker by resolution
        colour = {"section": "C0", "axis": "C2", "body": "C1"}[s["striker"]]
        marker = {10: "s", 20: "o", 40: "^"}.get(s["resolution"], "D")
        style = dict(marker=marker, color=colour, ls="none", ms=7, label=s["label"])
        a1.plot(s["J"] * 1e6, np.nan if s["arrest"] is None else s["arrest"], **style)
        a2.plot(s["J"] * 1e6, s["root"], **style)
    a1.set_ylabel("arrest_position  xi / L")
    a1.set_ylim(0, 1)
    a2.set_ylabel("root_hinge_time / t1")
    a2.set_xlabel("striker rotary inertia (1e-6 kg m^2); Parkes' point mass: 0")
    a1.legend(fontsize=7, title="SPH", title_fontsize=7)
    a1.set_title("parkes-steel: the arrest kink against the striker's rotary inertia", fontsize=10)
    fig.tight_layout()
    path = os.path.join(HERE, "..", "figures", "hinge_arrest_striker_inertia.png")
    fig.savefig(path, dpi=110)
    print("wrote", os.path.normpath(path))


if __name__ == "__main__":
    main(sys.argv[1:])
