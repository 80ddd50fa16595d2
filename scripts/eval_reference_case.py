"""Independent reference for sharp-basis's evaluation (crates/basis/tests/evaluate_reference.rs).

A small analytic case that Rust and Python both build from formulas (no data files):
grid 400:700:5 (61 samples), a Planckian light at 2856 K, three smooth reflectances, and a
3-vector sharp basis Q~ = Q T with Q = normalised box functions over samples 0-19, 20-39,
40-60 and a fixed non-orthogonal T. It computes with colour-science 0.4.7:

  exact one bounce    XYZ of E*S_j        (CIE 1931 2 deg CMFs sampled every 5 nm,
                                           k = 100 / sum(ybar * E): the light's white Y = 100)
  sharp one bounce    XYZ of Q~ (e~ * s~_j),            e~ = pinv(Q~) E, s~ = pinv(Q~) S
  two bounces         E*S_j*S_k and Q~ (e~ * s~_j * s~_k) for all pairs j <= k
  Lab                 relative to the light's white; dE00 = colour.delta_E(method="CIE 2000")

and prints median / p99 (numpy linear percentile) / max of each, which the Rust test asserts.
Run: /work/main/.venv/bin/python scripts/eval_reference_case.py
"""

import colour
import numpy as np

wl = np.arange(400, 701, 5, dtype=float)
n = wl.size


def planck(lam_nm, t):
    c2 = 1.4388e-2
    lam = lam_nm * 1e-9
    return lam**-5 / (np.exp(c2 / (lam * t)) - 1.0)


light = planck(wl, 2856.0) / planck(560.0, 2856.0)
mats = np.array(
    [
        0.2 + 0.6 * np.exp(-(((wl - 450.0) / 30.0) ** 2)),
        0.1 + 0.7 / (1.0 + np.exp(-(wl - 600.0) / 15.0)),
        0.5 + 0.3 * np.sin(wl / 40.0),
    ]
)

q = np.zeros((n, 3))
for c, (a, b) in enumerate([(0, 20), (20, 40), (40, 61)]):
    q[a:b, c] = 1.0 / np.sqrt(b - a)
t = np.array([[1.0, 0.2, 0.0], [0.0, 1.0, 0.1], [0.05, 0.0, 1.0]])
basis = q @ t
pinv = np.linalg.pinv(basis)

cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
cmf = np.array([cmfs[w] for w in wl])  # n x 3, the 1 nm table sampled at the grid
k = 100.0 / np.sum(cmf[:, 1] * light)


def xyz(signal):
    return k * signal @ cmf


white = xyz(light)
white_xy = colour.XYZ_to_xy(white / 100.0)


def lab(x):
    return colour.XYZ_to_Lab(x / 100.0, white_xy)


e_c = pinv @ light
s_c = mats @ pinv.T
one = [
    colour.delta_E(lab(xyz(basis @ (e_c * s_c[j]))), lab(xyz(light * mats[j])), method="CIE 2000")
    for j in range(3)
]
pairs = [(j, kk) for j in range(3) for kk in range(j, 3)]
two = [
    colour.delta_E(
        lab(xyz(basis @ (e_c * s_c[j] * s_c[kk]))), lab(xyz(light * mats[j] * mats[kk])), method="CIE 2000"
    )
    for j, kk in pairs
]
for name, v in [("one", one), ("two", two)]:
    v = np.array(v)
    print(name, "values", repr(v.tolist()))
    print(name, "median %.12f p99 %.12f max %.12f" % (np.median(v), np.percentile(v, 99), v.max()))
