//! The generated shaders run on a GPU API (wgpu; Mesa lavapipe in CI) and agree with the f64
//! formula M (e .* s) for every light x material of a bundle, plus second bounces
//! M (e .* s_a .* s_b) for a sample of material pairs, to 1e-5 relative.
//!
//! Metric: max over pixels of max_c |gpu_c - ref_c| / max_c |ref_c| (relative to the pixel's
//! largest component: f32 keeps about 7 digits of the pixel's magnitude, not of a component
//! that is near zero). Without a wgpu adapter the tests print `SKIPPED: no wgpu adapter` and
//! return early.

mod common;

use common::gpu::{run_jobs, GpuRun};
use common::{fixture, jobs, max_relative_error};
use sharp_codegen::{generate, CodegenInput, GlslVersion, Language};

const TOLERANCE: f64 = 1e-5;
const PAIRS: usize = 300;

fn check_on_gpu(input: &CodegenInput, shader: &str, label: &str) -> bool {
    let jobs = jobs(input, PAIRS);
    match run_jobs(shader, &jobs).unwrap_or_else(|e| panic!("{label}: {e}")) {
        GpuRun::NoAdapter => {
            println!("SKIPPED: no wgpu adapter ({label})");
            false
        }
        GpuRun::Output(out, adapter) => {
            let (err, at) = max_relative_error(input, &jobs, &out);
            let ref_rgb = common::reference_rgb(input, jobs[at]);
            println!(
                "{label}: {} jobs ({} light x material, {} second-bounce) on {adapter}: max relative error {err:.3e} at job {:?} (gpu {:?}, f64 {:?})",
                jobs.len(),
                input.lights.len() * input.materials.len(),
                jobs.len() - input.lights.len() * input.materials.len(),
                jobs[at],
                &out[at][..3],
                ref_rgb
            );
            assert!(err <= TOLERANCE, "{label}: max relative error {err:e} > {TOLERANCE:e}");
            true
        }
    }
}

#[test]
fn generated_wgsl_matches_f64_on_gpu() {
    for m in [3, 4, 6, 8, 12] {
        for sharpen in [false, true] {
            let input = fixture::input(m, sharpen);
            let src = generate(&input, Language::Wgsl, true).unwrap();
            let shader = format!("{src}{}", common::WGSL_KERNEL);
            if !check_on_gpu(&input, &shader, &format!("WGSL {}", input.bundle_name)) {
                return;
            }
        }
    }
}

/// GLSL 450 -> naga GLSL front end -> naga IR (validated) -> WGSL -> wgpu. The translation is
/// naga's; the semantics executed are those of the generated GLSL.
#[test]
fn generated_glsl_matches_f64_on_gpu_via_naga() {
    for m in [3, 4, 6, 8, 12] {
        let input = fixture::input(m, true);
        let src = generate(&input, Language::Glsl(GlslVersion::Core450), true).unwrap();
        let glsl = format!("{src}{}", common::GLSL_KERNEL);
        let module = naga::front::glsl::Frontend::default()
            .parse(&naga::front::glsl::Options::from(naga::ShaderStage::Compute), &glsl)
            .unwrap_or_else(|e| panic!("{}", e.emit_to_string(&glsl)));
        let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
            .validate(&module)
            .expect("valid GLSL module");
        let wgsl = naga::back::wgsl::write_string(&module, &info, naga::back::wgsl::WriterFlags::empty())
            .expect("naga WGSL writer");
        if !check_on_gpu(&input, &wgsl, &format!("GLSL {}", input.bundle_name)) {
            return;
        }
    }
}
