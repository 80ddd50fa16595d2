#!/usr/bin/env python3
"""Peer comparison: the measured Cornell box rendered by Mitsuba 3 and by sharp.

Builds the scene of a sharp scene file (default config/scenes/cornell_box.toml) in Mitsuba 3:
the same OBJ (split per material, fanned into triangles exactly as sharp's loader does), the
same pinhole camera, two-sided Lambertian BSDFs whose reflectances are the measured spectra of
the scene's CSV as Mitsuba `spectrum` wavelength:value pairs, a one-sided area light with the
chosen light spectrum normalised like sharp's scene loader, the `path` integrator with the same
max depth, a box pixel filter and an independent sampler.

For every light it then
  1. renders sharp's spectral reference (`sharp render --carrier spectral`, high spp, seed 1),
  2. renders sharp spectral and sharp RGB at --spp (seed 2) and records their s/spp,
  3. renders every Mitsuba variant (scalar_spectral, scalar_rgb, llvm_ad_rgb if it works) at the
     spp that makes its time equal to sharp's spectral render time (equal-time comparison),
  4. converts everything to CIE XYZ and reports per-pixel CIEDE2000 against the reference
     (median / p99 / max over pixels that do not see the light), plus dE00 of 16 x 16 pixel
     block means (noise averaged out, so mostly colour bias).

Colour spaces: sharp's EXR is linear sRGB (Rec. 709 primaries, D65 white, `--space
srgb-linear`), converted back to XYZ with the RP 177 matrix from colour-science (the same
derivation sharp uses). Mitsuba renders with `pixel_format = xyz`: in spectral variants that is
its own CIE 1931 integration of the spectral samples; in RGB variants it is Mitsuba's linear
sRGB converted by Mitsuba's sRGB->XYZ matrix.

Not part of CI: it needs the separate venv of scripts/requirements-mitsuba.txt, e.g.
    python3 -m venv .venv-mitsuba
    .venv-mitsuba/bin/pip install -r scripts/requirements-mitsuba.txt
    .venv-mitsuba/bin/python scripts/mitsuba_compare.py --lights d65,a --size 512x512 --spp 8
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import re
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent

# sharp's library names -> bundled files (crates/spectra/src/library.rs embeds the same files).
REFLECTANCE_SETS = {
    "colorchecker24": "spectra/reflectances/colorchecker24.csv",
    "munsell1269": "spectra/reflectances/munsell1269.csv",
    "cie224-r99": "spectra/reflectances/cie224_r99.csv",
    "cie13.3-tcs": "spectra/reflectances/cie133_tcs.csv",
    "cornell-box": "spectra/reflectances/cornell_box.csv",
}
ILLUMINANT_DIR = REPO / "spectra" / "illuminants"
OBSERVER_CSV = REPO / "spectra" / "observers" / "cie1931_2deg.csv"
# sharp's default grid (no bundle given): 400:700:5.
GRID = np.arange(400.0, 700.0 + 1e-9, 5.0)


class PeerError(Exception):
    """A problem with the inputs, reported without a traceback."""


# ----------------------------------------------------------------------------- spectra

def read_wide_csv(path: Path) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Reads a wide CSV (`wavelength_nm,<name>,...`) into name -> (wavelengths, values)."""
    try:
        lines = [l.strip() for l in path.read_text().splitlines() if l.strip() and not l.startswith("#")]
    except OSError as e:
        raise PeerError(f"{path}: cannot read: {e}") from e
    header = [h.strip() for h in lines[0].split(",")]
    rows = []
    for i, l in enumerate(lines[1:], start=2):
        try:
            rows.append([float(v) for v in l.split(",")])
        except ValueError as e:
            raise PeerError(f"{path}:{i}: not a number: {e}") from e
    a = np.array(rows)
    return {name: (a[:, 0], a[:, k]) for k, name in enumerate(header) if k > 0}


