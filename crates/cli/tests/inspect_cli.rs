//! `sharp inspect`: the human summary, the JSON view, and clear errors on bad files.

use serde_json::Value;
use sharp_bundle::{DisplaySpace, example_bundle};
use std::path::Path;
use std::process::{Command, Output};

fn inspect(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sharp"))
        .arg("inspect")
        .args(args)
        .output()
        .expect("run sharp")
}

fn write_example(dir: &Path) -> std::path::PathBuf {
    let path = dir.join("example.sharp");
    example_bundle().write_atomic(&path).unwrap();
    path
}

fn rows(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .expect("array of rows")
        .iter()
        .map(|r| {
            r.as_array()
                .expect("row")
                .iter()
                .map(|x| x.as_f64().expect("number"))
                .collect()
        })
        .collect()
}

#[test]
fn human_summary_shows_header_and_error_table() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_example(dir.path());
    let out = inspect(&[path.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let b = example_bundle();
    assert!(text.contains(".sharp bundle format 1.0"), "{text}");
    assert!(
        text.contains(&format!("CRC-32 {}", b.checksum_hex())),
        "{text}"
    );
    assert!(
        text.contains("grid 400:700:50 (7 samples), m = 3, observer cie1931-2"),
        "{text}"
    );
    assert!(text.contains("cond(T) = 1.5"), "{text}");
    assert!(text.contains("display white: d65"), "{text}");
    // One table row per light with the six statistics.
    let row = text
        .lines()
        .find(|l| l.starts_with("ramp"))
        .expect("row for light 'ramp'");
    let nums: Vec<f64> = row
        .split_whitespace()
        .filter_map(|t| t.parse().ok())
        .collect();
    assert_eq!(nums, vec![0.1, 0.2, 0.3, 0.1, 0.2, 0.3], "{row}");
}

#[test]
fn json_has_every_matrix_and_table_with_the_stored_values() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_example(dir.path());
    let out = inspect(&[path.to_str().unwrap(), "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: Value = serde_json::from_slice(&out.stdout).expect("valid JSON");
    let b = example_bundle();
    assert_eq!(j["format_version"], "1.0");
    assert_eq!(j["tool_version"], "sharp example");
    assert_eq!(j["checksum"], b.checksum_hex());
    assert_eq!(j["grid"]["start_nm"], 400.0);
    assert_eq!(j["grid"]["end_nm"], 700.0);
    assert_eq!(j["grid"]["step_nm"], 50.0);
    assert_eq!(j["observer"], "cie1931-2");
    assert_eq!(j["m"], 3);
    let (n, m) = (7, 3);
    let basis = rows(&j["basis"]);
    let pinv = rows(&j["pinv"]);
    let q = rows(&j["Q"]);
    let t = rows(&j["T"]);
    assert_eq!((basis.len(), basis[0].len()), (n, m));
    assert_eq!((pinv.len(), pinv[0].len()), (m, n));
    assert_eq!((q.len(), t.len(), t[0].len()), (n, m, m));
    for i in 0..n {
        for c in 0..m {
            // Shortest round-trip decimals, parsed exactly (serde_json `float_roundtrip`).
            assert_eq!(
                basis[i][c],
                b.basis().basis[(i, c)],
                "JSON numbers must round-trip exactly"
            );
            // The JSON alone is enough to check Q~ = Q T.
            let qt: f64 = (0..m).map(|k| q[i][k] * t[k][c]).sum();
            assert!((qt - basis[i][c]).abs() < 1e-12);
        }
    }
    for s in DisplaySpace::ALL {
        let mtx = rows(&j["to_rgb"][s.name()]);
        assert_eq!((mtx.len(), mtx[0].len()), (3, m), "{s}");
        assert_eq!(mtx[2][1], b.to_rgb(s)[(2, 1)], "{s}");
    }
    let e: Vec<f64> = j["lights"]["E"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(e, b.in_fit_light("E").unwrap());
    assert_eq!(j["materials"].as_object().unwrap().len(), 2);
    assert_eq!(j["report"]["cond_T"], 1.5);
    assert_eq!(j["report"]["cond_t"], 1.5);
    let l = &j["report"]["per_light"][0];
    assert_eq!(l["light"], "E");
    for bounce in ["one_bounce", "two_bounce"] {
        for k in ["median", "p99", "max"] {
            assert!(l["sharp"][bounce][k].is_number(), "{bounce}.{k}");
        }
    }
    assert_eq!(j["two_bounce_pairs"], serde_json::json!([[0, 1], [1, 1]]));
}

fn assert_fails_with(path: &Path, expect: &str) {
    for json in [false, true] {
        let mut args = vec![path.to_str().unwrap()];
        if json {
            args.push("--json");
        }
        let out = inspect(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "accepted {}", path.display());
        assert!(out.stdout.is_empty(), "printed output for a bad file");
        assert!(
            err.contains(&path.display().to_string()),
            "error does not name the file: {err}"
        );
        assert!(err.contains(expect), "expected '{expect}' in: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn bad_files_give_clear_errors_and_a_failure_status() {
    let dir = tempfile::tempdir().unwrap();
    let good = example_bundle().to_bytes();
    let put = |name: &str, bytes: &[u8]| {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    };
    assert_fails_with(&dir.path().join("missing.sharp"), "No such file");
    assert_fails_with(&put("empty.sharp", b""), "truncated");
    assert_fails_with(&put("half.sharp", &good[..good.len() / 2]), "truncated");
    assert_fails_with(
        &put("text.sharp", b"wavelength_nm,D65\n400,82.75\n"),
        "not a .sharp bundle",
    );
    let mut flipped = good.clone();
    flipped[good.len() / 3] ^= 0x20;
    assert_fails_with(&put("flipped.sharp", &flipped), "checksum mismatch");
    let mut v2 = good.clone();
    v2[8] = 2;
    assert_fails_with(&put("v2.sharp", &v2), "format version 2.0 is not supported");
}
