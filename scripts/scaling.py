#!/usr/bin/env python3
"""Scaling study of `fit_basis`: time per stage and peak memory as materials, lights and m grow.

    python3 scripts/scaling.py            # build, run every point, write docs/SCALING.md + plot
    python3 scripts/scaling.py --quick    # fewer points (a smoke test)
    python3 scripts/scaling.py --m-curve  # only the fit-vs-m study (m = 4..16, nested and not)

The m curve runs the `fit_curve` example once per mode: its nested chain fits m = 1, 2, ...
in turn, so the cumulative time at m is what `fit_basis(m)` costs (one process, one run).
It writes docs/fit_vs_m.json, docs/fit_vs_m.png and the section between the
`<!-- m-curve -->` markers of docs/SCALING.md; times of the solver before issue 12
(explicit-Jacobian LM, no nesting), measured once, are read from docs/fit_vs_m_before.json
when present.

Each point is one process of the `scaling_point` example of sharp-basis (release build), run
under `/usr/bin/time -v` so its peak resident memory ("Maximum resident set size") is that
point's alone. The plot needs matplotlib (the project venv has it: scripts/setup_venv.sh);
without it only the table is written.
"""
import argparse
import json
import os
import platform
import re
import subprocess
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
EXE = os.path.join(ROOT, "target", "release", "examples", "scaling_point")


def build():
    subprocess.run(["cargo", "build", "--release", "-p", "sharp-basis", "--example", "scaling_point"], cwd=ROOT, check=True)


def point(materials, lights, m, repeats):
    """Best-of-`repeats` stage timings and the largest peak RSS (MiB) of one configuration."""
    best = None
    rss = 0.0
    for _ in range(repeats):
        cmd = ["/usr/bin/time", "-v", EXE, "--materials", str(materials), "--lights", str(lights), "--m", str(m)]
        r = subprocess.run(cmd, capture_output=True, text=True, check=True)
        data = json.loads(r.stdout.strip().splitlines()[-1])
        kib = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", r.stderr).group(1))
        rss = max(rss, kib / 1024.0)
        if best is None or data["fit_s"] < best["fit_s"]:
            best = data
    best["peak_rss_mib"] = rss
    print(json.dumps(best), flush=True)
    return best


def table(rows, vary):
    head = f"| {vary} | materials SVD (s) | signals (s) | PCA SVD (s) | solve (s) | fit total (s) | evaluate (s) | peak RSS (MiB) | cond(T) |"
    out = [head, "|" + "---|" * 9]
    for r in rows:
        out.append(
            f"| {r[vary]} | {r['materials_svd_s']:.4f} | {r['signals_s']:.4f} | {r['pca_svd_s']:.4f} | {r['solve_s']:.3f} "
            f"| {r['fit_s']:.3f} | {r['evaluate_s']:.3f} | {r['peak_rss_mib']:.1f} | {r['cond_t']:.2f} |"
        )
    return "\n".join(out)