def read_observer() -> tuple[np.ndarray, np.ndarray]:
    """CIE 1931 2 degree CMFs at 1 nm (360-830): wavelengths, (3, n) array."""
    d = read_wide_csv(OBSERVER_CSV)
    wl = d["x_bar"][0]
    return wl, np.stack([d["x_bar"][1], d["y_bar"][1], d["z_bar"][1]])


def illuminant(name: str, scene_dir: Path) -> tuple[np.ndarray, np.ndarray]:
    """A light spectrum: a file next to the scene, else a bundled illuminant (case-insensitive)."""
    p = scene_dir / name
    if p.is_file():
        d = read_wide_csv(p)
        return next(iter(d.values()))
    for f in ILLUMINANT_DIR.glob("*.csv"):
        if f.stem.lower() == name.lower():
            return next(iter(read_wide_csv(f).values()))
    raise PeerError(f"light '{name}': not a file next to the scene nor a bundled illuminant")


def light_on_grid(sources: list[str], luminance: float, scene_dir: Path, cmf_wl, cmf) -> np.ndarray:
    """The light as sharp's scene loader builds it (scene_file.rs): every source on the grid,
    divided by its own Y (k = 1 / sum ybar on the grid), averaged, scaled to Y = luminance.
    The bundled lights are at 5 nm or coarser, where sharp's resampling is exact at the grid
    points (5 nm) or linear (the 4-point measured light), so np.interp reproduces it."""
    ybar = np.interp(GRID, cmf_wl, cmf[1])
    y_of = lambda v: float(np.sum(v * ybar) / np.sum(ybar))
    total = np.zeros_like(GRID)
    for s in sources:
        wl, v = illuminant(s, scene_dir)
        g = np.interp(GRID, wl, v)
        total += g / y_of(g) / len(sources)
    return total * (luminance / y_of(total))


def mitsuba_luminance(wl: np.ndarray, v: np.ndarray, cmf_wl, cmf) -> float:
    """Y of a piecewise-linear spectrum (zero outside its range) as Mitsuba computes it:
    integral of L ybar over 360-830 nm divided by the integral of ybar over 360-830 nm."""
    fine = np.arange(360.0, 830.0 + 1e-9, 0.1)
    lf = np.interp(fine, wl, v, left=0.0, right=0.0)
    yf = np.interp(fine, cmf_wl, cmf[1])
    return float(np.trapezoid(lf * yf, fine) / np.trapezoid(yf, fine))


# ----------------------------------------------------------------------------- geometry

def read_obj_by_material(path: Path) -> dict[str, list[tuple[np.ndarray, np.ndarray, np.ndarray]]]:
    """Faces of an OBJ grouped by `usemtl` name, fanned into triangles (sharp's obj.rs does the
    same fan and also drops zero-area triangles)."""
    verts: list[list[float]] = []
    out: dict[str, list] = {}
    material = ""
    try:
        text = path.read_text()
    except OSError as e:
        raise PeerError(f"{path}: cannot read: {e}") from e
    for ln, line in enumerate(text.splitlines(), start=1):
        parts = line.split("#", 1)[0].split()
        if not parts:
            continue
        if parts[0] == "v":
            try:
                verts.append([float(x) for x in parts[1:4]])
            except ValueError as e:
                raise PeerError(f"{path}:{ln}: bad vertex: {e}") from e
        elif parts[0] == "usemtl":
            material = parts[1] if len(parts) > 1 else ""
        elif parts[0] == "f":
            idx = []
            for tok in parts[1:]:
                i = int(tok.split("/")[0])
                idx.append(i - 1 if i > 0 else len(verts) + i)
            p = [np.array(verts[i]) for i in idx]
            for j in range(1, len(p) - 1):
                a, b, c = p[0], p[j], p[j + 1]
                if np.linalg.norm(np.cross(b - a, c - a)) > 0.0:
                    out.setdefault(material, []).append((a, b, c))
    if not out:
        raise PeerError(f"{path}: no faces")
    return out


