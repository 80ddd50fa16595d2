//! `sharp fit`, `sharp eval` and `sharp bench fit` end to end: outputs parse, numbers agree
//! between commands, fits are reproducible byte for byte, and bad input gives a clear error,
//! a non-zero exit and no output file.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn sharp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sharp"))
        .args(args)
        .output()
        .expect("run sharp")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn ok(o: &Output) -> String {
    assert!(o.status.success(), "sharp failed: {}", stderr(o));
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn path_str(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Fits ColorChecker under D65 at m = 4 with a small pair sample and returns (bundle, report).
fn small_fit(dir: &Path, name: &str, extra: &[&str]) -> (PathBuf, Value) {
    let out = dir.join(name);
    let m = if extra.contains(&"--m") {
        vec![]
    } else {
        vec!["--m", "4"]
    };
    let mut args = vec![
        "fit",
        "--lights",
        "D65",
        "--materials",
        "colorchecker24",
        "--pairs",
        "200",
    ];
    args.extend_from_slice(&m);
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--out", path_str(&out), "--json"]);
    let stdout = ok(&sharp(&args));
    (
        out,
        serde_json::from_str(&stdout).expect("--json prints the report"),
    )
}

#[test]
fn fit_writes_a_bundle_and_a_json_report_with_every_baseline() {
    let dir = tempfile::tempdir().unwrap();
    let (out, report) = small_fit(dir.path(), "cc.sharp", &[]);
    assert!(std::fs::metadata(&out).unwrap().len() > 0);
    assert_eq!(report["m"], 4);
    assert_eq!(report["solver"], "reduced");
    assert_eq!(report["lab_reference"], "light-white");
    assert!(report["cond_T"].is_number() || report["cond_t"].is_number());
    let light = &report["per_light"][0];
    assert_eq!(light["light"], "D65");
    assert_eq!(light["sharp"]["one_bounce"]["count"], 24);
    // 24 materials have 300 unordered pairs, more than the 200 asked for: a sample of 200.
    assert_eq!(light["sharp"]["two_bounce"]["count"], 200);
    for b in ["rgb", "pca", "pca-light-matrix", "full", "drew-finlayson"] {
        assert!(
            light["baselines"][b]["one_bounce"]["p99"].is_number(),
            "baseline {b} missing: {light}"
        );
    }
    // m = n is exact, and RGB is exact for one bounce under D65 (albedo is defined under D65).
    assert!(
        light["baselines"]["full"]["two_bounce"]["max"]
            .as_f64()
            .unwrap()
            < 1e-6
    );
    assert!(
        light["baselines"]["rgb"]["one_bounce"]["max"]
            .as_f64()
            .unwrap()
            < 1e-6
    );
    let p99 = light["sharp"]["one_bounce"]["p99"].as_f64().unwrap();
    assert!(p99 > 0.0 && p99 < 20.0, "p99 {p99}");
    let inputs = report["inputs"].as_array().unwrap();
    assert_eq!(inputs[0]["path"], "library:D65");
    assert_eq!(inputs[1]["path"], "library:colorchecker24");
    assert!(
        inputs
            .iter()
            .all(|i| i["sha256"].as_str().unwrap().len() == 64)
    );
    assert!(
        report["seconds"].is_null(),
        "timing only with --record-timing"
    );
}

#[test]
fn same_inputs_give_byte_identical_bundles() {
    let dir = tempfile::tempdir().unwrap();
    let (a, _) = small_fit(dir.path(), "a.sharp", &[]);
    let (b, _) = small_fit(dir.path(), "b.sharp", &[]);
    assert_eq!(std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
}

#[test]
fn eval_on_the_fit_sets_reproduces_the_report_and_warns_about_held_out_sets() {
    let dir = tempfile::tempdir().unwrap();
    let (bundle, report) = small_fit(dir.path(), "cc.sharp", &[]);
    let o = sharp(&[
        "eval",
        path_str(&bundle),
        "--lights",
        "D65",
        "--materials",
        "colorchecker24",
        "--json",
    ]);
    let ev: Value = serde_json::from_str(&ok(&o)).unwrap();
    assert!(
        !stderr(&o).contains("not in the bundle's fit"),
        "{}",
        stderr(&o)
    );
    // Same basis, same materials, the bundle's stored pairs: the same numbers, bit for bit.
    assert_eq!(ev["per_light"][0]["sharp"], report["per_light"][0]["sharp"]);

    let o = sharp(&[
        "eval",
        path_str(&bundle),
        "--lights",
        "D65,A",
        "--materials",
        "cie224-r99",
    ]);
    let table = ok(&o);
    let err = stderr(&o);
    assert!(
        err.contains("light(s) not in the bundle's fit") && err.contains(": A"),
        "{err}"
    );
    assert!(err.contains("material(s) not in the bundle's fit"), "{err}");
    assert!(
        table.contains("sharp m=4") && table.contains("rgb"),
        "{table}"
    );
}

#[test]
fn m_auto_says_why_it_stopped() {
    let dir = tempfile::tempdir().unwrap();
    // A generous target is met at once by the smallest m.
    let (_, r) = small_fit(
        dir.path(),
        "easy.sharp",
        &["--m", "auto", "--target-de", "50"],
    );
    assert_eq!(r["m"], 3);
    assert_eq!(r["auto_m"]["target_met"], true);
    assert!(
        r["auto_m"]["reason"]
            .as_str()
            .unwrap()
            .contains("smallest m")
    );
    // An impossible target is missed; the report says by how much.
    let (_, r) = small_fit(
        dir.path(),
        "hard.sharp",
        &["--m", "auto", "--target-de", "0.00001"],
    );
    assert_eq!(r["auto_m"]["target_met"], false);
    let reason = r["auto_m"]["reason"].as_str().unwrap();
    assert!(
        reason.contains("not met") && reason.contains("over the target"),
        "{reason}"
    );
    let tried = r["auto_m"]["tried"].as_array().unwrap();
    assert!(tried.len() >= 2);
}

#[test]
fn config_file_supplies_options_with_paths_relative_to_it() {
    let dir = tempfile::tempdir().unwrap();
    // 380-780 nm every 20 nm: flat 0.5 and a ramp 0.1 -> 0.9.
    let mut csv = String::from("wavelength_nm,flat,ramp\n");
    for w in (380..=780).step_by(20) {
        csv.push_str(&format!(
            "{w},0.5,{:.2}\n",
            0.1 + 0.8 * (w - 380) as f64 / 400.0
        ));
    }
    std::fs::write(dir.path().join("mats.csv"), csv).unwrap();
    std::fs::write(
        dir.path().join("fit.toml"),
        "lights = [\"D65\", \"A\"]\nmaterials = [\"colorchecker24\", \"mats.csv\"]\nm = 3\npairs = 100\n",
    )
    .unwrap();
    let out = dir.path().join("cfg.sharp");
    let cfg = dir.path().join("fit.toml");
    let r: Value = serde_json::from_str(&ok(&sharp(&[
        "fit",
        "--config",
        path_str(&cfg),
        "--out",
        path_str(&out),
        "--json",
    ])))
    .unwrap();
    assert_eq!(r["m"], 3);
    assert_eq!(r["lights"].as_array().unwrap().len(), 2);
    assert_eq!(r["materials"].as_array().unwrap().len(), 26);
    let file_input = &r["inputs"][3];
    assert!(file_input["path"].as_str().unwrap().ends_with("mats.csv"));
    // The hash of the file's bytes: hashlib.sha256 of the same text built in Python
    // ("".join(f"{w},0.5,{0.1+0.8*(w-380)/400:.2f}\\n" for w in range(380,781,20)) after the header).
    assert_eq!(
        file_input["sha256"],
        "3ca69b3097db6a0779bb170c3aa8fec833d74278c27975d84563dd02ac2e8f8f"
    );
}

fn assert_fails_cleanly(args: &[&str], out: &Path, expect: &[&str]) {
    let o = sharp(args);
    assert!(!o.status.success(), "expected failure: {args:?}");
    let err = stderr(&o);
    for e in expect {
        assert!(err.contains(e), "stderr of {args:?} lacks `{e}`:\n{err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out.exists(), "{} was written", out.display());
}

#[test]
fn bad_inputs_give_clear_errors_and_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never.sharp");
    let o = path_str(&out);
    let fit = |extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = ["fit", "--out", o].iter().map(|s| s.to_string()).collect();
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let run = |extra: &[&str], expect: &[&str]| {
        let args = fit(extra);
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        assert_fails_cleanly(&refs, &out, expect);
    };
    run(
        &["--lights", "D66", "--materials", "colorchecker24"],
        &["D66"],
    );
    run(
        &["--lights", "D65", "--materials", "nosuchset"],
        &["nosuchset"],
    );
    run(
        &[
            "--lights",
            "D65",
            "--materials",
            "colorchecker24",
            "--m",
            "0",
        ],
        &["--m"],
    );
    run(
        &[
            "--lights",
            "D65",
            "--materials",
            "colorchecker24",
            "--m",
            "six",
        ],
        &["--m", "six"],
    );
    run(
        &[
            "--lights",
            "D65",
            "--materials",
            "colorchecker24",
            "--m",
            "62",
        ],
        &["--m 62", "at most 16"],
    );
    run(
        &[
            "--lights",
            "D65",
            "--materials",
            "colorchecker24",
            "--bounces",
            "3",
        ],
        &["--bounces"],
    );
    run(
        &[
            "--lights",
            "D65",
            "--materials",
            "colorchecker24",
            "--solver",
            "magic",
        ],
        &["magic"],
    );
    run(
        &[
            "--lights",
            "D65",
            "--materials",
            "colorchecker24",
            "--target-de=-1",
            "--m",
            "auto",
        ],
        &["--target-de"],
    );
    run(
        &[
            "--lights",
            "D65",
            "--materials",
            "colorchecker24",
            "--lab-reference",
            "d50",
        ],
        &["d50"],
    );
    run(
        &[
            "--lights",
            "D65",
            "--materials",
            "colorchecker24",
            "--grid",
            "700:400:5",
        ],
        &["--grid"],
    );
    run(&["--materials", "colorchecker24"], &["no lights"]);

    // A malformed material file: the error names the file and the line.
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "wavelength_nm,a\n400,0.5\n410,abc\n420,0.5\n").unwrap();
    run(
        &["--lights", "D65", "--materials", path_str(&bad)],
        &["bad.csv", "3"],
    );

    // A config with an unknown key: the error names the file, the line and the key.
    let cfg = dir.path().join("typo.toml");
    std::fs::write(
        &cfg,
        "lights = [\"D65\"]\nmaterials = [\"colorchecker24\"]\nmm = 4\n",
    )
    .unwrap();
    run(
        &["--config", path_str(&cfg)],
        &["typo.toml", "line 3", "mm"],
    );

    // No --out at all.
    let o = sharp(&["fit", "--lights", "D65", "--materials", "colorchecker24"]);
    assert!(
        !o.status.success() && stderr(&o).contains("--out"),
        "{}",
        stderr(&o)
    );

    // A missing output directory is reported before any work is done.
    let nowhere = dir.path().join("missing/dir/x.sharp");
    assert_fails_cleanly(
        &[
            "fit",
            "--lights",
            "D65",
            "--materials",
            "colorchecker24",
            "--out",
            path_str(&nowhere),
        ],
        &nowhere,
        &["does not exist"],
    );
}

#[test]
fn eval_rejects_corrupt_bundles() {
    let dir = tempfile::tempdir().unwrap();
    let (bundle, _) = small_fit(dir.path(), "cc.sharp", &[]);
    let mut bytes = std::fs::read(&bundle).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x55;
    let corrupt = dir.path().join("corrupt.sharp");
    std::fs::write(&corrupt, &bytes).unwrap();
    let truncated = dir.path().join("truncated.sharp");
    std::fs::write(&truncated, &bytes[..mid]).unwrap();
    for b in [&corrupt, &truncated] {
        let o = sharp(&[
            "eval",
            path_str(b),
            "--lights",
            "D65",
            "--materials",
            "colorchecker24",
        ]);
        assert!(!o.status.success());
        let err = stderr(&o);
        assert!(
            err.contains(b.file_name().unwrap().to_str().unwrap()) && !err.contains("panicked"),
            "{err}"
        );
    }
}

/// `fit --scene` fits exactly what the scene renders, names the scene file among its inputs,
/// and rendering the scene with the bundle then warns about nothing.
#[test]
fn fit_scene_then_render_is_covered() {
    let dir = tempfile::tempdir().unwrap();
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/scenes/cornell_box.toml");
    let out = dir.path().join("box-a.sharp");
    let o = sharp(&[
        "fit",
        "--scene",
        path_str(&scene),
        "--light",
        "a",
        "--m",
        "3",
        "--pairs",
        "10",
        "--out",
        path_str(&out),
        "--json",
    ]);
    let report: Value = serde_json::from_slice(&o.stdout).unwrap_or_else(|_| {
        panic!(
            "fit --scene failed:\n{}",
            String::from_utf8_lossy(&o.stderr)
        )
    });
    assert_eq!(report["lights"], serde_json::json!(["a"]));
    assert!(
        report["inputs"][0]["path"]
            .as_str()
            .unwrap()
            .ends_with("cornell_box.toml")
    );
    let exr = dir.path().join("box.exr");
    let r = sharp(&[
        "render",
        path_str(&scene),
        "--carrier",
        "sharp",
        "--bundle",
        path_str(&out),
        "--light",
        "a",
        "--size",
        "16x16",
        "--spp",
        "1",
        "--out",
        path_str(&exr),
    ]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{err}");
    assert!(!err.contains("warning"), "{err}");
}
