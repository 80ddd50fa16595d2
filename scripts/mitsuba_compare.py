#!/usr/bin/env python3
"""Render the measured Cornell box with Mitsuba 3 and compare with sharp's tracer.

Not part of CI. Needs `pip install mitsuba numpy` (Mitsuba 3.9; the llvm_ad_* variants also
need Debian's libllvm19). Builds the same scene as config/scenes/cornell_box.toml: the OBJ's
objects as separate meshes, the measured 4 nm reflectances and the light spectrum scaled to
luminance Y = 15 (k = 1 / sum(ybar), sharp's convention), pinhole camera from the OBJ header,
path tracer with max_depth 6. Prints seconds per sample per pixel for each variant and, given
sharp's spectral reference EXR (linear sRGB), the CIEDE2000 of Mitsuba's image against it.

    sharp render config/scenes/cornell_box.toml --carrier spectral --spp 256 --out ref.exr
    python scripts/mitsuba_compare.py --reference ref.exr --spp 16 --light measured
"""

import argparse
import csv
import os
import tempfile
import time

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
SPECTRA = os.path.join(ROOT, "spectra")
LIGHTS = {"measured": ["cornell-box-light"], "d65": ["D65"], "a": ["A"], "f2": ["F2"], "mix": ["D65", "A", "F2"]}


def read_wide_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    head, data = rows[0], np.array([[float(v) for v in r] for r in rows[1:] if r])
    return {name: (data[:, 0], data[:, i + 1]) for i, name in enumerate(head[1:])}


def light_spectrum(choice, wl):
    """The scene light on wavelengths wl, each part normalised to Y = 1, averaged, Y = 15."""
    cmf = read_wide_csv(os.path.join(SPECTRA, "observers", "cie1931_2deg.csv"))
    ybar = np.interp(wl, *cmf["y_bar"])
    total = np.zeros_like(wl)
    for name in LIGHTS[choice]:
        x, v = read_wide_csv(os.path.join(SPECTRA, "illuminants", name + ".csv"))[name]
        s = np.interp(wl, x, v)
        total += s / (np.sum(ybar * s) / np.sum(ybar))
    return total * 15.0 / (np.sum(ybar * total) / np.sum(ybar))


def split_obj(path, out_dir):
    """One OBJ per `o` object (Mitsuba loads one mesh per file); returns (file, usemtl)."""
    verts, objects, cur = [], [], None
    for line in open(path):
        t = line.split()
        if not t:
            continue
        if t[0] == "v":
            verts.append(line)
        elif t[0] == "o":
            cur = {"name": t[1], "mtl": "", "faces": []}
            objects.append(cur)
        elif t[0] == "usemtl":
            cur["mtl"] = t[1]
        elif t[0] == "f":
            cur["faces"].append([int(i.split("/")[0]) for i in t[1:]])
    out = []
    for o in objects:
        used = sorted({i for f in o["faces"] for i in f})
        remap = {old: new + 1 for new, old in enumerate(used)}
        p = os.path.join(out_dir, o["name"] + ".obj")
        with open(p, "w") as f:
            for i in used:
                f.write(verts[i - 1])
            for face in o["faces"]:
                f.write("f " + " ".join(str(remap[i]) for i in face) + "\n")
        out.append((p, o["mtl"]))
    return out


def scene_dict(mi, variant, light, size, spp, tmp):
    wl = np.arange(400.0, 701.0, 4.0)
    refl = read_wide_csv(os.path.join(SPECTRA, "reflectances", "cornell_box.csv"))
    e = light_spectrum(light, wl)

    def spectrum(values, x):
        if variant.endswith("rgb"):
            # Mitsuba's RGB variants take an RGB triple; use its own spectrum-to-RGB upsampling
            # of the tabulated spectrum (what a user of scalar_rgb gets from the same data).
            return {"type": "spectrum", "value": [(float(a), float(b)) for a, b in zip(x, values)]}
        return {"type": "spectrum", "value": [(float(a), float(b)) for a, b in zip(x, values)]}

    d = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 6},
        "sensor": {
            "type": "perspective",
            "fov": 39.3077,
            "fov_axis": "y",
            "to_world": mi.ScalarTransform4f().look_at(origin=[278, 273, -800], target=[278, 273, 0], up=[0, 1, 0]),
            "film": {"type": "hdrfilm", "width": size, "height": size, "rfilter": {"type": "box"}, "pixel_format": "rgb"},
            "sampler": {"type": "independent", "sample_count": spp},
        },
    }
    names = {"white": "cornell-white", "green": "cornell-green", "red": "cornell-red"}
    for k, (path, mtl) in enumerate(split_obj(os.path.join(SPECTRA, "cornell_box", "cornell_box.obj"), tmp)):
        shape = {"type": "obj", "filename": path, "face_normals": True}
        if mtl == "light":
            shape["emitter"] = {"type": "area", "radiance": spectrum(e, wl)}
            shape["bsdf"] = {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.0, 0.0, 0.0]}}
        else:
            x, v = refl[names[mtl]]
            shape["bsdf"] = {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": spectrum(v, x)}}
        d[f"shape{k}"] = shape
    return d


def read_exr(path):
    import mitsuba as mi
    return np.array(mi.Bitmap(path).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32, False))


SRGB_TO_XYZ = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]])


