#!/usr/bin/env python3
"""Smoke test of the held-out study (docs/HELDOUT.md): `scripts/heldout_study.py --quick` into a
temporary directory, then checks on what it measured.

    .venv/bin/python scripts/verify_heldout.py

The quick study extracts the three luxpy sets (TM-30 fit set, Opstelten 215 and CRI2012 Real210
held out), fits a seeded sample of 300 fit spectra under D65 at m = 6 with both objectives and
evaluates each bundle on both held-out sets. Asserted:

* every extracted set is non-empty, passes `sharp spectra check` with as many spectra as were
  kept, and lies at least the study's minimum max-abs distance from every spectrum shipped in
  spectra/reflectances/ and from every other extracted set (measured after sharp's resampling);
* every in-sample and held-out dE00 statistic is finite and counts the expected signals;
* the perceptual fit's in-sample p99 is at most the spectral fit's, one and two bounces (the
  first half of issue 12's check, on the quick sample).

The sharp binary is $SHARP_BIN (scripts/test.sh sets the debug build), else target/release/sharp.
"""

import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main() -> int:
    sharp = os.environ.get("SHARP_BIN") or str(ROOT / "target" / "release" / "sharp")
    if not os.access(sharp, os.X_OK):
        sys.exit(f"verify_heldout: sharp binary not found at {sharp} (build it or set SHARP_BIN)")
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="sharp-heldout-") as tmp:
        out = Path(tmp) / "result.json"
        p = subprocess.run(
            [sys.executable, str(ROOT / "scripts" / "heldout_study.py"), "--quick", "--sharp", sharp,
             "--out-dir", tmp, "--json-out", str(out)],
            capture_output=True, text=True,
        )
        if p.returncode != 0:
            sys.exit(f"verify_heldout: heldout_study.py --quick failed ({p.returncode}):\n{p.stderr}")
        r = json.loads(out.read_text())

    failures = []
    ex = r["extraction"]
    sets = {s["key"]: s for s in ex["sets"]}
    for s in ex["sets"]:
        if s["kept"] <= 0:
            failures.append(f"{s['key']}: no spectra kept")
        if "ok" not in s["check"] or f"{s['kept']} spectra" not in s["check"]:
            failures.append(f"{s['key']}: sharp spectra check said {s['check']!r}")
        near = {k: d for k, d in s["nn_maxabs_after"].items() if not d >= ex["min_distance"]}
        if near:
            failures.append(f"{s['key']}: closer than {ex['min_distance']} to {near}")
        others = {k for k in s["nn_maxabs_after"] if not k.startswith("shipped:")}
        if others != set(sets) - {s["key"]}:
            failures.append(f"{s['key']}: distances to {sorted(others)} only")
    fit_n = next(s["kept"] for s in ex["sets"] if s["role"] == "fit")

    def finite(label, st, count):
        for b in ("one_bounce", "two_bounce"):
            for k in ("median", "p99", "max"):
                if not math.isfinite(st[b][k]):
                    failures.append(f"{label} {b} {k} = {st[b][k]}")
        if st["one_bounce"]["count"] != count:
            failures.append(f"{label}: {st['one_bounce']['count']} one-bounce signals, expected {count}")

    by = {}
    for run in r["runs"]:
        label = f"{run['light']} m = {run['m']} {run['objective']}"
        by[run["objective"]] = run
        finite(f"{label} in-sample", run["in_sample"], fit_n)
        for key, st in run["held_out"].items():
            finite(f"{label} {key}", st, sets[key]["kept"])
        if set(run["held_out"]) != {k for k, s in sets.items() if s["role"] == "held-out"}:
            failures.append(f"{label}: held-out sets {sorted(run['held_out'])}")
    for b in ("one_bounce", "two_bounce"):
        sp, pe = by["spectral"]["in_sample"][b]["p99"], by["perceptual"]["in_sample"][b]["p99"]
        if not pe <= sp:
            failures.append(f"perceptual in-sample {b} p99 {pe:.3f} > spectral {sp:.3f}")

    for v in r["runs"]:
        print(f"verify_heldout: {v['light']} m = {v['m']} {v['objective']}: in-sample p99 1b / 2b "
              f"{v['in_sample']['one_bounce']['p99']:.2f} / {v['in_sample']['two_bounce']['p99']:.2f}; held out "
              + ", ".join(f"{k} {h['one_bounce']['p99']:.2f} / {h['two_bounce']['p99']:.2f}" for k, h in v["held_out"].items()))
    print(f"verify_heldout: sets kept " + ", ".join(f"{k} {s['kept']}" for k, s in sets.items())
          + f"; {time.perf_counter() - t0:.1f} s")
    if failures:
        for f in failures:
            print(f"verify_heldout: FAIL: {f}", file=sys.stderr)
        return 1
    print("verify_heldout: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
