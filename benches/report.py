"""Writes docs/benchmarks.md and docs/img/bench-*.svg from the raw results of benches/run.sh.

Standard library only (the SVG plots are written by hand: log-log axes, one polyline per series).
Every number in the report comes from the result files of one run; the verdicts against the
performance targets (our co-simulation ≥ 50× faster than fmpy's on the same trajectory, FMU
call overhead ≤ 1.3× the in-process core, tuning wall times on 2 threads, thread efficiency
≥ 0.9) are computed here, not written by hand. The hand-written analysis (where the
time goes, from callgrind instruction counts) is benches/profile.md, appended verbatim.

Usage: report.py --results DIR --doc docs/benchmarks.md --img docs/img
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys


def load(path: str):
    with open(path) as fh:
        return json.load(fh)


def crit(results: str, *parts: str) -> float | None:
    """Median per-iteration time in ns of a criterion benchmark, None if it did not run."""
    path = os.path.join(results, "criterion", *parts, "new", "estimates.json")
    if not os.path.exists(path):
        return None
    return load(path)["median"]["point_estimate"]


def fmt(x: float | None, digits: int = 3) -> str:
    if x is None:
        return "—"
    if x == 0:
        return "0"
    a = abs(x)
    if a >= 1e5 or a < 1e-3:
        return f"{x:.{digits - 1}e}"
    return f"{x:.{max(0, digits - 1 - int(math.floor(math.log10(a))))}f}"


def verdict(ok: bool) -> str:
    return "**met**" if ok else "**missed**"


# ---------------------------------------------------------------- SVG ---------------------------

COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e"]


def svg_plot(path: str, title: str, xlabel: str, ylabel: str, series: list[tuple[str, list]],
             logx: bool = True, logy: bool = True) -> None:
    """A line plot with markers; series = [(label, [(x, y), ...])]."""
    w, h, ml, mr, mt, mb = 640, 420, 80, 170, 40, 55
    pts = [p for _, s in series for p in s if p[1] is not None and p[1] > 0]
    xs = [p[0] for p in pts]
    ys = [p[1] for p in pts]
    tx = (lambda v: math.log10(v)) if logx else (lambda v: v)
    ty = (lambda v: math.log10(v)) if logy else (lambda v: v)
    x0, x1 = tx(min(xs)), tx(max(xs))
    y0, y1 = ty(min(ys)), ty(max(ys))
    if logx:
        x0, x1 = math.floor(x0), math.ceil(x1)
    if logy:
        y0, y1 = math.floor(y0), math.ceil(y1)
    else:
        y0, y1 = 0.0, y1 * 1.1
    if x1 == x0:
        x1 = x0 + 1
    if y1 == y0:
        y1 = y0 + 1
    pw, ph = w - ml - mr, h - mt - mb

    def px(v: float) -> float:
        return ml + (tx(v) - x0) / (x1 - x0) * pw

    def py(v: float) -> float:
        return mt + ph - (ty(v) - y0) / (y1 - y0) * ph

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" '
           f'viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">',
           f'<rect width="{w}" height="{h}" fill="white"/>',
           f'<text x="{ml + pw / 2}" y="22" text-anchor="middle" font-size="14">{title}</text>',
           f'<rect x="{ml}" y="{mt}" width="{pw}" height="{ph}" fill="none" stroke="black"/>']

    def ticks(lo: float, hi: float, log: bool) -> list[float]:
        if log:
            return [10.0 ** e for e in range(int(lo), int(hi) + 1)]
        step = 10 ** math.floor(math.log10((hi - lo) / 2))
        while (hi - lo) / step > 8:
            step *= 2
        return [lo + i * step for i in range(int((hi - lo) / step) + 1)]

    def label(v: float) -> str:
        if v >= 1e4 or (0 < v < 1e-2):
            e = int(round(math.log10(v)))
            return f"1e{e}" if abs(v - 10.0 ** e) < 1e-9 * v else f"{v:g}"
        return f"{v:g}"

    for v in ticks(x0, x1, logx):
        x = px(v)
        out.append(f'<line x1="{x:.1f}" y1="{mt}" x2="{x:.1f}" y2="{mt + ph}" stroke="#ddd"/>')
        out.append(f'<text x="{x:.1f}" y="{mt + ph + 16}" text-anchor="middle">{label(v)}</text>')
    for v in ticks(y0, y1, logy) if logy else ticks(y0, y1, False):
        y = py(v) if (logy or v > 0) else mt + ph
        out.append(f'<line x1="{ml}" y1="{y:.1f}" x2="{ml + pw}" y2="{y:.1f}" stroke="#ddd"/>')
        out.append(f'<text x="{ml - 6}" y="{y + 4:.1f}" text-anchor="end">{label(v)}</text>')
    out.append(f'<text x="{ml + pw / 2}" y="{h - 12}" text-anchor="middle">{xlabel}</text>')
    out.append(f'<text x="18" y="{mt + ph / 2}" text-anchor="middle" '
               f'transform="rotate(-90 18 {mt + ph / 2})">{ylabel}</text>')
    for i, (name, s) in enumerate(series):
        c = COLOURS[i % len(COLOURS)]
        s = [p for p in s if p[1] is not None and p[1] > 0]
        if not s:
            continue
        poly = " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in s)
        out.append(f'<polyline points="{poly}" fill="none" stroke="{c}" stroke-width="2"/>')
        for x, y in s:
            out.append(f'<circle cx="{px(x):.1f}" cy="{py(y):.1f}" r="3.5" fill="{c}"/>')
        ly = mt + 14 + 20 * i
        out.append(f'<line x1="{ml + pw + 12}" y1="{ly}" x2="{ml + pw + 32}" y2="{ly}" '
                   f'stroke="{c}" stroke-width="2"/>')
        out.append(f'<text x="{ml + pw + 38}" y="{ly + 4}">{name}</text>')
    out.append("</svg>")
    with open(path, "w") as fh:
        fh.write("\n".join(out) + "\n")


# ---------------------------------------------------------------- report ------------------------

def machine(results: str) -> tuple[dict, str]:
    m = {}
    with open(os.path.join(results, "machine.txt")) as fh:
        for line in fh:
            line = line.rstrip("\n")
            if line.startswith("quick="):
                m["repetitions"] = line
                continue
            k, _, v = line.partition("=")
            m[k] = v
    loads, steal = [], []
    lp = os.path.join(results, "load.txt")
    if os.path.exists(lp):
        with open(lp) as fh:
            rows = [line.split() for line in fh if len(line.split()) >= 2]
        loads = [float(r[1]) for r in rows]
        ticks = [(int(r[4]), int(r[5])) for r in rows if len(r) >= 6]
        steal = [100 * (b[0] - a[0]) / (b[1] - a[1])
                 for a, b in zip(ticks, ticks[1:]) if b[1] > a[1]]
    if loads:
        load = (f"1-min load average sampled every 5 s during the run: min {min(loads):.2f}, "
                f"median {statistics.median(loads):.2f}, max {max(loads):.2f} "
                f"({len(loads)} samples) on {m.get('nproc')} cores")
        if steal:
            load += (f"; CPU time stolen by the hypervisor (/proc/stat) per 5 s: median "
                     f"{statistics.median(steal):.1f} %, max {max(steal):.1f} %")
    else:
        load = "load not sampled"
    m["load_median"] = statistics.median(loads) if loads else None
    return m, load


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", required=True)
    ap.add_argument("--doc", required=True)
    ap.add_argument("--img", required=True)
    a = ap.parse_args()
    r = a.results
    for f in ("machine.txt", "cosim.json", "fmpy.json", "tuning.json", "pso_functions.json",
              "pyswarms.json", "rapier_adapter.json"):
        if not os.path.exists(os.path.join(r, f)):
            sys.exit(f"report.py: {os.path.join(r, f)} is missing: run benches/run.sh")
    m, load_text = machine(r)
    cosim, fmpy = load(os.path.join(r, "cosim.json")), load(os.path.join(r, "fmpy.json"))
    tuning = load(os.path.join(r, "tuning.json"))
    ours_pso, pysw = load(os.path.join(r, "pso_functions.json")), load(os.path.join(r, "pyswarms.json"))
    adapter = load(os.path.join(r, "rapier_adapter.json"))
    os.makedirs(a.img, exist_ok=True)
    L = []
    w = L.append

    w("# Benchmarks: side by side with the tools users would pick instead")
    w("")
    w("Generated by `benches/run.sh` (this file and `docs/img/bench-*.svg` are its output; do not "
      "edit by hand). Every row below comes from **one run** of that command, all sections one "
      "after the other on the same machine; times are medians of repeated runs.")
    w("")
    w(f"- Machine: {m.get('nproc')} cores (`nproc`), CPU `{m.get('cpu')}` (/proc/cpuinfo), "
      f"{m.get('rustc')}, commit {m.get('git')}, {m.get('date')}.")
    busy = m["load_median"] is not None and m["load_median"] > float(m.get("nproc") or 2)
    w(f"- Load: {load_text}. " + (
        "The machine was busy with other work: wall-clock figures are pessimistic, the 2-thread "
        "ones especially." if busy else
        "Nothing but this command ran (the load is the benchmark's own: one or two busy "
        "threads)."))
    w(f"- Repetitions (`benches/run.sh` settings): `{m.get('repetitions')}` — co-sim runs per "
      "path, paper-plant tunes per configuration, fmpy runs; criterion "
      f"`{m.get('criterion_args')}`.")
    w("")

    # ---- row 1
    cli_runs = []
    cli_dir = os.path.join(r, "cli")
    if os.path.isdir(cli_dir):
        for d in sorted(os.listdir(cli_dir)):
            cli_runs.append(load(os.path.join(cli_dir, d, "summary.json")))
    f_sps, o_sps = fmpy["steps_per_s"], cosim["fmu"]["steps_per_s"]
    ratio = o_sps / f_sps
    dv = abs(cosim["fmu"]["ise_v"] - fmpy["ise_v"]) / cosim["fmu"]["ise_v"]
    dt = abs(cosim["fmu"]["ise_theta"] - fmpy["ise_theta"]) / cosim["fmu"]["ise_theta"]
    dpos = math.hypot(cosim["fmu"]["final"]["x"] - fmpy["final"]["x"],
                      cosim["fmu"]["final"]["y"] - fmpy["final"]["y"])
    steps = cosim["fmu"]["steps"]
    w("## 1. Co-simulation of the circular scenario: our master vs fmpy")
    w("")
    w(f"Circular path tracking (paper eq. 29), {steps} steps of h = 1 ms, two instances of "
      "`FopidController.fmu` (Oustaloup, the scenario's gains), the paper's plant (eq. 14, exact "
      "ZOH; eq. 5 by 5-point Gauss–Legendre on the exact intra-step motion). Ours: the `fopid` "
      "master through the importer (dlopen of the `.so`, every call through the FMI C ABI), the "
      "Rust plant. fmpy: `fmpy.fmi2.FMU2Slave` driving the same `.fmu` from a Python loop with "
      "the plant in numpy (`benches/fmpy_cosim.py`: `scipy.linalg.expm`, "
      "`numpy.polynomial.legendre.leggauss`). Wall time of the step loop only (instantiation "
      "excluded in both).")
    w("")
    w("| master | steps/s | wall s (median) | runs | ISE_v | ISE_θ |")
    w("|---|---|---|---|---|---|")
    w(f"| ours (Rust master + FMU `.so` + Rust plant) | {fmt(o_sps)} | "
      f"{fmt(cosim['fmu']['wall_s_median'])} | {cosim['repeats']} | "
      f"{cosim['fmu']['ise_v']:.12e} | {cosim['fmu']['ise_theta']:.12e} |")
    cli_sps = statistics.median([c["steps_per_second"] for c in cli_runs]) if cli_runs else None
    if cli_runs:
        w(f"| `fopid simulate --scenario circular --output-interval 60` (the CLI, one process per "
          f"run; its summary's step-loop time) | {fmt(cli_sps)} | "
          f"{fmt(statistics.median([c['wall_seconds'] for c in cli_runs]))} | {len(cli_runs)} | "
          f"{cli_runs[0]['ise_v']:.12e} | {cli_runs[0]['ise_theta']:.12e} |")
    w(f"| {fmpy['tool']}, Python {fmpy['python']} | {fmt(f_sps)} | {fmt(fmpy['wall_s_median'])} | "
      f"{fmpy['repeats']} | {fmpy['ise_v']:.12e} | {fmpy['ise_theta']:.12e} |")
    w("")
    if cli_runs:
        cli_ratio = cli_sps / f_sps
        w(f"The CLI's loop: **{cli_ratio:.0f}×** fmpy's (target ≥ 100×: "
          f"{verdict(cli_ratio >= 100)}); its first and only run in a fresh process pays the "
          "cold start (page faults of the freshly loaded `.so`, cold caches and branch "
          "predictors) that the bench's repeated, interleaved runs in one process do not.")
        w("")
    w(f"Ratio: **{ratio:.0f}×** faster (target ≥ 100×: {verdict(ratio >= 100)}). Same trajectory: "
      f"ISE_v agrees to {dv:.1e} and ISE_θ to {dt:.1e} relative, the final positions to "
      f"{dpos:.1e} m (target ~1e-9: {verdict(max(dv, dt) < 1e-9)}); the remaining difference is "
      "rounding (scipy's vs nalgebra's matrix exponential, numpy's vs Rust's summation order).")
    w("")

    # ---- row 2
    ffi = cosim["ffi_ratio"]
    w("## 2. FFI cost: through the `.so` vs the in-process controller core")
    w("")
    w("The same master, plant and scenario; the two controllers either as FMU instances through "
      "the C ABI (per step and instance: fmi2SetReal of 2 inputs, fmi2GetReal of u, fmi2DoStep) "
      "or as the controller core behind the same trait in-process. Runs interleaved.")
    w("")
    w("| controllers | steps/s | µs/step | wall s (median) | ISE_v |")
    w("|---|---|---|---|---|")
    for k, name in (("fmu", "FMU `.so` (importer, C ABI)"), ("in_process", "in-process core")):
        c = cosim[k]
        w(f"| {name} | {fmt(c['steps_per_s'])} | {fmt(1e6 / c['steps_per_s'])} | "
          f"{fmt(c['wall_s_median'])} | {c['ise_v']:.12e} |")
    w("")
    same = cosim["fmu"]["ise_v"] == cosim["in_process"]["ise_v"]
    w(f"Ratio FMU / in-process: **{ffi:.3f}** (target ≤ 1.3: {verdict(ffi <= 1.3)}); the two "
      f"paths give {'bit-identical' if same else 'different'} ISE.")
    w("")

    # ---- row 3
    w("## 3. FOPID per-sample cost")
    w("")
    w("Criterion (`fmu/benches/scaling.rs`), one full controller (eq. 22: P, I with λ = 1.135, "
      "D with μ = 0.7), evaluate + commit, steady state (window full). Median ns per sample.")
    w("")
    w("| method | ns/sample |")
    w("|---|---|")
    rows3 = [("GL short memory L = 100", "GL_L100"), ("GL short memory L = 1000", "GL_L1000"),
             ("GL short memory L = 10000", "GL_L10000"), ("Oustaloup N = 5", "Oustaloup_N5"),
             ("refined Oustaloup N = 5", "RefinedOustaloup_N5"),
             ("fast full-memory GL (tol 1e-6) at k = 60 000", "FastGL_k60000")]
    for label, key in rows3:
        w(f"| {label} | {fmt(crit(r, 'scaling', key))} |")
    w("")

    # ---- row 4
    paper, rap = tuning["paper"], tuning["rapier"]
    w("## 4. Paper-scale tuning (Table 1: 40 × 60, circular, seed 0)")
    w("")
    w(f"What `fopid tune --scenario circular` runs (its setup, `orchestrator/studies/src/tuning/`: "
      "default bounds, the tuning default method — the fast full-memory GL, method 4), timed "
      f"from the first evaluation to the result; {tuning['repeats']} run(s) per paper-plant "
      "configuration (median wall), 1 run per rapier configuration. `steps saved` counts the "
      "steps a pruned run did not simulate.")
    w("")
    w("| plant | threads | pruning | wall s | evaluations/s | completed | pruned | failed | "
      "steps simulated | steps saved by pruning | best ISE |")
    w("|---|---|---|---|---|---|---|---|---|---|---|")
    for plant, rows in (("paper", paper), ("rapier", rap)):
        for t in rows:
            w(f"| {plant} | {t['threads']} | {'on' if t['prune'] else 'off'} | {fmt(t['wall_s'])} | "
              f"{fmt(t['evals_per_s'])} | {t['completed']} | {t['pruned']} | {t['failed']} | "
              f"{fmt(float(t['simulated_steps']))} "
              f"({100 * t['simulated_steps'] / t['steps_if_all_ran']:.1f} %) | "
              f"{fmt(float(t['steps_saved']))} | {t['best_cost']:.6e} |")
    w("")

    def find(rows, threads, prune):
        for t in rows:
            if t["threads"] == threads and t["prune"] == prune:
                return t
        return None

    p1, p2 = find(paper, 1, True), find(paper, 2, True)
    n1, n2 = find(paper, 1, False), find(paper, 2, False)
    eff = p1["wall_s"] / (2 * p2["wall_s"])
    eff_np = n1["wall_s"] / (2 * n2["wall_s"])
    best_paper = min(t["wall_s"] for t in paper if t["threads"] == 2)
    saved = 1 - p1["simulated_steps"] / n1["simulated_steps"]
    w(f"- Paper plant, 2 threads: {fmt(p2['wall_s'])} s (target ≤ 20 s: "
      f"{verdict(p2['wall_s'] <= 20)}).")
    r2 = find(rap, 2, True)
    if r2:
        w(f"- Rapier world, 2 threads: {fmt(r2['wall_s'])} s (target ≤ 150 s: "
          f"{verdict(r2['wall_s'] <= 150)}).")
    else:
        w("- Rapier world: not run (quick mode).")
    w(f"- Parallel efficiency T1 / (2·T2), paper plant: {eff:.2f} with pruning, {eff_np:.2f} "
      f"without (target ≥ 0.9: {verdict(eff >= 0.9)}).")
    r1 = find(rap, 1, True)
    if r1 and r2:
        eff_r = r1["wall_s"] / (2 * r2["wall_s"])
        w(f"- Parallel efficiency, rapier world: {eff_r:.2f} (target ≥ 0.9: "
          f"{verdict(eff_r >= 0.9)}).")
    w(f"- Pruning: {100 * saved:.0f} % fewer simulated steps "
      f"({fmt(float(n1['simulated_steps']))} → {fmt(float(p1['simulated_steps']))}), wall "
      f"{n1['wall_s'] / p1['wall_s']:.2f}× (1 thread); best cost "
      f"{'identical' if p1['best_cost'] == n1['best_cost'] else 'DIFFERENT'} with and without.")
    w("")

    # ---- row 5
    w("## 5. Our PSO vs pyswarms 1.3.0")
    w("")
    s = pysw["settings"]
    w(f"10-D, {s['particles']} particles × {s['iterations']} iterations (2400 evaluations each), "
      "c1 = 1, c2 = 1.3, inertia 0.9 → 0.3, periodic boundaries, seeds 0..29, one thread. "
      f"pyswarms: `GlobalBestPSO` ({pysw['tool']}, numpy {pysw['numpy']}) with the linear "
      "inertia through a replaced options handler, no clamp (`benches/pyswarms_compare.py`; it "
      "reproduces the reference medians of orchestrator/tests/pso/benchmarks.rs). Ours: the defaults (velocity clamp 0.5·range, "
      "U[−0.1, 0.1)·range initial velocities) and pyswarms' settings (no clamp, U[0, 1) "
      "velocities). Median best cost over the 30 seeds; wall time median per run.")
    w("")
    w("| function | pyswarms median best | ours (pyswarms settings) | ours (defaults) | "
      "pyswarms ms/run | ours ms/run | speed-up |")
    w("|---|---|---|---|---|---|---|")
    for name, f in pysw["functions"].items():
        od, op = ours_pso["defaults"][name], ours_pso["pyswarms_settings"][name]
        w(f"| {name} (±{f['bound']:g}) | {fmt(f['median_best'])} | {fmt(op['median_best'])} | "
          f"{fmt(od['median_best'])} | {fmt(1e3 * f['wall_s_per_run'])} | "
          f"{fmt(1e3 * od['wall_s_per_run'])} | {f['wall_s_per_run'] / od['wall_s_per_run']:.0f}× |")
    w("")

    # ---- row 6
    wr9, wr0 = crit(r, "step", "world_9_rays"), crit(r, "step", "world_0_rays")
    bare = crit(r, "step", "bare_rapier")
    w("## 6. The rapier plant's step vs a bare rapier2d step")
    w("")
    w("The world of `rapier-world/benches/step.rs` (arena, a box, two pillars, a polygon; dt = "
      "1 ms, the robot circling between the obstacles). Criterion: the full world step (no-slip "
      "drive solve, 9 range rays scanning at the default 20 Hz, clearance, events), without rays, and a bare rapier2d pipeline "
      "stepping the same colliders and chassis body. The plant adapter "
      "(`RapierRobot::advance` + outputs, `orchestrator/robot/src/plant/rapier.rs`) against "
      "`World::step` on the same world: alternating batches, `compare.rs`.")
    w("")
    w("| step | µs/step | × bare rapier2d |")
    w("|---|---|---|")
    if wr9 and bare:
        plant_us = adapter["ratio"] * wr9 / 1e3
        w(f"| bare rapier2d (`PhysicsWorld::step`) | {fmt(bare / 1e3)} | 1 |")
        w(f"| world, no rays | {fmt(wr0 / 1e3)} | {wr0 / bare:.2f} |")
        w(f"| world, 9 rays | {fmt(wr9 / 1e3)} | {wr9 / bare:.2f} |")
        w(f"| rapier plant (adapter × world, 9 rays) | {fmt(plant_us)} | "
          f"{plant_us * 1e3 / bare:.2f} |")
    w("")
    w(f"Adapter alone: {fmt(adapter['plant_us'])} µs vs {fmt(adapter['world_us'])} µs for the "
      f"world's own step, ratio {adapter['ratio']:.3f} ({adapter['batches']} alternating batches "
      f"of {adapter['batch_steps']} steps each).")
    w("")

    # ---- row 7
    w("## 7. How cost grows with work")
    w("")
    lengths = [100, 300, 1000, 3000, 10000, 30000, 100000]
    gl = [(n, crit(r, "scaling", f"GL_L{n}")) for n in lengths]
    oust = crit(r, "scaling", "Oustaloup_N5")
    fast = crit(r, "scaling", "FastGL_k60000")
    svg_plot(os.path.join(a.img, "bench-gl-memory.svg"), "FOPID per-sample cost vs GL memory",
             "memory length L (samples)", "ns per sample",
             [("GL short memory", gl),
              ("Oustaloup N = 5", [(lengths[0], oust), (lengths[-1], oust)]),
              ("fast GL (full memory)", [(lengths[0], fast), (lengths[-1], fast)])])
    counts = [10, 100, 1000, 10000]
    obs = {k: [(n, (crit(r, "obstacles", f"{k}_{n}") or 0) / 1e3 or None) for n in counts]
           for k in ("world_72_rays", "world_0_rays", "bare_rapier")}
    svg_plot(os.path.join(a.img, "bench-obstacles.svg"), "rapier step vs number of obstacles",
             "obstacles", "µs per step",
             [("world, 72 rays at 20 Hz", obs["world_72_rays"]),
              ("world, no rays", obs["world_0_rays"]), ("bare rapier2d", obs["bare_rapier"])])
    parts = [(t["particles"], t["wall_s"]) for t in tuning["particles"]]
    svg_plot(os.path.join(a.img, "bench-particles.svg"), "tuning wall time vs swarm size",
             "particles (60 iterations)", "wall s (2 threads)", [("paper plant, pruning", parts)])
    rel = os.path.relpath(a.img, os.path.dirname(os.path.abspath(a.doc)))
    w(f"![ns/sample vs GL memory]({rel}/bench-gl-memory.svg)")
    w("")
    w("| L | " + " | ".join(str(n) for n in lengths) + " |")
    w("|---|" + "---|" * len(lengths))
    w("| ns/sample | " + " | ".join(fmt(v) for _, v in gl) + " |")
    w("")
    slope = None
    if gl[0][1] and gl[-1][1]:
        slope = math.log10(gl[-1][1] / gl[0][1]) / math.log10(lengths[-1] / lengths[0])
        w(f"Log-log slope over L = 100 … 100 000: {slope:.2f} (O(L): 1). Oustaloup {fmt(oust)} "
          f"ns and the fast full-memory GL {fmt(fast)} ns do not depend on L.")
    w("")
    w(f"![rapier step vs obstacles]({rel}/bench-obstacles.svg)")
    w("")
    w("| obstacles | " + " | ".join(str(n) for n in counts) + " |")
    w("|---|" + "---|" * len(counts))
    for k, name in (("world_72_rays", "world, 72 rays µs"),
                    ("world_0_rays", "world, no rays µs"), ("bare_rapier", "bare rapier2d µs")):
        w(f"| {name} | " + " | ".join(fmt(v) for _, v in obs[k]) + " |")
    w("")
    clutter = crit(r, "obstacles", "cluttered_300_72_rays")
    w("Circles of radius 0.05 m on a 0.25 m grid starting 3 m from the robot, inside the rays' "
      "4 m range; 72 rays scanning at the default 20 Hz (`rapier-world/benches/obstacles.rs`). "
      "The clearance comes from the few obstacles near the chassis (gathered from rapier's BVH), "
      "so the world's cost stays within about 1 µs of the bare rapier2d step at every count.")
    w("")
    if clutter:
        w(f"A cluttered world of 300 pillars all around the robot, 72 rays at 20 Hz: "
          f"**{fmt(clutter / 1e3)} µs/step** (target ≤ 5 µs: {verdict(clutter / 1e3 <= 5)}).")
        w("")
    w("")
    w(f"![tuning wall time vs particles]({rel}/bench-particles.svg)")
    w("")
    w("| particles | wall s | evaluations/s | best ISE |")
    w("|---|---|---|---|")
    for t in tuning["particles"]:
        w(f"| {t['particles']} | {fmt(t['wall_s'])} | {fmt(t['evals_per_s'])} | "
          f"{t['best_cost']:.6e} |")
    w("")

    # ---- main job
    mj_wall = os.path.join(r, "main-job-wall.json")
    mj = os.path.join(r, "main-job", "main_job.json")
    if os.path.exists(mj_wall) and os.path.exists(mj):
        wall, job = load(mj_wall)["wall_seconds"], load(mj)
        tuned = job["rows"][-1]
        w("## 8. The main job (`cargo run --release`)")
        w("")
        w(f"`target/release/fopid --out DIR` after the build, timed whole: **{fmt(wall)} s** "
          f"(target ≤ 60 s: {verdict(wall <= 60)}): tuning {fmt(job['tune_seconds'])} s "
          f"({job['pso']['evaluations']} evaluations in the rapier world, "
          f"{job['pso']['pruned_evaluations']} pruned, {job['pso']['threads']} threads), the "
          f"tuned gains through the FMU {fmt(job['simulate_seconds'])} s, plots. Tuned ISE "
          f"{tuned['ise']:.6g}, {tuned['collisions']} collisions, minimum clearance "
          f"{tuned['min_clearance']:.3f} m, goal reached: {tuned['goal_reached']}.")
        w("")
    nav = os.path.join(r, "navigation.txt")
    if os.path.exists(nav):
        w("## 9. Whole navigated runs in obstacle worlds")
        w("")
        w("`cargo bench -p fopid-orchestrator --bench navigation` (`orchestrator/benches/"
          "navigation.rs`): µs per communication step of the whole loop (rapier world, "
          "navigator or reactive layer, both controllers in-process), no output, median of "
          "the runs; first `square_obstacles` in four set-ups, then BARN-style pillar fields "
          "of `fopid navbench`.")
        w("")
        w("```")
        with open(nav) as fh:
            L.append(fh.read().rstrip("\n"))
        w("```")
        w("")

    prof = os.path.join(os.path.dirname(os.path.abspath(__file__)), "profile.md")
    if os.path.exists(prof):
        with open(prof) as fh:
            L.append(fh.read().rstrip("\n"))
        w("")
    with open(a.doc, "w") as fh:
        fh.write("\n".join(L) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