def write_obj(path: Path, tris) -> None:
    """Writes triangles as an OBJ without shared vertices (face normals come from the winding)."""
    lines = []
    for a, b, c in tris:
        for p in (a, b, c):
            lines.append(f"v {p[0]:.6f} {p[1]:.6f} {p[2]:.6f}")
    for k in range(len(tris)):
        lines.append(f"f {3 * k + 1} {3 * k + 2} {3 * k + 3}")
    path.write_text("\n".join(lines) + "\n")


def camera_rays(cam: dict, w: int, h: int, sub: int):
    """Ray directions of sharp's pinhole camera (camera.rs) at sub x sub points per pixel."""
    pos = np.array(cam["position"], float)
    fwd = np.array(cam["look_at"], float) - pos
    fwd /= np.linalg.norm(fwd)
    right = np.cross(fwd, np.array(cam.get("up", [0, 1, 0]), float))
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    t = math.tan(math.radians(cam["vfov_deg"]) / 2)
    o = (np.arange(sub) + 0.5) / sub
    xs = (np.arange(w)[:, None] + o[None, :]).ravel()
    ys = (np.arange(h)[:, None] + o[None, :]).ravel()
    sx, sy = np.meshgrid(xs, ys)
    px = (2 * sx / w - 1) * t * (w / h)
    py = (1 - 2 * sy / h) * t
    d = fwd[None, None, :] + right[None, None, :] * px[..., None] + up[None, None, :] * py[..., None]
    return pos, d


def light_mask(cam: dict, light_tris, w: int, h: int, sub: int = 4) -> np.ndarray:
    """Pixels where more than half the camera rays hit the light directly (sharp's light_mask
    rule, computed here from the geometry: nothing occludes the Cornell box light from the
    camera). Ray/triangle tests against the light's triangles."""
    pos, d = camera_rays(cam, w, h, sub)
    hit = np.zeros(d.shape[:2], bool)
    for a, b, c in light_tris:
        e1, e2 = b - a, c - a
        pv = np.cross(d, e2)
        det = pv @ e1
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / det
            tv = pos - a
            u = (pv @ tv) * inv
            qv = np.cross(tv, e1)
            v = (d @ qv) * inv
            tt = (qv @ e2) * inv
        hit |= (u >= 0) & (v >= 0) & (u + v <= 1) & (tt > 0) & np.isfinite(inv)
    frac = hit.reshape(h, sub, w, sub).mean(axis=(1, 3))
    return frac > 0.5


# ----------------------------------------------------------------------------- colour

def srgb_to_xyz_matrix() -> np.ndarray:
    import colour

    return np.array(colour.RGB_COLOURSPACES["sRGB"].matrix_RGB_to_XYZ)


def reference_white(ref_xyz: np.ndarray, mask: np.ndarray, light_xyz: np.ndarray) -> np.ndarray:
    """sharp's compare.rs rule: the light's chromaticity at the luminance of the 99th percentile
    of the reference's non-light pixels."""
    ys = np.sort(ref_xyz[..., 1][~mask])
    y = float(ys[min(int(len(ys) * 0.99), len(ys) - 1)])
    y = y if y > 0 else 1.0
    return light_xyz * (y / light_xyz[1])


def lab(xyz: np.ndarray, white: np.ndarray) -> np.ndarray:
    import colour

    xy = white[:2] / white.sum()
    return colour.XYZ_to_Lab(xyz / white[1], illuminant=xy)


