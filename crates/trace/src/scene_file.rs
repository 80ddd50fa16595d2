//! Scene files (TOML): geometry (OBJ), camera, the light spectrum choices and the materials.
//! See `config/scenes/cornell_box.toml` for a commented example.
//!
//! Loading gives a carrier-independent [`Scene`] plus the [`SpectrumTable`] of every spectrum
//! it references; [`crate::setup::carrier_inputs`] then adds the observer and conventions.

use crate::TraceError;
use crate::camera::Camera;
use crate::carrier::{SpectrumKind as Kind, SpectrumTable};
use crate::math::Vec3;
use crate::mesh::Triangle;
use crate::obj::load_obj;
use crate::rng::PathRng;
use crate::scene::{Material, Scene, SpectralTexture, Surface, ThinFilm};
use crate::spectrum_source::{NamedSpectrum, resolve};
use serde::Deserialize;
use sharp_colour::Observer;
use sharp_spectra::{Diagnostic, Grid, SpectrumKind};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The scene file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Optional human-readable name.
    pub name: Option<String>,
    /// OBJ file, relative to the scene file.
    pub obj: PathBuf,
    /// Camera.
    pub camera: CameraSpec,
    /// Light spectrum choices.
    pub light: LightSpec,
    /// Materials by name (OBJ `usemtl` names, or names used in `objects`).
    pub materials: BTreeMap<String, MaterialSpec>,
    /// OBJ object name -> material name, overriding the OBJ's `usemtl`.
    #[serde(default)]
    pub objects: BTreeMap<String, String>,
}

/// A pinhole camera.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// Eye position.
    pub position: [f32; 3],
    /// Point looked at.
    pub look_at: [f32; 3],
    /// Up direction.
    #[serde(default = "default_up")]
    pub up: [f32; 3],
    /// Vertical field of view in degrees.
    pub vfov_deg: f32,
}

fn default_up() -> [f32; 3] {
    [0.0, 1.0, 0.0]
}

/// The scene's light: named choices, each one or more spectra (averaged after normalising).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightSpec {
    /// The choice used when none is given.
    pub default: String,
    /// Every light spectrum is scaled to this luminance Y (k = 1 / Σ ȳ, so an equal-energy
    /// emitter of value 1 has Y = 1) to keep brightness comparable across choices.
    pub luminance: f64,
    /// Choice name -> library illuminant names or files.
    pub choices: BTreeMap<String, Vec<String>>,
}

/// A material.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Lambertian reflectance.
    pub reflectance: Option<ReflectanceSpec>,
    /// Lambertian spectral texture.
    pub texture: Option<TextureSpec>,
    /// Thin-film interference over a diffuse base.
    pub thin_film: Option<ThinFilmSpec>,
    /// Emits the scene's light (`emission = "light"`).
    pub emission: Option<String>,
}

/// A reflectance: a constant, or a named spectrum of a library set or file.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum ReflectanceSpec {
    /// Spectrally flat.
    Constant(f64),
    /// `{ set = "cornell-box", name = "cornell-white" }` (a library set or a file).
    Named {
        /// Library set name or file path.
        set: String,
        /// Spectrum name inside it.
        name: String,
    },
}

/// A texture of reflectance chips.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TextureSpec {
    /// Library sets or files whose spectra are the chips.
    pub sets: Vec<String>,
    /// Texels across and down.
    pub texels: [u32; 2],
    /// Number of distinct spectra: the sets' spectra, then mixtures of two random chips
    /// (random weight 0.2-0.8) until there are this many.
    pub distinct: usize,
    /// Seed of the chip arrangement and the mixtures.
    #[serde(default)]
    pub seed: u64,
}

/// A thin film.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThinFilmSpec {
    /// Film index (1.33 soapy water).
    pub film_ior: f32,
    /// Index below the film.
    pub substrate_ior: f32,
    /// Thickness range in nm.
    pub thickness_nm: [f32; 2],
    /// Flat diffuse reflectance of the base.
    #[serde(default)]
    pub base_reflectance: f32,
}

