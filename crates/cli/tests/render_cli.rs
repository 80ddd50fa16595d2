//! `sharp render` and `sharp bench render` end to end: outputs written, JSON report shape,
//! bundles, dE00 maps, and bad input that fails with a clear message and writes nothing.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn sharp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sharp"))
        .args(args)
        .output()
        .expect("run sharp")
}

fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "sharp failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn scene(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../config/scenes")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn render_writes_exr_and_png_for_every_carrier_and_a_de_map() {
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("spectral.exr");
    let base = ["--spp", "2", "--size", "32x24", "--light", "a"];
    let sc = scene("cornell_box.toml");
    for carrier in ["spectral", "rgb", "sharp", "hero"] {
        let out = dir.path().join(format!("{carrier}.exr"));
        let mut args = vec!["render", &sc, "--carrier", carrier, "--out", s(&out)];
        args.extend(base);
        let stdout = ok(&sharp(&args));
        assert!(stdout.contains(carrier), "{stdout}");
        let exr = std::fs::read(&out).unwrap();
        assert_eq!(&exr[..4], &[0x76, 0x2f, 0x31, 0x01], "EXR magic");
        let png = std::fs::read(out.with_extension("png")).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    }
    let map = dir.path().join("de.png");
    let out = dir.path().join("rgb2.exr");
    let mut args = vec![
        "render",
        &sc,
        "--carrier",
        "rgb",
        "--out",
        s(&out),
        "--reference",
        s(&reference),
        "--de-map",
        s(&map),
    ];
    args.extend(base);
    let stdout = ok(&sharp(&args));
    assert!(stdout.contains("dE00"), "{stdout}");
    let png = std::fs::read(&map).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // RGB under illuminant A is visibly off the spectral reference on this box.
    let median: f64 = stdout
        .split("median ")
        .nth(1)
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(median > 0.3, "rgb median dE00 {median}");
}

#[test]
fn bench_json_has_the_agreed_shape() {
    let sc = scene("cornell_box.toml");
    let stdout = ok(&sharp(&[
        "bench", "render", &sc, "--spp", "1", "--size", "24x24", "--m", "4,6", "--json",
    ]));
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["scene"], "cornell_box");
    assert_eq!(v["spp"], 1);
    assert_eq!(v["size"], serde_json::json!([24, 24]));
    let carriers = v["carriers"].as_array().unwrap();
    let kinds: Vec<String> = carriers
        .iter()
        .map(|c| match c.get("m") {
            Some(m) => format!("{}{}", c["carrier"].as_str().unwrap(), m),
            None => c["carrier"].as_str().unwrap().to_string(),
        })
        .collect();
    assert_eq!(kinds, ["rgb", "sharp4", "sharp6", "spectral", "hero"]);
    for c in carriers {
        assert!(c["seconds"].as_f64().unwrap() > 0.0);
        assert!(c["relative_cost"].as_f64().unwrap() > 0.0);
        for k in ["median", "p99", "max"] {
            assert!(c["de00"][k].as_f64().unwrap() >= 0.0);
        }
    }
    assert_eq!(carriers[0]["relative_cost"], 1.0);
    assert_eq!(carriers[3]["de00"]["max"], 0.0);
}

