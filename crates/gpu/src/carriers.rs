//! What each representation puts in the texture and the light uniform, and its f64 CPU model
//! (the same numbers, shaded on the CPU): RGB by `sharp_colour`'s renderer convention, sharp
//! coefficients `pinv * spectrum` of the bundle with its display matrix M, and the 61 samples
//! with the 3 x 61 matrix `XYZ_to_RGB * k * CMF^T`.

use crate::GpuError;
use crate::reference::{CpuModel, xyz_to_display};
use crate::representation::{Representation, SPECTRAL_SAMPLES};
use crate::scene::{QuadScene, SceneSpectra};
use crate::shaders::SPECTRAL_VEC4;
use sharp_bundle::{Bundle, DisplaySpace};
use sharp_codegen::{CodegenInput, Language, Options, generate_with};
use sharp_colour::{Observer, RgbSpace, renderer_rgb::RendererRgb};

/// The data of one representation for one scene.
pub struct Carrier {
    /// Which representation.
    pub rep: Representation,
    /// Values of each palette entry (3, m or 61).
    pub materials: Vec<Vec<f64>>,
    /// Each light as the `vec4`s of its uniform entry.
    pub lights: Vec<Vec<[f64; 4]>>,
    /// Extra uniform `vec4`s after the lights (the spectral to-RGB matrix).
    pub extra: Vec<[f64; 4]>,
    /// The f64 CPU model with the same values.
    pub model: CpuModel,
    /// The generated WGSL module (sharp only).
    pub generated: Option<String>,
}

fn table(scene: &impl SceneSpectra, f: impl Fn(usize, usize) -> [f64; 3]) -> CpuModel {
    let np = scene.palette().len();
    CpuModel {
        palette: np,
        rgb: (0..scene.lights().len())
            .flat_map(|i| (0..np).map(move |p| (i, p)))
            .map(|(i, p)| f(i, p))
            .collect(),
    }
}

/// RGB: albedo per texel, emission per light (both linear sRGB).
pub fn rgb(scene: &impl SceneSpectra) -> Carrier {
    // Both GPU scenes are on the 400-700 nm, 5 nm grid, where D65 is a valid white.
    let conv = RendererRgb::new(&Observer::cie1931_2(&scene.grid()), &RgbSpace::srgb())
        .expect("D65 is a valid sRGB white on the GPU scenes' 400-700 nm grid");
    let materials: Vec<Vec<f64>> = scene
        .palette()
        .iter()
        .map(|r| conv.albedo_rgb(r).to_vec())
        .collect();
    let emission: Vec<[f64; 3]> = scene
        .lights()
        .iter()
        .map(|(_, spd)| conv.emission_rgb(spd))
        .collect();
    let model = table(scene, |i, p| {
        [0, 1, 2].map(|c| emission[i][c] * materials[p][c])
    });
    Carrier {
        rep: Representation::Rgb,
        lights: emission
            .iter()
            .map(|e| vec![[e[0], e[1], e[2], 0.0]])
            .collect(),
        materials,
        extra: Vec::new(),
        model,
        generated: None,
    }
}