/// Options for loading a scene.
#[derive(Clone, Debug)]
pub struct LoadOptions {
    /// The spectral grid (the bundle's).
    pub grid: Grid,
    /// Light choice name, or a library illuminant name / file (relative to the current
    /// directory, else to the scene file's); `None` for the default.
    pub light: Option<String>,
    /// Observer (for luminance normalisation).
    pub observer: String,
}

/// A loaded scene with its spectra.
pub struct LoadedScene {
    /// Name (file stem if the file has none).
    pub name: String,
    /// The grid every spectrum is sampled on.
    pub scene_grid: Grid,
    /// The renderable scene.
    pub scene: Scene,
    /// Every spectrum the scene references.
    pub spectra: SpectrumTable,
    /// The light choice used and its normalised spectrum.
    pub light: NamedSpectrum,
    /// The library/file names the light was built from.
    pub light_sources: Vec<String>,
    /// The distinct base reflectances (materials and chip sets, before mixing), for fitting.
    pub base_reflectances: Vec<NamedSpectrum>,
    /// Per material of `scene.materials`: the names of the base reflectances it shows (one
    /// for a diffuse material, the chip sets of a texture, none for thin films and emitters).
    pub material_bases: Vec<Vec<String>>,
    /// Warnings met while loading.
    pub warnings: Vec<Diagnostic>,
    /// Every file the scene was built from: the scene file, its OBJ, the OBJ's material
    /// libraries and the spectrum files its light and materials name (outputs must not be any
    /// of them).
    pub files: Vec<PathBuf>,
}

/// Largest camera coordinate a scene may give (f32 rays stay finite well beyond any scene).
pub const MAX_COORDINATE: f32 = 1e15;

/// Largest `light.luminance` (path throughput times emission stays far inside f32).
pub const MAX_LUMINANCE: f64 = 1e12;

fn scene_err(path: &Path, msg: impl std::fmt::Display) -> TraceError {
    TraceError::Scene(format!("{}: {msg}", path.display()))
}

