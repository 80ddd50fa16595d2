//! A sharp scene file as Mitsuba 3 scenes (`sharp export mitsuba`).
//!
//! - `pass_k.xml` (k = 0 .. ceil(m / 3) - 1), for the `scalar_rgb` variant: every material's
//!   reflectance is the `rgb` triple of its sharp coefficients 3k..3k+2 (zero beyond m),
//!   textures are EXR bitmaps of those coefficients per texel loaded `raw` (no sRGB decode)
//!   with nearest-texel lookup, and the area light's radiance is the light's coefficients
//!   3k..3k+2. The film stores raw RGB (`pixel_format = rgb`, float32), so the rendered
//!   "RGB" is the three coefficients; `sharp combine` maps all passes to display colour.
//! - `spectral.xml`, for `scalar_spectral`: the same scene with the real spectra on the
//!   bundle's grid (wavelength:value pairs); a textured material becomes one shape per texel
//!   spectrum ([`crate::texels`]), since Mitsuba has no spectral textures. The light is scaled
//!   so Mitsuba's luminance (CIE 1931 over 360-830 nm, 0.1 nm steps of the piecewise-linear
//!   light, zero outside the grid) equals the scene's; the film writes CIE XYZ.
//!
//! Geometry, camera and integrator as `scripts/mitsuba_compare.py` built them before this
//! module replaced it: the scene's OBJ split per material (fanned into triangles exactly as
//! sharp's loader does), two-sided Lambertian BSDFs, a one-sided area light facing the
//! scene (sharp's emitter orientation), a pinhole `perspective` sensor with sharp's vertical
//! field of view, a box pixel filter, the `path` integrator with sharp's max depth.
//!
//! **Identical paths in every pass.** Each pass uses the same `independent` sampler seed and
//! sample count, and Russian roulette is off (`rr_depth = max_depth + 1`: Mitsuba starts
//! roulette only at depths above `rr_depth`, and no path gets there). What remains of
//! Mitsuba's path integrator consumes random numbers independently of colour: cosine
//! sampling of the diffuse BSDF, area sampling of the one emitter, and termination on a zero
//! throughput, which in a pass happens only where all three of a material's coefficients of
//! that pass are 0 (the light's black BSDF is black in every pass). The export warns for any
//! material that has such a pass, the one case where paths could diverge between passes.

use crate::PeerError;
use crate::texels::texel_pieces;
use crate::xml::{comment, escape, file_stem, num};
use rayon::prelude::*;
use sharp_bundle::Bundle;
use sharp_colour::Observer;
use sharp_spectra::Grid;
use sharp_trace::image_out::{RgbImage, exr_bytes};
use sharp_trace::math::Vec3;
use sharp_trace::mesh::Triangle;
use sharp_trace::scene::Surface;
use sharp_trace::scene_file::{LoadOptions, load_scene};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Settings of the exported scenes.
#[derive(Clone, Debug, PartialEq)]
pub struct MitsubaOptions {
    /// The scene's light choice (or a library illuminant / file); `None`: the scene default.
    pub light: Option<String>,
    /// Film width in pixels.
    pub width: u32,
    /// Film height in pixels.
    pub height: u32,
    /// Samples per pixel of the sampler (the comparison script overrides it per render).
    pub spp: u32,
    /// Longest path (Mitsuba `max_depth`, sharp `--max-depth`).
    pub max_depth: u32,
    /// Seed of the `independent` sampler, the same in every pass.
    pub seed: u32,
    /// Also write `spectral.xml` and its meshes (a textured scene's per-texel meshes are
    /// thousands of files; the passes of several bundles on one scene and light can share one
    /// spectral reference).
    pub spectral: bool,
}

impl Default for MitsubaOptions {
    /// 256 x 256, 16 spp, max depth 6 (sharp render's default), seed 0.
    fn default() -> Self {
        MitsubaOptions {
            light: None,
            width: 256,
            height: 256,
            spp: 16,
            max_depth: 6,
            seed: 0,
            spectral: true,
        }
    }
}

