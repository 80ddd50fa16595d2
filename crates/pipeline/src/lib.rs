//! The fit pipeline: the one place where a scene's lights and materials become a `.sharp`
//! bundle.
//!
//! A [`FitRequest`] names what to fit (lights, materials, a fixed m or `auto` with a dE00
//! target, solver options, how to evaluate); [`run_fit`] fits the basis, evaluates it and its
//! baselines on one draw of two-bounce pairs, writes those same pairs into the bundle, and
//! returns a [`FitRun`] with the outcome, the evaluation, the report and the bundle. `sharp
//! fit`, `sharp demo` and any build pipeline call this function, so a bundle's report, its
//! pair section and its input hashes are made one way.
//!
//! [`provenance`] hashes inputs (files by their bytes, library and in-memory data by their
//! sampled values); [`scene`] turns a loaded scene into a request and tells whether a
//! bundle's fit covers a scene; [`preview`] scores a scene fit's candidate transforms by a
//! small render of the scene ([`run_fit_scored`]).
//!
//! ```
//! use sharp_pipeline::{FitRequest, MChoice, run_fit};
//! use sharp_spectra::{Grid, SpectrumKind, SpectrumSet, library};
//!
//! let grid = Grid::default();
//! let mut lights = SpectrumSet::new(grid, SpectrumKind::Illuminant);
//! lights.spectra.push(library::illuminant("A", &grid).unwrap());
//! let materials = library::reflectances("colorchecker24", &grid).unwrap();
//!
//! let mut request = FitRequest::new(lights, materials, MChoice::Fixed(6));
//! request.eval.two_bounce_pairs = 200;
//! let run = run_fit(&request, &mut |_stage| {}).unwrap();
//!
//! // The bundle stores the pairs its report was computed on, and knows what it was fitted for.
//! assert_eq!(run.bundle.two_bounce_pairs().len(), run.pairs.len());
//! assert!(run.bundle.in_fit_light("A").is_some());
//! assert!(run.report.per_light[0].sharp.one_bounce.p99 < 2.0);
//!
//! let dir = tempfile::tempdir().unwrap();
//! run.bundle.write_atomic(&dir.path().join("a.sharp")).unwrap();
//! ```

pub mod error;
pub mod preview;
pub mod provenance;
pub mod request;
pub mod run;
pub mod scene;

pub use error::PipelineError;
pub use preview::PreviewScorer;
pub use request::{FitRequest, MAX_M, MChoice};
pub use run::{FitRun, FitSeries, FitStage, run_fit, run_fit_scored};