/// Reads and builds the scene at `path`.
pub fn load_scene(path: &Path, opts: &LoadOptions) -> Result<LoadedScene, TraceError> {
    let text = sharp_io::read_to_string_bounded(path, sharp_io::InputKind::Config)
        .map_err(|e| TraceError::Scene(e.to_string()))?;
    let file: SceneFile = toml::from_str(&text).map_err(|e| {
        // toml reports a byte span; turn it into line:column.
        let (line, col) = e.span().map(|s| line_col(&text, s.start)).unwrap_or((1, 1));
        TraceError::Scene(format!("{}:{line}:{col}: {}", path.display(), e.message()))
    })?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let grid = &opts.grid;
    let observer =
        Observer::by_name(&opts.observer, grid).map_err(|e| TraceError::Scene(e.to_string()))?;
    let mut warnings = Vec::new();
    let mut table = SpectrumTable::new(grid.len());
    let mut base_reflectances: Vec<NamedSpectrum> = Vec::new();

    // The light.
    let choice = opts
        .light
        .clone()
        .unwrap_or_else(|| file.light.default.clone());
    let key = choice.to_ascii_lowercase();
    let sources: Vec<String> = match file
        .light
        .choices
        .iter()
        .find(|(k, _)| k.to_ascii_lowercase() == key)
    {
        Some((_, v)) => v.clone(),
        // A file given on the command line is relative to the current directory first.
        None if opts.light.is_some() => match std::path::absolute(&choice) {
            Ok(abs) if abs.is_file() => vec![abs.to_string_lossy().into_owned()],
            _ => vec![choice.clone()],
        },
        None => {
            return Err(scene_err(
                path,
                format!("light.default '{choice}' is not one of light.choices"),
            ));
        }
    };
    if sources.is_empty() {
        return Err(scene_err(
            path,
            format!("light choice '{choice}' lists no spectra"),
        ));
    }
    if !(file.light.luminance > 0.0 && file.light.luminance <= MAX_LUMINANCE) {
        return Err(scene_err(
            path,
            format!(
                "light.luminance = {:e}: must be a positive number at most {MAX_LUMINANCE:e}",
                file.light.luminance
            ),
        ));
    }
    let mut light = vec![0.0f64; grid.len()];
    for s in &sources {
        let (got, w) = resolve(s, SpectrumKind::Illuminant, dir, grid)?;
        warnings.extend(w);
        let spd = got
            .into_iter()
            .next()
            .ok_or_else(|| scene_err(path, format!("light '{s}': no spectrum")))?;
        let y = observer.light_to_xyz(&spd.values).y / 100.0;
        if !(y.is_finite() && y > 0.0) {
            return Err(scene_err(path, format!("light '{s}' has no luminance")));
        }
        for (l, v) in light.iter_mut().zip(&spd.values) {
            *l += v / y / sources.len() as f64;
        }
    }
    let y = observer.light_to_xyz(&light).y / 100.0;
    for l in &mut light {
        *l *= file.light.luminance / y;
    }
    let light_id = table.push(format!("light:{choice}"), Kind::Illuminant, &light);

    // Materials.
    let mut set_cache: BTreeMap<String, Vec<NamedSpectrum>> = BTreeMap::new();
    let mut load_set =
        |set: &str, warnings: &mut Vec<Diagnostic>| -> Result<Vec<NamedSpectrum>, TraceError> {
            if let Some(v) = set_cache.get(set) {
                return Ok(v.clone());
            }
            let (v, w) = resolve(set, SpectrumKind::Reflectance, dir, grid)?;
            warnings.extend(w);
            set_cache.insert(set.to_string(), v.clone());
            Ok(v)
        };
    let mut materials = Vec::new();
    let mut material_bases = Vec::new();
    let mut textures = Vec::new();
    let mut material_index = BTreeMap::new();
    for (name, m) in &file.materials {
        let bases_before = base_reflectances.len();
        let kinds = m.reflectance.is_some() as u32
            + m.texture.is_some() as u32
            + m.thin_film.is_some() as u32;
        if kinds > 1 {
            return Err(scene_err(
                path,
                format!("material '{name}': give one of reflectance, texture, thin_film"),
            ));
        }
        let emission = match m.emission.as_deref() {
            None => None,
            Some("light") => Some(light_id),
            Some(other) => {
                return Err(scene_err(
                    path,
                    format!("material '{name}': emission must be \"light\", not '{other}'"),
                ));
            }
        };
        let (surface, rr_albedo) = if let Some(r) = &m.reflectance {
            let (spectrum_name, values) = match r {
                ReflectanceSpec::Constant(c) => {
                    if !(0.0..=1.0).contains(c) {
                        return Err(scene_err(
                            path,
                            format!("material '{name}': reflectance {c} is outside [0, 1]"),
                        ));
                    }
                    (format!("constant {c}"), vec![*c; grid.len()])
                }
                ReflectanceSpec::Named { set, name: sname } => {
                    let all = load_set(set, &mut warnings)?;
                    all.iter()
                        .find(|s| s.name.eq_ignore_ascii_case(sname))
                        .map(|s| (s.name.clone(), s.values.clone()))
                        .ok_or_else(|| {
                            scene_err(
                                path,
                                format!("material '{name}': no spectrum '{sname}' in '{set}'"),
                            )
                        })?
                }
            };
            let id = table.push(name.clone(), Kind::Reflectance, &values);
            base_reflectances.push(NamedSpectrum {
                name: spectrum_name,
                values: values.clone(),
            });
            (Surface::Diffuse { albedo: id }, rr_albedo(&values))
        } else if let Some(t) = &m.texture {
            let mut chips = Vec::new();
            for s in &t.sets {
                chips.extend(load_set(s, &mut warnings)?);
            }
            if chips.is_empty() {
                return Err(scene_err(
                    path,
                    format!("material '{name}': texture sets hold no spectra"),
                ));
            }
            let [w, h] = t.texels;
            if w == 0 || h == 0 || t.distinct == 0 {
                return Err(scene_err(
                    path,
                    format!("material '{name}': texels and distinct must be positive"),
                ));
            }
            base_reflectances.extend(chips.iter().cloned());
            textures.push(build_texture(
                &mut table, name, &chips, w, h, t.distinct, t.seed,
            ));
            (
                Surface::Textured {
                    texture: (textures.len() - 1) as u32,
                },
                1.0,
            )
        } else if let Some(f) = &m.thin_film {
            let [t0, t1] = f.thickness_nm;
            let ok = f.film_ior >= 1.0
                && f.substrate_ior >= 1.0
                && t0 >= 0.0
                && t1 >= t0
                && (0.0..=1.0).contains(&f.base_reflectance);
            if !ok {
                return Err(scene_err(
                    path,
                    format!(
                        "material '{name}': thin_film needs indices >= 1, 0 <= thickness min <= max, base in [0, 1]"
                    ),
                ));
            }
            let film = ThinFilm {
                film_ior: f.film_ior,
                substrate_ior: f.substrate_ior,
                thickness_min_nm: t0,
                thickness_max_nm: t1,
                base_reflectance: f.base_reflectance,
            };
            (Surface::ThinFilm(film), film.rr_albedo())
        } else if emission.is_some() {
            (Surface::Black, 0.0)
        } else {
            return Err(scene_err(
                path,
                format!("material '{name}': give reflectance, texture, thin_film or emission"),
            ));
        };
        material_index.insert(name.clone(), materials.len() as u32);
        material_bases.push(
            base_reflectances[bases_before..]
                .iter()
                .map(|b| b.name.clone())
                .collect(),
        );
        materials.push(Material {
            name: name.clone(),
            surface,
            emission,
            rr_albedo,
        });
    }
    for (object, mat) in &file.objects {
        if !material_index.contains_key(mat) {
            return Err(scene_err(
                path,
                format!("objects.{object} = '{mat}': no such material"),
            ));
        }
    }

    // Geometry.
    let obj_path = dir.join(&file.obj);
    let obj = load_obj(&obj_path)?;
    let faces = obj.triangles;
    let mut triangles = Vec::with_capacity(faces.len());
    for f in faces {
        let mat_name = file.objects.get(&f.object).unwrap_or(&f.material);
        let Some(&m) = material_index.get(mat_name) else {
            return Err(scene_err(
                path,
                format!(
                    "{}: object '{}' uses material '{}', which the scene does not define",
                    obj_path.display(),
                    f.object,
                    mat_name
                ),
            ));
        };
        triangles.push(Triangle::new(f.p[0], f.p[1], f.p[2], m, f.uv));
    }
    let mut files = vec![path.to_path_buf(), obj_path.clone()];
    files.extend(obj.material_files);
    files.extend(
        sources
            .iter()
            .chain(set_cache.keys())
            .filter_map(|s| crate::spectrum_source::file_of(s, dir)),
    );
    let c = &file.camera;
    let v = |a: [f32; 3]| Vec3::new(a[0], a[1], a[2]);
    if !(c.vfov_deg > 0.0 && c.vfov_deg < 180.0) {
        return Err(scene_err(path, "camera.vfov_deg must be in (0, 180)"));
    }
    for (key, a) in [
        ("position", c.position),
        ("look_at", c.look_at),
        ("up", c.up),
    ] {
        if !a.iter().all(|x| x.is_finite() && x.abs() <= MAX_COORDINATE) {
            return Err(scene_err(
                path,
                format!(
                    "camera.{key} = {a:?}: every coordinate must be finite and at most \
                     {MAX_COORDINATE:e} in magnitude"
                ),
            ));
        }
    }
    let view = v(c.look_at) - v(c.position);
    if view.length() == 0.0 {
        return Err(scene_err(
            path,
            "camera.look_at equals camera.position: the camera looks nowhere",
        ));
    }
    if view.normalized().cross(v(c.up)).length() < 1e-6 * v(c.up).length().max(f32::MIN_POSITIVE) {
        return Err(scene_err(
            path,
            "camera.up is zero or parallel to the view direction (look_at - position)",
        ));
    }
    let camera = Camera::new(v(c.position), v(c.look_at), v(c.up), c.vfov_deg);
    let scene = Scene::new(triangles, materials, textures, camera);
    if scene.emitters.is_empty() {
        warnings.push(
            Diagnostic::warning("scene has no emitting surfaces: the image will be black")
                .in_file(path),
        );
    }
    // Deduplicate base reflectances by name (sets may be shared by materials).
    let mut seen = std::collections::BTreeSet::new();
    base_reflectances.retain(|s| seen.insert(s.name.clone()));
    Ok(LoadedScene {
        name: file.name.clone().unwrap_or_else(|| {
            path.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default()
        }),
        scene_grid: *grid,
        scene,
        spectra: table,
        light: NamedSpectrum {
            name: choice,
            values: light,
        },
        light_sources: sources,
        base_reflectances,
        material_bases,
        warnings,
        files,
    })
}

