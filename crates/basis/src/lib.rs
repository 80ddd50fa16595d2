//! Sharp spectral bases: PCA of colour signals, the sharpening transform T, and evaluation in
//! CIEDE2000.
//!
//! This crate implements the method of Drew & Finlayson ("Multispectral processing without
//! spectra", JOSA A 20(7), 2003) as developed for rendering by C. A. Waddle ("Real-Time
//! Spectral Rendering", CIC 2013; "Fast spectral multiplication for real-time rendering",
//! thesis, 2018): a 61 x m orthonormal basis Q from the colour signals E_i * S_j (and second
//! bounces E_i * S_j * S_k), and an m x m transform T so that the coefficients of the sharp
//! basis Q~ = Q T multiply componentwise.
//!
//! - [`fit_basis`] fits one m ([`fit`]: PCA, starts, solver); [`auto_m`] walks m upward to a
//!   dE00 target; [`sharpen`] holds the objective and the solvers.
//! - [`evaluate`] measures a basis and its baselines ([`baselines`]) on one- and two-bounce
//!   colour signals, with the two-bounce pairs of [`pairs`].
//! - The result types (the basis, the report, the statistics) live in `sharp-model`, which the
//!   consumers of a basis use without this crate's solvers.
//!
//! ```
//! use sharp_basis::{FitOptions, fit_basis};
//! use sharp_basis::evaluate::{EvalOptions, evaluate, worst_p99};
//! use sharp_colour::Observer;
//! use sharp_spectra::{Grid, SpectrumKind, SpectrumSet, library};
//!
//! let grid = Grid::default();
//! let mut lights = SpectrumSet::new(grid, SpectrumKind::Illuminant);
//! lights.spectra.push(library::illuminant("D65", &grid).unwrap());
//! let materials = library::reflectances("colorchecker24", &grid).unwrap();
//! let fit = fit_basis(&lights, &materials, 6, &FitOptions::default()).unwrap();
//! let observer = Observer::cie1931_2(&grid);
//! let errors = evaluate(&fit.basis, &lights, &materials, &observer, &EvalOptions::default())
//!     .unwrap();
//! assert!(worst_p99(&errors) < 2.0, "m = 6 on the ColorChecker under D65");
//! ```

pub mod auto_m;
pub mod baselines;
pub mod evaluate;
pub mod fit;
pub mod pairs;
pub mod path_check;
pub mod pca;
pub mod sharpen;
pub mod signals;

// The data model, for the paths `crate::report::..` / `crate::stats::..` inside this crate.
use sharp_model::{report, stats};

pub use fit::{
    CandidateScorer, FitError, FitObjective, FitOptions, FitOutcome, NestedFitter, Solver,
    SpectralWeighting, fit_basis, fit_basis_scored,
};
pub use pca::{pca_basis, signal_rank};
pub use sharp_model::{
    AutoMReport, BounceErrors, ErrorStats, FitReport, InputFile, LightErrors, SharpBasis,
};
pub use signals::LightWeighting;