/// The exported files (paths relative to the output directory) and what to tell the user.
#[derive(Clone, Debug)]
pub struct MitsubaExport {
    /// (relative path, bytes), scene files last.
    pub files: Vec<(PathBuf, Vec<u8>)>,
    /// Number of RGB passes, `ceil(m / 3)`.
    pub passes: usize,
    /// Warnings (coefficients outside the RGB range, passes with zero triples).
    pub warnings: Vec<String>,
    /// The factor applied to the light spectrum in `spectral.xml` (Mitsuba luminance ->
    /// the scene's).
    pub spectral_light_scale: f64,
    /// The light choice the scene loader resolved.
    pub light: String,
    /// Every file the scene was read from (scene file, OBJ, MTL, spectrum files): no output
    /// may be one of them.
    pub scene_files: Vec<PathBuf>,
}

/// Mitsuba's luminance of a light sampled on `grid`: the light piecewise linear between the
/// grid's samples and zero outside, integrated against CIE 1931 y-bar (1 nm table, linear
/// between) in 0.1 nm steps over 360-830 nm, divided by the integral of y-bar over the same
/// range (Mitsuba's `CIE_Y_integral` normalisation: a constant 1 has Y = 1).
pub fn mitsuba_luminance(grid: &Grid, light: &[f64]) -> Result<f64, PeerError> {
    let fine = Grid::new(360.0, 830.0, 1.0).map_err(|e| PeerError::Input(e.to_string()))?;
    let obs = Observer::cie1931_2(&fine);
    let ybar = |l: f64| {
        let x = (l - 360.0).clamp(0.0, 470.0);
        let i = (x.floor() as usize).min(469);
        let t = x - i as f64;
        obs.y_bar[i] * (1.0 - t) + obs.y_bar[i + 1] * t
    };
    let (g0, step, n) = (grid.start_nm(), grid.step_nm(), grid.len());
    let light_at = |l: f64| {
        let x = (l - g0) / step;
        if x < 0.0 || x > (n - 1) as f64 {
            return 0.0;
        }
        let i = (x.floor() as usize).min(n.saturating_sub(2));
        let t = x - i as f64;
        if n == 1 {
            light[0]
        } else {
            light[i] * (1.0 - t) + light[i + 1] * t
        }
    };
    let (mut num_, mut den) = (0.0, 0.0);
    for k in 0..=4700 {
        let l = 360.0 + 0.1 * k as f64;
        let w = if k == 0 || k == 4700 { 0.5 } else { 1.0 };
        let y = ybar(l);
        num_ += w * light_at(l) * y;
        den += w * y;
    }
    Ok(num_ / den)
}

/// One material's geometry and colour, as every pass and the spectral scene need it.
struct Part<'a> {
    name: &'a str,
    triangles: Vec<&'a Triangle>,
}

fn obj_text(tris: &[[Vec3; 3]], uv: Option<&[[[f32; 2]; 3]]>) -> String {
    let mut s = String::with_capacity(tris.len() * 120);
    for t in tris {
        for p in t {
            let _ = writeln!(s, "v {} {} {}", p.x, p.y, p.z);
        }
    }
    if let Some(uv) = uv {
        for t in uv {
            for q in t {
                let _ = writeln!(s, "vt {} {}", q[0], q[1]);
            }
        }
    }
    for k in 0..tris.len() {
        let (a, b, c) = (3 * k + 1, 3 * k + 2, 3 * k + 3);
        if uv.is_some() {
            let _ = writeln!(s, "f {a}/{a} {b}/{b} {c}/{c}");
        } else {
            let _ = writeln!(s, "f {a} {b} {c}");
        }
    }
    s
}

/// The vertices of `t`, wound so that their face normal is `t.normal` (sharp turns emitter
/// normals to face the scene; Mitsuba's area light emits along the winding's normal).
fn oriented(t: &Triangle) -> [Vec3; 3] {
    let [a, b, c] = t.vertices();
    if t.e1.cross(t.e2).dot(t.normal) < 0.0 {
        [a, c, b]
    } else {
        [a, b, c]
    }
}

