"""A weak-scaling model of one run over many ranks, from the figures rank_scaling.py measured here.

    python benchmarks/scaling_model.py benchmarks/rank_scaling.json [--per-rank 1e5] [--bytes-per-particle 4342]

Measured (this machine, the 3D elastic block cut in two): a rank's stepping rate on one core, its
ghosts per owned particle through one cut face, and the doubles it receives per ghost per step.
Assumed (stated, not measured here: no cluster is reachable): the network's latency and each
rank's share of its node's injection bandwidth. Per rank and step the model adds

- compute: n / (one core's particle-steps/s);
- halo: a cube of n particles has 6 faces of n^(2/3) particles, each with the measured ghost depth
  (ghosts per face particle) and width (doubles per ghost per step); two exchanges per step, one
  message per neighbouring rank (26 for a cube among cubes); two ranks share one face only (the
  measured case), more ranks are counted with all six;
- reductions: the time step's MIN (log2 P latencies) and the hourglass work's sum up the fixed tree
  over the blocks (BlockSums.h): one buffer of the nodes where the cuts fall, at most two a level of
  the tree, reduced and broadcast (2 log2 P messages of it);
- memory: every rank holds the whole run's arrays today (bytes per particle times P n).

It prints a markdown table for docs/performance.md: the parallel efficiency compute / (compute +
halo + reductions) and the memory per rank, at 1 to 64 nodes of 32 ranks.
"""
from __future__ import annotations

import argparse
import json
import math

LATENCY_S = 2e-6            # assumed: one small message between nodes (InfiniBand class)
BANDWIDTH_PER_RANK = 0.4e9  # assumed: B/s, a node's ~12.5 GB/s injection shared by 32 ranks
RANKS_PER_NODE = 32
NEIGHBOURS = 26
BLOCK = 64                  # particles per block of the deterministic sums (distributed/BlockSums.h)


def tree_buffer_bytes(particles: float, sums: int) -> float:
    """The buffer of a partial tree (PartialTree::buffer_doubles): a header of 3 doubles and room
    for two nodes a level plus two, each its level, index and `sums` values."""
    blocks = math.ceil(particles / BLOCK)
    levels = 1 + math.ceil(math.log2(max(blocks, 1)))
    return 8.0 * (3 + (2 * levels + 2) * (2 + sums))


def model(measured: dict, n: float, ranks: int, bytes_per_particle: float) -> dict:
    rate = measured["one_rank_particle_steps_per_s"]
    depth, width = measured["ghost_depth"], measured["doubles_per_ghost_per_step"]
    compute = n / rate
    faces = 6 if ranks > 2 else 1
    ghosts = faces * n ** (2.0 / 3.0) * depth
    halo_bytes = 8.0 * width * ghosts
    messages = 2 * min(NEIGHBOURS, ranks - 1)
    halo = messages * LATENCY_S + halo_bytes / BANDWIDTH_PER_RANK
    hops = math.ceil(math.log2(max(ranks, 2)))
    partial_bytes = 2 * hops * tree_buffer_bytes(n * ranks, sums=1)
    reductions = hops * LATENCY_S + 2 * hops * LATENCY_S + partial_bytes / BANDWIDTH_PER_RANK
    return {"ranks": ranks, "compute_s": compute, "halo_bytes": halo_bytes, "halo_s": halo,
            "partial_bytes": partial_bytes, "reductions_s": reductions,
            "efficiency": compute / (compute + halo + reductions), "memory_bytes": bytes_per_particle * n * ranks}


def measured_figures(path: str) -> dict:
    with open(path) as f:
        run = json.load(f)
    s = run["summary"]
    edge = round(s["particles"] ** (1.0 / 3.0))
    ghosts = sum(s["ghosts_per_rank"]) / len(s["ghosts_per_rank"])
    doubles = sum(b / 8.0 for b in s["bytes_received_per_rank_per_step"]) / len(s["bytes_received_per_rank_per_step"])
    # Two ranks of a cube in Morton order share one plane of edge^2 particles.
    return {"one_rank_particle_steps_per_s": s["one_rank_particle_steps_per_s"], "ghost_depth": ghosts / edge ** 2,
            "doubles_per_ghost_per_step": doubles / ghosts, "speedup": s["speedup_median"],
            "ceiling": s["ceiling_median"], "exchange_share": s["exchange_share_median"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("measured", help="rank_scaling.py's JSON")
    ap.add_argument("--per-rank", type=float, default=1e5, help="particles per rank (weak scaling)")
    ap.add_argument("--bytes-per-particle", type=float, default=4342.0,
                    help="memory per particle of the 3D block (make bench's peak-memory column), B")
    a = ap.parse_args()
    m = measured_figures(a.measured)
    print(f"Measured: one rank {m['one_rank_particle_steps_per_s'] / 1e6:.3f} M particle-steps/s; ghost depth "
          f"{m['ghost_depth']:.2f} per face particle; {m['doubles_per_ghost_per_step']:.1f} doubles per ghost per step; "
          f"2 ranks {m['speedup']:.2f}x (ceiling {m['ceiling']:.2f}x), exchange {100 * m['exchange_share']:.1f} % of a step.")
    print(f"\n| nodes x ranks | particles | compute, s/step | halo, kB/step | halo, s/step | partials, kB/step "
          f"| reductions, s/step | efficiency | memory per rank, GB |")
    print("|---|---|---|---|---|---|---|---|---|")
    for nodes in (1, 2, 8, 64):
        for ranks in ((2, RANKS_PER_NODE) if nodes == 1 else (nodes * RANKS_PER_NODE,)):
            r = model(m, a.per_rank, ranks, a.bytes_per_particle)
            label = f"{nodes} x {ranks // nodes if nodes > 1 else ranks}"
            print(f"| {label} | {a.per_rank * ranks:.3g} | {r['compute_s']:.3f} | {r['halo_bytes'] / 1e3:.0f} | "
                  f"{r['halo_s']:.4f} | {r['partial_bytes'] / 1e3:.0f} | {r['reductions_s']:.4f} | "
                  f"{100 * r['efficiency']:.0f} % | {r['memory_bytes'] / 1e9:.1f} |")


if __name__ == "__main__":
    main()
