#!/usr/bin/env python3
"""Generate the ingest-robustness fixtures in tests/data/ingest/.

Standard library only (no venv needed), deterministic output. Real-data fixtures are cut
from the bundled tables in spectra/ (so run scripts/extract_spectra.py first if those
change). Every file, and what reading it must produce, is listed in
tests/data/ingest/README.md and, machine-readably, in tests/data/ingest/EXPECTED.csv.

Usage:  python3 scripts/make_fixtures.py [--out tests/data/ingest] [--check-only]
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import os
import sys
import tempfile
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
SPECTRA = REPO_ROOT / "spectra"

# Mercury emission lines (nm) visible in every fluorescent lamp, with illustrative relative
# peak heights (roughly as in a low-pressure Hg lamp seen through glass; the test is about
# energy bookkeeping, not about the lamp).
HG_LINES = [(404.66, 0.35), (435.83, 1.0), (546.07, 0.85), (576.96, 0.12), (579.07, 0.13)]
HG_FWHM_NM = 0.5

# The grid the expectations are computed for: the project default.
GRID_START, GRID_END, GRID_STEP = 400.0, 700.0, 5.0


def fmt(x: float) -> str:
    """Shortest round-trip decimal, never in exponent form (same rule as extract_spectra)."""
    x = float(x)
    if x == 0.0:
        return "0"
    r = repr(x)
    if "e" not in r and "E" not in r:
        return r[:-2] if r.endswith(".0") else r
    # Expand an exponent form without losing digits.
    mant, exp = r.lower().split("e")
    exp = int(exp)
    sign = "-" if mant.startswith("-") else ""
    mant = mant.lstrip("-")
    digits = mant.replace(".", "")
    point = (mant.index(".") if "." in mant else len(mant)) + exp
    if point <= 0:
        s = "0." + "0" * (-point) + digits
    elif point >= len(digits):
        s = digits + "0" * (point - len(digits))
    else:
        s = digits[:point] + "." + digits[point:]
    s = s.rstrip("0").rstrip(".") if "." in s else s
    return sign + s


def tenths(start: float, end: float) -> list[float]:
    """Wavelengths start..end every 0.1 nm, computed from integers so they print exactly."""
    a, b = round(start * 10), round(end * 10)
    return [i / 10 for i in range(a, b + 1)]


def gaussian_lines(wl: list[float], lines: list[tuple[float, float]], fwhm: float) -> list[float]:
    sigma = fwhm / (2 * math.sqrt(2 * math.log(2)))
    out = []
    for w in wl:
        v = sum(h * math.exp(-0.5 * ((w - c) / sigma) ** 2) for c, h in lines)
        # Below 1e-12 of the peak a value is noise in the 12th digit; write exact zeros so
        # the file stays readable and the expectations are exact.
        out.append(round(v, 12) if v >= 1e-12 else 0.0)
    return out


def integrate_linear(wl: list[float], v: list[float], a: float, b: float) -> float:
    """Exact integral over [a, b] of the piecewise-linear interpolant of (wl, v); zero outside."""
    total = 0.0
    for i in range(len(wl) - 1):
        x0, x1, y0, y1 = wl[i], wl[i + 1], v[i], v[i + 1]
        lo, hi = max(a, x0), min(b, x1)
        if hi <= lo:
            continue
        slope = (y1 - y0) / (x1 - x0)
        ylo, yhi = y0 + slope * (lo - x0), y0 + slope * (hi - x0)
        total += 0.5 * (ylo + yhi) * (hi - lo)
    return total


def grid_wavelengths() -> list[float]:
    n = round((GRID_END - GRID_START) / GRID_STEP)
    return [GRID_START + i * GRID_STEP for i in range(n + 1)]


def bin_means(wl: list[float], v: list[float]) -> list[float]:
    """Mean of the piecewise-linear source over each grid bin [l - step/2, l + step/2]."""
    h = GRID_STEP / 2
    return [integrate_linear(wl, v, g - h, g + h) / GRID_STEP for g in grid_wavelengths()]


def wide_csv(wl: list[float], columns: list[tuple[str, list[float]]], newline: str = "\n",
             delimiter: str = ",") -> bytes:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator=newline, delimiter=delimiter)
    w.writerow(["wavelength_nm"] + [n for n, _ in columns])
    for i, x in enumerate(wl):
        w.writerow([fmt(x)] + [fmt(c[i]) for _, c in columns])
    return buf.getvalue().encode("utf-8")


def read_wide(path: Path) -> tuple[list[float], list[tuple[str, list[float]]]]:
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    wl = [float(r[0]) for r in rows[1:]]
    cols = [(header[j], [float(r[j]) for r in rows[1:]]) for j in range(1, len(header))]
    return wl, cols


def text(lines: list[str], newline: str = "\n") -> bytes:
    return (newline.join(lines) + newline).encode("utf-8")


# --------------------------------------------------------------------------------------


def build() -> tuple[dict[str, bytes], list[dict[str, str]]]:
    files: dict[str, bytes] = {}
    expected: list[dict[str, str]] = []

    def add(path: str, data: bytes, kind: str, outcome: str, line: str = "", column: str = "",
            problem: str = "", spectra: str = "") -> None:
        files[path] = data
        expected.append({"file": path, "kind": kind, "outcome": outcome, "line": line,
                         "column": column, "problem": problem, "spectra": spectra})

    # ---- line spectra at 0.1 nm (good) ------------------------------------------------
    wl = tenths(380, 780)
    hg = gaussian_lines(wl, HG_LINES, HG_FWHM_NM)
    laser = [0.0] * len(wl)
    laser[wl.index(532.0)] = 1.0
    laser_edge = [0.0] * len(wl)
    laser_edge[wl.index(532.5)] = 1.0  # exactly on the 530/535 bin boundary

    energy_rows = []
    for path, name, values, note in [
        ("good/hg_lines_0.1nm.csv", "Hg-lines", hg,
         f"Hg lines {', '.join(f'{c} nm' for c, _ in HG_LINES)}, Gaussian FWHM {HG_FWHM_NM} nm"),
        ("good/laser_532nm_0.1nm.csv", "laser-532nm", laser, "one non-zero sample at 532.0 nm"),
        ("good/laser_532.5nm_0.1nm.csv", "laser-532.5nm", laser_edge,
         "one non-zero sample at 532.5 nm, on a 5 nm bin boundary"),
    ]:
        add(path, wide_csv(wl, [(name, values)]), "illuminant", "ok", spectra=name)
        means = bin_means(wl, values)
        exp_path = path.replace(".csv", ".expected_400_700_5.csv")
        files[exp_path] = wide_csv(grid_wavelengths(), [(name, [round(m, 12) for m in means])])
        energy_rows.append((path, name, integrate_linear(wl, values, 400, 700),
                            sum(means) * GRID_STEP, note))

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["file", "name", "energy_400_700_source", "energy_grid_400_700_5", "note"])
    for path, name, e_src, e_grid, note in energy_rows:
        w.writerow([path, name, f"{e_src:.12g}", f"{e_grid:.12g}", note])
    files["good/line_energies.csv"] = buf.getvalue().encode("utf-8")

    # ---- CGATS.17 as exported by X-Rite i1Profiler from an i1Pro (good) -------------
    cc_wl, cc = read_wide(SPECTRA / "reflectances" / "colorchecker24.csv")
    nm = list(range(380, 731, 10))
    idx = [cc_wl.index(float(x)) for x in nm]
    rows_ids = [f"{r}{c}" for r in "ABCD" for c in range(1, 7)]
    fields = ["SampleID", "SAMPLE_NAME"] + [f"SPECTRAL_NM{x}" for x in nm]
    lines = [
        "CGATS.17",
        'ORIGINATOR\t"i1Profiler"',
        'CREATED\t"December 12, 2026"',
        'DESCRIPTOR\t"ColorChecker Classic, ISO 17321-1 reflectances (fixture)"',
        'INSTRUMENTATION\t"i1Pro 2"',
        'INSTRUMENT_SERIAL_NUMBER\t"0000000"',
        'MEASUREMENT_CONDITION\t"M0"',
        'MEASUREMENT_SOURCE\t"Illumination=A\tObserverAngle=2\tWhiteBase=Abs\tFilter=No"',
        'WEIGHTING_FUNCTION\t"ILLUMINANT, D50"',
        'WEIGHTING_FUNCTION\t"OBSERVER, 2 degree"',
        'KEYWORD\t"SampleID"',
        'KEYWORD\t"SAMPLE_NAME"',
        'KEYWORD\t"MEASUREMENT_CONDITION"',
        f"NUMBER_OF_FIELDS\t{len(fields)}",
        "BEGIN_DATA_FORMAT",
        "\t".join(fields) + "\t",
        "END_DATA_FORMAT",
        f"NUMBER_OF_SETS\t{len(cc)}",
        "BEGIN_DATA",
    ]
    for k, (name, values) in enumerate(cc):
        lines.append("\t".join([str(k + 1), rows_ids[k]] + [f"{values[i]:.4f}" for i in idx]) + "\t")
    lines.append("END_DATA")
    add("good/i1pro_colorchecker.txt", text(lines, "\r\n"), "reflectance", "ok",
        spectra="24: A1..D6 (SAMPLE_NAME), 380-730 nm every 10 nm")

    # ArgyllCMS .ti3 style: SPECTRAL_380 fields in percent, LF, with device and XYZ fields.
    lines = [
        "CTI3   ",
        "",
        'DESCRIPTOR "Argyll Calibration Target chart information 3"',
        'ORIGINATOR "Argyll chartread"',
        'CREATED "Sat Dec 12 15:00:00 2026"',
        'KEYWORD "DEVICE_CLASS"',
        'DEVICE_CLASS "OUTPUT"',
        'KEYWORD "SPECTRAL_BANDS"',
        f'SPECTRAL_BANDS "{len(nm)}"',
        'KEYWORD "SPECTRAL_START_NM"',
        'SPECTRAL_START_NM "380.000000"',
        'KEYWORD "SPECTRAL_END_NM"',
        'SPECTRAL_END_NM "730.000000"',
        'KEYWORD "SPECTRAL_NORM"',
        'SPECTRAL_NORM "100.000000"',
        "",
        f"NUMBER_OF_FIELDS {2 + len(nm)}",
        "BEGIN_DATA_FORMAT",
        "SAMPLE_ID SAMPLE_NAME " + " ".join(f"SPECTRAL_{x}" for x in nm),
        "END_DATA_FORMAT",
        "",
        "NUMBER_OF_SETS 6",
        "BEGIN_DATA",
    ]
    for k, (name, values) in enumerate(cc[:6]):
        lines.append(f'{k + 1} "{name}" ' + " ".join(f"{100 * values[i]:.6f}" for i in idx))
    lines.append("END_DATA")
    add("good/argyll_percent.ti3", text(lines), "reflectance", "ok (with --scale percent)",
        problem="percent values: with --scale fraction each spectrum exceeds 1.5 -> warning",
        spectra="6: dark skin, light skin, blue sky, foliage, blue flower, bluish green")

    # ---- long-format CSV: semicolon, UTF-8 BOM, CRLF (good) --------------------------
    cb_wl, cb = read_wide(SPECTRA / "reflectances" / "cornell_box.csv")
    buf = io.StringIO()
    w = csv.writer(buf, delimiter=";", lineterminator="\r\n")
    w.writerow(["name"] + [fmt(x) for x in cb_wl])
    for name, values in cb:
        w.writerow([name] + [fmt(v) for v in values])
    add("good/long_semicolon_bom_crlf.csv", b"\xef\xbb\xbf" + buf.getvalue().encode("utf-8"),
        "reflectance", "ok", spectra="cornell-white, cornell-green, cornell-red (400-700 nm, 4 nm)")

    # Same data, European spreadsheet style: decimal comma, semicolon, 'nm' headers.
    buf = io.StringIO()
    w = csv.writer(buf, delimiter=";", lineterminator="\r\n")
    w.writerow(["Probe"] + [f"{fmt(x)} nm" for x in cb_wl])
    for name, values in cb:
        w.writerow([name] + [fmt(v).replace(".", ",") for v in values])
    add("good/long_semicolon_decimal_comma.csv", buf.getvalue().encode("utf-8"), "reflectance", "ok",
        spectra="cornell-white, cornell-green, cornell-red; values equal long_semicolon_bom_crlf.csv")

    # ---- JSON (good) -----------------------------------------------------------------
    led_wl, led = read_wide(SPECTRA / "illuminants" / "LED-B1.csv")
    tcs_wl, tcs = read_wide(SPECTRA / "reflectances" / "cie133_tcs.csv")
    doc = {"spectra": [
        {"name": n, "kind": "reflectance", "wavelengths_nm": tcs_wl, "values": v} for n, v in tcs[:3]
    ] + [{"name": "TCS04", "wavelengths_nm": tcs_wl, "values": tcs[3][1]}]}
    add("good/spectra.json", (json.dumps(doc, indent=1) + "\n").encode(), "reflectance", "ok",
        spectra="TCS01, TCS02, TCS03, TCS04 (last one without 'kind')")
    single = {"name": "LED-B1", "kind": "illuminant", "wavelengths_nm": led_wl, "values": led[0][1]}
    add("good/single_illuminant.json", (json.dumps(single) + "\n").encode(), "illuminant", "ok",
        spectra="LED-B1")
    # Irregular grid: a measurement at uneven wavelengths (steps 3..20 nm, largest hole 20 nm).
    irr_wl = [380, 395, 400, 403, 410, 420, 435, 450, 470, 490, 500, 510, 530, 550, 560, 575,
              590, 600, 620, 640, 650, 670, 690, 700, 720, 740, 760, 780]
    orange = dict(cc)["orange"]

    def orange_at(x: float) -> float:
        """The 5 nm ISO 17321-1 'orange' patch, linearly interpolated where x is off its grid."""
        lo = max(w for w in cc_wl if w <= x)
        hi = min(w for w in cc_wl if w >= x)
        vlo, vhi = orange[cc_wl.index(lo)], orange[cc_wl.index(hi)]
        return vlo if hi == lo else vlo + (x - lo) / (hi - lo) * (vhi - vlo)

    irr_v = [round(orange_at(float(x)), 6) for x in irr_wl]
    add("good/irregular_grid.json",
        (json.dumps({"name": "orange (irregular)", "kind": "reflectance",
                     "wavelengths_nm": irr_wl, "values": irr_v}) + "\n").encode(),
        "reflectance", "ok", spectra="orange (irregular); 28 samples 380-780 nm, steps 3-20 nm")

    # ---- accepted with a warning -----------------------------------------------------
    base_wl = [float(x) for x in range(380, 781, 10)]
    flat = [0.5] * len(base_wl)

    v = list(flat)
    v[base_wl.index(700.0)] = -0.002
    add("warn/negative_reflectance_noise.csv", wide_csv(base_wl, [("grey", v)]), "reflectance",
        "warning", line=str(2 + base_wl.index(700.0)), column="2",
        problem="small negative reflectance (-0.002) clamped to 0", spectra="grey")

    v = [50.0 + 0.1 * i for i in range(len(base_wl))]
    add("warn/percent_reflectance.csv", wide_csv(base_wl, [("percent tile", v)]), "reflectance",
        "warning", problem="reflectance exceeds 1.5 (looks like percent; use --scale percent)",
        spectra="percent tile")

    nw = [float(x) for x in range(450, 651, 10)]
    add("warn/narrow_range_450_650.csv", wide_csv(nw, [("narrow", [0.4] * len(nw))]), "reflectance",
        "warning (error with --strict)",
        problem="source 450-650 nm does not cover the 400-700 nm grid: constant extension",
        spectra="narrow")

    hw = [float(x) for x in range(380, 781, 10) if not (500 < x < 520)]
    add("warn/hole_20nm.csv", wide_csv(hw, [("hole20", [0.3] * len(hw))]), "reflectance", "ok",
        problem="20 nm gap 500-520 nm is the largest allowed (not > 20 nm): no error", spectra="hole20")

    # ---- malformed (each must fail: non-zero exit, no output, message with line) --------
    def bad(path: str, data: bytes, line: str, column: str, problem: str, kind: str = "reflectance") -> None:
        add("bad/" + path, data, kind, "error", line=line, column=column, problem=problem)

    def rows_csv(rows: list[list[str]], newline: str = "\n") -> bytes:
        return text([",".join(r) for r in rows], newline)

    good_rows = [["wavelength_nm", "a", "b"]] + [[str(x), "0.2", "0.4"] for x in range(380, 781, 10)]

    bad("empty.csv", b"", "", "", "empty file")
    bad("header_only.csv", rows_csv(good_rows[:1]), "1|2", "", "no data rows (fewer than two samples)")
    bad("whitespace_only.csv", b"  \n\n \r\n", "", "", "empty file (only blank lines)")

    r = [list(x) for x in good_rows]
    r[5] = r[5][:2]
    bad("ragged_row.csv", rows_csv(r), "6", "", "ragged row: 2 fields, header has 3")

    r = [list(x) for x in good_rows]
    r[7] = r[7][:] + ["0.9"]
    bad("ragged_row_extra.csv", rows_csv(r), "8", "4", "ragged row: 4 fields, header has 3")

    r = [list(x) for x in good_rows]
    r[3][2] = "0.4x3"
    bad("non_numeric.csv", rows_csv(r), "4", "3", "non-numeric cell '0.4x3'")

    r = [list(x) for x in good_rows]
    r[4][1] = ""
    bad("empty_cell.csv", rows_csv(r), "5", "2", "empty cell")

    r = [list(x) for x in good_rows]
    r[5][1] = "NaN"
    bad("nan.csv", rows_csv(r), "6", "2", "NaN is not a finite number")

    r = [list(x) for x in good_rows]
    r[9][2] = "inf"
    bad("inf.csv", rows_csv(r), "10", "3", "inf is not a finite number")

    il = [["wavelength_nm", "lamp"]] + [[str(x), "10"] for x in range(380, 781, 10)]
    il[7][1] = "-0.5"
    bad("negative_illuminant.csv", rows_csv(il), "8", "2", "negative value -0.5 in an illuminant",
        kind="illuminant")

    r = [list(x) for x in good_rows]
    r[6][1] = "-0.3"
    bad("negative_reflectance_large.csv", rows_csv(r), "7", "2",
        "negative reflectance -0.3 (too large to be noise)")

    r = [list(x) for x in good_rows]
    r[4][0], r[5][0] = r[5][0], r[4][0]
    bad("unsorted_wavelengths.csv", rows_csv(r), "6", "1", "wavelength 410 after 420: not increasing")

    r = [list(x) for x in good_rows]
    r[5][0] = r[4][0]
    bad("duplicate_wavelengths.csv", rows_csv(r), "6", "1", "duplicate wavelength 410")

    bad("one_sample.csv", rows_csv(good_rows[:2]), "2", "", "one sample (fewer than two)")

    r = [list(x) for x in good_rows] + [["1200", "0.2", "0.4"]]
    bad("wavelength_1200nm.csv", rows_csv(r), str(len(r)), "1",
        "wavelength 1200 nm outside 300-1000 nm")

    r = [list(x) for x in good_rows]
    r.insert(1, ["250", "0.2", "0.4"])
    bad("wavelength_250nm.csv", rows_csv(r), "2", "1", "wavelength 250 nm outside 300-1000 nm")

    r = [["wavelength_nm", "a", "b", "a"]] + [x + ["0.6"] for x in good_rows[1:]]
    bad("duplicate_names.csv", rows_csv(r), "1", "4", "duplicate spectrum name 'a' (columns 2 and 4)")

    hole = [["wavelength_nm", "a"]] + [[str(x), "0.2"] for x in range(380, 781, 10) if not (500 < x < 530)]
    bad("hole_30nm.csv", rows_csv(hole), str(1 + [int(x[0]) for x in hole[1:]].index(530) + 1), "1",
        "30 nm hole 500-530 nm (> 20 nm)")

    bad("no_wavelength_column.csv", rows_csv([["a", "b"], ["x", "0.2"], ["y", "0.3"]]), "1|2", "",
        "no wavelength column or wavelength headers")

    r = [list(x) for x in good_rows]
    r[0][0] = "wavelength_nm"
    r[12][0] = "490.0.1"
    bad("bad_wavelength.csv", rows_csv(r), "13", "1", "wavelength '490.0.1' is not a number")

    # Long format with a bad header wavelength.
    long_rows = [["name"] + [str(x) for x in range(400, 701, 10)]]
    long_rows += [["tile 1"] + ["0.3"] * 31, ["tile 2"] + ["0.5"] * 31]
    lr = [list(x) for x in long_rows]
    lr[0][5] = "44O"  # letter O instead of zero
    bad("long_bad_header.csv", rows_csv(lr, "\r\n"), "1", "6", "header '44O' is not a wavelength")
    lr = [list(x) for x in long_rows]
    lr[2] = lr[2][:20]
    bad("long_ragged.csv", rows_csv(lr, "\r\n"), "3", "", "ragged row: 20 fields, header has 32")

    # JSON errors.
    bad("json_syntax.json", b'{"name": "a",\n "wavelengths_nm": [400, 500],\n "values": [0.1 0.2]}\n',
        "3", "17", "JSON syntax: expected ',' or ']' before '0.2'")
    bad("json_truncated.json", b'{"spectra": [{"name": "a", "wavelengths_nm": [400, 500],\n "values": [0.1, 0.2]}\n',
        "2|3", "", "JSON syntax: unexpected end of input (missing ']' and '}')")
    bad("json_length_mismatch.json",
        b'{"name": "a",\n "wavelengths_nm": [400, 450, 500, 550, 600],\n "values": [0.1, 0.2, 0.3, 0.4]}\n',
        "3", "", "'values' has 4 entries but 'wavelengths_nm' has 5")
    bad("json_nan.json",
        b'{"name": "a",\n "wavelengths_nm": [400, 450, 500],\n "values": [0.1, NaN, 0.3]}\n',
        "3", "18", "NaN is not a finite number")
    bad("json_string_value.json",
        b'{"name": "a",\n "wavelengths_nm": [400, 450, 500],\n "values": [0.1, "0.2", 0.3]}\n',
        "3", "18", "value is a string, not a number")
    bad("json_duplicate_names.json",
        b'{"spectra": [\n {"name": "a", "wavelengths_nm": [400, 500], "values": [0.1, 0.2]},\n'
        b' {"name": "a", "wavelengths_nm": [400, 500], "values": [0.3, 0.4]}\n]}\n',
        "3", "", "duplicate spectrum name 'a'")
    bad("json_wrong_kind.json",
        b'{"name": "lamp", "kind": "illuminant", "wavelengths_nm": [400, 500], "values": [1, 2]}\n',
        "1", "", "kind 'illuminant' but a reflectance was asked for")
    bad("json_missing_values.json", b'{"name": "a", "wavelengths_nm": [400, 500]}\n', "1", "",
        "missing 'values'")

    # CGATS errors.
    cg = ["CGATS.17", 'ORIGINATOR "fixture"', "NUMBER_OF_FIELDS 4", "BEGIN_DATA_FORMAT",
          "SAMPLE_ID SAMPLE_NAME SPECTRAL_NM400 SPECTRAL_NM410", "END_DATA_FORMAT",
          "NUMBER_OF_SETS 3", "BEGIN_DATA", '1 "A1" 0.1 0.2', '2 "A2" 0.3 0.4']
    bad("cgats_truncated.txt", text(cg), "8|10|11", "", "missing END_DATA (truncated file)")
    bad("cgats_set_count.txt", text(cg + ["END_DATA"]), "7|11", "",
        "NUMBER_OF_SETS says 3, the data has 2")
    cg2 = list(cg[:8]) + ['1 "A1" 0.1 0.2', '2 "A2" 0.3', '3 "A3" 0.5 0.6', "END_DATA"]
    bad("cgats_ragged.txt", text(cg2), "10", "", "data set has 3 values, format has 4 fields")
    cg3 = list(cg[:8]) + ['1 "A1" 0.1 0.2', '2 "A2" 0.3 x0.4', '3 "A3" 0.5 0.6', "END_DATA"]
    bad("cgats_non_numeric.txt", text(cg3), "10", "4", "non-numeric value 'x0.4'")
    cg4 = ["CGATS.17", "NUMBER_OF_FIELDS 3", "BEGIN_DATA_FORMAT", "SAMPLE_ID XYZ_X XYZ_Y",
           "END_DATA_FORMAT", "NUMBER_OF_SETS 1", "BEGIN_DATA", "1 20.1 21.3", "END_DATA"]
    bad("cgats_no_spectral_fields.txt", text(cg4), "3|4", "", "no spectral fields in BEGIN_DATA_FORMAT")

    # Binary garbage and invalid UTF-8.
    bad("binary.csv", bytes(range(256)) * 4, "", "", "not UTF-8 text")
    bad("invalid_utf8.csv", b"wavelength_nm,caf\xe9\n400,0.1\n500,0.2\n", "1", "", "invalid UTF-8")

    return files, expected


def write_atomic(path: Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix="." + path.name + ".", suffix=".tmp")
    with os.fdopen(fd, "wb") as f:
        f.write(data)
    os.replace(tmp, path)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, default=REPO_ROOT / "tests" / "data" / "ingest")
    ap.add_argument("--check-only", action="store_true", help="compare with the files on disk")
    args = ap.parse_args(argv)

    files, expected = build()
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(expected[0]), lineterminator="\n")
    w.writeheader()
    w.writerows(expected)
    files["EXPECTED.csv"] = buf.getvalue().encode("utf-8")

    differing = 0
    for rel, data in sorted(files.items()):
        target = args.out / rel
        if args.check_only:
            if not (target.is_file() and target.read_bytes() == data):
                differing += 1
                print(f"DIFFERS {rel}")
        else:
            write_atomic(target, data)
            print(f"wrote {rel:48} {len(data):>8} B")
    if args.check_only:
        print(f"{len(files) - differing} of {len(files)} fixture files match")
        return 1 if differing else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
