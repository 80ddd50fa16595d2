//! The generated shaders run on a GPU API (wgpu; Mesa lavapipe in CI) and agree with the f64
//! formula M (e .* s) for every light x material of a bundle, plus second bounces
//! M (e .* s_a .* s_b) for a sample of material pairs, to 1e-5 relative.
//!
//! Metric: max over pixels of max_c |gpu_c - ref_c| / max_c |ref_c| (relative to the pixel's
//! largest component: f32 keeps about 7 digits of the pixel's magnitude, not of a component
//! that is near zero). Without a wgpu adapter the tests print `SKIPPED: no wgpu adapter` and
//! return early.

mod common;

use common::gpu::{GpuRun, run_jobs};
use common::{fixture, jobs, max_relative_error};
use sharp_codegen::{CodegenInput, GlslVersion, Language, generate};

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
            assert!(
                err <= TOLERANCE,
                "{label}: max relative error {err:e} > {TOLERANCE:e}"
            );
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
            .parse(
                &naga::front::glsl::Options::from(naga::ShaderStage::Compute),
                &glsl,
            )
            .unwrap_or_else(|e| panic!("{}", e.emit_to_string(&glsl)));
        let info = naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(&module)
        .expect("valid GLSL module");
        let wgsl =
            naga::back::wgsl::write_string(&module, &info, naga::back::wgsl::WriterFlags::empty())
                .expect("naga WGSL writer");
        if !check_on_gpu(&input, &wgsl, &format!("GLSL {}", input.bundle_name)) {
            return;
        }
    }
}

/// A real `sharp_bundle::Bundle` (the crate's example bundle, and any `.sharp` file named by
/// SHARP_TEST_BUNDLE): the reference is the bundle's own f64 `coeffs_to(space, mul(e, s))`.
#[test]
fn generated_wgsl_matches_bundle_coeffs_to_on_gpu() {
    use sharp_bundle::{Bundle, DisplaySpace, mul};
    let mut bundles = vec![("example".to_string(), sharp_bundle::example_bundle())];
    if let Some(p) = std::env::var_os("SHARP_TEST_BUNDLE") {
        let p = std::path::PathBuf::from(p);
        bundles.push((
            p.display().to_string(),
            Bundle::read(&p).expect("SHARP_TEST_BUNDLE readable"),
        ));
    }
    for (name, bundle) in bundles {
        for space in DisplaySpace::ALL {
            let input = CodegenInput::from_bundle(&bundle, &name, space);
            // The generic reference (M from the input) must be the bundle's own mapping.
            for (l, e) in bundle.lights().iter().enumerate() {
                for (s, mat) in bundle.materials().iter().enumerate() {
                    let r =
                        common::reference_rgb(&input, [l as u32, s as u32, common::NO_SECOND, 0]);
                    let b = bundle.coeffs_to(space, &mul(&e.coeffs, &mat.coeffs));
                    for c in 0..3 {
                        assert!(
                            (r[c] - b[c]).abs() <= 1e-12 * b[c].abs().max(1.0),
                            "{name} {space}: {r:?} vs {b:?}"
                        );
                    }
                }
            }
            let src = generate(&input, Language::Wgsl, true).unwrap();
            let shader = format!("{src}{}", common::WGSL_KERNEL);
            if !check_on_gpu(&input, &shader, &format!("WGSL bundle {name} {space}")) {
                return;
            }
        }
    }
}
