//! Shared test fixtures: the project's Cornell box and a closed furnace box.
#![allow(dead_code)]

use nalgebra::{DMatrix, DVector};
use sharp_colour::{Observer, RgbSpace};
use sharp_model::SharpBasis;
use sharp_spectra::Grid;
use sharp_trace::camera::Camera;
use sharp_trace::carrier::{CarrierInputs, SpectrumKind, SpectrumTable};
use sharp_trace::math::Vec3;
use sharp_trace::mesh::Triangle;
use sharp_trace::scene::{Material, Scene, Surface};
use sharp_trace::scene_file::{LoadOptions, LoadedScene, load_scene};
use sharp_trace::setup::carrier_inputs;
use std::path::PathBuf;

pub fn scene_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../config/scenes")
        .join(name)
}

pub fn load(name: &str, light: Option<&str>) -> LoadedScene {
    let opts = LoadOptions {
        grid: Grid::default(),
        light: light.map(str::to_string),
        observer: "cie1931-2".into(),
    };
    load_scene(&scene_path(name), &opts).expect("scene loads")
}

/// A "band" sharp basis: m indicator functions of equal wavelength bands. Products of
/// piecewise-constant spectra are exact in it, so it is a perfectly sharp basis.
pub fn band_basis(grid: Grid, m: usize) -> SharpBasis {
    let n = grid.len();
    let band = |i: usize| (i * m / n).min(m - 1);
    let counts: Vec<f64> = (0..m)
        .map(|k| (0..n).filter(|&i| band(i) == k).count() as f64)
        .collect();
    let basis = DMatrix::from_fn(n, m, |i, k| if band(i) == k { 1.0 } else { 0.0 });
    let q = DMatrix::from_fn(n, m, |i, k| basis[(i, k)] / counts[k].sqrt());
    let t = DMatrix::from_diagonal(&DVector::from_iterator(m, counts.iter().map(|c| c.sqrt())));
    let pinv = DMatrix::from_fn(m, n, |k, i| basis[(i, k)] / counts[k]);
    SharpBasis {
        grid,
        q,
        t,
        basis,
        pinv,
    }
}

pub fn inputs(loaded: &LoadedScene, sharp: Option<&SharpBasis>) -> CarrierInputs {
    let grid = loaded.scene_grid;
    carrier_inputs(
        loaded,
        &grid,
        &Observer::cie1931_2(&grid),
        &RgbSpace::srgb(),
        sharp,
    )
    .expect("inputs")
}

/// A closed cube [0,1]^3 whose every face reflects `albedo` (flat) and emits `emission`
/// (flat), seen from its centre. Returns the scene and the inputs of all carriers.
pub fn furnace(albedo: f64, emission: f64) -> (Scene, CarrierInputs) {
    let grid = Grid::default();
    let n = grid.len();
    let mut table = SpectrumTable::new(n);
    let e = table.push("emission", SpectrumKind::Illuminant, &vec![emission; n]);
    let a = table.push("albedo", SpectrumKind::Reflectance, &vec![albedo; n]);
    let materials = vec![Material {
        name: "furnace".into(),
        surface: Surface::Diffuse { albedo: a },
        emission: Some(e),
        rr_albedo: albedo as f32,
    }];
    let v = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
    let quads = [
        [v(0., 0., 0.), v(1., 0., 0.), v(1., 1., 0.), v(0., 1., 0.)],
        [v(0., 0., 1.), v(1., 0., 1.), v(1., 1., 1.), v(0., 1., 1.)],
        [v(0., 0., 0.), v(0., 1., 0.), v(0., 1., 1.), v(0., 0., 1.)],
        [v(1., 0., 0.), v(1., 1., 0.), v(1., 1., 1.), v(1., 0., 1.)],
        [v(0., 0., 0.), v(1., 0., 0.), v(1., 0., 1.), v(0., 0., 1.)],
        [v(0., 1., 0.), v(1., 1., 0.), v(1., 1., 1.), v(0., 1., 1.)],
    ];
    let mut tris = Vec::new();
    for q in quads {
        tris.push(Triangle::new(q[0], q[1], q[2], 0, [[0.0; 2]; 3]));
        tris.push(Triangle::new(q[0], q[2], q[3], 0, [[0.0; 2]; 3]));
    }
    let camera = Camera::new(v(0.5, 0.5, 0.5), v(0.5, 0.5, 1.0), v(0.0, 1.0, 0.0), 60.0);
    let scene = Scene::new(tris, materials, Vec::new(), camera);
    let observer = Observer::cie1931_2(&grid);
    let conv = sharp_colour::renderer_rgb::RendererRgb::new(&observer, &RgbSpace::srgb()).unwrap();
    let f32v = |v: &[f64]| v.iter().map(|&x| x as f32).collect::<Vec<f32>>();
    let flat3 = |m: &DMatrix<f64>| {
        (0..3)
            .flat_map(|r| (0..n).map(move |c| m[(r, c)] as f32))
            .collect()
    };
    let m = RgbSpace::srgb().rgb_to_xyz_matrix();
    let b = band_basis(grid, 3);
    let inputs = CarrierInputs {
        wavelengths: f32v(&grid.wavelengths()),
        step_nm: grid.step_nm() as f32,
        cmf: [
            f32v(&observer.x_bar),
            f32v(&observer.y_bar),
            f32v(&observer.z_bar),
        ],
        spectra: table,
        albedo_rgb: flat3(conv.albedo_matrix()),
        emission_rgb: flat3(conv.emission_matrix()),
        rgb_to_xyz: [0, 1, 2].map(|r| [0, 1, 2].map(|c| m[(r, c)] as f32)),
        sharp: Some(sharp_trace::carrier::SharpInputs::from_basis(&b)),
    };
    (scene, inputs)
}
