#!/usr/bin/env python3
"""Independent verification of sharp's colorimetry against colour-science.

(a) For every bundled reflectance set (spectra/reflectances/*.csv) under D65, A and F2, the
    CIELAB that `sharp spectra xyz --json` reports must equal colour-science's to
    dE00 < 0.01 when both start from the same 5 nm data: the reflectances and the light are
    brought to the grid by `sharp spectra import`, read into colour-science, integrated with
    `colour.sd_to_XYZ(..., method="Integration")` using colour-science's own CIE 1931 2 degree
    CMFs aligned to the same 5 nm shape, and converted to CIELAB relative to the light's
    white. dE00 is colour-science's `delta_E(..., method="CIE 2000")`.

(b) For every bundled light (spectra/illuminants/*.csv) the XYZ our grid gives (from
    `sharp spectra xyz --kind illuminant --json`, Y normalised to 100) is compared with
    colour-science's 1 nm integration of the original data over 360-830 nm (the CMF tables'
    range). The difference is the error of the grid (sampling and truncation to 400-700 nm)
    and is printed as dE00 between the two XYZ taken relative to one fixed white (D65,
    xy 0.3127, 0.3290). It is informative; it only has to be finite and below 5.

Usage: scripts/verify_colorimetry.py [--grid 400:700:5]
The sharp binary is $SHARP_BIN, or target/debug/sharp under the repository root.
Exit status 0 when every check passes, 1 otherwise.
"""

import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

warnings.filterwarnings("ignore")  # colour-science's alignment/usage warnings are not findings
import colour  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
LIGHTS_FOR_REFLECTANCES = ["D65", "A", "F2"]
DE00_LIMIT_SAME_DATA = 0.01
DE00_LIMIT_GRID = 5.0
CMFS_NAME = "CIE 1931 2 Degree Standard Observer"


def sharp_bin() -> str:
    b = os.environ.get("SHARP_BIN") or str(ROOT / "target" / "debug" / "sharp")
    if not Path(b).is_file():
        sys.exit(f"verify_colorimetry: sharp binary not found at {b} (build it or set SHARP_BIN)")
    return b


def run_sharp(*args: str) -> str:
    p = subprocess.run([sharp_bin(), *args], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"verify_colorimetry: `sharp {' '.join(args)}` failed ({p.returncode}):\n{p.stderr}")
    return p.stdout


def read_wide_csv(path: Path):
    """(wavelengths, names, values[n_wavelengths, n_spectra]) of a wide CSV."""
    with open(path, newline="", encoding="utf-8-sig") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], [r for r in rows[1:] if r and any(c.strip() for c in r)]
    data = np.array([[float(c) for c in r] for r in body])
    return data[:, 0], header[1:], data[:, 1:]


def parse_grid(text: str):
    start, end, step = (float(t) for t in text.split(":"))
    return start, end, step


def lab_de00(lab1, lab2):
    return np.asarray(colour.delta_E(np.asarray(lab1), np.asarray(lab2), method="CIE 2000"))


def check_reflectances(grid: str, tmp: Path):
    start, end, step = parse_grid(grid)
    shape = colour.SpectralShape(start, end, step)
    cmfs = colour.MSDS_CMFS[CMFS_NAME].copy().align(shape)
    rows, ok = [], True
    lights = {}
    for light in LIGHTS_FOR_REFLECTANCES:
        out = tmp / f"light_{light}.csv"
        run_sharp("spectra", "import", str(ROOT / "spectra" / "illuminants" / f"{light}.csv"),
                  "--kind", "illuminant", "--grid", grid, "--out", str(out))
        w, _, v = read_wide_csv(out)
        lights[light] = colour.SpectralDistribution(dict(zip(w, v[:, 0])), name=light)
    for refl in sorted((ROOT / "spectra" / "reflectances").glob("*.csv")):
        out = tmp / f"refl_{refl.stem}.csv"
        run_sharp("spectra", "import", str(refl), "--grid", grid, "--out", str(out))
        w, names, values = read_wide_csv(out)
        msds = colour.MultiSpectralDistributions(
            values, w, labels=[f"s{i}" for i in range(len(names))])
        for light in LIGHTS_FOR_REFLECTANCES:
            ours = json.loads(run_sharp("spectra", "xyz", str(refl), "--illuminant", light,
                                        "--grid", grid, "--json"))
            if [o["name"] for o in ours] != names:
                print(f"FAIL {refl.name} under {light}: names differ from the imported file")
                ok = False
                continue
            ill = lights[light]
            xyz = np.atleast_2d(colour.sd_to_XYZ(msds, cmfs, ill, method="Integration"))
            white = colour.sd_to_XYZ(colour.sd_ones(shape), cmfs, ill, method="Integration")
            lab_cs = colour.XYZ_to_Lab(xyz / 100.0, colour.XYZ_to_xy(white / 100.0))
            lab_ours = np.array([o["Lab"] for o in ours])
            xyz_ours = np.array([o["XYZ"] for o in ours])
            de = lab_de00(lab_ours, lab_cs)
            dxyz = np.abs(xyz_ours - xyz).max()
            worst = int(np.argmax(de))
            passed = bool(np.all(np.isfinite(de)) and de.max() < DE00_LIMIT_SAME_DATA)
            ok &= passed
            rows.append((refl.stem, light, len(names), de.max(), de.mean(), dxyz, names[worst], passed))
    print(f"(a) same {grid} data, sharp vs colour-science sd_to_XYZ(method='Integration'), "
          f"limit dE00 < {DE00_LIMIT_SAME_DATA}")
    print(f"    {'set':<16} {'light':<5} {'n':>5} {'max dE00':>10} {'mean dE00':>10} "
          f"{'max|dXYZ|':>10}  {'worst':<24} result")
    for s, l, n, mx, mean, dx, worst, p in rows:
        print(f"    {s:<16} {l:<5} {n:>5} {mx:>10.2e} {mean:>10.2e} {dx:>10.2e}  {worst[:24]:<24} "
              f"{'ok' if p else 'FAIL'}")
    return ok


