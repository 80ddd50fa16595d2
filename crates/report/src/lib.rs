//! The sharp demo and its report.
//!
//! [`demo::run_demo`] fits sharp bases for the bundled Cornell box under D65, A, F2 and their
//! mixture, renders the scene with every colour carrier on the same paths, and measures cost
//! and colour error; [`html::report_html`] and [`plot::write_plot`] turn the resulting
//! [`model::DemoReport`] into a page a person reads.

pub mod compare;
pub mod de_map;
pub mod demo;
pub mod fit_scene;
pub mod html;
pub mod model;
pub mod plot;
pub mod published;
pub mod render_bench;

pub use demo::{DemoPlan, default_scene, run_demo};
pub use model::{DeStats, DemoReport, LightSection, Published, Row};

/// Why the demo stopped: a sentence naming the step and what went wrong.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct DemoError(pub String);
