//! Hard inputs through the `sharp` binary: spiky and line lights, extreme and degenerate
//! material sets, every bad ingest fixture, corrupted bundles. Each run must end with a
//! result or a clear error: exit code 0 or 1 (never a panic's 101), no NaN or infinity in
//! any output (bundle report, generated shader code, converted tables), and no output file
//! when it fails. Inputs are `tests/data/hard/` (made by its `make.py`), the ingest fixtures
//! of `tests/data/ingest/` and the bundled library.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn sharp() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sharp"))
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn hard(file: &str) -> String {
    repo()
        .join("tests/data/hard")
        .join(file)
        .to_string_lossy()
        .into_owned()
}

fn ingest(file: &str) -> String {
    repo()
        .join("tests/data/ingest")
        .join(file)
        .to_string_lossy()
        .into_owned()
}

/// Runs `sharp args...` (with extra environment) and checks it did not panic.
fn run_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = sharp();
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    let out = c.output().expect("run sharp");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !stderr.contains("panicked") && out.status.code() != Some(101),
        "sharp {args:?} panicked:\n{stderr}"
    );
    out
}

fn run(args: &[&str]) -> Output {
    run_env(args, &[])
}

fn ok(args: &[&str]) -> Output {
    let out = run(args);
    assert!(
        out.status.success(),
        "sharp {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Runs a command that must fail with exit code 1 and returns its stderr.
fn fails(args: &[&str]) -> String {
    let out = run(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(
        out.status.code(),
        Some(1),
        "sharp {args:?} should fail with 1:\n{stderr}"
    );
    assert!(stderr.contains("error"), "no error message: {stderr}");
    stderr
}

/// Every number in a JSON document is finite (serde_json writes NaN/inf as `null`, so a null
/// in a numeric array counts as a non-finite number too).
fn assert_finite_json(v: &Value, path: &str) {
    match v {
        Value::Number(n) => assert!(n.as_f64().is_some_and(f64::is_finite), "{path}: {n}"),
        Value::Array(a) => {
            let numeric = a.iter().any(Value::is_number);
            for (i, x) in a.iter().enumerate() {
                assert!(
                    !(numeric && x.is_null()),
                    "{path}[{i}] is null in a numeric array (a NaN?)"
                );
                assert_finite_json(x, &format!("{path}[{i}]"));
            }
        }
        Value::Object(o) => {
            for (k, x) in o {
                assert_finite_json(x, &format!("{path}.{k}"));
            }
        }
        _ => {}
    }
}

fn inspect_json(bundle: &Path) -> Value {
    let out = ok(&["inspect", "--json", bundle.to_str().unwrap()]);
    serde_json::from_slice(&out.stdout).expect("inspect --json is JSON")
}

/// Fits, then checks every output derived from the bundle for non-finite values.
fn fit_and_check_outputs(
    dir: &Path,
    label: &str,
    lights: &str,
    materials: &str,
    m: &str,
    extra: &[&str],
) -> Value {
    let bundle = dir.join(format!("{label}.sharp"));
    let mut args = vec![
        "fit",
        "--lights",
        lights,
        "--materials",
        materials,
        "--m",
        m,
        "--pairs",
        "2000",
        "--out",
        bundle.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = ok(&args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    for bad in ["NaN", "inf "] {
        assert!(
            !stderr.contains(bad),
            "{label}: '{bad}' in the fit summary:\n{stderr}"
        );
    }
    let doc = inspect_json(&bundle);
    assert_finite_json(&doc, label);
    let report = &doc["report"];
    let cond = report["cond_t"].as_f64().expect("cond_t reported");
    assert!((1.0..=105.0).contains(&cond), "{label}: cond(T) = {cond}");
    for lang in ["wgsl", "glsl"] {
        let code = dir.join(format!("{label}.{lang}"));
        ok(&[
            "codegen",
            "--lang",
            lang,
            "--out",
            code.to_str().unwrap(),
            bundle.to_str().unwrap(),
        ]);
        let text = std::fs::read_to_string(&code).unwrap();
        for bad in ["NaN", "nan", "inf", "Inf"] {
            let hit = text.match_indices(bad).find(|(i, _)| {
                // Identifiers like `info` or `infer` are fine; a literal is `inf` as a word.
                let after = text[i + bad.len()..].chars().next().unwrap_or(' ');
                let before = text[..*i].chars().last().unwrap_or(' ');
                !after.is_alphanumeric()
                    && after != '_'
                    && !before.is_alphanumeric()
                    && before != '_'
            });
            assert!(
                hit.is_none(),
                "{label}: non-finite literal '{bad}' in generated {lang}"
            );
        }
    }
    let table = dir.join(format!("{label}.convert.json"));
    // `convert` takes repeated values (space-separated), not the comma lists of `fit`.
    let mut conv_args = vec![
        "convert",
        bundle.to_str().unwrap(),
        "--out",
        table.to_str().unwrap(),
        "--lights",
    ];
    conv_args.extend(lights.split(','));
    conv_args.push("--materials");
    conv_args.extend(materials.split(','));
    ok(&conv_args);
    let conv: Value = serde_json::from_str(&std::fs::read_to_string(&table).unwrap()).unwrap();
    assert_finite_json(&conv, &format!("{label} convert"));
    report.clone()
}

fn worst_sharp_max(report: &Value) -> f64 {
    report["per_light"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["sharp"]["one_bounce"]["max"].as_f64().unwrap())
        .fold(0.0, f64::max)
}

#[test]
fn spiky_and_line_lights_finish_with_finite_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let laser = ingest("good/laser_532nm_0.1nm.csv");
    let hg = ingest("good/hg_lines_0.1nm.csv");
    let laser_d65 = format!("D65,{laser}");
    let cases: Vec<(&str, &str, &str, &str)> = vec![
        ("fluorescent", "F2,F10,F11", "colorchecker24", "6"),
        (
            "fl3",
            "FL3.1,FL3.4,FL3.8,FL3.12,FL3.15",
            "colorchecker24",
            "12",
        ),
        ("led_rgb", "LED-RGB1", "cie224-r99", "6"),
        ("laser_d65", &laser_d65, "colorchecker24", "6"),
        ("hg", &hg, "colorchecker24", "3"),
    ];
    for (label, lights, materials, m) in cases {
        let report = fit_and_check_outputs(d, label, lights, materials, m, &[]);
        println!(
            "{label}: worst one-bounce max dE00 {:.3}, cond(T) {:.2}",
            worst_sharp_max(&report),
            report["cond_t"]
        );
    }
}

#[test]
fn extreme_and_degenerate_materials_finish_with_finite_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases: Vec<(&str, String, String, &str)> = vec![
        (
            "near_black",
            "D65,A,F11".into(),
            hard("near_black.csv"),
            "6",
        ),
        (
            "near_white",
            "D65,F2".into(),
            format!("{},colorchecker24", hard("near_white.csv")),
            "6",
        ),
        ("blocks", "D65".into(), hard("optimal_blocks.csv"), "6"),
        (
            "fluorescent_refl",
            "D65,A".into(),
            format!("{},colorchecker24", hard("fluorescent_1.3.csv")),
            "6",
        ),
        (
            "duplicates",
            "D65,F2".into(),
            hard("duplicate_spectra.csv"),
            "3",
        ),
        (
            "identical_lights",
            hard("d65_twice.csv"),
            "colorchecker24".into(),
            "6",
        ),
        (
            "lights_1e6_apart",
            format!("{},{}", hard("d65.csv"), hard("d65_x1e-6.csv")),
            "colorchecker24".into(),
            "6",
        ),
    ];
    for (label, lights, materials, m) in cases {
        let report = fit_and_check_outputs(d, label, &lights, &materials, m, &[]);
        println!(
            "{label}: worst one-bounce max dE00 {:.3}, cond(T) {:.2}",
            worst_sharp_max(&report),
            report["cond_t"]
        );
    }
}

#[test]
fn m_above_the_rank_is_a_clear_error_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.sharp");
    let o = out.to_str().unwrap();
    // One light x one material, one bounce: rank 1.
    let e = fails(&[
        "fit",
        "--lights",
        "D65",
        "--materials",
        &hard("one_material.csv"),
        "--m",
        "3",
        "--bounces",
        "1",
        "--out",
        o,
    ]);
    assert!(e.contains("m = 3") && e.contains("rank 1"), "{e}");
    // A material that is a combination of three others: rank 3 under one light, one bounce.
    let e = fails(&[
        "fit",
        "--lights",
        "D65",
        "--materials",
        &hard("linear_combination.csv"),
        "--m",
        "4",
        "--bounces",
        "1",
        "--out",
        o,
    ]);
    assert!(e.contains("rank 3"), "{e}");
    // A monochromatic light: every signal is the same spike, rank 1.
    let e = fails(&[
        "fit",
        "--lights",
        &ingest("good/laser_532nm_0.1nm.csv"),
        "--materials",
        "colorchecker24",
        "--m",
        "3",
        "--out",
        o,
    ]);
    assert!(e.contains("rank 1"), "{e}");
    // m above the grid size.
    let e = fails(&[
        "fit",
        "--lights",
        "D65",
        "--materials",
        "colorchecker24",
        "--m",
        "70",
        "--out",
        o,
    ]);
    assert!(e.contains("61 samples"), "{e}");
    assert!(!out.exists(), "a failed fit left {}", out.display());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "a failed fit left files behind"
    );
}

#[test]
fn auto_m_stops_at_the_rank_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("auto.sharp");
    let o = out.to_str().unwrap();
    let fit = ok(&[
        "fit",
        "--lights",
        "D65",
        "--materials",
        &hard("linear_combination.csv"),
        "--m",
        "auto",
        "--bounces",
        "1",
        "--target-de",
        "1e-9",
        "--pairs",
        "100",
        "--out",
        o,
    ]);
    let said = format!(
        "{}{}",
        String::from_utf8_lossy(&fit.stdout),
        String::from_utf8_lossy(&fit.stderr)
    );
    let doc = inspect_json(&out);
    let auto = &doc["report"]["auto_m"];
    let reason = auto["reason"].as_str().unwrap();
    println!("{reason}");
    assert_eq!(doc["m"].as_u64(), Some(3), "auto m must stop at the rank 3");
    assert!(
        reason.contains("rank"),
        "the reason must say the rank stopped the search: {reason}"
    );
    assert!(
        said.contains("rank"),
        "the summary must say so too:\n{said}"
    );
}

