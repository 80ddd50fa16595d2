//! `sharp convert` as a build system uses it: byte-identical outputs across runs, coefficients
//! equal to the bundle's own tables for fitted spectra, warnings (with an error estimate that
//! agrees with `sharp eval`) for spectra outside the fit, `--strict`, `--if-changed`, and bad
//! inputs that fail with a clear message and leave no output file.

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
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A real fitted bundle: D65, A and F2 on the ColorChecker, m = 6.
fn fitted_bundle(dir: &Path) -> PathBuf {
    let p = dir.join("cc.sharp");
    ok(&sharp(&[
        "fit",
        "--lights",
        "D65,A,F2",
        "--materials",
        "colorchecker24",
        "--m",
        "6",
        "--out",
        p.to_str().unwrap(),
    ]));
    p
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

#[test]
fn fitted_spectra_get_the_bundle_coefficients_and_runs_are_byte_identical() {
    let dir = tempfile::tempdir().unwrap();
    let b = fitted_bundle(dir.path());
    let inspect = sharp(&["inspect", b.to_str().unwrap(), "--json"]);
    let bundle: serde_json::Value = serde_json::from_slice(&inspect.stdout).unwrap();
    let out1 = dir.path().join("t1.json");
    let out2 = dir.path().join("t2.json");
    for o in [&out1, &out2] {
        let err = ok(&sharp(&[
            "convert",
            b.to_str().unwrap(),
            "--materials",
            "colorchecker24",
            "--lights",
            "D65",
            "A",
            "--out",
            o.to_str().unwrap(),
        ]));
        assert!(
            !err.contains("warning"),
            "fitted inputs must not warn: {err}"
        );
    }
    assert_eq!(std::fs::read(&out1).unwrap(), std::fs::read(&out2).unwrap());
    let t = json(&out1);
    assert_eq!(t["manifest"]["bundle"]["checksum"], bundle["checksum"]);
    assert_eq!(t["materials"].as_array().unwrap().len(), 24);
    for e in t["materials"].as_array().unwrap() {
        assert_eq!(e["in_fit"], true);
        let name = e["name"].as_str().unwrap();
        let want = bundle["materials"][name].as_array().unwrap();
        let got = e["coefficients"].as_array().unwrap();
        for (g, w) in got.iter().zip(want) {
            let (g, w) = (g.as_f64().unwrap(), w.as_f64().unwrap());
            assert!(
                (g - w).abs() <= 1e-12 * w.abs().max(1.0),
                "{name}: {g} vs {w}"
            );
        }
    }
    // Names inside the bundle are inputs too, and give the same coefficients.
    let out3 = dir.path().join("t3.json");
    let first = t["materials"][0]["name"].as_str().unwrap().to_string();
    ok(&sharp(&[
        "convert",
        b.to_str().unwrap(),
        "--materials",
        &first,
        "--out",
        out3.to_str().unwrap(),
    ]));
    let t3 = json(&out3);
    assert_eq!(t3["materials"][0]["source"], "bundle");
    assert_eq!(
        t3["materials"][0]["coefficients"],
        bundle["materials"][first.as_str()]
    );
}

#[test]
fn spectra_outside_the_fit_warn_with_an_estimate_that_matches_sharp_eval() {
    let dir = tempfile::tempdir().unwrap();
    let b = fitted_bundle(dir.path());
    // One held-out material in its own file, so `sharp eval` reports exactly its errors.
    let csv = dir.path().join("tile.csv");
    let mut text = String::from("wavelength_nm,glazed tile\n");
    for i in 0..=60 {
        let nm = 400 + 5 * i;
        let v = 0.08 + 0.8 / (1.0 + (-(nm as f64 - 590.0) / 18.0).exp());
        text.push_str(&format!("{nm},{v:.6}\n"));
    }
    std::fs::write(&csv, text).unwrap();
    let out = dir.path().join("t.json");
    let err = ok(&sharp(&[
        "convert",
        b.to_str().unwrap(),
        "--materials",
        csv.to_str().unwrap(),
        "--lights",
        "D65",
        "F11",
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(
        err.contains("warning: material 'glazed tile'") && err.contains("not in the bundle's fit"),
        "{err}"
    );
    assert!(err.contains("warning: light 'F11'"), "{err}");
    assert!(!err.contains("light 'D65'"), "{err}");
    let t = json(&out);
    let est = &t["materials"][0]["estimate"];
    let max = est["max_de00"].as_f64().unwrap();
    assert!(max > 0.0 && est["mean_de00"].as_f64().unwrap() <= max);
    assert_eq!(est["partners"], 3);

    // Independent implementation: `sharp eval` of the bundle on this material under its lights.
    let e = sharp(&[
        "eval",
        b.to_str().unwrap(),
        "--lights",
        "D65",
        "A",
        "F2",
        "--materials",
        csv.to_str().unwrap(),
        "--pairs",
        "0",
        "--json",
    ]);
    assert!(e.status.success(), "{}", String::from_utf8_lossy(&e.stderr));
    let ev: serde_json::Value = serde_json::from_slice(&e.stdout).unwrap();
    let eval_max = ev["per_light"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["sharp"]["one_bounce"]["max"].as_f64().unwrap())
        .fold(0.0, f64::max);
    println!("out-of-fit estimate: convert max dE00 {max:.6}, sharp eval max {eval_max:.6}");
    assert!(
        (max - eval_max).abs() <= 1e-6 * eval_max.max(1.0),
        "convert {max} vs eval {eval_max}"
    );

    // --strict turns the warning into an error and writes nothing.
    let strict_out = dir.path().join("strict.json");
    let r = sharp(&[
        "convert",
        b.to_str().unwrap(),
        "--materials",
        csv.to_str().unwrap(),
        "--strict",
        "--out",
        strict_out.to_str().unwrap(),
    ]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("glazed tile"));
    assert!(!strict_out.exists());
}

#[test]
fn if_changed_skips_work_until_an_input_changes() {
    let dir = tempfile::tempdir().unwrap();
    let b = fitted_bundle(dir.path());
    let csv = dir.path().join("m.csv");
    let paint = |first: f64| {
        let mut t = String::from("wavelength_nm,paint\n");
        for i in 0..=30 {
            t.push_str(&format!(
                "{},{}\n",
                400 + 10 * i,
                if i == 0 {
                    first
                } else {
                    0.2 + 0.015 * i as f64
                }
            ));
        }
        t
    };
    std::fs::write(&csv, paint(0.2)).unwrap();
    for format in ["json", "csv", "bin"] {
        let out = dir.path().join(format!("t.{format}"));
        let args = |extra: &[&'static str]| {
            let mut a = vec![
                "convert",
                b.to_str().unwrap(),
                "--materials",
                csv.to_str().unwrap(),
                "--format",
                format,
                "--if-changed",
                "--out",
                out.to_str().unwrap(),
            ];
            a.extend_from_slice(extra);
            a.into_iter().map(String::from).collect::<Vec<_>>()
        };
        let run = |a: Vec<String>| sharp(&a.iter().map(String::as_str).collect::<Vec<_>>());
        let e1 = ok(&run(args(&[])));
        assert!(e1.contains("wrote"), "{e1}");
        let first = std::fs::read(&out).unwrap();
        let e2 = ok(&run(args(&[])));
        assert!(e2.contains("up to date"), "{format}: {e2}");
        // Another option is another output.
        let e3 = ok(&run(args(&["--strict"])
            .into_iter()
            .filter(|s| s != "--strict")
            .chain(["--lights".to_string(), "D65".to_string()])
            .collect()));
        assert!(e3.contains("wrote"), "{format}: {e3}");
        // A changed input file is converted again.
        ok(&run(args(&[])));
        std::fs::write(&csv, paint(0.25)).unwrap();
        let e4 = ok(&run(args(&[])));
        assert!(e4.contains("wrote"), "{format}: {e4}");
        assert_ne!(std::fs::read(&out).unwrap(), first);
        std::fs::write(&csv, paint(0.2)).unwrap();
        ok(&run(args(&[])));
        assert_eq!(
            std::fs::read(&out).unwrap(),
            first,
            "{format}: same inputs, same bytes"
        );
    }
}

#[test]
fn bad_inputs_fail_clearly_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let b = fitted_bundle(dir.path());
    let out = dir.path().join("t.json");
    let o = out.to_str().unwrap();
    let bs = b.to_str().unwrap();

    let r = sharp(&["convert", bs, "--materials", "no-such-material", "--out", o]);
    assert!(!r.status.success());
    let e = String::from_utf8_lossy(&r.stderr);
    assert!(
        e.contains("no-such-material") && e.contains("not a material of the bundle"),
        "{e}"
    );

    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "wavelength_nm,x\n400,0.2\n500,oops\n600,0.3\n").unwrap();
    let r = sharp(&[
        "convert",
        bs,
        "--materials",
        bad.to_str().unwrap(),
        "--out",
        o,
    ]);
    assert!(!r.status.success());
    let e = String::from_utf8_lossy(&r.stderr);
    assert!(
        e.contains("bad.csv:3"),
        "error must name file and line: {e}"
    );

    let r = sharp(&[
        "convert",
        bs,
        "--materials",
        "colorchecker24",
        "colorchecker24",
        "--out",
        o,
    ]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("duplicate material name"));

    let corrupt = dir.path().join("corrupt.sharp");
    let mut bytes = std::fs::read(&b).unwrap();
    let n = bytes.len();
    bytes.truncate(n - 9);
    std::fs::write(&corrupt, bytes).unwrap();
    let r = sharp(&[
        "convert",
        corrupt.to_str().unwrap(),
        "--materials",
        "colorchecker24",
        "--out",
        o,
    ]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("corrupt.sharp"));

    let r = sharp(&["convert", bs, "--out", o]);
    assert!(!r.status.success());
    assert!(!out.exists(), "no output after any failure");
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

mod textures {
    use super::*;
    use exr::prelude::{
        AnyChannel, AnyChannels, FlatSamples, Image, SmallVec, WritableImage,
        read_first_flat_layer_from_file,
    };

    fn write_exr(path: &Path, w: usize, h: usize, channels: Vec<(String, Vec<f32>)>) {
        let list: Vec<AnyChannel<FlatSamples>> = channels
            .into_iter()
            .map(|(n, v)| AnyChannel::new(n.as_str(), FlatSamples::F32(v)))
            .collect();
        Image::from_channels((w, h), AnyChannels::sort(SmallVec::from_vec(list)))
            .write()
            .to_file(path)
            .unwrap();
    }

    /// `sharp.j` channels of a coefficient EXR, pixel-major.
    fn read_coefficients(path: &Path, m: usize) -> (usize, Vec<Vec<f32>>) {
        let img = read_first_flat_layer_from_file(path).unwrap();
        let l = &img.layer_data;
        let count = l.size.width() * l.size.height();
        let mut px = vec![vec![0.0f32; m]; count];
        assert_eq!(l.channel_data.list.len(), m, "m channels");
        for j in 0..m {
            let ch = l
                .channel_data
                .list
                .iter()
                .find(|c| c.name.to_string() == format!("sharp.{j}"))
                .expect("sharp.j channel");
            for (p, v) in ch.sample_data.values_as_f32().enumerate() {
                px[p][j] = v;
            }
        }
        (l.size.width(), px)
    }

    #[test]
    fn multispectral_exr_and_stack_become_coefficient_exrs() {
        let dir = tempfile::tempdir().unwrap();
        let b = fitted_bundle(dir.path());
        let inspect: serde_json::Value =
            serde_json::from_slice(&sharp(&["inspect", b.to_str().unwrap(), "--json"]).stdout)
                .unwrap();
        let m = inspect["m"].as_u64().unwrap() as usize;
        let grid = sharp_spectra::Grid::default();
        let cc = sharp_spectra::library::reflectances("colorchecker24", &grid).unwrap();
        // 6 x 4 texture, pixel i = ColorChecker patch i, one channel per bundle-grid wavelength.
        let exr_path = dir.path().join("checker.exr");
        let channels = (0..grid.len())
            .map(|k| {
                (
                    format!("{}nm", grid.wavelength(k)),
                    cc.spectra.iter().map(|s| s.values[k] as f32).collect(),
                )
            })
            .collect();
        write_exr(&exr_path, 6, 4, channels);
        let out = dir.path().join("t.json");
        ok(&sharp(&[
            "convert",
            b.to_str().unwrap(),
            "--spectral-texture",
            exr_path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]));
        let (w, px) = read_coefficients(&dir.path().join("checker.sharp.exr"), m);
        assert_eq!(w, 6);
        let mut worst = 0.0f64;
        for (i, s) in cc.spectra.iter().enumerate() {
            let want = inspect["materials"][s.name.as_str()].as_array().unwrap();
            for j in 0..m {
                let wv = want[j].as_f64().unwrap();
                // The texture holds f32 reflectances: compare to f32 precision of the inputs.
                worst = worst.max((px[i][j] as f64 - wv).abs() / wv.abs().max(1.0));
            }
        }
        println!("spectral EXR vs bundle coefficients: max relative difference {worst:.2e}");
        assert!(worst < 1e-5, "{worst}");
        assert_eq!(json(&out)["textures"][0]["width"], 6);

        // The same reflectances at 10 nm as a stack of single-channel EXRs, against the same
        // spectra converted from a 10 nm CSV (same resampling path as any measured file).
        let mut stack = Vec::new();
        let mut csv = String::from("wavelength_nm");
        for s in &cc.spectra[..4] {
            csv.push_str(&format!(",{}", s.name));
        }
        csv.push('\n');
        for k in (0..grid.len()).step_by(2) {
            let nm = grid.wavelength(k);
            let p = dir.path().join(format!("wall_{nm}nm.exr"));
            write_exr(
                &p,
                2,
                2,
                vec![(
                    "Y".into(),
                    cc.spectra[..4].iter().map(|s| s.values[k] as f32).collect(),
                )],
            );
            stack.push(p.to_str().unwrap().to_string());
            csv.push_str(&format!("{nm}"));
            for s in &cc.spectra[..4] {
                csv.push_str(&format!(",{}", s.values[k] as f32));
            }
            csv.push('\n');
        }
        let csv_path = dir.path().join("wall10.csv");
        std::fs::write(&csv_path, csv).unwrap();
        let mut args = vec![
            "convert",
            b.to_str().unwrap(),
            "--materials",
            csv_path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--spectral-stack",
        ];
        args.extend(stack.iter().map(String::as_str));
        ok(&sharp(&args));
        let (_, px) = read_coefficients(&dir.path().join("wall.sharp.exr"), m);
        let t = json(&out);
        let mut worst = 0.0f64;
        for i in 0..4 {
            let want = t["materials"][i]["coefficients"].as_array().unwrap();
            for j in 0..m {
                let wv = want[j].as_f64().unwrap();
                worst = worst.max((px[i][j] as f64 - wv).abs() / wv.abs().max(1.0));
            }
        }
        println!(
            "spectral stack (10 nm) vs the same spectra from CSV: max relative difference {worst:.2e}"
        );
        assert!(worst < 1e-5, "{worst}");
    }

    #[test]
    fn rgb_texture_matches_rgb_colours_and_bad_textures_fail() {
        let dir = tempfile::tempdir().unwrap();
        let b = fitted_bundle(dir.path());
        let pixels: [[u8; 3]; 4] = [
            [200, 40, 30],
            [20, 180, 60],
            [128, 128, 128],
            [255, 255, 255],
        ];
        let png_path = dir.path().join("albedo.png");
        {
            let f = std::fs::File::create(&png_path).unwrap();
            let mut enc = png::Encoder::new(std::io::BufWriter::new(f), 2, 2);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc.write_header().unwrap();
            w.write_image_data(&pixels.concat()).unwrap();
        }
        let out = dir.path().join("t.json");
        let specs: Vec<String> = pixels
            .iter()
            .map(|p| {
                format!(
                    "{},{},{}",
                    p[0] as f64 / 255.0,
                    p[1] as f64 / 255.0,
                    p[2] as f64 / 255.0
                )
            })
            .collect();
        let mut args = vec![
            "convert",
            b.to_str().unwrap(),
            "--rgb-texture",
            png_path.to_str().unwrap(),
            "--rgb-encoding",
            "srgb",
            "--out",
            out.to_str().unwrap(),
            "--rgb",
        ];
        args.extend(specs.iter().map(String::as_str));
        ok(&sharp(&args));
        let t = json(&out);
        let m = t["manifest"]["bundle"]["m"].as_u64().unwrap() as usize;
        let (_, px) = read_coefficients(&dir.path().join("albedo.sharp.exr"), m);
        for i in 0..4 {
            let want = t["materials"][i]["coefficients"].as_array().unwrap();
            for j in 0..m {
                let wv = want[j].as_f64().unwrap();
                assert!(
                    (px[i][j] as f64 - wv).abs() <= 1e-6 * wv.abs().max(1.0),
                    "pixel {i} coefficient {j}"
                );
            }
        }
        // No encoding: error, nothing written.
        let out2 = dir.path().join("t2.json");
        let r = sharp(&[
            "convert",
            b.to_str().unwrap(),
            "--rgb-texture",
            png_path.to_str().unwrap(),
            "--out",
            out2.to_str().unwrap(),
        ]);
        assert!(!r.status.success());
        assert!(String::from_utf8_lossy(&r.stderr).contains("--rgb-encoding"));
        assert!(!out2.exists());
        // An EXR without wavelength channels.
        let bad = dir.path().join("rgbonly.exr");
        write_exr(
            &bad,
            1,
            1,
            vec![
                ("R".into(), vec![0.5]),
                ("G".into(), vec![0.5]),
                ("B".into(), vec![0.5]),
            ],
        );
        let r = sharp(&[
            "convert",
            b.to_str().unwrap(),
            "--spectral-texture",
            bad.to_str().unwrap(),
            "--out",
            out2.to_str().unwrap(),
        ]);
        assert!(!r.status.success());
        let e = String::from_utf8_lossy(&r.stderr);
        assert!(e.contains("rgbonly.exr") && e.contains("wavelength"), "{e}");
        assert!(!out2.exists() && !dir.path().join("rgbonly.sharp.exr").exists());
    }
}

#[test]
fn many_inputs_outside_the_fit_are_summarised_and_listed_with_verbose() {
    let dir = tempfile::tempdir().unwrap();
    let b = fitted_bundle(dir.path());
    let out = dir.path().join("cc.json");
    let args = |verbose: bool| {
        let mut a = vec![
            "convert".to_string(),
            b.to_str().unwrap().to_string(),
            "--materials".into(),
            "cie13.3-tcs".into(),
            "--out".into(),
            out.to_str().unwrap().to_string(),
        ];
        if verbose {
            a.push("--verbose".into());
        }
        a
    };
    let run = |verbose: bool| {
        let a = args(verbose);
        ok(&sharp(&a.iter().map(String::as_str).collect::<Vec<_>>()))
    };
    let summary = run(false);
    let lines = summary
        .lines()
        .filter(|l| l.contains("not in the bundle's fit"))
        .count();
    assert_eq!(lines, 1, "{summary}");
    let t = json(&out);
    let outside = t["materials"].as_array().unwrap().len();
    assert!(outside > 3, "the TCS set has {outside} materials");
    assert!(
        summary.contains(&format!("{outside} inputs are not in the bundle's fit")),
        "{summary}"
    );
    // The summary names the worst material first: the largest max_de00 in the table.
    let worst = t["materials"]
        .as_array()
        .unwrap()
        .iter()
        .max_by(|a, b| {
            let de = |v: &serde_json::Value| v["estimate"]["max_de00"].as_f64().unwrap();
            de(a).total_cmp(&de(b))
        })
        .unwrap()["name"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(
        summary.contains(&format!("worst one-bounce errors: material '{worst}'")),
        "{summary}"
    );
    let all = run(true);
    let lines = all
        .lines()
        .filter(|l| l.contains("not in the bundle's fit"))
        .count();
    assert_eq!(lines, outside, "{all}");
}
