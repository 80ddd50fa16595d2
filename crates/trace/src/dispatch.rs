//! From a runtime carrier choice to the compiled carrier type: `Sharp<M>` for M = 3..=12 and
//! `Spectral<N>` for the grids sharp supports (31, 61 or 81 samples).

use crate::TraceError;
use crate::carrier::{Carrier, CarrierInputs, Hero, Rgb, Sharp, Spectral};
use crate::render::{RenderSettings, XyzImage, render};
use crate::scene::Scene;
use std::time::{Duration, Instant};

/// Smallest and largest sharp m compiled.
pub const SHARP_M_RANGE: (usize, usize) = (3, 12);
/// Grid sizes the spectral carrier is compiled for (400:700:10, 400:700:5, 380:780:5).
pub const SPECTRAL_N: [usize; 3] = [31, 61, 81];

/// Which carrier to render with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CarrierChoice {
    /// Linear RGB.
    Rgb,
    /// m sharp coefficients.
    Sharp(usize),
    /// The full grid spectrum.
    Spectral,
    /// Four hero wavelengths.
    Hero,
}

impl CarrierChoice {
    /// `rgb`, `sharp`, `spectral` or `hero`.
    pub fn kind(&self) -> &'static str {
        match self {
            CarrierChoice::Rgb => "rgb",
            CarrierChoice::Sharp(_) => "sharp",
            CarrierChoice::Spectral => "spectral",
            CarrierChoice::Hero => "hero",
        }
    }
    /// A label such as `sharp m=6`.
    pub fn label(&self) -> String {
        match self {
            CarrierChoice::Sharp(m) => format!("sharp m={m}"),
            c => c.kind().to_string(),
        }
    }
}

/// A finished render and the time its tracing took (table setup excluded).
pub struct Rendered {
    /// The image.
    pub image: XyzImage,
    /// Wall time of `render` alone.
    pub seconds: f64,
}

fn run<C: Carrier>(
    scene: &Scene,
    inputs: &CarrierInputs,
    settings: &RenderSettings,
) -> Result<Rendered, TraceError> {
    let tables = C::tables(inputs)?;
    let t0 = Instant::now();
    let image = render::<C>(scene, &tables, settings);
    let seconds = Duration::as_secs_f64(&t0.elapsed());
    Ok(Rendered { image, seconds })
}

macro_rules! sharp_dispatch {
    ($m:expr, $scene:expr, $inputs:expr, $settings:expr, [$($k:literal),*]) => {
        match $m {
            $($k => run::<Sharp<$k>>($scene, $inputs, $settings),)*
            m => Err(TraceError::Setup(format!(
                "sharp carrier supports m = {}..={}, not {m}", SHARP_M_RANGE.0, SHARP_M_RANGE.1
            ))),
        }
    };
}

/// Renders `scene` with the chosen carrier.
pub fn render_carrier(
    choice: CarrierChoice,
    scene: &Scene,
    inputs: &CarrierInputs,
    settings: &RenderSettings,
) -> Result<Rendered, TraceError> {
    match choice {
        CarrierChoice::Rgb => run::<Rgb>(scene, inputs, settings),
        CarrierChoice::Hero => run::<Hero>(scene, inputs, settings),
        CarrierChoice::Sharp(m) => sharp_dispatch!(
            m,
            scene,
            inputs,
            settings,
            [3, 4, 5, 6, 7, 8, 9, 10, 11, 12]
        ),
        CarrierChoice::Spectral => match inputs.n() {
            31 => run::<Spectral<31>>(scene, inputs, settings),
            61 => run::<Spectral<61>>(scene, inputs, settings),
            81 => run::<Spectral<81>>(scene, inputs, settings),
            n => Err(TraceError::Setup(format!(
                "the spectral carrier is compiled for grids of {SPECTRAL_N:?} samples; this grid has {n}"
            ))),
        },
    }
}