def light_white(choice):
    """XYZ of the scene light (Y = 1): sharp's Lab white has the light's chromaticity."""
    wl = np.arange(400.0, 701.0, 5.0)
    cmf = read_wide_csv(os.path.join(SPECTRA, "observers", "cie1931_2deg.csv"))
    e = light_spectrum(choice, wl)
    xyz = np.array([np.sum(np.interp(wl, *cmf[k]) * e) for k in ("x_bar", "y_bar", "z_bar")])
    return xyz / xyz[1]


def srgb_to_lab(rgb, white):
    xyz = rgb @ SRGB_TO_XYZ.T
    t = xyz / white
    f = np.where(t > (6 / 29) ** 3, np.cbrt(t), t / (3 * (6 / 29) ** 2) + 4 / 29)
    return np.stack([116 * f[..., 1] - 16, 500 * (f[..., 0] - f[..., 1]), 200 * (f[..., 1] - f[..., 2])], -1)


def delta_e_2000(lab1, lab2):
    """CIEDE2000 (Sharma, Wu, Dalal 2005), vectorised."""
    L1, a1, b1 = np.moveaxis(lab1, -1, 0)
    L2, a2, b2 = np.moveaxis(lab2, -1, 0)
    C1, C2 = np.hypot(a1, b1), np.hypot(a2, b2)
    Cm = (C1 + C2) / 2
    G = 0.5 * (1 - np.sqrt(Cm**7 / (Cm**7 + 25.0**7)))
    a1p, a2p = (1 + G) * a1, (1 + G) * a2
    C1p, C2p = np.hypot(a1p, b1), np.hypot(a2p, b2)
    h1p = np.degrees(np.arctan2(b1, a1p)) % 360
    h2p = np.degrees(np.arctan2(b2, a2p)) % 360
    dLp, dCp = L2 - L1, C2p - C1p
    dh = h2p - h1p
    dh = np.where(C1p * C2p == 0, 0, np.where(dh > 180, dh - 360, np.where(dh < -180, dh + 360, dh)))
    dHp = 2 * np.sqrt(C1p * C2p) * np.sin(np.radians(dh / 2))
    Lpm, Cpm = (L1 + L2) / 2, (C1p + C2p) / 2
    hs = h1p + h2p
    hpm = np.where(C1p * C2p == 0, hs, np.where(np.abs(h1p - h2p) <= 180, hs / 2, np.where(hs < 360, (hs + 360) / 2, (hs - 360) / 2)))
    T = 1 - 0.17 * np.cos(np.radians(hpm - 30)) + 0.24 * np.cos(np.radians(2 * hpm)) + 0.32 * np.cos(np.radians(3 * hpm + 6)) - 0.20 * np.cos(np.radians(4 * hpm - 63))
    dtheta = 30 * np.exp(-(((hpm - 275) / 25) ** 2))
    Rc = 2 * np.sqrt(Cpm**7 / (Cpm**7 + 25.0**7))
    Sl = 1 + 0.015 * (Lpm - 50) ** 2 / np.sqrt(20 + (Lpm - 50) ** 2)
    Sc, Sh = 1 + 0.045 * Cpm, 1 + 0.015 * Cpm * T
    Rt = -np.sin(np.radians(2 * dtheta)) * Rc
    return np.sqrt((dLp / Sl) ** 2 + (dCp / Sc) ** 2 + (dHp / Sh) ** 2 + Rt * (dCp / Sc) * (dHp / Sh))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--variants", default="scalar_rgb,scalar_spectral")
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--spp", type=int, default=16)
    ap.add_argument("--light", default="measured", choices=sorted(LIGHTS))
    ap.add_argument("--reference", help="sharp spectral render (EXR, linear sRGB) of the same size")
    ap.add_argument("--out-dir", default=".")
    a = ap.parse_args()
    import mitsuba as mi

    for variant in a.variants.split(","):
        mi.set_variant(variant)
        with tempfile.TemporaryDirectory() as tmp:
            scene = mi.load_dict(scene_dict(mi, variant, a.light, a.size, a.spp, tmp))
            t0 = time.perf_counter()
            img = mi.render(scene, spp=a.spp)
            if hasattr(img, "numpy"):
                img = img.numpy()
            secs = time.perf_counter() - t0
        img = np.array(img)[..., :3]
        out = os.path.join(a.out_dir, f"mitsuba_{variant}_{a.light}.exr")
        mi.Bitmap(img).write(out)
        line = f"{variant:<16} {a.size}x{a.size} {a.spp} spp: {secs:.2f} s, {secs / a.spp:.4f} s per sample per pixel -> {out}"
        if a.reference:
            ref = read_exr(a.reference)
            if ref.shape != img.shape:
                raise SystemExit(f"{a.reference}: reference is {ref.shape[1]}x{ref.shape[0]}, render is {a.size}x{a.size}")
            y = (ref @ SRGB_TO_XYZ.T)[..., 1]
            lamp = y > 0.5 * y.max()
            # sharp's convention: the light's chromaticity, L* = 100 at the p99 non-lamp luminance.
            white = light_white(a.light) * np.percentile(y[~lamp], 99)
            de = delta_e_2000(srgb_to_lab(ref, white), srgb_to_lab(img, white))[~lamp]
            line += f" | dE00 vs reference: median {np.median(de):.3f}, p99 {np.percentile(de, 99):.3f}, max {de.max():.3f}"
        print(line)


if __name__ == "__main__":
    main()
