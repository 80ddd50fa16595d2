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

pub mod bvh;
pub mod camera;
pub mod carrier;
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
