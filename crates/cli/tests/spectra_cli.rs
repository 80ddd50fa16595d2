//! `sharp spectra import` and `sharp spectra check`, run as a user runs them (the built
//! binary), on the fixtures of `tests/data/ingest/` and on files generated here.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn sharp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sharp"))
        .args(args)
        .output()
        .expect("run sharp")
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn fixture(rel: &str) -> String {
    root()
        .join("tests/data/ingest")
        .join(rel)
        .to_string_lossy()
        .into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Rows of `EXPECTED.csv`: (file, kind, outcome, line). Those four fields never hold quotes.
fn expected_rows() -> Vec<(String, String, String, String)> {
    let text = std::fs::read_to_string(root().join("tests/data/ingest/EXPECTED.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.splitn(5, ',').collect();
            (
                f[0].to_string(),
                f[1].to_string(),
                f[2].to_string(),
                f[3].to_string(),
            )
        })
        .collect()
}

/// Reads our own output: a wide CSV whose names may be quoted (enough of RFC 4180 for it).
fn read_wide(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = split_csv_line(lines.next().unwrap());
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect())
        .collect();
    (header, rows)
}

fn split_csv_line(line: &str) -> Vec<String> {
    let mut out = vec![String::new()];
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                chars.next();
                out.last_mut().unwrap().push('"');
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(String::new()),
            (c, _) => out.last_mut().unwrap().push(c),
        }
    }
    out
}

#[test]
fn every_bad_fixture_fails_names_its_line_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let mut n = 0;
    for (file, kind, outcome, line) in expected_rows() {
        if outcome != "error" {
            continue;
        }
        let out = dir.path().join(format!("out{n}.csv"));
        let input = fixture(&file);
        for cmd in ["import", "check"] {
            let mut args = vec!["spectra", cmd, input.as_str(), "--kind", kind.as_str()];
            let out_s = out.to_string_lossy().into_owned();
            if cmd == "import" {
                args.extend(["--out", out_s.as_str()]);
            }
            let o = sharp(&args);
            let err = stderr(&o);
            assert!(!o.status.success(), "{cmd} {file}: exit 0\n{err}");
            assert_eq!(o.status.code(), Some(1), "{cmd} {file}: {err}");
            assert!(!err.contains("panicked"), "{cmd} {file}: {err}");
            assert!(
                err.contains(&format!("{input}:")) && err.contains(": error: "),
                "{cmd} {file}: {err}"
            );
            if !line.is_empty() {
                let named = line
                    .split('|')
                    .any(|l| err.contains(&format!("{input}:{l}:")));
                assert!(named, "{cmd} {file}: no message names line {line}:\n{err}");
            }
        }
        assert!(!out.exists(), "{file}: output written");
        n += 1;
    }
    assert!(n >= 35, "only {n} bad fixtures");
    // Nothing half-written either (no temporary files left next to the output).
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn an_existing_output_survives_a_failed_import() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.csv");
    std::fs::write(&out, "previous").unwrap();
    let o = sharp(&[
        "spectra",
        "import",
        &fixture("bad/nan.csv"),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "previous");
}

/// Trapezoid integral of (x, y) over [a, b] where x covers it (x sorted).
fn trapz_between(x: &[f64], y: &[f64], a: f64, b: f64) -> f64 {
    let lerp = |t: f64| {
        let j = x.partition_point(|&v| v <= t).clamp(1, x.len() - 1) - 1;
        y[j] + (t - x[j]) / (x[j + 1] - x[j]) * (y[j + 1] - y[j])
    };
    let mut pts: Vec<(f64, f64)> = vec![(a, lerp(a))];
    pts.extend(
        x.iter()
            .zip(y)
            .filter(|(w, _)| **w > a && **w < b)
            .map(|(w, v)| (*w, *v)),
    );
    pts.push((b, lerp(b)));
    pts.windows(2)
        .map(|p| 0.5 * (p[0].1 + p[1].1) * (p[1].0 - p[0].0))
        .sum()
}