impl LoadedScene {
    /// The surface area of each material of `scene.materials` (sum of its triangles' areas,
    /// in the scene's units squared): how much of the scene a material covers.
    pub fn material_areas(&self) -> Vec<f64> {
        let mut area = vec![0.0; self.scene.materials.len()];
        for t in &self.scene.bvh.triangles {
            if let Some(a) = area.get_mut(t.material as usize) {
                *a += 0.5 * t.e1.cross(t.e2).length() as f64;
            }
        }
        area
    }
}

/// The roulette scalar of a reflectance: its maximum, at most 1.
fn rr_albedo(values: &[f64]) -> f32 {
    values.iter().cloned().fold(0.0, f64::max).min(1.0) as f32
}

/// Builds a texture: `distinct` spectra (the chips, then random two-chip mixtures), spread
/// over the texels in a shuffled order so neighbours differ.
fn build_texture(
    table: &mut SpectrumTable,
    name: &str,
    chips: &[NamedSpectrum],
    w: u32,
    h: u32,
    distinct: usize,
    seed: u64,
) -> SpectralTexture {
    let mut rng = PathRng::new(seed, 0x7E47, 0);
    let mut ids = Vec::with_capacity(distinct);
    let mut rr = Vec::with_capacity(distinct);
    for k in 0..distinct {
        let values: Vec<f64> = if k < chips.len() {
            chips[k].values.clone()
        } else {
            let a = &chips[(rng.next_u32() as usize) % chips.len()].values;
            let b = &chips[(rng.next_u32() as usize) % chips.len()].values;
            let t = 0.2 + 0.6 * rng.next_f32() as f64;
            a.iter()
                .zip(b)
                .map(|(x, y)| (1.0 - t) * x + t * y)
                .collect()
        };
        rr.push(rr_albedo(&values));
        ids.push(table.push(format!("{name}#{k}"), Kind::Reflectance, &values));
    }
    let n = (w * h) as usize;
    let mut order: Vec<usize> = (0..n).map(|i| i % distinct).collect();
    for i in (1..n).rev() {
        let j = (rng.next_u32() as usize) % (i + 1);
        order.swap(i, j);
    }
    SpectralTexture {
        width: w,
        height: h,
        texels: order.iter().map(|&k| ids[k]).collect(),
        rr_albedo: order.iter().map(|&k| rr[k]).collect(),
    }
}

fn line_col(text: &str, byte: usize) -> (usize, usize) {
    let before = &text[..byte.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before
        .rsplit('\n')
        .next()
        .map(|l| l.chars().count())
        .unwrap_or(0)
        + 1;
    (line, col)
}