/// Parses `tests/data/ingest/EXPECTED.csv` (quoted fields may hold commas).
fn expected_rows() -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(repo().join("tests/data/ingest/EXPECTED.csv")).unwrap();
    let mut rows = Vec::new();
    for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let mut fields = Vec::new();
        let mut cur = String::new();
        let mut quoted = false;
        let mut chars = line.chars().peekable();
        while let Some(c) = chars.next() {
            match c {
                '"' if quoted && chars.peek() == Some(&'"') => {
                    cur.push('"');
                    chars.next();
                }
                '"' => quoted = !quoted,
                ',' if !quoted => fields.push(std::mem::take(&mut cur)),
                _ => cur.push(c),
            }
        }
        fields.push(cur);
        rows.push(fields);
    }
    rows
}

#[test]
fn every_bad_ingest_fixture_stops_the_fit_naming_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.sharp");
    let o = out.to_str().unwrap();
    let mut checked = 0;
    for row in expected_rows() {
        let (file, kind, outcome, line) = (&row[0], &row[1], &row[2], &row[3]);
        if outcome != "error" {
            continue;
        }
        let path = ingest(file);
        let e = if kind == "illuminant" {
            fails(&[
                "fit",
                "--lights",
                &path,
                "--materials",
                "colorchecker24",
                "--m",
                "3",
                "--out",
                o,
            ])
        } else {
            fails(&[
                "fit",
                "--lights",
                "D65",
                "--materials",
                &path,
                "--m",
                "3",
                "--out",
                o,
            ])
        };
        let name = Path::new(file).file_name().unwrap().to_str().unwrap();
        assert!(
            e.contains(name),
            "{file}: the error does not name the file:\n{e}"
        );
        if !line.is_empty() {
            let lines: Vec<&str> = line.split('|').collect();
            assert!(
                lines
                    .iter()
                    .any(|l| e.contains(&format!("{name}:{l}:"))
                        || e.contains(&format!("{name}:{l}"))),
                "{file}: the error does not name line {line}:\n{e}"
            );
        }
        assert!(!out.exists(), "{file}: a failed fit wrote {o}");
        checked += 1;
    }
    assert!(checked >= 20, "only {checked} bad fixtures found");
}