#[test]
fn line_spectra_keep_their_energy_over_400_700() {
    let dir = tempfile::tempdir().unwrap();
    for file in [
        "good/hg_lines_0.1nm.csv",
        "good/laser_532nm_0.1nm.csv",
        "good/laser_532.5nm_0.1nm.csv",
    ] {
        let out = dir.path().join("lines.csv");
        let o = sharp(&[
            "spectra",
            "import",
            &fixture(file),
            "--kind",
            "illuminant",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{file}: {}", stderr(&o));
        let (_, rows) = read_wide(&out);
        assert_eq!(rows.len(), 61);
        let (gx, gy): (Vec<f64>, Vec<f64>) = rows.iter().map(|r| (r[0], r[1])).unzip();
        // The source, integrated by the test itself (trapezoids on the 0.1 nm samples).
        let (sx, sy) = {
            let p = PathBuf::from(fixture(file));
            let (_, r) = read_wide(&p);
            r.iter()
                .map(|r| (r[0], r[1]))
                .unzip::<f64, f64, Vec<f64>, Vec<f64>>()
        };
        let source = trapz_between(&sx, &sy, 400.0, 700.0);
        let ours_trapz = trapz_between(&gx, &gy, 400.0, 700.0);
        let ours_sum = 5.0 * gy.iter().sum::<f64>();
        let (e1, e2) = (
            (ours_trapz - source).abs() / source,
            (ours_sum - source).abs() / source,
        );
        println!(
            "{file}: source {source}, output trapz {ours_trapz} ({e1:e}), 5 nm x sum {ours_sum} ({e2:e})"
        );
        assert!(e1 < 0.005 && e2 < 0.005, "{file}");
    }
}

#[test]
fn munsell_at_1_nm_keeps_every_name() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("munsell.csv");
    let input = root().join("spectra/reflectances/munsell1269.csv");
    let o = sharp(&[
        "spectra",
        "import",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let in_header = std::fs::read_to_string(&input)
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_string();
    let out_text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(out_text.lines().next().unwrap(), in_header);
    let (names, rows) = read_wide(&out);
    assert_eq!(names.len(), 1270);
    assert_eq!(rows.len(), 61);
    assert!(
        rows.iter()
            .all(|r| r.len() == 1270 && r.iter().all(|v| v.is_finite()))
    );
    // Deterministic: a second run writes the same bytes.
    let out2 = dir.path().join("again.csv");
    sharp(&[
        "spectra",
        "import",
        input.to_str().unwrap(),
        "--out",
        out2.to_str().unwrap(),
    ]);
    assert_eq!(std::fs::read(&out2).unwrap(), out_text.as_bytes());
}

#[test]
fn names_with_punctuation_are_quoted_and_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("names.csv");
    std::fs::write(&input, "nm,\"red, glossy\",\"say \"\"hi\"\"\",plain;semi,5R 4/14\n400,0.1,0.2,0.3,0.4\n410,0.5,0.6,0.7,0.8\n420,0.3,0.2,0.1,0.0\n").unwrap();
    let out = dir.path().join("out.csv");
    let o = sharp(&[
        "spectra",
        "import",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--grid",
        "400:420:5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(
        text,
        "wavelength_nm,\"red, glossy\",\"say \"\"hi\"\"\",\"plain;semi\",5R 4/14\n400,0.1,0.2,0.3,0.4\n405,0.30000000000000004,0.4,0.5,0.6000000000000001\n410,0.5,0.6,0.7,0.8\n415,0.4,0.4,0.39999999999999997,0.4\n420,0.3,0.2,0.1,0\n"
    );
    // (the 405 and 415 nm rows are the f64 midpoints of linear interpolation: 3 samples are too
    // few for Sprague.) Re-importing our own output gives the same names and values.
    let again = dir.path().join("again.csv");
    let o = sharp(&[
        "spectra",
        "import",
        out.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
        "--grid",
        "400:420:5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&again).unwrap(), text);
}

#[test]
fn warnings_are_located_and_do_not_fail() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.csv");
    let input = fixture("warn/negative_reflectance_noise.csv");
    let o = sharp(&["spectra", "import", &input, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(&format!("{input}:34:2: warning: ")),
        "{}",
        stderr(&o)
    );
    let (_, rows) = read_wide(&out);
    assert_eq!(rows[60], vec![700.0, 0.0]);
    // --strict turns the warning into an error, and nothing is written.
    let out2 = dir.path().join("strict.csv");
    let o = sharp(&[
        "spectra",
        "import",
        &input,
        "--strict",
        "--out",
        out2.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains(&format!("{input}:34:2: error: ")),
        "{}",
        stderr(&o)
    );
    assert!(!out2.exists());
    // Not covering the grid: a warning, an error under --strict.
    let narrow = fixture("warn/narrow_range_450_650.csv");
    let o = sharp(&["spectra", "check", &narrow]);
    assert!(
        o.status.success() && stderr(&o).contains("warning: spectrum 'narrow' covers 450-650 nm"),
        "{}",
        stderr(&o)
    );
    let o = sharp(&["spectra", "check", "--strict", &narrow]);
    assert!(!o.status.success());
    // Percent: a warning suggesting --percent; with --percent, values divided by 100.
    let pct = fixture("warn/percent_reflectance.csv");
    let o = sharp(&["spectra", "check", &pct]);
    assert!(
        o.status.success() && stderr(&o).contains("pass --percent"),
        "{}",
        stderr(&o)
    );
    let out3 = dir.path().join("pct.csv");
    let o = sharp(&[
        "spectra",
        "import",
        &pct,
        "--percent",
        "--out",
        out3.to_str().unwrap(),
    ]);
    assert!(
        o.status.success() && stderr(&o).is_empty(),
        "{}",
        stderr(&o)
    );
    let (_, rows) = read_wide(&out3);
    assert!(rows.iter().all(|r| r[1] > 0.4 && r[1] < 0.6));
}

#[test]
fn check_prints_a_summary_per_file() {
    let o = sharp(&[
        "spectra",
        "check",
        &fixture("good/i1pro_colorchecker.txt"),
        &fixture("good/irregular_grid.json"),
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}{}", out, stderr(&o));
    assert!(
        out.contains("i1pro_colorchecker.txt: ok: CGATS, 24 spectra, 380-730 nm, step 10 nm"),
        "{out}"
    );
    assert!(
        out.contains(
            "irregular_grid.json: ok: JSON, 1 spectra, 380-780 nm, irregular steps 3-20 nm"
        ),
        "{out}"
    );
    assert!(out.contains("2 file(s), 0 error(s), 0 warning(s)"), "{out}");
}

#[test]
fn duplicate_names_across_files_are_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.csv");
    let b = dir.path().join("b.csv");
    std::fs::write(&a, "nm,tile\n400,0.1\n410,0.2\n").unwrap();
    std::fs::write(&b, "nm,other,tile\n400,0.1,0.3\n410,0.2,0.4\n").unwrap();
    let out = dir.path().join("out.csv");
    let o = sharp(&[
        "spectra",
        "import",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--grid",
        "400:410:5",
    ]);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(
        err.contains(&format!(
            "{}:1:3: error: duplicate spectrum name 'tile'",
            b.display()
        )),
        "{err}"
    );
    assert!(!out.exists());
    let o = sharp(&[
        "spectra",
        "check",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--grid",
        "400:410:5",
    ]);
    assert!(!o.status.success());
}

#[test]
fn five_nm_data_on_the_5_nm_grid_is_copied_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cc.csv");
    let input = root().join("spectra/reflectances/colorchecker24.csv");
    let o = sharp(&[
        "spectra",
        "import",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (_, src) = read_wide(&input);
    let (_, ours) = read_wide(&out);
    for r in &ours {
        let s = src.iter().find(|s| s[0] == r[0]).unwrap();
        assert_eq!(r, s);
    }
    // And on a 1 nm grid 380-780 (Sprague), every value stays finite and the 5 nm nodes are kept.
    let fine = dir.path().join("fine.csv");
    let o = sharp(&[
        "spectra",
        "import",
        input.to_str().unwrap(),
        "--grid",
        "380:780:1",
        "--out",
        fine.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (_, f) = read_wide(&fine);
    assert_eq!(f.len(), 401);
    assert_eq!(f[20], src.iter().find(|s| s[0] == 400.0).unwrap().clone());
}
