//! The sharp demo and its report.
//!
//! [`demo::run_demo`] fits sharp bases for the bundled Cornell box under D65, A, F2 and their
//! mixture, renders the scene with every colour carrier on the same paths, and measures cost
//! and colour error; [`html::report_html`] and [`plot::speed_plot`] turn the resulting
//! [`model::DemoReport`] into a page a person reads.
//!
//! The measuring parts are usable alone: [`render_bench`] renders every carrier on the same
//! paths and times them, [`compare`] gives per-pixel CIEDE2000 between two renders, and
//! [`de_map`] draws such a map.
//!
//! ```
//! use sharp_colour::Xyz;
//! use sharp_model::error_stats_of_present;
//! use sharp_report::compare::delta_e_2000_map;
//! use sharp_trace::render::XyzImage;
//!
//! let reference = XyzImage {
//!     width: 2,
//!     height: 1,
//!     pixels: vec![[0.2, 0.2, 0.2], [0.5, 0.4, 0.3]],
//!     light_mask: vec![false, true],
//!     nonfinite_samples: 0,
//! };
//! let test = [[0.2, 0.21, 0.2], [9.0, 9.0, 9.0]];
//! let de = delta_e_2000_map(&reference, &test, Xyz::new(0.95, 1.0, 1.09));
//! assert!(de[1].is_none(), "light pixels are not compared");
//! let stats = error_stats_of_present(&de).unwrap();
//! assert!(stats.max > 0.0 && stats.count == 1);
//! ```

pub use sharp_trace::compare;
pub mod de_map;
pub mod demo;
pub mod fit_scene;
pub mod gpu_section;
pub mod html;
pub mod model;
pub mod peer;
pub mod plot;
pub mod plot_basis;
pub mod plot_m;
pub mod progress;
pub mod published;
pub mod render_bench;
pub mod verdict;

pub use demo::{DemoPlan, default_scene, run_demo};
pub use model::{DeStats, DemoReport, LightSection, Published, Row};

/// Why the demo stopped: a sentence naming the step and what went wrong.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct DemoError(pub String);