/// Sharp coefficients of `bundle` (any m the code generator packs); the shader module is
/// `sharp_codegen::generate_with` of the bundle for linear sRGB with the texture fetch
/// helpers (`sharp codegen --lang wgsl --texture-fetch`).
pub fn sharp(scene: &impl SceneSpectra, bundle: &Bundle, name: &str) -> Result<Carrier, GpuError> {
    let m = bundle.m();
    let project = |s: &[f64]| {
        bundle
            .try_project(s)
            .map_err(|e| GpuError::Input(format!("bundle {name}: {e}")))
    };
    let materials = scene
        .palette()
        .iter()
        .map(|r| project(r))
        .collect::<Result<Vec<_>, _>>()?;
    let light_c = scene
        .lights()
        .iter()
        .map(|(_, spd)| project(spd))
        .collect::<Result<Vec<_>, _>>()?;
    let mm = bundle.to_rgb(DisplaySpace::SrgbLinear);
    let model = table(scene, |i, p| {
        let mut out = [0.0; 3];
        for (r, o) in out.iter_mut().enumerate() {
            *o = (0..m)
                .map(|j| mm[(r, j)] * light_c[i][j] * materials[p][j])
                .sum();
        }
        out
    });
    let input = CodegenInput::from_bundle(bundle, name, DisplaySpace::SrgbLinear);
    // `sharp codegen --lang wgsl --texture-fetch`: the half-float packing reads its texels
    // through the generated `sharp_fetch_h8`.
    let generated = generate_with(
        &input,
        &Options {
            texture_fetch: true,
            ..Options::new(Language::Wgsl)
        },
    )
    .map_err(|e| GpuError::Input(format!("bundle {name}: code generation: {e}")))?;
    Ok(Carrier {
        rep: Representation::Sharp { m },
        lights: light_c.iter().map(|c| sharp_codegen::pack(c)).collect(),
        materials,
        extra: Vec::new(),
        model,
        generated: Some(generated),
    })
}

/// The 3 x 61 matrix from a colour signal to display RGB: `XYZ_to_RGB * k * CMF^T`.
pub fn spectral_to_display(scene: &impl SceneSpectra) -> Vec<[f64; SPECTRAL_SAMPLES]> {
    let obs = Observer::cie1931_2(&scene.grid());
    let k = 1.0 / obs.y_bar.iter().sum::<f64>();
    let d = xyz_to_display();
    (0..3)
        .map(|r| {
            let mut row = [0.0; SPECTRAL_SAMPLES];
            for (l, v) in row.iter_mut().enumerate() {
                *v = k
                    * (d[(r, 0)] * obs.x_bar[l]
                        + d[(r, 1)] * obs.y_bar[l]
                        + d[(r, 2)] * obs.z_bar[l]);
            }
            row
        })
        .collect()
}

fn vec4s(v: &[f64]) -> Vec<[f64; 4]> {
    (0..SPECTRAL_VEC4)
        .map(|j| [0, 1, 2, 3].map(|l| v.get(4 * j + l).copied().unwrap_or(0.0)))
        .collect()
}

/// The 61 samples per texel and per light.
pub fn spectral(scene: &impl SceneSpectra) -> Result<Carrier, GpuError> {
    if scene.grid().len() != SPECTRAL_SAMPLES {
        return Err(GpuError::Input(format!(
            "the spectral shader takes {SPECTRAL_SAMPLES} samples, the scene has {}",
            scene.grid().len()
        )));
    }
    let to_rgb = spectral_to_display(scene);
    let lights = scene.lights();
    let model = table(scene, |i, p| {
        let l = lights[i].1;
        let r = &scene.palette()[p];
        [0, 1, 2].map(|c| {
            (0..SPECTRAL_SAMPLES)
                .map(|s| to_rgb[c][s] * l[s] * r[s])
                .sum()
        })
    });
    Ok(Carrier {
        rep: Representation::Spectral,
        materials: scene.palette().to_vec(),
        lights: lights.iter().map(|(_, spd)| vec4s(spd)).collect(),
        extra: to_rgb.iter().flat_map(|row| vec4s(row)).collect(),
        model,
        generated: None,
    })
}

/// The `Scene` uniform of the shaders: `inv_size`, one position per light, the lights, the
/// extra `vec4`s; as f32 words.
pub fn uniform(scene: &QuadScene, carrier: &Carrier) -> Vec<f32> {
    let mut u: Vec<f32> = vec![
        1.0 / scene.width as f32,
        1.0 / scene.height as f32,
        0.0,
        0.0,
    ];
    for l in &scene.lights {
        u.extend([l.position[0] as f32, l.position[1] as f32, 0.0, 0.0]);
    }
    for l in &carrier.lights {
        for v in l {
            u.extend(v.map(|x| x as f32));
        }
    }
    for v in &carrier.extra {
        u.extend(v.map(|x| x as f32));
    }
    u
}
