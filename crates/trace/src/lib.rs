//! A CPU path tracer generic over its colour carrier.
//!
//! The same integrator ([`integrator::trace_path`]) renders with RGB ([`carrier::Rgb`]), M
//! sharp coefficients ([`carrier::Sharp`]), the full grid spectrum ([`carrier::Spectral`]) or
//! four hero wavelengths ([`carrier::Hero`]); only the type parameter changes. Paths do not
//! depend on the carrier (same seed, same rays), so per-pixel differences between carriers
//! measure colour representation only.
//!
//! Pipeline: a scene file ([`scene_file`]) is loaded into a carrier-independent [`Scene`]
//! (triangles in a SAH [`bvh::Bvh`], materials as spectrum ids) and a
//! [`carrier::CarrierInputs`] (the spectra, observer, RGB convention, sharp basis); each
//! carrier builds its tables from the inputs; [`render::render`] produces an XYZ image that
//! [`image_out`] writes as EXR/PNG.
//!
//! The renderer takes a scene and, for the sharp carrier, a [`sharp_model::SharpBasis`]; where
//! the basis came from (a bundle, a fit) is the caller's business.
//!
//! ```
//! use sharp_colour::{Observer, RgbSpace};
//! use sharp_spectra::Grid;
//! use sharp_trace::dispatch::{CarrierChoice, render_carrier};
//! use sharp_trace::render::RenderSettings;
//! use sharp_trace::scene_file::{LoadOptions, load_scene};
//! use sharp_trace::setup::carrier_inputs;
//!
//! let grid = Grid::default();
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../config/scenes/cornell_box.toml");
//! let opts = LoadOptions { grid, light: None, observer: "cie1931-2".into() };
//! let loaded = load_scene(std::path::Path::new(path), &opts).unwrap();
//! let inputs = carrier_inputs(&loaded, &grid, &Observer::cie1931_2(&grid), &RgbSpace::srgb(), None)
//!     .unwrap();
//! let settings = RenderSettings { width: 8, height: 8, spp: 1, seed: 1, progress: false,
//!     path: Default::default() };
//! let rgb = render_carrier(CarrierChoice::Rgb, &loaded.scene, &inputs, &settings).unwrap();
//! let spectral = render_carrier(CarrierChoice::Spectral, &loaded.scene, &inputs, &settings)
//!     .unwrap();
//! // Same paths, different colour carriers: the images have the same size and light mask.
//! assert_eq!(rgb.image.light_mask, spectral.image.light_mask);
//! assert!(spectral.image.pixels.iter().all(|p| p.iter().all(|v| v.is_finite())));
//! ```

pub mod bvh;
pub mod camera;
pub mod carrier;
pub mod compare;
pub mod dispatch;
pub mod image_out;
pub mod integrator;
pub mod math;
pub mod mesh;
pub mod obj;
pub mod render;
pub mod rng;
pub mod scene;
pub mod scene_file;
pub mod setup;
pub mod spectral_exr;
pub mod spectrum_source;
pub mod thin_film;

pub use scene::Scene;

/// Errors of scene loading, setup and output.
#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    /// A carrier could not be set up for these inputs.
    #[error("{0}")]
    Setup(String),
    /// A scene file or its referenced files are invalid.
    #[error("{0}")]
    Scene(String),
    /// Writing or reading an image failed.
    #[error("{0}")]
    Image(String),
}
