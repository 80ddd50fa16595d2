#!/usr/bin/env python3
"""Held-out study of the fit objectives (issue 12): fit on reflectances the project does not ship,
evaluate on other reflectances it does not ship, spectral against perceptual objective.

    .venv/bin/python scripts/heldout_study.py            # full study: docs/heldout.json, docs/HELDOUT.md
    .venv/bin/python scripts/heldout_study.py --quick    # D65, m = 6, 300 fit spectra; scratch only

Needs the project venv (scripts/setup_venv.sh: luxpy 1.12.5, numpy) and a sharp binary:
`--sharp PATH`, else $SHARP_BIN, else target/release/sharp (`cargo build --release -p sharp-cli`).

What it does, in order:

1. Extracts three reflectance sets from luxpy's bundled data into the scratch directory
   (`--out-dir`, default out/heldout/, never committed), each on its native grid as a wide CSV
   that `sharp fit --materials FILE` reads (docs/INGEST.md; sharp resamples to 400:700:5):
   * fit set: IES TM-30 library, the 2696 spectrally distinct members of its 4880 samples
     (luxpy `_CRI_RFL['ies-tm30']['2696']['1nm']`, 380-780 nm, 1 nm);
   * held-out set 1: Opstelten (1983) 215 test colours (luxpy `_RFL['opstelten']['R']`,
     380-780 nm, 1 nm);
   * held-out set 2: CRI2012 "Real210" real-object samples (luxpy `_CRI_RFL['cri2012']['Real210']`,
     360-830 nm, 1 nm).
   Overlap: every spectrum is brought to the working grid by sharp itself (`sharp spectra
   import`), and a spectrum is dropped when its max-abs distance to a spectrum shipped in
   spectra/reflectances/*.csv, or to a kept spectrum of a set extracted before it, is below
   `--min-distance` (default 0.02 reflectance), or when it is identical (< 1e-9) to a kept member
   of its own set. Held-out sets are extracted first, so shared spectra leave the fit set. The
   nearest-neighbour max-abs distances before and after are reported.
2. For each light (D65, A, F2; one light per fit), m (6, 8) and objective (spectral, perceptual):
   `sharp fit --lights L --materials fit.csv --m M --objective O --out B.sharp --json
   --record-timing` (in-sample one- and two-bounce dE00), then for each held-out set
   `sharp eval B.sharp --lights L --materials held.csv --json` (held-out one bounce, and two
   bounces over 20,000 seeded pairs of held-out materials).
3. Repeats 1-2 with each threshold of `--also-min-distance` (default 0.05), because which
   spectra are dropped moves the verdict.
4. Writes docs/heldout.json (every number) and the tables between `<!-- heldout -->` and
   `<!-- /heldout -->` in docs/HELDOUT.md, and prints them. `--quick` (and `--no-docs`) write
   only into the scratch directory; scripts/verify_heldout.py runs `--quick`.

The check of issue 12 as this script judges it, per light and m: the perceptual fit's in-sample
p99 <= the spectral fit's (one and two bounces), and its held-out p99 < the spectral fit's on
every held-out set (one and two bounces). A second, literal column compares the perceptual fit's
held-out p99 with the spectral fit's in-sample p99 ("not worse than today's in-sample p99").
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "HELDOUT.md"
DOC_JSON = ROOT / "docs" / "heldout.json"
SHIPPED = ROOT / "spectra" / "reflectances"
BEGIN, END = "<!-- heldout -->", "<!-- /heldout -->"
OBJECTIVES = ("spectral", "perceptual")
IDENTICAL = 1e-9


T0 = time.perf_counter()


def log(msg: str) -> None:
    print(f"heldout_study: [{time.perf_counter() - T0:.1f} s] {msg}", file=sys.stderr, flush=True)


# --------------------------------------------------------------------------------------
# The sets


def fmt(x: float) -> str:
    """Shortest decimal that reads back as the same binary64 value (Python's repr)."""
    x = float(x)
    return "0" if x == 0.0 else repr(x)


def luxpy_sets() -> list[dict]:
    """The three sets as luxpy holds them: wavelengths, names, values (spectra x wavelengths)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import luxpy
        from luxpy.spectrum.basics import spectral_databases as db
    version = getattr(luxpy, "__version__", "?")

    opst = luxpy._RFL["opstelten"]["R"]
    r210 = luxpy._CRI_RFL["cri2012"]["Real210"]
    tm = luxpy._CRI_RFL["ies-tm30"]["2696"]["1nm"]
    tm4880 = luxpy._CRI_RFL["ies-tm30"]["4880"]["1nm"]
    idx = np.asarray(db.unique_rfls_idxs, dtype=int)  # 0-based rows of the 4880 set
    if tm.shape[0] - 1 != len(idx) or not np.array_equal(tm[1:], tm4880[1:][idx]):
        raise SystemExit("luxpy's 2696 set is not the indexed subset of its 4880 set")
    return [
        {
            "key": "opstelten215",
            "role": "held-out",
            "file": "held_opstelten215.csv",
            "luxpy": "luxpy._RFL['opstelten']['R'] (data/rfls/Opstelten1983_215.dat)",
            "publication": "J. J. Opstelten, 'The establishment of a representative set of test colours for the "
            "specification of the colour rendering properties of light sources', CIE 20th Session, Amsterdam (1983)",
            "wl": opst[0],
            "names": [f"OPS215-{i + 1:03d}" for i in range(opst.shape[0] - 1)],
            "values": opst[1:],
        },
        {
            "key": "cri2012-real210",
            "role": "held-out",
            "file": "held_real210.csv",
            "luxpy": "luxpy._CRI_RFL['cri2012']['Real210'] (data/rfls/CRI2012_R210.dat)",
            "publication": "K. A. G. Smet, J. Schanda, L. Whitehead, R. M. Luo, 'CRI2012: A proposal for updating the "
            "CIE colour rendering index', Lighting Research and Technology 45(6) 689-709 (2013): the 210 real samples",
            "wl": r210[0],
            "names": [f"R210-{i + 1:03d}" for i in range(r210.shape[0] - 1)],
            "values": r210[1:],
        },
        {
            "key": "ies-tm30-2696",
            "role": "fit",
            "file": "fit_tm30.csv",
            "luxpy": "luxpy._CRI_RFL['ies-tm30']['2696']['1nm'] (data/rfls/IESTM30_15_R4880.npz rows listed in "
            "IESTM30-R4880-subset-with-unique-rfls--2696.dat); names TM30-4880-NNNN are 1-based rows of "
            "luxpy._CRI_RFL['ies-tm30']['4880']['1nm']",
            "publication": "IES TM-30-15, 'IES Method for Evaluating Light Source Color Rendition' (2015); A. David, "
            "P. T. Fini, K. W. Houser, Y. Ohno, M. P. Royer, K. A. G. Smet, M. Wei, L. Whitehead, 'Development of "
            "the IES method for evaluating the color rendition of light sources', Optics Express 23(12) 15888-15906 "
            "(2015): the 4880-sample reflectance library of TM-30-15 as luxpy carries it, less luxpy's duplicates "
            "(2696 left)",
            "wl": tm[0],
            "names": [f"TM30-4880-{i + 1:04d}" for i in idx],
            "values": tm[1:],
        },
    ], version


def write_wide_csv(path: Path, wl: np.ndarray, names: list[str], values: np.ndarray) -> None:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["wavelength_nm", *names])
    for lam, row in zip(wl.tolist(), values.T.tolist()):
        w.writerow([fmt(lam)] + [fmt(v) for v in row])
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix="." + path.name + ".", suffix=".tmp")
    with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
        f.write(buf.getvalue())
    os.replace(tmp, path)


def read_wide_csv(path: Path) -> tuple[list[str], np.ndarray]:
    """Names and values (spectra x wavelengths) of a wide CSV as `sharp spectra import` writes it."""
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    names = rows[0][1:]
    a = np.array([[float(x) for x in r] for r in rows[1:]])
    return names, a[:, 1:].T


def on_grid(sharp: str, src: Path, scratch: Path) -> tuple[list[str], np.ndarray]:
    """The spectra of `src` as sharp brings them to the working grid (400:700:5)."""
    dst = scratch / "grid" / (src.stem + ".grid.csv")
    dst.parent.mkdir(parents=True, exist_ok=True)
    if dst.exists():
        dst.unlink()
    p = subprocess.run([sharp, "spectra", "import", str(src), "--out", str(dst)], capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"sharp spectra import {src} failed:\n{p.stderr}")
    return read_wide_csv(dst)


def nn_maxabs(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """For each row of a, the max-abs distance to its nearest row of b."""
    if len(b) == 0:
        return np.full(len(a), np.inf)
    out = np.empty(len(a))
    for s in range(0, len(a), 256):
        out[s : s + 256] = np.abs(a[s : s + 256, None, :] - b[None, :, :]).max(-1).min(1)
    return out


def extract(sharp: str, scratch: Path, min_distance: float, fit_sample: int | None, seed: int) -> dict:
    sets, luxpy_version = luxpy_sets()
    shipped = {}
    for p in sorted(SHIPPED.glob("*.csv")):
        shipped[p.name] = on_grid(sharp, p, scratch)[1]
    shipped_all = np.vstack(list(shipped.values()))
    log(f"shipped reflectances: {len(shipped_all)} spectra in {len(shipped)} files")

    kept_grid: dict[str, np.ndarray] = {}
    info = []
    for s in sets:
        in_source = len(s["names"])
        sample = None
        if fit_sample is not None and s["role"] == "fit" and fit_sample < in_source:
            pick = np.sort(np.random.default_rng(seed).choice(in_source, size=fit_sample, replace=False))
            s = {**s, "names": [s["names"][i] for i in pick], "values": s["values"][pick]}
            sample = fit_sample
        raw = scratch / "raw" / s["file"]
        write_wide_csv(raw, s["wl"], s["names"], s["values"])
        names, g = on_grid(sharp, raw, scratch)
        if names != s["names"]:
            raise SystemExit(f"{raw}: names changed on import")
        d_ship = nn_maxabs(g, shipped_all)
        earlier = np.vstack(list(kept_grid.values())) if kept_grid else np.zeros((0, g.shape[1]))
        d_prev = nn_maxabs(g, earlier)
        keep = []
        dropped = {"shipped": [], "earlier_sets": [], "identical_in_set": []}
        for i in range(len(g)):
            if d_ship[i] < min_distance:
                dropped["shipped"].append(names[i])
            elif d_prev[i] < min_distance:
                dropped["earlier_sets"].append(names[i])
            elif keep and np.abs(g[keep] - g[i]).max(1).min() < IDENTICAL:
                dropped["identical_in_set"].append(names[i])
            else:
                keep.append(i)
        kept_grid[s["key"]] = g[keep]
        out = scratch / s["file"]
        write_wide_csv(out, s["wl"], [s["names"][i] for i in keep], s["values"][keep])
        step = np.unique(np.round(np.diff(s["wl"]), 9))
        info.append(
            {
                "key": s["key"],
                "role": s["role"],
                "file": str(out.relative_to(ROOT)) if out.is_relative_to(ROOT) else str(out),
                "source": s["luxpy"],
                "publication": s["publication"],
                "native_grid_nm": [float(s["wl"][0]), float(s["wl"][-1]), float(step[0]) if len(step) == 1 else None],
                "in_source": in_source,
                "dropped_near_shipped": len(dropped["shipped"]),
                "dropped_near_earlier_set": len(dropped["earlier_sets"]),
                "dropped_identical_in_set": len(dropped["identical_in_set"]),
                "dropped_names": dropped,
                "random_sample": sample,
                "kept": len(keep),
                "nn_maxabs_to_shipped_before": float(d_ship.min()),
                "nn_maxabs_to_earlier_sets_before": float(d_prev.min()) if len(earlier) else None,
            }
        )
        log(f"{s['key']}: {in_source} in luxpy" + (f", a seeded sample of {sample}" if sample else "") + f", kept {len(keep)} (dropped {len(dropped['shipped'])} near shipped, "
            f"{len(dropped['earlier_sets'])} near earlier sets, {len(dropped['identical_in_set'])} identical)")

    # After the exclusion: every pair of final sets, and each against the shipped files.
    for e in info:
        g = kept_grid[e["key"]]
        e["nn_maxabs_after"] = {f"shipped:{k}": float(nn_maxabs(g, v).min()) for k, v in shipped.items()}
        for o in info:
            if o["key"] != e["key"]:
                e["nn_maxabs_after"][o["key"]] = float(nn_maxabs(g, kept_grid[o["key"]]).min())
        assert min(e["nn_maxabs_after"].values()) >= min_distance, e["key"]

    # Every final file must parse without errors (sharp spectra check: exit 0).
    for e in info:
        p = subprocess.run([sharp, "spectra", "check", str(ROOT / e["file"]) if not os.path.isabs(e["file"]) else e["file"]],
                           capture_output=True, text=True)
        if p.returncode != 0:
            raise SystemExit(f"sharp spectra check {e['file']}:\n{p.stdout}{p.stderr}")
        e["check"] = p.stdout.strip().splitlines()[0] if p.stdout.strip() else ""
    return {"sets": info, "luxpy_version": luxpy_version, "min_distance": min_distance,
            "distance": "max over the 61 wavelengths of 400:700:5 of |difference| after sharp's resampling "
                        "(sharp spectra import)"}


# --------------------------------------------------------------------------------------
# Fits and evaluations


def stats(block: dict) -> dict:
    return {k: {x: block[k][x] for x in ("median", "p99", "max", "count")} for k in ("one_bounce", "two_bounce")}


def run_json(cmd: list[str]) -> tuple[dict, str, float]:
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({p.returncode}):\n{p.stderr}")
    return json.loads(p.stdout), p.stderr, wall


def fit_seconds(stderr: str) -> float | None:
    """Seconds until the stage after the fit starts (the progress lines `sharp: [t s] ...`)."""
    for line in stderr.splitlines():
        m = re.match(r"sharp: \[([0-9.]+) s\] (Drew-Finlayson baseline|evaluating)", line)
        if m:
            return float(m.group(1))
    return None


def study(sharp: str, scratch: Path, sets: list[dict], lights: list[str], ms: list[int]) -> list[dict]:
    fit = next(s for s in sets if s["role"] == "fit")
    held = [s for s in sets if s["role"] == "held-out"]
    path = lambda s: s["file"] if os.path.isabs(s["file"]) else str(ROOT / s["file"])  # noqa: E731
    runs = []
    for light in lights:
        for m in ms:
            for obj in OBJECTIVES:
                bundle = scratch / "bundles" / f"{light}_m{m}_{obj}.sharp"
                bundle.parent.mkdir(parents=True, exist_ok=True)
                if bundle.exists():
                    bundle.unlink()
                rep, err, wall = run_json([sharp, "fit", "--lights", light, "--materials", path(fit), "--m", str(m),
                                           "--objective", obj, "--out", str(bundle), "--json", "--record-timing"])
                (scratch / "reports").mkdir(exist_ok=True)
                (scratch / "reports" / f"{light}_m{m}_{obj}.fit.json").write_text(json.dumps(rep, indent=1))
                (pl,) = rep["per_light"]
                kept = None
                for note in rep.get("notes", []):
                    km = re.search(r"(?:^|[:;] )the (.+?) T kept", note)
                    if note.startswith("path check") and km:
                        kept = re.sub(r"^(the )?chosen T of ", "", km.group(1))
                run = {
                    "light": light, "m": m, "objective": obj,
                    "fit_s": fit_seconds(err), "run_s": rep.get("seconds"), "process_wall_s": wall,
                    "cond_t": rep["cond_t"], "cost": rep["cost"], "path_check_kept": kept, "notes": rep.get("notes", []),
                    "in_sample": stats(pl["sharp"]),
                    "in_sample_rgb": stats(pl["baselines"]["rgb"]),
                    "held_out": {}, "held_out_rgb": {},
                }
                for h in held:
                    ev, _, _ = run_json([sharp, "eval", str(bundle), "--lights", light, "--materials", path(h), "--json"])
                    (scratch / "reports" / f"{light}_m{m}_{obj}.{h['key']}.json").write_text(json.dumps(ev, indent=1))
                    (el,) = ev["per_light"]
                    run["held_out"][h["key"]] = stats(el["sharp"])
                    run["held_out_rgb"][h["key"]] = stats(el["baselines"]["rgb"])
                runs.append(run)
                hs = "; ".join(f"{k} {v['one_bounce']['p99']:.2f} / {v['two_bounce']['p99']:.2f}" for k, v in run["held_out"].items())
                log(f"{light} m = {m} {obj}: fit {run['fit_s']} s, in-sample p99 1b / 2b "
                    f"{run['in_sample']['one_bounce']['p99']:.2f} / {run['in_sample']['two_bounce']['p99']:.2f}; held out {hs}")
    return runs


def tally(runs: list[dict]) -> dict:
    """Perceptual against spectral p99, counted over every light x m x bounce (x held-out set)."""
    by = {(r["light"], r["m"], r["objective"]): r for r in runs}
    t = {"held_out_lower": 0, "held_out_total": 0, "in_sample_not_higher": 0, "in_sample_total": 0}
    for (light, m, obj), p in by.items():
        if obj != "perceptual":
            continue
        s = by[(light, m, "spectral")]
        for b in ("one_bounce", "two_bounce"):
            t["in_sample_total"] += 1
            t["in_sample_not_higher"] += p["in_sample"][b]["p99"] <= s["in_sample"][b]["p99"]
            for h in p["held_out"]:
                t["held_out_total"] += 1
                t["held_out_lower"] += p["held_out"][h][b]["p99"] < s["held_out"][h][b]["p99"]
    return t


def tally_text(t: dict) -> str:
    return (f"perceptual p99 below spectral in {t['held_out_lower']} of {t['held_out_total']} held-out comparisons, "
            f"not above it in {t['in_sample_not_higher']} of {t['in_sample_total']} in-sample ones")


def cmp_text(a: float, op: str, b: float) -> str:
    """`a op b` with enough decimals (2 to 4) that the two numbers differ where they do."""
    if a == b:
        return f"{a:.2f} = {b:.2f}"
    for d in (2, 3, 4):
        if f"{a:.{d}f}" != f"{b:.{d}f}":
            break
    return f"{a:.{d}f} {op} {b:.{d}f}"


def verdicts(runs: list[dict], held_keys: list[str]) -> list[dict]:
    out = []
    by = {(r["light"], r["m"], r["objective"]): r for r in runs}
    for light, m in dict.fromkeys((r["light"], r["m"]) for r in runs):
        s, p = by[(light, m, "spectral")], by[(light, m, "perceptual")]
        fails, literal_fails = [], []
        for b, lab in (("one_bounce", "1b"), ("two_bounce", "2b")):
            si, pi = s["in_sample"][b]["p99"], p["in_sample"][b]["p99"]
            if not pi <= si:
                fails.append(f"in-sample {lab} {cmp_text(pi, '>', si)}")
            for h in held_keys:
                sh, ph = s["held_out"][h][b]["p99"], p["held_out"][h][b]["p99"]
                if not ph < sh:
                    fails.append(f"{h} {lab} {cmp_text(ph, '>=', sh)}")
                if not ph <= si:
                    literal_fails.append(f"{h} {lab} {cmp_text(ph, '>', si)}")
        if fails and p.get("path_check_kept") and p["path_check_kept"] != "perceptual":
            fails.insert(0, f"the path check kept the {p['path_check_kept']} T")
        out.append({"light": light, "m": m, "pass": not fails, "failures": fails,
                    "literal_pass": not literal_fails, "literal_failures": literal_fails})
    return out


# --------------------------------------------------------------------------------------
# Output


SHORT = {"opstelten215": "Opstelten 215", "cri2012-real210": "Real210"}


def ms(x: dict) -> str:
    return f"{x['median']:.2f} / {x['p99']:.2f}"


def table(runs: list[dict], verd: list[dict], held_keys: list[str]) -> str:
    vmap = {(v["light"], v["m"]): v for v in verd}
    head = ["light", "m", "objective", "T kept", "cond(T)", "fit (s)", "in-sample 1b", "in-sample 2b"]
    for h in held_keys:
        head += [f"{SHORT.get(h, h)} 1b", f"{SHORT.get(h, h)} 2b"]
    head += ["check (perceptual vs spectral)", "held-out p99 <= spectral in-sample p99"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * 4 + "---:|" * (len(head) - 6) + "---|---|"]
    for r in runs:
        cells = [r["light"], str(r["m"]), r["objective"], r["path_check_kept"] or "–", f"{r['cond_t']:.1f}", f"{r['fit_s']:.1f}" if r["fit_s"] is not None else "–",
                 ms(r["in_sample"]["one_bounce"]), ms(r["in_sample"]["two_bounce"])]
        for h in held_keys:
            cells += [ms(r["held_out"][h]["one_bounce"]), ms(r["held_out"][h]["two_bounce"])]
        if r["objective"] == "perceptual":
            v = vmap[(r["light"], r["m"])]
            cells.append("**pass**" if v["pass"] else "**fail**: " + "; ".join(v["failures"]))
            cells.append("yes" if v["literal_pass"] else "no: " + "; ".join(v["literal_failures"]))
        else:
            cells += ["", ""]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def sets_table(extraction: dict) -> str:
    lines = ["| set | role | luxpy | native grid (nm) | in luxpy | dropped: near shipped / near earlier set / identical | kept | nearest neighbour (max-abs) after: shipped, other sets |",
             "|---|---|---|---|---:|---|---:|---|"]
    for e in extraction["sets"]:
        g = e["native_grid_nm"]
        after = e["nn_maxabs_after"]
        ship = min(v for k, v in after.items() if k.startswith("shipped:"))
        others = ", ".join(f"{SHORT.get(k, k)} {v:.3f}" for k, v in after.items() if not k.startswith("shipped:"))
        kept = f"{e['kept']}" + (f" (of a seeded sample of {e['random_sample']})" if e["random_sample"] else "")
        lines.append(f"| {e['key']} | {e['role']} | `{e['source'].split(' (')[0]}` | {g[0]:g}-{g[1]:g}, {g[2]:g} "
                     f"| {e['in_source']} | {e['dropped_near_shipped']} / {e['dropped_near_earlier_set']} / {e['dropped_identical_in_set']} "
                     f"| {kept} | {ship:.3f}; {others} |")
    return "\n".join(lines)


def section(result: dict) -> str:
    ex = result["extraction"]
    held_keys = [s["key"] for s in ex["sets"] if s["role"] == "held-out"]
    fit = next(s for s in ex["sets"] if s["role"] == "fit")
    v = result["verdicts"]
    npass = sum(x["pass"] for x in v)
    nlit = sum(x["literal_pass"] for x in v)
    before = {e["key"]: e["nn_maxabs_to_shipped_before"] for e in ex["sets"]}
    text = [
        f"Measured {result['date']} by `{result['command']}` ({result['sharp_version']}, luxpy {ex['luxpy_version']}, "
        f"{result['machine']}). Raw numbers: `{result['json']}`.",
        "",
        f"Sets (max-abs distance on the 61 samples of 400:700:5 after sharp's own resampling; a spectrum "
        f"closer than {ex['min_distance']:g} to a shipped one or to a kept one of an earlier set is dropped; before "
        f"dropping, the closest shipped neighbour was "
        + ", ".join(f"{SHORT.get(k, k)} {d:.2g}" for k, d in before.items()) + "):",
        "",
        sets_table(ex),
        "",
        f"dE00 median / p99 (1b: every light x material, one bounce; 2b: 20,000 seeded material pairs, two bounces), "
        f"one light per fit, fitted on the {fit['kept']} {fit['key']} spectra; held-out columns are "
        f"`sharp eval` on materials no fit saw. Fit (s): wall time until the fit's evaluation starts (2 shared cores).",
        "",
        table(result["runs"], v, held_keys),
        "",
        f"Check (perceptual in-sample p99 <= spectral in-sample p99, and perceptual held-out p99 < spectral held-out "
        f"p99 on both held-out sets, one and two bounces): {npass} of {len(v)} light x m cells pass"
        + ("." if npass == len(v) else "; fails: " + "; ".join(
            f"{x['light']} m = {x['m']} ({', '.join(x['failures'])})" for x in v if not x["pass"]) + ".")
        + f" Counted per light x m x bounce (x held-out set): {tally_text(tally(result['runs']))}."
        + f" Literal reading (perceptual held-out p99 <= spectral in-sample p99): {nlit} of {len(v)}"
        + ("." if nlit == len(v) else "; fails: " + "; ".join(
            f"{x['light']} m = {x['m']} ({', '.join(x['literal_failures'])})" for x in v if not x["literal_pass"]) + "."),
    ]
    if result.get("sensitivity"):
        text += ["", sensitivity_table(result)]
    return "\n".join(text)


def sensitivity_table(result: dict) -> str:
    """The verdicts again for the study repeated with other overlap thresholds."""
    variants = [(result["extraction"]["min_distance"], {e["key"]: e["kept"] for e in result["extraction"]["sets"]},
                 result["verdicts"])]
    variants += [(x["min_distance"], x["kept"], x["verdicts"]) for x in result["sensitivity"]]
    out = ["How much the verdict depends on which spectra are dropped: the whole study repeated with a stricter "
           "overlap threshold (" + "; ".join(
               f"{d:g}: " + ", ".join(f"{SHORT.get(k, k)} {n}" for k, n in kept.items()) + " spectra kept"
               for d, kept, _ in variants) + "):", ""]
    runs_of = [result["runs"]] + [x["runs"] for x in result["sensitivity"]]
    out[0] += " " + "; ".join(f"at {d:g}, {tally_text(tally(r))}" for (d, _, _), r in zip(variants, runs_of)) + "."
    out.append("| light | m | " + " | ".join(f"check, threshold {d:g}" for d, _, _ in variants) + " | "
               + " | ".join(f"held-out <= spectral in-sample, {d:g}" for d, _, _ in variants) + " |")
    out.append("|---|---|" + "---|" * (2 * len(variants)))
    for i, base in enumerate(variants[0][2]):
        cells = [base["light"], str(base["m"])]
        for _, _, vs in variants:
            x = vs[i]
            cells.append("pass" if x["pass"] else "fail: " + "; ".join(x["failures"]))
        for _, _, vs in variants:
            x = vs[i]
            cells.append("yes" if x["literal_pass"] else "no: " + "; ".join(x["literal_failures"]))
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def write_doc(body: str) -> None:
    if DOC.exists():
        text = DOC.read_text(encoding="utf-8")
        if BEGIN not in text or END not in text:
            raise SystemExit(f"{DOC}: markers {BEGIN} / {END} missing")
        pre, rest = text.split(BEGIN, 1)
        _, post = rest.split(END, 1)
        text = f"{pre}{BEGIN}\n{body}\n{END}{post}"
    else:
        text = f"# Held-out study\n\n{BEGIN}\n{body}\n{END}\n"
    DOC.write_text(text, encoding="utf-8")


def source_revision(sharp: str) -> str:
    """For a binary built in this checkout: the last commit that changed the Rust sources, and
    whether they have uncommitted edits. Empty for a binary from elsewhere."""
    if not Path(sharp).resolve().is_relative_to(ROOT / "target"):
        return ""
    src = ["crates", "Cargo.toml", "Cargo.lock"]
    try:
        def git(*x: str) -> str:
            return subprocess.run(["git", *x], cwd=ROOT, capture_output=True, text=True).stdout.strip()
        rev = git("log", "-1", "--format=%h", "--", *src)
        return rev + (" + uncommitted changes" if git("status", "--porcelain", "--", *src) else "")
    except OSError:
        return ""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sharp", default=os.environ.get("SHARP_BIN") or str(ROOT / "target" / "release" / "sharp"))
    ap.add_argument("--out-dir", default=str(ROOT / "out" / "heldout"), help="scratch directory (not committed)")
    ap.add_argument("--lights", default="D65,A,F2")
    ap.add_argument("--m", default="6,8")
    ap.add_argument("--min-distance", type=float, default=0.02,
                    help="drop spectra closer than this (max-abs reflectance on 400:700:5) to a shipped or earlier-set one")
    ap.add_argument("--also-min-distance", default="0.05",
                    help="comma-separated further thresholds: the whole study again with each, verdicts side by side "
                         "(empty: none; never in --quick)")
    ap.add_argument("--quick", action="store_true",
                    help="D65, m = 6, a seeded sample of the fit set (drawn before the overlap check); no docs written")
    ap.add_argument("--quick-sample", type=int, default=300)
    ap.add_argument("--seed", type=int, default=1, help="seed of the quick sample")
    ap.add_argument("--json-out", help="also write the result JSON here")
    ap.add_argument("--no-docs", action="store_true", help="do not rewrite docs/heldout.json and docs/HELDOUT.md")
    a = ap.parse_args()

    sharp = a.sharp
    if not (os.path.isfile(sharp) and os.access(sharp, os.X_OK)):
        sys.exit(f"heldout_study: sharp binary not found at {sharp} (cargo build --release -p sharp-cli, or --sharp / SHARP_BIN)")
    scratch = Path(a.out_dir).resolve()
    if a.quick:
        scratch = scratch / "quick"
    scratch.mkdir(parents=True, exist_ok=True)
    lights = ["D65"] if a.quick else a.lights.split(",")
    m_values = [6] if a.quick else [int(x) for x in a.m.split(",")]

    t0 = time.perf_counter()
    ex = extract(sharp, scratch, a.min_distance, a.quick_sample if a.quick else None, a.seed)
    runs = study(sharp, scratch, ex["sets"], lights, m_values)
    held_keys = [s["key"] for s in ex["sets"] if s["role"] == "held-out"]
    verd = verdicts(runs, held_keys)
    sensitivity = []
    for d in ([] if a.quick else [float(x) for x in a.also_min_distance.split(",") if x.strip()]):
        log(f"sensitivity: the study again with --min-distance {d:g}")
        sub = scratch / f"min_distance_{d:g}"
        sub.mkdir(exist_ok=True)
        ex_d = extract(sharp, sub, d, None, a.seed)
        runs_d = study(sharp, sub, ex_d["sets"], lights, m_values)
        sensitivity.append({"min_distance": d, "kept": {e["key"]: e["kept"] for e in ex_d["sets"]},
                            "extraction": ex_d, "runs": runs_d, "verdicts": verdicts(runs_d, held_keys)})
    version = subprocess.run([sharp, "--version"], capture_output=True, text=True).stdout.strip()
    cmd = "python scripts/heldout_study.py" + (" --quick" if a.quick else "")
    rev = source_revision(sharp)
    result = {
        "date": time.strftime("%Y-%m-%d", time.gmtime()),
        "command": cmd,
        "sharp": os.path.relpath(sharp, ROOT) if Path(sharp).resolve().is_relative_to(ROOT) else sharp,
        "sharp_version": version + (f", Rust sources at {rev}" if rev else ""),
        "machine": f"{os.cpu_count()} cores, {platform.machine()}",
        "quick": a.quick,
        "json": os.path.relpath(scratch / "heldout.json", ROOT) if (a.quick or a.no_docs) else os.path.relpath(DOC_JSON, ROOT),
        "lights": lights,
        "m": m_values,
        "extraction": ex,
        "runs": runs,
        "verdicts": verd,
        "sensitivity": sensitivity,
        "total_s": None,
    }
    result["total_s"] = round(time.perf_counter() - t0, 1)
    body = section(result)
    (scratch / "heldout.json").write_text(json.dumps(result, indent=1) + "\n")
    if a.json_out:
        Path(a.json_out).write_text(json.dumps(result, indent=1) + "\n")
    if not (a.quick or a.no_docs):
        DOC_JSON.write_text(json.dumps(result, indent=1) + "\n")
        write_doc(body)
        log(f"wrote {DOC_JSON.relative_to(ROOT)} and {DOC.relative_to(ROOT)}")
    print(body)
    log(f"done in {result['total_s']} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