def check_lights(grid: str):
    files = sorted((ROOT / "spectra" / "illuminants").glob("*.csv"))
    # By bundled name (each file's stem), as a user would ask for them; the library bridges
    # the coarse Cornell-box light table (100 nm steps), which a user file may not have.
    ours = json.loads(run_sharp("spectra", "xyz", *[f.stem for f in files], "--kind", "illuminant",
                                "--grid", grid, "--json"))
    fine = colour.SpectralShape(360, 830, 1)
    cmfs = colour.MSDS_CMFS[CMFS_NAME].copy().align(fine)
    white = colour.xy_to_XYZ([0.3127, 0.3290]) * 100.0
    rows, ok = [], True
    for f, o in zip(files, ours):
        w, names, v = read_wide_csv(f)
        sd = colour.SpectralDistribution(dict(zip(w, v[:, 0])), name=names[0])
        # colour-science aligns with its default interpolator (Sprague for uniform data) and
        # constant extrapolation, as CIE 15 recommends; Sprague needs six samples, so shorter
        # tables (the Cornell-box light) are interpolated linearly, as sharp does.
        interp = {} if len(w) >= 6 else {"interpolator": colour.LinearInterpolator}
        xyz_cs = colour.sd_to_XYZ(sd.copy().align(fine, **interp), cmfs, method="Integration")
        xyz_cs = xyz_cs * 100.0 / xyz_cs[1]
        xyz_ours = np.array(o["XYZ"])
        de = float(lab_de00(colour.XYZ_to_Lab(xyz_ours / 100, colour.XYZ_to_xy(white / 100)),
                            colour.XYZ_to_Lab(xyz_cs / 100, colour.XYZ_to_xy(white / 100))))
        dxy = np.abs(np.array(o["xy"]) - colour.XYZ_to_xy(xyz_cs)).max()
        passed = o["name"] == names[0] and np.isfinite(de) and de < DE00_LIMIT_GRID
        ok &= bool(passed)
        rows.append((names[0], o["xy"], colour.XYZ_to_xy(xyz_cs), dxy, de, passed))
    print(f"(b) grid error: sharp on {grid} vs colour-science 1 nm over 360-830 nm from the original "
          f"data (informative; must be finite and < {DE00_LIMIT_GRID})")
    print(f"    {'light':<18} {'x ours':>8} {'y ours':>8} {'x 1nm':>8} {'y 1nm':>8} {'max|dxy|':>9} "
          f"{'dE00':>7} result")
    for name, xy, xyc, dxy, de, p in rows:
        print(f"    {name:<18} {xy[0]:>8.5f} {xy[1]:>8.5f} {xyc[0]:>8.5f} {xyc[1]:>8.5f} {dxy:>9.2e} "
              f"{de:>7.3f} {'ok' if p else 'FAIL'}")
    return ok


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--grid", default="400:700:5", help="grid START:END:STEP (nm)")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="sharp-verify-") as tmp:
        ok_a = check_reflectances(a.grid, Path(tmp))
    ok_b = check_lights(a.grid)
    print(f"verify_colorimetry: (a) {'PASS' if ok_a else 'FAIL'}, (b) {'PASS' if ok_b else 'FAIL'}")
    sys.exit(0 if ok_a and ok_b else 1)


if __name__ == "__main__":
    main()