fn header(out: &mut String, what: &str) {
    out.push_str("<?xml version=\"1.0\" encoding=\"utf-8\"?>\n");
    let _ = writeln!(out, "<!-- {} -->", comment(what));
    out.push_str("<scene version=\"3.0.0\">\n");
}

fn common(out: &mut String, file: &CameraOut, opts: &MitsubaOptions, pixel_format: &str) {
    let _ = writeln!(
        out,
        "  <integrator type=\"path\">\n    <integer name=\"max_depth\" value=\"{}\"/>\n    <!-- roulette off: rr_depth above max_depth, so paths are the same in every pass -->\n    <integer name=\"rr_depth\" value=\"{}\"/>\n  </integrator>",
        opts.max_depth,
        opts.max_depth + 1
    );
    let v = |a: [f32; 3]| format!("{}, {}, {}", a[0], a[1], a[2]);
    let _ = writeln!(
        out,
        "  <sensor type=\"perspective\">\n    <float name=\"fov\" value=\"{}\"/>\n    <string name=\"fov_axis\" value=\"y\"/>\n    <transform name=\"to_world\">\n      <lookat origin=\"{}\" target=\"{}\" up=\"{}\"/>\n    </transform>\n    <sampler type=\"independent\">\n      <integer name=\"sample_count\" value=\"{}\"/>\n      <integer name=\"seed\" value=\"{}\"/>\n    </sampler>\n    <film type=\"hdrfilm\">\n      <integer name=\"width\" value=\"{}\"/>\n      <integer name=\"height\" value=\"{}\"/>\n      <string name=\"pixel_format\" value=\"{pixel_format}\"/>\n      <string name=\"component_format\" value=\"float32\"/>\n      <rfilter type=\"box\"/>\n    </film>\n  </sensor>",
        file.vfov_deg,
        v(file.position),
        v(file.look_at),
        v(file.up),
        opts.spp,
        opts.seed,
        opts.width,
        opts.height
    );
}

/// The camera as the scene file gives it (the loaded camera keeps only derived vectors).
struct CameraOut {
    position: [f32; 3],
    look_at: [f32; 3],
    up: [f32; 3],
    vfov_deg: f32,
}

fn read_camera(path: &Path) -> Result<CameraOut, PeerError> {
    let text = sharp_io::read_to_string_bounded(path, sharp_io::InputKind::Config)
        .map_err(|e| PeerError::Scene(e.to_string()))?;
    let file: sharp_trace::scene_file::SceneFile =
        toml_scene(&text).map_err(|e| PeerError::Scene(format!("{}: {e}", path.display())))?;
    let c = &file.camera;
    Ok(CameraOut {
        position: c.position,
        look_at: c.look_at,
        up: c.up,
        vfov_deg: c.vfov_deg,
    })
}

fn toml_scene(text: &str) -> Result<sharp_trace::scene_file::SceneFile, String> {
    // the loader has already accepted this file; this only re-reads its camera
    toml::from_str(text).map_err(|e| e.to_string())
}

fn rgb_triple(c: &[f64], k: usize) -> [f64; 3] {
    [0, 1, 2].map(|j| c.get(3 * k + j).copied().unwrap_or(0.0))
}

fn rgb_attr(v: [f64; 3]) -> String {
    format!("{}, {}, {}", num(v[0]), num(v[1]), num(v[2]))
}

