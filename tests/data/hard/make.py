#!/usr/bin/env python3
"""Writes the hard-case inputs of this folder (standard library only, deterministic).

Run from anywhere: python3 tests/data/hard/make.py. Values are written with repr(), so they
read back exactly. See README.md for what each file is and what a reader must do with it.
"""
import csv, os

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..", "..", "..")
WL = list(range(380, 781, 5))


def read_wide(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    names = rows[0][1:]
    wl = [float(r[0]) for r in rows[1:]]
    cols = {n: [float(r[i + 1]) for r in rows[1:]] for i, n in enumerate(names)}
    return wl, names, cols


def write_wide(name, wl, spectra):
    with open(os.path.join(HERE, name), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["wavelength_nm"] + [n for n, _ in spectra])
        for i, x in enumerate(wl):
            w.writerow([repr(x) if x != int(x) else int(x)] + [repr(v[i]) for _, v in spectra])


def main():
    # Optimal-colour (block) reflectances: 1 inside a band, 0 outside, and the complements.
    blocks = []
    for lo, hi in [(400, 450), (450, 500), (500, 550), (550, 600), (600, 650), (650, 700), (430, 480), (520, 620)]:
        band = [1.0 if lo <= x < hi else 0.0 for x in WL]
        blocks.append((f"band {lo}-{hi}", band))
        blocks.append((f"stop {lo}-{hi}", [1.0 - v for v in band]))
    write_wide("optimal_blocks.csv", WL, blocks)

    # ColorChecker chips scaled so each peaks at 0.49 % (near-black), and near-perfect whites.
    wl, names, cols = read_wide(os.path.join(ROOT, "spectra/reflectances/colorchecker24.csv"))
    dark = [(f"dark {n}", [v * 0.0049 / max(cols[n]) for v in cols[n]]) for n in names]
    write_wide("near_black.csv", wl, dark)
    write_wide("near_white.csv", WL, [(f"white {k}", [0.999 - 0.002 * ((i + k) % 3) for i in range(len(WL))]) for k in range(4)])

    # Fluorescent-looking: reflectance 1.3 at 600-640 nm (above 1, below the percent guess).
    write_wide("fluorescent_1.3.csv", WL, [("fluorescent orange", [1.3 if 600 <= x <= 640 else 0.3 for x in WL])])

    # Degenerate material sets: one chip; a chip twice under two names; a mix of three chips.
    a, b, c = (cols[n] for n in names[:3])
    write_wide("one_material.csv", wl, [("only", a)])
    write_wide("duplicate_spectra.csv", wl, [("chip", a), ("same chip", list(a)), ("other", b)])
    write_wide("linear_combination.csv", wl, [("a", a), ("b", b), ("c", c), ("0.3a+0.5b+0.2c", [0.3 * x + 0.5 * y + 0.2 * z for x, y, z in zip(a, b, c)])])
    # The ColorChecker in reverse column order (results must not depend on order).
    write_wide("colorchecker_reversed.csv", wl, [(n, cols[n]) for n in reversed(names)])

    # Lights: D65 and D65 x 1e6 (same name in different files), and D65 twice under two names.
    lwl, _, lcols = read_wide(os.path.join(ROOT, "spectra/illuminants/D65.csv"))
    d65 = lcols["D65"]
    write_wide("d65.csv", lwl, [("D65", d65)])
    write_wide("d65_x1e6.csv", lwl, [("D65", [v * 1e6 for v in d65])])
    write_wide("d65_x1e-6.csv", lwl, [("D65 dim", [v * 1e-6 for v in d65])])
    write_wide("d65_twice.csv", lwl, [("D65", d65), ("D65 copy", list(d65))])


if __name__ == "__main__":
    main()
