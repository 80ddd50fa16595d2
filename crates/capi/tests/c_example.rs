//! Builds examples/c/sharp_example.c with the system C compiler against include/sharp.h and
//! the static library, runs it on the example bundle, and compares every number it prints with
//! what the Rust crate computes.

use sharp_bundle::{DisplaySpace, example_bundle, mul};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Builds the static library (`cargo test` builds only the rlib for the tests) into the
/// same target directory and profile as the test and returns its path:
/// target/debug/libsharp.a (target/release/ under `cargo test --release`).
fn static_library() -> PathBuf {
    // The test binary is target/<profile>/deps/c_example-HASH.
    let exe = std::env::current_exe().unwrap();
    let profile_dir = exe.parent().unwrap().parent().unwrap();
    let target_dir = profile_dir.parent().unwrap();
    let mut build = Command::new(env!("CARGO"));
    build
        .args([
            "build",
            "--locked",
            "-p",
            "sharp-capi",
            "--lib",
            "--target-dir",
        ])
        .arg(target_dir);
    if profile_dir.file_name() == Some(std::ffi::OsStr::new("release")) {
        build.arg("--release");
    }
    let out = build.output().unwrap();
    assert!(
        out.status.success(),
        "cargo build -p sharp-capi failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    profile_dir.join("libsharp.a")
}

fn row_major(m: &nalgebra::DMatrix<f64>) -> Vec<f64> {
    (0..m.nrows())
        .flat_map(|r| (0..m.ncols()).map(move |c| m[(r, c)]))
        .collect()
}

fn numbers(line: &[&str]) -> Vec<f64> {
    line.iter().map(|v| v.parse::<f64>().unwrap()).collect()
}

#[test]
fn the_c_example_compiles_runs_and_agrees_with_rust() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let lib = static_library();
    assert!(lib.exists(), "{} was not built", lib.display());
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let dir = tempfile::tempdir().unwrap();
    let exe = dir.path().join("sharp_example");
    let out = Command::new(&cc)
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-I"])
        .arg(root.join("include"))
        .arg(root.join("examples/c/sharp_example.c"))
        .arg(&lib)
        .args(["-lpthread", "-ldl", "-lm", "-o"])
        .arg(&exe)
        .output()
        .unwrap_or_else(|e| panic!("cannot run the C compiler '{cc}': {e}"));
    assert!(
        out.status.success(),
        "{cc} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let b = example_bundle();
    let bundle = dir.path().join("example.sharp");
    b.write_atomic(&bundle).unwrap();
    let run = Command::new(&exe).arg(&bundle).output().unwrap();
    let stdout = String::from_utf8(run.stdout).unwrap();
    assert!(
        run.status.success(),
        "sharp_example failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let lines: HashMap<&str, Vec<&str>> = stdout
        .lines()
        .map(|l| {
            let mut w = l.split(' ');
            (w.next().unwrap(), w.collect())
        })
        .collect();
    let get = |k: &str| numbers(&lines[k]);

    let (n, m) = (b.grid().len(), b.m());
    assert_eq!(get("m"), [m as f64]);
    assert_eq!(get("n"), [n as f64]);
    assert_eq!(get("grid"), [400.0, 700.0, 50.0]);
    assert_eq!(get("wavelengths"), b.grid().wavelengths());
    let table = |t: &[sharp_bundle::NamedCoefficients]| -> Vec<f64> {
        t.iter().flat_map(|e| e.coeffs.clone()).collect()
    };
    for (key, want, shape) in [
        ("basis", row_major(&b.basis().basis), [n, m]),
        ("pinv", row_major(&b.basis().pinv), [m, n]),
        ("Q", row_major(&b.basis().q), [n, m]),
        ("T", row_major(&b.basis().t), [m, m]),
        ("cmfs", row_major(b.cmfs()), [n, 3]),
        (
            "to_srgb_linear",
            row_major(b.to_rgb(DisplaySpace::SrgbLinear)),
            [3, m],
        ),
        (
            "to_rec2020",
            row_major(b.to_rgb(DisplaySpace::Rec2020)),
            [3, m],
        ),
        (
            "to_acescg",
            row_major(b.to_rgb(DisplaySpace::Acescg)),
            [3, m],
        ),
        ("to_xyz", row_major(b.to_rgb(DisplaySpace::Xyz)), [3, m]),
        ("lights", table(b.lights()), [2, m]),
        ("materials", table(b.materials()), [2, m]),
    ] {
        // %.17g round-trips a double exactly.
        assert_eq!(get(key), want, "{key}");
        assert_eq!(
            get(&format!("shape_{key}")),
            [shape[0] as f64, shape[1] as f64]
        );
    }
    assert_eq!(lines["light"], ["1", "ramp"]); // the last light line wins in the map
    assert!(stdout.contains("light 0 E\n"));

    // The C program's own spectra, projected, multiplied and displayed by Rust.
    let w = b.grid().wavelengths();
    let t: Vec<f64> = w.iter().map(|x| (x - 400.0) / 300.0).collect();
    let light: Vec<f64> = t.iter().map(|t| 0.5 + t).collect();
    let refl: Vec<f64> = t.iter().map(|t| 0.2 + 0.6 * t * t).collect();
    let (e, s) = (b.project(&light), b.project(&refl));
    let es = mul(&e, &s);
    assert_eq!(get("project_light"), e);
    assert_eq!(get("project_reflectance"), s);
    assert_eq!(get("one_bounce"), es);
    assert_eq!(
        get("srgb_linear"),
        b.coeffs_to(DisplaySpace::SrgbLinear, &es)
    );
    assert_eq!(get("xyz"), b.coeffs_to(DisplaySpace::Xyz, &es));

    assert_eq!(get("error_null"), [1.0]);
    assert_eq!(get("error_size"), [2.0]);
    assert_eq!(
        lines["error_size_message"].join(" "),
        "spectrum has 6 elements, the bundle needs 7"
    );
    assert_eq!(get("error_matrix_id"), [4.0]);
    assert_eq!(get("error_open"), [3.0]);
    assert!(
        lines["error_open_message"]
            .join(" ")
            .starts_with("/nonexistent/none.sharp")
    );
    assert_eq!(get("memory_equal"), [1.0]);
    assert_eq!(get("error_damaged"), [3.0]);
}
