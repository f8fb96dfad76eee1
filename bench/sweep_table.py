#!/usr/bin/env python3
"""Prints the Markdown tables of docs/performance.md from evaluator_sweep JSON files.

    bench/sweep_table.py sweep-1e-6.json [more.json ...]

One table of times, speed-ups and errors, one of the FMM's phases and, where the JSON has them,
one of CPU seconds, per file, rows in the order of the files' entries.
"""
import json
import sys


def g(x, fmt):
    return "–" if x is None else format(x, fmt)


def times(r, suffix):
    """The cells: direct, treecode and FMM times (key suffix "_s" or "_cpu_s"), then the speed-ups."""
    d, t, f = r["direct" + suffix], r["treecode" + suffix], r["fmm" + suffix]
    star = "*" if r["direct_sampled"] else ""
    return (f"{d:.4g}{star} | {g(t, '.4g')} | {f:.4g} | {g(None if t is None else d / t, '.2f')} "
            f"| {d / f:.2f}")


for path in sys.argv[1:]:
    rows = json.load(open(path))
    if not rows:
        continue
    r0 = rows[0]
    print(f"{path}: geometry {r0['geometry']}, tolerance {r0['tolerance']:g}, {r0['threads']} threads\n")
    print("| segments | targets | direct [s] | treecode [s] | FMM [s] | treecode × | FMM × "
          "| treecode rel. L2 | FMM rel. L2 | FMM max rel. | p, θ | peak RSS [MB] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['n_segments']:,} | {r['n_targets']:,} | {times(r, '_s')} | {g(r['treecode_rel_l2'], '.1e')} "
              f"| {r['fmm_rel_l2']:.1e} | {r['fmm_max_rel']:.1e} | {r['fmm']['order']}, {r['fmm']['theta']:g} "
              f"| {r['peak_rss_mb']:.0f} |")
    print()
    print("| segments | tree build | lists | P2M | M2M | M2L | L2L | L2P | near (P2P + leaf M2P) "
          "| M2L ops | near pairs / target | work / direct |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        p, f = r["fmm_phases"], r["fmm"]
        print(f"| {r['n_segments']:,} | {p['tree_build_s']:.3g} | {p['lists_s']:.3g} | {p['p2m_s']:.3g} "
              f"| {p['m2m_s']:.3g} | {p['m2l_s']:.3g} | {p['l2l_s']:.3g} | {p['l2p_s']:.3g} | {p['near_s']:.3g} "
              f"| {f['m2l']:,} | {f['near_pairs'] / r['n_targets']:,.0f} | {g(f.get('work_over_direct'), '.3f')} |")
    print()
    if all("fmm_cpu_s" in r for r in rows):
        print("| segments | direct CPU [s] | treecode CPU [s] | FMM CPU [s] | treecode × (CPU) | FMM × (CPU) "
              "| FMM CPU / wall |")
        print("|---|---|---|---|---|---|---|")
        for r in rows:
            print(f"| {r['n_segments']:,} | {times(r, '_cpu_s')} | {r['fmm_cpu_s'] / r['fmm_s']:.2f} |")
        print()
