"""Writes config/fits/d65-a-f2-mixture.csv: the mixed light (D65 + A + F2) / 3 of Waddle's
published figures, from the bundled spectra/illuminants files.

Each light is first scaled to equal luminance (sum of ybar * E = 100 over 380-780 nm every
5 nm, CIE 1931 2 degree CMFs from spectra/observers), so that no light dominates the mixture
through its arbitrary normalisation; then the three are averaged on their common 5 nm range
380-780 nm (F2's tabulated range). Run from the repository root:

    .venv/bin/python scripts/make_mixture_light.py
"""

import csv
from pathlib import Path

root = Path(__file__).resolve().parent.parent


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {float(r[0]): [float(v) for v in r[1:]] for r in rows[1:]}


cmf = read(root / "spectra/observers/cie1931_2deg.csv")
wl = [380 + 5 * i for i in range(81)]
lights = {name: read(root / f"spectra/illuminants/{name}.csv") for name in ["D65", "A", "F2"]}
scaled = []
for name, table in lights.items():
    e = [table[float(w)][0] for w in wl]
    y = sum(cmf[float(w)][1] * v for w, v in zip(wl, e))
    scaled.append([100.0 * v / y for v in e])
mix = [sum(col) / 3.0 for col in zip(*scaled)]
out = root / "config/fits/d65-a-f2-mixture.csv"
with open(out, "w", newline="") as f:
    w = csv.writer(f, lineterminator="\n")
    w.writerow(["wavelength_nm", "mixture-d65-a-f2"])
    for x, v in zip(wl, mix):
        w.writerow([x, f"{v:.6f}"])
print(f"wrote {out}")