fn spectrum_attr(grid: &Grid, values: &[f64], scale: f64) -> String {
    (0..grid.len())
        .map(|i| format!("{}:{}", num(grid.wavelength(i)), num(values[i] * scale)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Builds the Mitsuba scenes of the sharp scene file `scene_path` with the bundle's basis.
/// `bundle_label` names the bundle in the files' comments (escaped).
pub fn export_mitsuba(
    scene_path: &Path,
    bundle: &Bundle,
    bundle_label: &str,
    opts: &MitsubaOptions,
) -> Result<MitsubaExport, PeerError> {
    if opts.width == 0 || opts.height == 0 || opts.spp == 0 || opts.max_depth == 0 {
        return Err(PeerError::Input(
            "width, height, spp and max depth must be at least 1".into(),
        ));
    }
    let basis = bundle.basis();
    let grid = basis.grid;
    let loaded = load_scene(
        scene_path,
        &LoadOptions {
            grid,
            light: opts.light.clone(),
            observer: bundle.observer().to_string(),
        },
    )
    .map_err(|e| PeerError::Scene(e.to_string()))?;
    let camera = read_camera(scene_path)?;
    let m = basis.m();
    let passes = m.div_ceil(3);
    let mut warnings: Vec<String> = loaded.warnings.iter().map(|d| d.to_string()).collect();
    let scene = &loaded.scene;
    let spectrum =
        |id: u32| -> Vec<f64> { loaded.spectra.get(id).iter().map(|&v| v as f64).collect() };
    let project = |v: &[f64]| -> Vec<f64> { basis.project(v).iter().copied().collect() };
    let check = |what: &str, c: &[f64], light: bool, warnings: &mut Vec<String>| {
        if c.iter().any(|x| !x.is_finite()) {
            return Err(PeerError::Input(format!(
                "{what}: the bundle's basis gives non-finite coefficients"
            )));
        }
        if c.iter().any(|&x| x < 0.0 || (!light && x > 1.0)) {
            warnings.push(format!(
                "{what}: coefficients outside {} (min {:.4}, max {:.4}): an RGB renderer may clamp them; fit the bundle with --nonnegative",
                if light { "[0, inf)" } else { "[0, 1]" },
                c.iter().cloned().fold(f64::INFINITY, f64::min),
                c.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            ));
        }
        if !light {
            for k in 0..passes {
                if rgb_triple(c, k).iter().all(|&x| x == 0.0) {
                    warnings.push(format!("{what}: all three coefficients of pass {k} are 0: Mitsuba ends paths there in that pass only, so paths may differ between passes"));
                }
            }
        }
        Ok(())
    };

    // Light.
    let light_values = loaded.light.values.clone();
    let light_c = project(&light_values);
    check(
        &format!("light '{}'", loaded.light.name),
        &light_c,
        true,
        &mut warnings,
    )?;
    let y_sharp = Observer::by_name(bundle.observer(), &grid)
        .map_err(|e| PeerError::Input(e.to_string()))?
        .light_to_xyz(&light_values)
        .y
        / 100.0;
    let y_mitsuba = mitsuba_luminance(&grid, &light_values)?;
    if !(y_mitsuba > 0.0 && y_sharp.is_finite()) {
        return Err(PeerError::Scene(format!(
            "{}: the light has no luminance on the bundle's grid",
            scene_path.display()
        )));
    }
    let light_scale = y_sharp / y_mitsuba;

    // Geometry per material (triangles in BVH order).
    let mut parts: Vec<Part> = scene
        .materials
        .iter()
        .map(|mat| Part {
            name: &mat.name,
            triangles: Vec::new(),
        })
        .collect();
    for t in &scene.bvh.triangles {
        parts[t.material as usize].triangles.push(t);
    }

    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    let mut pass_xml: Vec<String> = (0..passes)
        .map(|k| {
            let mut s = String::new();
            header(
                &mut s,
                &format!(
                    "sharp export mitsuba: pass {k} of {passes} (sharp coefficients {}..{} of m = {m}) for scalar_rgb; scene {}, light {}, bundle {}",
                    3 * k,
                    (3 * k + 2).min(m - 1),
                    scene_path.display(),
                    loaded.light.name,
                    bundle_label
                ),
            );
            common(&mut s, &camera, opts, "rgb");
            s
        })
        .collect();
    let mut spectral = String::new();
    header(
        &mut spectral,
        &format!(
            "sharp export mitsuba: the reference for scalar_spectral with the real spectra on the grid {grid}; scene {}, light {} (scaled by {} to the scene's luminance)",
            scene_path.display(),
            loaded.light.name,
            light_scale
        ),
    );
    common(&mut spectral, &camera, opts, "xyz");

    for (index, (part, mat)) in parts.iter().zip(&scene.materials).enumerate() {
        if part.triangles.is_empty() {
            continue;
        }
        let stem = file_stem(index, part.name);
        let id = escape(part.name);
        let emits = mat.emission.is_some();
        let tris: Vec<[Vec3; 3]> = part
            .triangles
            .iter()
            .map(|t| if emits { oriented(t) } else { t.vertices() })
            .collect();
        let emitter_rgb = |k: usize| {
            format!(
                "    <emitter type=\"area\">\n      <rgb name=\"radiance\" value=\"{}\"/>\n    </emitter>\n",
                rgb_attr(rgb_triple(&light_c, k))
            )
        };
        match &mat.surface {
            Surface::Diffuse { albedo } => {
                let values = spectrum(*albedo);
                let c = project(&values);
                check(
                    &format!("material '{}'", part.name),
                    &c,
                    false,
                    &mut warnings,
                )?;
                let mesh = format!("meshes/{stem}.obj");
                files.push((PathBuf::from(&mesh), obj_text(&tris, None).into_bytes()));
                for (k, s) in pass_xml.iter_mut().enumerate() {
                    let _ = write!(
                        s,
                        "  <shape type=\"obj\" id=\"{id}\">\n    <string name=\"filename\" value=\"{}\"/>\n    <boolean name=\"face_normals\" value=\"true\"/>\n    <bsdf type=\"twosided\">\n      <bsdf type=\"diffuse\">\n        <rgb name=\"reflectance\" value=\"{}\"/>\n      </bsdf>\n    </bsdf>\n{}  </shape>\n",
                        escape(&mesh),
                        rgb_attr(rgb_triple(&c, k)),
                        if emits { emitter_rgb(k) } else { String::new() }
                    );
                }
                let _ = write!(
                    spectral,
                    "  <shape type=\"obj\" id=\"{id}\">\n    <string name=\"filename\" value=\"{}\"/>\n    <boolean name=\"face_normals\" value=\"true\"/>\n    <bsdf type=\"twosided\">\n      <bsdf type=\"diffuse\">\n        <spectrum name=\"reflectance\" value=\"{}\"/>\n      </bsdf>\n    </bsdf>\n{}  </shape>\n",
                    escape(&mesh),
                    spectrum_attr(&grid, &values, 1.0),
                    if emits {
                        format!(
                            "    <emitter type=\"area\">\n      <spectrum name=\"radiance\" value=\"{}\"/>\n    </emitter>\n",
                            spectrum_attr(&grid, &light_values, light_scale)
                        )
                    } else {
                        String::new()
                    }
                );
            }
            Surface::Black => {
                let mesh = format!("meshes/{stem}.obj");
                files.push((PathBuf::from(&mesh), obj_text(&tris, None).into_bytes()));
                let black = "    <bsdf type=\"diffuse\">\n      <rgb name=\"reflectance\" value=\"0\"/>\n    </bsdf>\n";
                for (k, s) in pass_xml.iter_mut().enumerate() {
                    let _ = write!(
                        s,
                        "  <shape type=\"obj\" id=\"{id}\">\n    <string name=\"filename\" value=\"{}\"/>\n    <boolean name=\"face_normals\" value=\"true\"/>\n{black}{}  </shape>\n",
                        escape(&mesh),
                        if emits { emitter_rgb(k) } else { String::new() }
                    );
                }
                let _ = write!(
                    spectral,
                    "  <shape type=\"obj\" id=\"{id}\">\n    <string name=\"filename\" value=\"{}\"/>\n    <boolean name=\"face_normals\" value=\"true\"/>\n    <bsdf type=\"diffuse\">\n      <spectrum name=\"reflectance\" value=\"0\"/>\n    </bsdf>\n{}  </shape>\n",
                    escape(&mesh),
                    if emits {
                        format!(
                            "    <emitter type=\"area\">\n      <spectrum name=\"radiance\" value=\"{}\"/>\n    </emitter>\n",
                            spectrum_attr(&grid, &light_values, light_scale)
                        )
                    } else {
                        String::new()
                    }
                );
            }
            Surface::Textured { texture } => {
                if emits {
                    return Err(PeerError::Scene(format!(
                        "material '{}': an emitting textured surface is not exported",
                        part.name
                    )));
                }
                let tex = &scene.textures[*texture as usize];
                // Coefficients per distinct texel spectrum, then the pass bitmaps.
                let mut coeffs: BTreeMap<u32, Vec<f64>> = BTreeMap::new();
                let mut outside = 0usize;
                let mut zero_triples = 0usize;
                for &sid in &tex.texels {
                    if let std::collections::btree_map::Entry::Vacant(e) = coeffs.entry(sid) {
                        let c = project(&spectrum(sid));
                        if c.iter().any(|x| !x.is_finite()) {
                            return Err(PeerError::Input(format!(
                                "material '{}': a texel spectrum projects to non-finite coefficients",
                                part.name
                            )));
                        }
                        if c.iter().any(|&x| !(0.0..=1.0).contains(&x)) {
                            outside += 1;
                        }
                        if (0..passes).any(|k| rgb_triple(&c, k).iter().all(|&x| x == 0.0)) {
                            zero_triples += 1;
                        }
                        e.insert(c);
                    }
                }
                if outside > 0 {
                    warnings.push(format!(
                        "material '{}': {outside} of {} texel spectra have coefficients outside [0, 1]: an RGB renderer may clamp them; fit the bundle with --nonnegative",
                        part.name,
                        coeffs.len()
                    ));
                }
                if zero_triples > 0 {
                    warnings.push(format!(
                        "material '{}': {zero_triples} texel spectra have a pass whose three coefficients are all 0 (paths may differ between passes there)",
                        part.name
                    ));
                }
                let uv: Vec<[[f32; 2]; 3]> = part.triangles.iter().map(|t| t.uv).collect();
                let mesh = format!("meshes/{stem}.obj");
                files.push((
                    PathBuf::from(&mesh),
                    obj_text(&tris, Some(&uv)).into_bytes(),
                ));
                for (k, s) in pass_xml.iter_mut().enumerate() {
                    let img = RgbImage {
                        width: tex.width,
                        height: tex.height,
                        pixels: tex
                            .texels
                            .iter()
                            .map(|sid| rgb_triple(&coeffs[sid], k).map(|v| v as f32))
                            .collect(),
                    };
                    let bitmap = format!("textures/{stem}_pass_{k}.exr");
                    files.push((
                        PathBuf::from(&bitmap),
                        // coefficients, not colours: tagged with Mitsuba's RGB working space (Rec.709 / sRGB
                        // primaries), which `raw` bitmaps are read in without conversion
                        exr_bytes(&img, &sharp_colour::RgbSpace::srgb())
                            .map_err(|e| PeerError::Write(e.to_string()))?,
                    ));
                    let _ = write!(
                        s,
                        "  <shape type=\"obj\" id=\"{id}\">\n    <string name=\"filename\" value=\"{}\"/>\n    <boolean name=\"face_normals\" value=\"true\"/>\n    <!-- sharp's uv as written: row floor(v h) of the bitmap, as sharp looks texels up -->\n    <boolean name=\"flip_tex_coords\" value=\"false\"/>\n    <bsdf type=\"twosided\">\n      <bsdf type=\"diffuse\">\n        <texture type=\"bitmap\" name=\"reflectance\">\n          <string name=\"filename\" value=\"{}\"/>\n          <boolean name=\"raw\" value=\"true\"/>\n          <string name=\"filter_type\" value=\"nearest\"/>\n          <string name=\"wrap_mode\" value=\"repeat\"/>\n        </texture>\n      </bsdf>\n    </bsdf>\n  </shape>\n",
                        escape(&mesh),
                        escape(&bitmap)
                    );
                }
                if !opts.spectral {
                    continue;
                }
                // The spectral reference: one shape per texel spectrum.
                let mut pieces: BTreeMap<u32, Vec<[Vec3; 3]>> = BTreeMap::new();
                for t in &part.triangles {
                    let got = texel_pieces(t, tex).ok_or_else(|| {
                        PeerError::Scene(format!(
                            "material '{}': a triangle's texture coordinates span too many texels to export",
                            part.name
                        ))
                    })?;
                    for (texel, tris) in got {
                        pieces.entry(tex.texels[texel]).or_default().extend(tris);
                    }
                }
                for (j, (sid, tris)) in pieces.iter().enumerate() {
                    let mesh = format!("meshes/{stem}_texel_{j}.obj");
                    files.push((PathBuf::from(&mesh), obj_text(tris, None).into_bytes()));
                    let _ = write!(
                        spectral,
                        "  <shape type=\"obj\" id=\"{id}#{j}\">\n    <string name=\"filename\" value=\"{}\"/>\n    <boolean name=\"face_normals\" value=\"true\"/>\n    <bsdf type=\"twosided\">\n      <bsdf type=\"diffuse\">\n        <spectrum name=\"reflectance\" value=\"{}\"/>\n      </bsdf>\n    </bsdf>\n  </shape>\n",
                        escape(&mesh),
                        spectrum_attr(&grid, &spectrum(*sid), 1.0)
                    );
                }
            }
            Surface::ThinFilm(_) => {
                return Err(PeerError::Scene(format!(
                    "material '{}': thin films are not exported to Mitsuba (their reflectance depends on the angle and the wavelength; no RGB pass can carry it)",
                    part.name
                )));
            }
        }
    }
    for (k, mut s) in pass_xml.into_iter().enumerate() {
        s.push_str("</scene>\n");
        files.push((PathBuf::from(format!("pass_{k}.xml")), s.into_bytes()));
    }
    if opts.spectral {
        spectral.push_str("</scene>\n");
        files.push((PathBuf::from("spectral.xml"), spectral.into_bytes()));
    }
    Ok(MitsubaExport {
        files,
        passes,
        warnings,
        spectral_light_scale: light_scale,
        light: loaded.light.name.clone(),
        scene_files: loaded.files.clone(),
    })
}

/// Writes every file of `export` under `dir` (created if missing, subdirectories too), each
/// through the atomic writer. Refuses to overwrite any of `inputs` or of the files the scene
/// was read from, and to write into a `meshes` / `textures` subdirectory that is a symbolic
/// link (it would put the files wherever the link points).
pub fn write_export(export: &MitsubaExport, dir: &Path, inputs: &[&Path]) -> Result<(), PeerError> {
    let targets: Vec<PathBuf> = export.files.iter().map(|(p, _)| dir.join(p)).collect();
    let refs: Vec<&Path> = targets.iter().map(|p| p.as_path()).collect();
    let mut all_inputs: Vec<&Path> = inputs.to_vec();
    all_inputs.extend(export.scene_files.iter().map(|p| p.as_path()));
    sharp_io::check_outputs(&refs, &all_inputs).map_err(|e| PeerError::Write(e.to_string()))?;
    for sub in ["meshes", "textures"] {
        let d = dir.join(sub);
        if std::fs::symlink_metadata(&d).is_ok_and(|m| m.file_type().is_symlink()) {
            return Err(PeerError::Write(format!(
                "{}: is a symbolic link; refusing to write the export's files through it \
                 (remove it or choose another output directory)",
                d.display()
            )));
        }
    }
    for sub in ["meshes", "textures"] {
        if export.files.iter().any(|(p, _)| p.starts_with(sub)) {
            std::fs::create_dir_all(dir.join(sub)).map_err(|e| {
                PeerError::Write(format!("{}: cannot create: {e}", dir.join(sub).display()))
            })?;
        }
    }
    // Thousands of small mesh files for a textured scene: each write waits for its fsync, so
    // they go out from a pool of writers (16 at a time, whatever the core count: the wait is
    // the disk's, not the CPU's). The scene files come last, after every file they name.
    let (scenes, data): (Vec<_>, Vec<_>) = export
        .files
        .iter()
        .partition(|(p, _)| p.extension().is_some_and(|e| e == "xml"));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(16)
        .build()
        .map_err(|e| PeerError::Write(format!("cannot start the writers: {e}")))?;
    let write = |(p, bytes): &&(PathBuf, Vec<u8>)| {
        let target = dir.join(p);
        sharp_io::write_atomic(&target, bytes)
            .map_err(|e| PeerError::Write(format!("{}: {e}", target.display())))
    };
    pool.install(|| data.par_iter().try_for_each(write))?;
    scenes.iter().try_for_each(write)
}