def de_stats(ref_xyz, test_xyz, mask, white) -> dict:
    """CIEDE2000 per pixel (light pixels excluded): median, p99 (nearest rank), max; and the
    same over 16 x 16 block means (blocks touching the light excluded)."""
    import colour

    de = colour.delta_E(lab(ref_xyz, white), lab(test_xyz, white), method="CIE 2000")
    v = np.sort(de[~mask & np.isfinite(de)])

    def ranks(v):
        if len(v) == 0:
            return {"median": float("nan"), "p99": float("nan"), "max": float("nan")}
        r = lambda q: float(v[min(max(math.ceil(q * len(v)), 1), len(v)) - 1])
        return {"median": r(0.5), "p99": r(0.99), "max": float(v[-1])}

    out = ranks(v)
    h, w = mask.shape
    b = 16
    if h % b == 0 and w % b == 0:
        blk = lambda a: a.reshape(h // b, b, w // b, b, -1).mean(axis=(1, 3))
        bm = mask.reshape(h // b, b, w // b, b).any(axis=(1, 3))
        dbl = colour.delta_E(lab(blk(ref_xyz), white), lab(blk(test_xyz), white), method="CIE 2000")
        out["blocks16"] = ranks(np.sort(dbl[~bm]))
    # dE00 of region means of the three walls (fractions of the image; the camera is fixed by
    # the scene file): colour bias with the noise averaged out.
    regions = {"red_wall": (0.31, 0.62, 0.016, 0.11), "green_wall": (0.31, 0.62, 0.89, 0.984),
               "back_wall": (0.23, 0.39, 0.39, 0.61)}
    out["walls"] = {}
    for name, (r0, r1, c0, c1) in regions.items():
        sl = (slice(int(r0 * h), int(r1 * h)), slice(int(c0 * w), int(c1 * w)))
        a = ref_xyz[sl].reshape(-1, 3).mean(axis=0)
        t = test_xyz[sl].reshape(-1, 3).mean(axis=0)
        out["walls"][name] = float(colour.delta_E(lab(a, white), lab(t, white), method="CIE 2000"))
    out["mean_y_ratio"] = float(test_xyz[..., 1][~mask].mean() / ref_xyz[..., 1][~mask].mean())
    return out


def read_exr_rgb(path: Path) -> np.ndarray:
    """The R, G, B channels of an EXR as an (h, w, 3) float array."""
    import OpenEXR

    with OpenEXR.File(str(path)) as f:
        ch = f.channels()
        if "RGB" in ch:
            return np.asarray(ch["RGB"].pixels, dtype=np.float64)[..., :3]
        return np.stack([np.asarray(ch[c].pixels, dtype=np.float64) for c in "RGB"], axis=-1)


# ----------------------------------------------------------------------------- sharp

def run_sharp(sharp: Path, scene: Path, carrier: str, light: str, spp: int, size, depth: int, seed: int, out: Path):
    """Runs `sharp render` and returns (seconds, s/spp, command) from its report line."""
    cmd = [str(sharp), "render", str(scene), "--carrier", carrier, "--light", light, "--spp", str(spp),
           "--size", f"{size[0]}x{size[1]}", "--max-depth", str(depth), "--seed", str(seed), "--out", str(out)]
    print("  $", " ".join(cmd), flush=True)
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise PeerError(f"sharp render failed ({r.returncode}):\n{r.stderr}")
    m = re.search(r"\| ([0-9.]+) s \(([0-9.]+) s/spp\)", r.stdout)
    if not m:
        raise PeerError(f"cannot parse sharp's report: {r.stdout}")
    return float(m.group(1)), float(m.group(2)), " ".join(cmd)


# ----------------------------------------------------------------------------- mitsuba

def spectrum_pairs(wl, v) -> dict:
    return {"type": "spectrum", "value": [(float(a), float(b)) for a, b in zip(wl, v)]}


def mitsuba_scene(mi, scene_toml: dict, scene_dir: Path, mesh_dir: Path, light_wl, light_v,
                  size, depth: int, rr_depth: int | None = None):
    """The scene dict for the current Mitsuba variant."""
    cam = scene_toml["camera"]
    integrator = {"type": "path", "max_depth": depth}
    if rr_depth is not None:
        integrator["rr_depth"] = rr_depth
    d = {
        "type": "scene",
        "integrator": integrator,
        "sensor": {
            "type": "perspective",
            "fov": float(cam["vfov_deg"]),
            "fov_axis": "y",
            "to_world": mi.ScalarTransform4f().look_at(
                origin=cam["position"], target=cam["look_at"], up=cam.get("up", [0, 1, 0])),
            "sampler": {"type": "independent"},
            "film": {"type": "hdrfilm", "width": size[0], "height": size[1],
                     "pixel_format": "xyz", "rfilter": {"type": "box"}},
        },
    }
    obj = scene_dir / scene_toml["obj"]
    groups = read_obj_by_material(obj)
    materials = scene_toml["materials"]
    black = {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": {"type": "spectrum", "value": 0.0}}}
    for mat, tris in groups.items():
        name = scene_toml.get("objects", {}).get(mat, mat)
        spec = materials.get(name)
        if spec is None:
            raise PeerError(f"{obj}: material '{name}' is not in the scene file")
        f = mesh_dir / f"{name}.obj"
        write_obj(f, tris)
        shape = {"type": "obj", "filename": str(f), "face_normals": True}
        if "reflectance" in spec:
            r = spec["reflectance"]
            if isinstance(r, (int, float)):
                refl = {"type": "spectrum", "value": float(r)}
            else:
                path = scene_dir / r["set"]
                csv = path if path.is_file() else REPO / REFLECTANCE_SETS.get(r["set"].lower(), r["set"])
                table = {k.lower(): v for k, v in read_wide_csv(csv).items()}
                if r["name"].lower() not in table:
                    raise PeerError(f"material '{name}': no spectrum '{r['name']}' in {csv}")
                refl = spectrum_pairs(*table[r["name"].lower()])
            # sharp's surfaces are two-sided (the OBJ winding is not consistent).
            shape["bsdf"] = {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": refl}}
        elif spec.get("emission") == "light":
            shape["bsdf"] = black
        else:
            raise PeerError(f"material '{name}': only reflectance and emission materials are supported here")
        if spec.get("emission") == "light":
            shape["emitter"] = {"type": "area", "radiance": spectrum_pairs(light_wl, light_v)}
        d[f"shape_{name}"] = shape
    return mi.load_dict(d)


def mitsuba_render(mi, scene, spp: int, seed: int) -> tuple[np.ndarray, float]:
    import drjit as dr

    t0 = time.perf_counter()
    img = mi.render(scene, spp=spp, seed=seed)
    a = np.array(img, dtype=np.float64)  # forces evaluation of JIT variants
    dr.sync_thread()
    return a[..., :3], time.perf_counter() - t0


# ----------------------------------------------------------------------------- main

def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scene", type=Path, default=REPO / "config/scenes/cornell_box.toml")
    ap.add_argument("--sharp", type=Path, default=REPO / "target/release/sharp")
    ap.add_argument("--lights", default="d65,a", help="comma-separated light choices of the scene")
    ap.add_argument("--size", default="512x512")
    ap.add_argument("--spp", type=int, default=8, help="spp of sharp's spectral and RGB timing renders")
    ap.add_argument("--ref-spp", type=int, default=256, help="spp of sharp's spectral reference")
    ap.add_argument("--max-depth", type=int, default=6)
    ap.add_argument("--variants", default="scalar_spectral,scalar_rgb,llvm_ad_rgb")
    ap.add_argument("--calibration-spp", type=int, default=2, help="spp of Mitsuba's timing pre-render")
    ap.add_argument("--out-dir", type=Path, default=REPO / "out/peer")
    ap.add_argument("--json", type=Path, help="write all results here (default OUT_DIR/results.json)")
    ap.add_argument("--mitsuba-rr-depth", type=int, default=None,
                    help="Mitsuba's rr_depth (default: Mitsuba's own, 5; sharp starts roulette at the "
                         "third bounce, which is rr_depth 3)")
    ap.add_argument("--repeats", type=int, default=1,
                    help="timed renders per renderer/variant; the fastest counts (the machine is shared)")
    ap.add_argument("--reuse-ref", action="store_true", help="reuse an existing reference EXR")
    ap.add_argument("--converged-spp", type=int, default=0,
                    help="also render every Mitsuba variant at this spp (a low-noise check of colour bias)")
    args = ap.parse_args()

    import warnings

    warnings.filterwarnings("ignore", message=".*related API features are not available.*")
    import colour
    import mitsuba as mi

    w, h = (int(x) for x in args.size.lower().split("x"))
    scene_path = args.scene.resolve()
    scene_dir = scene_path.parent
    try:
        scene_toml = tomllib.loads(scene_path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise PeerError(f"{scene_path}: {e}") from e
    if not args.sharp.is_file():
        raise PeerError(f"{args.sharp}: no sharp binary (cargo build --release -p sharp-cli)")
    out = args.out_dir
    out.mkdir(parents=True, exist_ok=True)
    mesh_dir = out / "meshes"
    mesh_dir.mkdir(exist_ok=True)
    cmf_wl, cmf = read_observer()
    m_rgb2xyz = srgb_to_xyz_matrix()
    light_tris = read_obj_by_material(scene_dir / scene_toml["obj"]).get("light", [])
    mask = light_mask(scene_toml["camera"], light_tris, w, h)
    uptime = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"load: {uptime}", flush=True)

    results = {
        "scene": str(scene_path.relative_to(REPO)) if scene_path.is_relative_to(REPO) else str(scene_path),
        "size": [w, h], "max_depth": args.max_depth, "spp": args.spp, "ref_spp": args.ref_spp, "repeats": args.repeats,
        "mitsuba_rr_depth": args.mitsuba_rr_depth,
        "versions": {"mitsuba": mi.__version__, "colour-science": colour.__version__, "numpy": np.__version__,
                     "python": platform.python_version(),
                     "sharp": subprocess.run([str(args.sharp), "--version"], capture_output=True, text=True).stdout.strip()},
        "cpu": {"cores": os.cpu_count(), "model": _cpu_model()},
        "load_start": uptime, "command": " ".join([Path(sys.executable).name] + sys.argv), "lights": [],
    }
    choices = {k.lower(): v for k, v in scene_toml["light"]["choices"].items()}
    variants = [v for v in args.variants.split(",") if v]
    for light in [l.strip().lower() for l in args.lights.split(",") if l.strip()]:
        sources = choices.get(light, [light])
        lg = light_on_grid(sources, scene_toml["light"]["luminance"], scene_dir, cmf_wl, cmf)
        # The same light values, scaled so Mitsuba's own Y (over its 360-830 nm CMF integral) is
        # the luminance sharp uses; the light is zero outside 400-700 nm in both renderers.
        lm = lg * (scene_toml["light"]["luminance"] / mitsuba_luminance(GRID, lg, cmf_wl, cmf))
        cg = np.stack([np.interp(GRID, cmf_wl, c) for c in cmf])
        light_xyz = cg @ lg / cg[1].sum()
        print(f"light {light} ({'+'.join(sources)}): sharp Y {light_xyz[1]:.4f}; Mitsuba scale {lm.sum() / lg.sum():.5f}", flush=True)
        entry = {"light": light, "sources": sources, "mitsuba_light_scale": float(lm.sum() / lg.sum()), "renders": []}

        ref_path = out / f"ref_{light}.exr"
        if not (args.reuse_ref and ref_path.is_file()):
            secs, _, cmd = run_sharp(args.sharp, scene_path, "spectral", light, args.ref_spp, (w, h), args.max_depth, 1, ref_path)
            entry["reference"] = {"command": cmd, "seconds": secs}
        ref = read_exr_rgb(ref_path) @ m_rgb2xyz.T
        white = reference_white(ref, mask, light_xyz)
        entry["white_xyz"] = white.tolist()

        def record(renderer, variant, spp, secs, xyz, extra=None):
            st = de_stats(ref, xyz, mask, white)
            r = {"renderer": renderer, "variant": variant, "spp": spp, "seconds": secs, "s_per_spp": secs / spp, "de00": st}
            if extra:
                r.update(extra)
            entry["renders"].append(r)
            b = st.get("blocks16", {})
            print(f"  {renderer:8} {variant:16} {spp:4d} spp {secs:8.2f} s {secs / spp:8.4f} s/spp | dE00 med {st['median']:.3f} "
                  f"p99 {st['p99']:.3f} max {st['max']:.2f} | blocks med {b.get('median', float('nan')):.3f} "
                  f"p99 {b.get('p99', float('nan')):.3f} | walls R/G/B " + "/".join(f"{v:.2f}" for v in st["walls"].values())
                  + f" | Y ratio {st['mean_y_ratio']:.4f}", flush=True)

        sharp_times = {}
        for carrier in ("spectral", "rgb"):
            p = out / f"sharp_{carrier}_{light}.exr"
            # Same seed every repeat: the image is identical, only the time varies.
            secs, _, cmd = min(run_sharp(args.sharp, scene_path, carrier, light, args.spp, (w, h), args.max_depth, 2, p)
                               for _ in range(max(1, args.repeats)))
            sharp_times[carrier] = secs
            record("sharp", carrier, args.spp, secs, read_exr_rgb(p) @ m_rgb2xyz.T, {"command": cmd})
        budget = sharp_times["spectral"]

        for variant in variants:
            try:
                mi.set_variant(variant)
            except Exception as e:  # noqa: BLE001 - a missing variant is reported, not fatal
                print(f"  mitsuba {variant}: unavailable ({e})", flush=True)
                entry["renders"].append({"renderer": "mitsuba", "variant": variant, "error": str(e)})
                continue
            jit = variant.startswith(("llvm", "cuda"))
            try:
                t0 = time.perf_counter()
                scene = mitsuba_scene(mi, scene_toml, scene_dir, mesh_dir, GRID, lm, (w, h), args.max_depth,
                                      args.mitsuba_rr_depth)
                load_s = time.perf_counter() - t0
                # Timing pre-render; JIT variants compile their kernels here (cached on disk by
                # Dr.Jit), so it is rendered twice and the second time counts.
                _, cal = mitsuba_render(mi, scene, args.calibration_spp * (2 if jit else 1), 11)
                if jit:
                    _, cal = mitsuba_render(mi, scene, args.calibration_spp * 2, 12)
                    cal_spp = args.calibration_spp * 2
                else:
                    cal_spp = args.calibration_spp
                spp_eq = max(1, round(budget / (cal / cal_spp)))
                warm = None
                if jit:
                    # The sample count is baked into the kernel: compile it for spp_eq first.
                    _, warm = mitsuba_render(mi, scene, spp_eq, 2)
                xyz, secs = mitsuba_render(mi, scene, spp_eq, 2)
                for _ in range(max(1, args.repeats) - 1):
                    secs = min(secs, mitsuba_render(mi, scene, spp_eq, 2)[1])
            except Exception as e:  # noqa: BLE001
                print(f"  mitsuba {variant}: failed ({e})", flush=True)
                entry["renders"].append({"renderer": "mitsuba", "variant": variant, "error": str(e)})
                continue
            record("mitsuba", variant, spp_eq, secs, xyz,
                   {"load_seconds": load_s, "calibration": {"spp": cal_spp, "seconds": cal}, "equal_time_to": budget,
                    "first_render_seconds": warm})
            np.save(out / f"mitsuba_{variant}_{light}_xyz.npy", xyz.astype(np.float32))
            if args.converged_spp > 0:
                xyz, secs = mitsuba_render(mi, scene, args.converged_spp, 3)
                record("mitsuba", variant + " (fixed spp)", args.converged_spp, secs, xyz)
        results["lights"].append(entry)

    results["load_end"] = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"load: {results['load_end']}", flush=True)
    jpath = args.json or out / "results.json"
    tmp = jpath.with_suffix(".tmp")
    tmp.write_text(json.dumps(results, indent=2) + "\n")
    tmp.replace(jpath)
    print(f"wrote {jpath}")
    return 0


def _cpu_model() -> str:
    try:
        for l in Path("/proc/cpuinfo").read_text().splitlines():
            if l.startswith("model name"):
                return l.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


if __name__ == "__main__":
    try:
        sys.exit(main())
    except PeerError as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(1)
