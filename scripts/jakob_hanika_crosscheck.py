#!/usr/bin/env python3
"""Cross-check sharp's Jakob-Hanika 2019 RGB upsampling against colour-science.

For a lattice of linear sRGB colours, `sharp convert --rgb` reports the sigmoid-polynomial
coefficients it used (in its JSON `source`, over t = (lambda - 380 nm) / 400 nm). This script
rebuilds those reflectances, fits the same colours with colour-science's own optimiser
(`colour.recovery.find_coefficients_Jakob2019`, CIE 1931 2 deg, D65), and reports:

- the largest reflectance difference between the two spectra on 400-700 nm;
- the RGB -> spectrum -> RGB round trip of each method in colour-science's colorimetry
  (sd_to_XYZ under D65, XYZ_to_sRGB without the transfer function), as CIEDE2000.

Usage: scripts/jakob_hanika_crosscheck.py BUNDLE [SHARP_BINARY]
(run inside the venv of scripts/setup_venv.sh)."""

import json
import re
import subprocess
import sys
import tempfile

import colour
import numpy as np
from colour.recovery import find_coefficients_Jakob2019

PATTERN = re.compile(r"c = \[([^,]+), ([^,]+), ([^\]]+)\]")


def sharp_coefficients(sharp, bundle, colours):
    with tempfile.TemporaryDirectory() as d:
        out = f"{d}/rgb.json"
        args = [sharp, "convert", bundle, "--rgb-encoding", "linear", "--out", out, "--rgb"]
        args += [",".join(f"{v:.6f}" for v in c) for c in colours]
        subprocess.run(args, check=True, capture_output=True)
        with open(out) as f:
            table = json.load(f)
    return [np.array([float(g) for g in PATTERN.search(e["source"]).groups()]) for e in table["materials"]]


def sharp_reflectance(c, wl):
    t = (wl - 380.0) / 400.0
    x = (c[0] * t + c[1]) * t + c[2]
    return 0.5 + x / (2.0 * np.sqrt(1.0 + x * x))


def main(argv):
    if len(argv) not in (2, 3):
        print(__doc__)
        return 2
    bundle = argv[1]
    sharp = argv[2] if len(argv) == 3 else "target/debug/sharp"
    levels = [0.02, 0.2, 0.5, 0.8, 0.98]
    colours = [(r, g, b) for r in levels for g in levels for b in levels]
    ours = sharp_coefficients(sharp, bundle, colours)
    cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"].copy().align(colour.SpectralShape(380, 780, 5))
    d65 = colour.SDS_ILLUMINANTS["D65"].copy().align(cmfs.shape)
    space = colour.RGB_COLOURSPACES["sRGB"]
    wl = np.arange(400.0, 701.0, 5.0)
    max_diff, worst_de_sharp, worst_de_colour = 0.0, 0.0, 0.0

    def round_trip(sd, rgb):
        xyz = colour.sd_to_XYZ(sd, cmfs, d65) / 100.0
        back = colour.XYZ_to_RGB(xyz, space, apply_cctf_encoding=False)
        lab = lambda v: colour.XYZ_to_Lab(colour.RGB_to_XYZ(v, space, apply_cctf_decoding=False), space.whitepoint)
        return float(colour.delta_E(lab(np.array(rgb)), lab(back), method="CIE 2000"))

    for rgb, c in zip(colours, ours):
        xyz = colour.RGB_to_XYZ(np.array(rgb), space, apply_cctf_decoding=False)
        coeffs, _ = find_coefficients_Jakob2019(xyz, cmfs, d65)
        theirs = colour.recovery.sd_Jakob2019(coeffs, cmfs.shape)
        mine = colour.SpectralDistribution(sharp_reflectance(c, cmfs.wavelengths), cmfs.wavelengths)
        diff = np.max(np.abs(sharp_reflectance(c, wl) - theirs[wl]))
        max_diff = max(max_diff, diff)
        worst_de_sharp = max(worst_de_sharp, round_trip(mine, rgb))
        worst_de_colour = max(worst_de_colour, round_trip(theirs, rgb))
    print(f"{len(colours)} linear sRGB colours (levels {levels})")
    print(f"max |sharp - colour-science| reflectance on 400-700 nm: {max_diff:.2e}")
    print(f"round trip dE00 in colour-science colorimetry: sharp max {worst_de_sharp:.2e}, colour-science max {worst_de_colour:.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