#[test]
fn corrupted_bundles_are_refused_by_every_reader() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let good = d.join("good.sharp");
    ok(&[
        "fit",
        "--lights",
        "D65,F2",
        "--materials",
        "colorchecker24",
        "--m",
        "4",
        "--pairs",
        "500",
        "--out",
        good.to_str().unwrap(),
    ]);
    let bytes = std::fs::read(&good).unwrap();
    let mut damaged: Vec<(String, Vec<u8>)> = Vec::new();
    for k in 0..16 {
        let len = bytes.len() * k / 16;
        damaged.push((format!("truncated to {len}"), bytes[..len].to_vec()));
    }
    for k in 0..24 {
        let pos = (bytes.len() - 1) * k / 23;
        let mut b = bytes.clone();
        b[pos] ^= 0x5A;
        damaged.push((format!("byte {pos} changed"), b));
    }
    let mut extended = bytes.clone();
    extended.extend_from_slice(b"trailing garbage");
    damaged.push(("trailing bytes".into(), extended));
    damaged.push((
        "a CSV file".into(),
        std::fs::read(ingest("good/hg_lines_0.1nm.csv")).unwrap(),
    ));
    let bad = d.join("bad.sharp");
    let b = bad.to_str().unwrap();
    for (what, data) in damaged {
        std::fs::write(&bad, &data).unwrap();
        let e = fails(&["inspect", b]);
        assert!(
            e.contains("bad.sharp"),
            "{what}: the error does not name the file: {e}"
        );
        let code = d.join("bad.wgsl");
        fails(&[
            "codegen",
            "--lang",
            "wgsl",
            "--out",
            code.to_str().unwrap(),
            b,
        ]);
        assert!(
            !code.exists(),
            "{what}: codegen wrote output from a damaged bundle"
        );
        let table = d.join("bad.json");
        fails(&[
            "convert",
            b,
            "--materials",
            "colorchecker24",
            "--out",
            table.to_str().unwrap(),
        ]);
        assert!(
            !table.exists(),
            "{what}: convert wrote output from a damaged bundle"
        );
    }
}