def plot(series, path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not available: no plot", file=sys.stderr)
        return False
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    mats = series["materials"]
    q = [r["materials"] for r in mats]
    ax = axes[0]
    for key, label in [("fit_s", "fit total"), ("solve_s", "solve"), ("signals_s", "signals"), ("materials_svd_s", "materials SVD"), ("evaluate_s", "evaluate")]:
        ax.loglog(q, [max(r[key], 1e-5) for r in mats], "o-", label=label)
    ax.set_xlabel("materials q (3 lights, m = 6)")
    ax.set_ylabel("seconds")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    ax2 = ax.twinx()
    ax2.semilogx(q, [r["peak_rss_mib"] for r in mats], "k--", label="peak RSS")
    ax2.set_ylabel("peak RSS (MiB), dashed")
    for ax, key, xlabel in [(axes[1], "lights", "lights p (1269 materials, m = 6)"), (axes[2], "m", "m (1269 materials, 3 lights)")]:
        rows = series[key]
        x = [r[key] for r in rows]
        for k, label in [("fit_s", "fit total"), ("solve_s", "solve"), ("evaluate_s", "evaluate")]:
            ax.plot(x, [r[k] for r in rows], "o-", label=label)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("seconds")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("sharp fit_basis scaling (release build, one process per point)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return True


CURVE = os.path.join(ROOT, "target", "release", "examples", "fit_curve")


def m_curve(out, lo=4, hi=16, build_first=True):
    """Fit time and cost against m, nested (default) and un-nested; table + plot into `out`."""
    if build_first:
        subprocess.run(["cargo", "build", "--release", "-p", "sharp-basis", "--example", "fit_curve"], cwd=ROOT, check=True)
    runs = {}
    for mode, extra in [("nested", []), ("unnested", ["--no-nest"])]:
        r = subprocess.run([CURVE, "--m", f"{lo}..{hi}", "--no-eval"] + extra, capture_output=True, text=True, check=True)
        runs[mode] = [json.loads(l) for l in r.stdout.splitlines() if l.startswith("{")]
        print(mode, json.dumps(runs[mode][-1]), flush=True)
    docs = os.path.dirname(out)
    before_path = os.path.join(docs, "fit_vs_m_before.json")
    before = {}
    if os.path.exists(before_path):
        with open(before_path) as f:
            before = {int(k): v for k, v in json.load(f).items()}
    with open(os.path.join(docs, "fit_vs_m.json"), "w") as f:
        json.dump(runs, f, indent=1)
    have_plot = False
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
        ax = axes[0]
        for mode, style in [("nested", "o-"), ("unnested", "s--")]:
            ax.semilogy([r["m"] for r in runs[mode]], [r["fit_s"] for r in runs[mode]], style, label=f"{mode} (default: nested)" if mode == "nested" else mode)
        if before:
            ks = sorted(before)
            ax.semilogy(ks, [before[k] for k in ks], "x:", label="before issue 12 (dense LM)")
        ax.set_xlabel("m (3 lights x 1269 Munsell, two bounces)")
        ax.set_ylabel("fit time (s), 2 shared cores")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        ax = axes[1]
        for mode, style in [("nested", "o-"), ("unnested", "s--")]:
            ax.semilogy([r["m"] for r in runs[mode]], [r["cost"] for r in runs[mode]], style, label=mode)
        ax.set_xlabel("m")
        ax.set_ylabel("cost (relative spectral error energy)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(docs, "fit_vs_m.png"), dpi=110)
        have_plot = True
    except ImportError:
        print("matplotlib not available: no plot", file=sys.stderr)
    rows = ["| m | nested fit (s) | nested cost | un-nested fit (s) | un-nested cost | before (s) |", "|---|---|---|---|---|---|"]
    un = {r["m"]: r for r in runs["unnested"]}
    for r in runs["nested"]:
        u = un.get(r["m"], {})
        b = before.get(r["m"])
        rows.append(
            f"| {r['m']} | {r['fit_s']:.2f} | {r['cost']:.6e} | {u.get('fit_s', float('nan')):.2f} "
            f"| {u.get('cost', float('nan')):.6e} | {'%.1f' % b if b is not None else '-'} |"
        )
    nested = {r["m"]: r for r in runs["nested"]}
    ratio = nested[12]["fit_s"] / nested[8]["fit_s"] if 8 in nested and 12 in nested else float("nan")
    body = "\n".join(rows) + f"\n\nm = 12 / m = 8 (nested): {ratio:.2f}x.\n"
    if have_plot:
        body += "\n![fit time and cost against m](fit_vs_m.png)\n"
    with open(out) as f:
        text = f.read()
    a, b = "<!-- m-curve -->", "<!-- /m-curve -->"
    if a in text and b in text:
        text = text.split(a)[0] + a + "\n" + body + b + text.split(b, 1)[1]
    with open(out, "w") as f:
        f.write(text)
    print(f"wrote {out}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="fewer points")
    ap.add_argument("--repeats", type=int, default=1, help="runs per point (best time kept)")
    ap.add_argument("--no-build", action="store_true")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "SCALING.md"))
    ap.add_argument("--m-curve", action="store_true", help="only the fit-vs-m study (m = 4..16)")
    a = ap.parse_args()
    if a.m_curve:
        m_curve(a.out, build_first=not a.no_build)
        return
    if not a.no_build:
        build()
    mats = [100, 1000, 10000] if a.quick else [100, 300, 1000, 3000, 10000, 30000, 100000]
    lights = [1, 3, 10] if a.quick else [1, 2, 3, 5, 7, 10]
    ms = [3, 6, 12] if a.quick else list(range(3, 13))
    t0 = time.time()
    series = {
        "materials": [point(q, 3, 6, a.repeats) for q in mats],
        "lights": [point(1269, p, 6, a.repeats) for p in lights],
        "m": [point(1269, 3, m, a.repeats) for m in ms],
    }
    png = os.path.join(os.path.dirname(a.out), "scaling.png")
    have_plot = plot(series, png)
    with open(os.path.join(os.path.dirname(a.out), "scaling.json"), "w") as f:
        json.dump(series, f, indent=1)
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(l.split(":", 1)[1].strip() for l in f if l.startswith("model name"))
    except (OSError, StopIteration):
        pass
    q0, q1 = series["materials"][0], series["materials"][-1]
    body = f"""
## Measured

Machine: {cpu}, {os.cpu_count()} cores (shared with other jobs while measured), one process
per point, {a.repeats} run(s) per point; {time.time() - t0:.0f} s in all. Raw numbers:
`docs/scaling.json`. Regenerate everything with `python3 scripts/scaling.py`.

{"![scaling plot](scaling.png)" if have_plot else "(no plot: matplotlib missing)"}

### Materials (3 lights, m = 6, second bounces over all q^2 pairs)

{table(series["materials"], "materials")}

From {q0["materials"]} to {q1["materials"]} materials ({q1["materials"] / q0["materials"]:.0f}x) the fit
took {q1["fit_s"] / max(q0["fit_s"], 1e-9):.1f}x as long and peak memory went from
{q0["peak_rss_mib"]:.1f} to {q1["peak_rss_mib"]:.1f} MiB.

### Lights (1269 materials, m = 6)

{table(series["lights"], "lights")}

### m (1269 materials, 3 lights)

{table(series["m"], "m")}
"""
    with open(a.out) as f:
        text = f.read()
    marker = "<!-- measured -->"
    head = text.split(marker)[0] if marker in text else text
    with open(a.out, "w") as f:
        f.write(head.rstrip() + "\n\n" + marker + "\n" + body)
    print(f"wrote {a.out}" + (f" and {png}" if have_plot else ""))


if __name__ == "__main__":
    main()
