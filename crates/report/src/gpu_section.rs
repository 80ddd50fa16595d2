//! The demo report's GPU section: the seed's textured-quad test (`sharp_gpu::bench::run_quad`,
//! the code of `sharp bench gpu`) at a small size with few frames, ambient and 4 lights, when
//! the machine has an adapter (lavapipe counts); otherwise the section says "no GPU adapter".
//!
//! The bases are fitted once per m for the four lights (D65, A, F2, F11) and the quad's 1,293
//! chips, and serve both lightings (the ambient light, D65, is one of the four).

use crate::DemoError;
use serde::{Deserialize, Serialize};
use sharp_gpu::bench::{BenchOptions, NamedBundle, run_quad};
use sharp_gpu::{Gpu, GpuError, Lighting, Packing, QuadScene, bases};

/// What the section runs.
#[derive(Clone, Debug)]
pub struct GpuPlan {
    /// Frame width and height.
    pub size: (u32, u32),
    /// Timed frames per representation.
    pub frames: u32,
    /// Sharp m values.
    pub m: Vec<usize>,
}

impl Default for GpuPlan {
    /// 256 x 192, 5 frames, m = 4 and 8: a few seconds on lavapipe.
    fn default() -> GpuPlan {
        GpuPlan {
            size: (256, 192),
            frames: 5,
            m: vec![4, 8],
        }
    }
}

/// The GPU section of a demo report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GpuSection {
    /// `ok` or `no GPU adapter`.
    pub status: String,
    /// What was run, or why nothing was.
    pub message: String,
    /// Each run's table as `sharp bench gpu` prints it (ambient, then 4 lights).
    pub tables: Vec<String>,
    /// Each run's report as `sharp bench gpu --json` writes it.
    pub runs: Vec<serde_json::Value>,
}

/// Runs the section. No adapter is not an error (the section says so); any other GPU failure
/// is.
pub fn gpu_section(plan: &GpuPlan) -> Result<GpuSection, DemoError> {
    let gpu = match Gpu::new() {
        Ok(g) => g,
        Err(GpuError::NoAdapter(why)) => {
            return Ok(GpuSection {
                status: "no GPU adapter".into(),
                message: format!("no GPU adapter ({why}); the GPU bench was not run"),
                tables: Vec::new(),
                runs: Vec::new(),
            });
        }
        Err(e) => return Err(DemoError(format!("GPU section: {e}"))),
    };
    let err = |e: GpuError| DemoError(format!("GPU section: {e}"));
    let (w, h) = plan.size;
    let four = QuadScene::new(w, h, Lighting::Lights(4)).map_err(err)?;
    let mut bundles = Vec::new();
    for &m in &plan.m {
        bundles.push(NamedBundle {
            name: format!("fit-m{m}"),
            bundle: bases::fit_bundle(&four, m).map_err(err)?,
        });
    }
    let mut tables = Vec::new();
    let mut runs = Vec::new();
    for lighting in [Lighting::Ambient, Lighting::Lights(4)] {
        let opts = BenchOptions {
            width: w,
            height: h,
            frames: plan.frames,
            lighting,
            packings: Packing::DEFAULT.to_vec(),
            spectral: true,
        };
        let report = run_quad(
            &gpu,
            &opts,
            &bundles,
            "fitted in process for the 4 lights (D65, A, F2, F11) and the quad's chips",
            &mut |_| {},
        )
        .map_err(err)?;
        tables.push(report.to_text());
        runs.push(serde_json::to_value(&report).map_err(|e| DemoError(e.to_string()))?);
    }
    Ok(GpuSection {
        status: "ok".into(),
        message: format!(
            "the quad bench of sharp bench gpu at {w}x{h}, {} frames, m = {}, packings {}, \
             spectral also from storage buffers, ambient and 4 lights (bases fitted for the 4 \
             lights), on {} ({})",
            plan.frames,
            plan.m
                .iter()
                .map(|m| m.to_string())
                .collect::<Vec<_>>()
                .join(","),
            Packing::DEFAULT.map(|p| p.to_string()).join(", "),
            gpu.adapter.name,
            gpu.adapter.backend
        ),
        tables,
        runs,
    })
}