#[test]
fn same_inputs_give_byte_identical_bundles_across_runs_and_thread_counts() {
    let dir = tempfile::tempdir().unwrap();
    let mut outputs = Vec::new();
    for (i, threads) in ["1", "2", "2", "4"].iter().enumerate() {
        let p = dir.path().join(format!("run{i}.sharp"));
        let out = run_env(
            &[
                "fit",
                "--lights",
                "D65,F11,LED-RGB1",
                "--materials",
                "colorchecker24",
                "--m",
                "6",
                "--pairs",
                "2000",
                "--out",
                p.to_str().unwrap(),
            ],
            &[("RAYON_NUM_THREADS", threads)],
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        outputs.push((threads.to_string(), std::fs::read(&p).unwrap()));
    }
    for (t, b) in &outputs[1..] {
        assert!(
            b == &outputs[0].1,
            "RAYON_NUM_THREADS={t} gave a different bundle than RAYON_NUM_THREADS=1"
        );
    }
}

fn per_light_sharp(report: &Value) -> Vec<(String, f64, f64)> {
    report["per_light"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| {
            let one = &l["sharp"]["one_bounce"];
            (
                l["light"].as_str().unwrap().to_string(),
                one["p99"].as_f64().unwrap(),
                one["max"].as_f64().unwrap(),
            )
        })
        .collect()
}

fn fit_report(dir: &Path, name: &str, lights: &str, materials: &str) -> Value {
    let p = dir.join(name);
    ok(&[
        "fit",
        "--lights",
        lights,
        "--materials",
        materials,
        "--m",
        "6",
        "--pairs",
        "2000",
        "--out",
        p.to_str().unwrap(),
    ]);
    inspect_json(&p)["report"].clone()
}

#[test]
fn results_do_not_depend_on_light_scale_or_material_order() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let plain = fit_report(
        d,
        "plain.sharp",
        &format!("{},F11", hard("d65.csv")),
        "colorchecker24",
    );
    let scaled = fit_report(
        d,
        "scaled.sharp",
        &format!("{},F11", hard("d65_x1e6.csv")),
        "colorchecker24",
    );
    let reversed = fit_report(
        d,
        "reversed.sharp",
        &format!("{},F11", hard("d65.csv")),
        &hard("colorchecker_reversed.csv"),
    );
    let a = per_light_sharp(&plain);
    for (what, other) in [("D65 x 1e6", &scaled), ("reversed materials", &reversed)] {
        let b = per_light_sharp(other);
        assert_eq!(a.len(), b.len());
        for ((la, pa, ma), (lb, pb, mb)) in a.iter().zip(&b) {
            assert_eq!(la, lb);
            assert!(
                (pa - pb).abs() < 1e-6 && (ma - mb).abs() < 1e-6,
                "{what}: {la} p99/max {pa}/{ma} vs {pb}/{mb}"
            );
        }
        let (ca, cb) = (
            plain["cond_t"].as_f64().unwrap(),
            other["cond_t"].as_f64().unwrap(),
        );
        assert!((ca - cb).abs() < 1e-6 * ca, "{what}: cond(T) {ca} vs {cb}");
    }
}

#[test]
fn spectra_import_of_line_spectra_keeps_the_energy() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("hg.csv");
    ok(&[
        "spectra",
        "import",
        "--kind",
        "illuminant",
        "--out",
        out.to_str().unwrap(),
        &ingest("good/hg_lines_0.1nm.csv"),
    ]);
    let text = std::fs::read_to_string(&out).unwrap();
    let sum: f64 = text
        .lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| l.split(',').nth(1).unwrap().trim().parse::<f64>().unwrap())
        .sum();
    // 5 nm bins: energy = 5 x sum of bin means; the analytic line area is 1.30397209880325.
    assert!(
        (5.0 * sum - 1.303_972_098_8).abs() < 1e-6,
        "energy {}",
        5.0 * sum
    );
}