/// The m list is fitted as one series (smallest m first) and reported in the order asked
/// for, each carrier with its own m's basis; a bad m is refused before any fit.
#[test]
fn bench_m_list_keeps_its_order_and_refuses_a_bad_m() {
    let sc = scene("cornell_box.toml");
    let run = |m: &str| -> serde_json::Value {
        let stdout = ok(&sharp(&[
            "bench", "render", &sc, "--spp", "1", "--size", "16x16", "--m", m, "--json",
        ]));
        serde_json::from_str(&stdout).unwrap()
    };
    let sharp_rows = |v: &serde_json::Value| -> Vec<(u64, f64)> {
        v["carriers"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|c| c["carrier"] == "sharp")
            .map(|c| (c["m"].as_u64().unwrap(), c["de00"]["p99"].as_f64().unwrap()))
            .collect()
    };
    let up = sharp_rows(&run("4,6"));
    let down = sharp_rows(&run("6,4"));
    assert_eq!(up.iter().map(|r| r.0).collect::<Vec<_>>(), [4, 6]);
    assert_eq!(down, [up[1], up[0]]);
    let o = sharp(&[
        "bench", "render", &sc, "--spp", "1", "--size", "16x16", "--m", "0,4",
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--m = 0 is outside 1..="), "{err}");
    assert!(
        !err.contains("fitting sharp bases"),
        "refused after starting: {err}"
    );
}

#[test]
fn render_with_a_fitted_bundle_and_coverage_warning() {
    let dir = tempfile::tempdir().unwrap();
    let bundle = dir.path().join("cc.sharp");
    let fit = sharp(&[
        "fit",
        "--lights",
        "D65,A,F2",
        "--materials",
        "colorchecker24",
        "--m",
        "6",
        "--out",
        s(&bundle),
    ]);
    if !fit.status.success() {
        panic!("sharp fit failed: {}", String::from_utf8_lossy(&fit.stderr));
    }
    let out = dir.path().join("box.exr");
    let sc = scene("cornell_box.toml");
    let o = sharp(&[
        "render",
        &sc,
        "--carrier",
        "sharp",
        "--bundle",
        s(&bundle),
        "--spp",
        "1",
        "--size",
        "16x16",
        "--out",
        s(&out),
    ]);
    ok(&o);
    let stderr = String::from_utf8_lossy(&o.stderr);
    // The ColorChecker fit has neither the measured lamp nor the box's wall spectra.
    assert!(
        stderr.contains("did not include the light cornell-box-light"),
        "{stderr}"
    );
    assert!(
        stderr.contains("did not include 3 of the scene's 3 reflectances"),
        "{stderr}"
    );
    assert!(out.exists());
    let o = sharp(&[
        "render",
        &sc,
        "--carrier",
        "sharp",
        "--bundle",
        s(&bundle),
        "--m",
        "8",
        "--out",
        s(&out),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("the bundle has m = 6, not 8"));
}

#[test]
fn bad_scene_files_fail_with_location_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "obj = \"x.obj\"\n[camera]\nposition = [1, 2, oops]\n").unwrap();
    let out = dir.path().join("o.exr");
    let o = sharp(&["render", s(&bad), "--carrier", "rgb", "--out", s(&out)]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.toml:3:"), "{err}");
    assert!(!out.exists() && !out.with_extension("png").exists());

    // A material the OBJ uses but the scene does not define.
    let text = std::fs::read_to_string(scene("cornell_box.toml")).unwrap();
    let text = text.replace(
        "../../spectra/",
        &format!(
            "{}/",
            PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("../../spectra")
                .display()
        ),
    );
    let missing = text.replace(
        "[materials.red]\nreflectance = { set = \"cornell-box\", name = \"cornell-red\" }\n",
        "",
    );
    let p = dir.path().join("missing.toml");
    std::fs::write(&p, missing).unwrap();
    let o = sharp(&["render", s(&p), "--carrier", "rgb", "--out", s(&out)]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("uses material 'red', which the scene does not define"),
        "{err}"
    );

    // An unknown spectrum name in a set.
    let wrong = text.replace("cornell-red", "cornell-blue");
    std::fs::write(&p, wrong).unwrap();
    let o = sharp(&["render", s(&p), "--carrier", "rgb", "--out", s(&out)]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("no spectrum 'cornell-blue' in 'cornell-box'")
    );

    // Not an EXR output; zero spp; bad size.
    let sc = scene("cornell_box.toml");
    let png = dir.path().join("o.png");
    assert!(
        !sharp(&["render", &sc, "--carrier", "rgb", "--out", s(&png)])
            .status
            .success()
    );
    assert!(
        !sharp(&[
            "render",
            &sc,
            "--carrier",
            "rgb",
            "--spp",
            "0",
            "--out",
            s(&out)
        ])
        .status
        .success()
    );
    assert!(
        !sharp(&[
            "render",
            &sc,
            "--carrier",
            "rgb",
            "--size",
            "0x5",
            "--out",
            s(&out)
        ])
        .status
        .success()
    );
    assert!(!out.exists() && !png.exists());
}
