//! Hard inputs for ingest and resampling, and property tests of the readers:
//! - line spectra at 0.1 nm keep their energy on every grid;
//! - extreme values (near-black, above 1, huge) are read or refused clearly;
//! - CSV (wide and long), JSON and CGATS written from random spectra read back exactly;
//! - arbitrary bytes, and valid files with random damage, never make a reader panic.

use proptest::prelude::*;
use sharp_spectra::ingest::{Format, IngestOptions, Scale, read_bytes, read_path};
use sharp_spectra::resample::{ResampleOptions, to_grid};
use sharp_spectra::{Grid, SpectrumKind, TabulatedSpectrum};
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn illuminant_opts() -> IngestOptions {
    IngestOptions::for_kind(SpectrumKind::Illuminant)
}

/// Exact integral of a piecewise-linear tabulated spectrum over [a, b] (trapezoids, clipped).
fn integral(t: &TabulatedSpectrum, a: f64, b: f64) -> f64 {
    let (x, y) = (&t.wavelengths_nm, &t.values);
    let at = |w: f64, i: usize| y[i] + (y[i + 1] - y[i]) * (w - x[i]) / (x[i + 1] - x[i]);
    let mut sum = 0.0;
    for i in 0..x.len() - 1 {
        let (l, r) = (x[i].max(a), x[i + 1].min(b));
        if r > l {
            sum += 0.5 * (at(l, i) + at(r, i)) * (r - l);
        }
    }
    sum
}

// ---------------------------------------------------------------------------------------
// Line spectra through ingest
// ---------------------------------------------------------------------------------------

#[test]
fn line_spectra_at_a_tenth_of_a_nanometre_keep_their_energy_on_every_grid() {
    for file in [
        "hg_lines_0.1nm.csv",
        "laser_532nm_0.1nm.csv",
        "laser_532.5nm_0.1nm.csv",
    ] {
        let path = repo().join("tests/data/ingest/good").join(file);
        let got = read_path(&path, &illuminant_opts()).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(got.warnings.is_empty(), "{file}: {:?}", got.warnings);
        let src = &got.spectra[0];
        for grid in [
            "400:700:5",
            "380:780:1",
            "400:700:10",
            "420:680:20",
            "380:780:2.5",
        ] {
            let grid: Grid = grid.parse().unwrap();
            let (out, _) = to_grid(src, &grid, &ResampleOptions::default()).unwrap();
            assert!(
                out.values.iter().all(|v| v.is_finite() && *v >= 0.0),
                "{file} on {grid}"
            );
            // The grid's bins cover [start - step/2, end + step/2].
            let h = grid.step_nm();
            let want = integral(src, grid.start_nm() - h / 2.0, grid.end_nm() + h / 2.0);
            let got = out.integral();
            assert!(
                (got - want).abs() <= 1e-9 * want.max(1e-12),
                "{file} on {grid}: energy {got} vs exact {want}"
            );
        }
    }
}

#[test]
fn a_one_nanometre_spike_is_one_bin_on_a_five_nanometre_grid() {
    let mut text = String::from("wavelength_nm,spike\n");
    for w in 380..=780 {
        text += &format!("{w},{}\n", if w == 589 { 1000.0 } else { 0.0 });
    }
    let got = read_bytes(text.as_bytes(), Path::new("spike.csv"), &illuminant_opts()).unwrap();
    let (out, _) = to_grid(
        &got.spectra[0],
        &Grid::default(),
        &ResampleOptions::default(),
    )
    .unwrap();
    // The triangle 588..590 nm (area 1000) lies inside the 590 nm bin [587.5, 592.5].
    let lit: Vec<(f64, f64)> = (0..out.values.len())
        .filter(|&i| out.values[i] > 0.0)
        .map(|i| (Grid::default().wavelength(i), out.values[i]))
        .collect();
    assert_eq!(lit.len(), 1, "{lit:?}");
    assert_eq!(lit[0].0, 590.0);
    assert!((lit[0].1 - 200.0).abs() < 1e-9, "bin mean {}", lit[0].1);
}

// ---------------------------------------------------------------------------------------
// Extreme values
// ---------------------------------------------------------------------------------------

fn wide_csv(name: &str, values: &[(f64, f64)]) -> String {
    let mut t = format!("wavelength_nm,{name}\n");
    for (w, v) in values {
        t += &format!("{w},{v}\n");
    }
    t
}

fn flat(from: u32, to: u32, step: u32, v: f64) -> Vec<(f64, f64)> {
    (from..=to)
        .step_by(step as usize)
        .map(|w| (w as f64, v))
        .collect()
}

#[test]
fn near_black_values_are_kept_exactly() {
    let text = wide_csv("near black", &flat(380, 780, 5, 0.0004));
    let got = read_bytes(
        text.as_bytes(),
        Path::new("black.csv"),
        &IngestOptions::default(),
    )
    .unwrap();
    assert!(got.warnings.is_empty(), "{:?}", got.warnings);
    assert!(got.spectra[0].values.iter().all(|&v| v == 0.0004));
}

#[test]
fn reflectance_above_one_is_accepted() {
    let mut v = flat(380, 780, 5, 0.3);
    for p in v.iter_mut().filter(|p| (600.0..=640.0).contains(&p.0)) {
        p.1 = 1.3;
    }
    let text = wide_csv("fluorescent orange", &v);
    let got = read_bytes(
        text.as_bytes(),
        Path::new("fl.csv"),
        &IngestOptions::default(),
    )
    .unwrap();
    let max = got.spectra[0].values.iter().cloned().fold(0.0, f64::max);
    assert_eq!(max, 1.3, "values above 1 must be kept, not clamped");
}

#[test]
fn reflectance_above_one_warns() {
    let mut v = flat(380, 780, 5, 0.3);
    v[40].1 = 1.3;
    let text = wide_csv("fluorescent orange", &v);
    let got = read_bytes(
        text.as_bytes(),
        Path::new("fl.csv"),
        &IngestOptions::default(),
    )
    .unwrap();
    assert!(
        got.warnings.iter().any(|w| w.message.contains("1.3")),
        "{:?}",
        got.warnings
    );
}

#[test]
fn huge_values_are_an_error_or_finite_never_a_panic_or_inf() {
    for v in [1e300, 1.7e308] {
        let text = wide_csv("huge", &flat(380, 780, 1, v));
        let opts = illuminant_opts();
        match read_bytes(text.as_bytes(), Path::new("huge.csv"), &opts) {
            Err(e) => println!("{v}: read error {e}"),
            Ok(got) => match to_grid(
                &got.spectra[0],
                &Grid::default(),
                &ResampleOptions::default(),
            ) {
                Ok((out, _)) => assert!(
                    out.values.iter().all(|x| x.is_finite()),
                    "{v}: non-finite resampled value"
                ),
                Err(e) => {
                    let msg = e.to_string();
                    assert!(msg.contains("huge"), "{msg}");
                    println!("{v}: {msg}");
                }
            },
        }
    }
}

#[test]
fn a_hole_wider_than_twenty_nanometres_is_a_clear_error() {
    let v: Vec<(f64, f64)> = flat(380, 500, 5, 0.5)
        .into_iter()
        .chain(flat(525, 780, 5, 0.5))
        .collect();
    let got = read_bytes(
        wide_csv("holey", &v).as_bytes(),
        Path::new("h.csv"),
        &IngestOptions::default(),
    )
    .unwrap();
    let e = to_grid(
        &got.spectra[0],
        &Grid::default(),
        &ResampleOptions::default(),
    )
    .unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("holey") && msg.contains("500") && msg.contains("525"),
        "{msg}"
    );
}

// ---------------------------------------------------------------------------------------
// Round trips: what a tool writes, ingest reads back exactly
// ---------------------------------------------------------------------------------------

/// Names that exercise quoting: spaces, commas, quotes, parentheses, non-ASCII.
fn name_strategy() -> impl Strategy<Value = String> {
    "[A-Za-z\u{e9}\u{3bb}][A-Za-z0-9 ,\"()\u{e9}.-]{0,12}[A-Za-z0-9)]"
}

/// Increasing wavelengths inside 300-1000 nm with steps 0.1-20 nm (written with `{}`, which
/// prints the shortest decimal that parses back to the same f64).
fn wavelengths_strategy() -> impl Strategy<Value = Vec<f64>> {
    (300.0f64..400.0, prop::collection::vec(0.1f64..20.0, 1..30)).prop_map(|(start, steps)| {
        let mut w = vec![start];
        for s in steps {
            let next = w[w.len() - 1] + s;
            w.push(next);
        }
        w
    })
}

/// 1-5 spectra on one set of wavelengths, values in [0, 1], unique names.
fn spectra_strategy() -> impl Strategy<Value = (Vec<f64>, Vec<(String, Vec<f64>)>)> {
    wavelengths_strategy().prop_flat_map(|w| {
        let n = w.len();
        let spectrum = (name_strategy(), prop::collection::vec(0.0f64..=1.0, n));
        (Just(w), prop::collection::vec(spectrum, 1..5)).prop_map(|(w, specs)| {
            let specs = specs
                .into_iter()
                .enumerate()
                .map(|(i, (name, v))| (format!("{name} #{i}"), v))
                .collect();
            (w, specs)
        })
    })
}

fn csv_quote(s: &str) -> String {
    format!("\"{}\"", s.replace('"', "\"\""))
}

fn read_as(text: &str, file: &str, kind: SpectrumKind) -> Vec<TabulatedSpectrum> {
    let opts = IngestOptions {
        kind,
        scale: Scale::Fraction,
        strict: false,
        format: None,
    };
    match read_bytes(text.as_bytes(), Path::new(file), &opts) {
        Ok(got) => got.spectra,
        Err(e) => panic!("{file} did not read back: {e}\n---\n{text}"),
    }
}

fn assert_same(back: &[TabulatedSpectrum], w: &[f64], specs: &[(String, Vec<f64>)]) {
    assert_eq!(back.len(), specs.len());
    for (b, (name, v)) in back.iter().zip(specs) {
        assert_eq!(&b.name, name);
        assert_eq!(&b.wavelengths_nm, w, "{name}: wavelengths");
        assert_eq!(&b.values, v, "{name}: values");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn wide_csv_round_trips((w, specs) in spectra_strategy(), delim in prop::sample::select(vec![",", ";", "\t"]), crlf in any::<bool>()) {
        let nl = if crlf { "\r\n" } else { "\n" };
        let mut t = String::from("wavelength_nm");
        for (name, _) in &specs {
            t += delim;
            t += &csv_quote(name);
        }
        t += nl;
        for (i, wl) in w.iter().enumerate() {
            t += &wl.to_string();
            for (_, v) in &specs {
                t += delim;
                t += &v[i].to_string();
            }
            t += nl;
        }
        assert_same(&read_as(&t, "rt.csv", SpectrumKind::Reflectance), &w, &specs);
    }

    #[test]
    fn long_csv_round_trips((w, specs) in spectra_strategy(), delim in prop::sample::select(vec![",", ";"])) {
        let mut t = String::from("name");
        for wl in &w {
            t += delim;
            t += &wl.to_string();
        }
        t += "\n";
        for (name, v) in &specs {
            t += &csv_quote(name);
            for x in v {
                t += delim;
                t += &x.to_string();
            }
            t += "\n";
        }
        assert_same(&read_as(&t, "rt.csv", SpectrumKind::Reflectance), &w, &specs);
    }

    #[test]
    fn json_round_trips((w, specs) in spectra_strategy(), illuminant in any::<bool>(), single in any::<bool>()) {
        let kind = if illuminant { SpectrumKind::Illuminant } else { SpectrumKind::Reflectance };
        let objs: Vec<serde_json::Value> = specs.iter().map(|(name, v)| serde_json::json!({
            "name": name,
            "kind": if illuminant { "illuminant" } else { "reflectance" },
            "wavelengths_nm": w,
            "values": v,
        })).collect();
        let doc = if single && objs.len() == 1 { objs[0].clone() } else { serde_json::json!({ "spectra": objs }) };
        let text = serde_json::to_string_pretty(&doc).unwrap();
        assert_same(&read_as(&text, "rt.json", kind), &w, &specs);
    }

    #[test]
    fn cgats_round_trips((start, count) in (380u32..420, 2usize..40), values in prop::collection::vec(prop::collection::vec(0.0f64..=1.0, 40), 1..6)) {
        let w: Vec<f64> = (0..count).map(|i| (start + 10 * i as u32) as f64).collect();
        let specs: Vec<(String, Vec<f64>)> = values.iter().enumerate().map(|(i, v)| (format!("patch {i}"), v[..count].to_vec())).collect();
        let mut t = String::from("CGATS.17\nORIGINATOR \"sharp hard-case test\"\n");
        t += &format!("NUMBER_OF_FIELDS {}\nBEGIN_DATA_FORMAT\nSAMPLE_ID SAMPLE_NAME", count + 2);
        for wl in &w {
            t += &format!(" SPECTRAL_NM{wl}");
        }
        t += &format!("\nEND_DATA_FORMAT\nNUMBER_OF_SETS {}\nBEGIN_DATA\n", specs.len());
        for (i, (name, v)) in specs.iter().enumerate() {
            t += &format!("{} \"{name}\"", i + 1);
            for x in v {
                t += &format!(" {x}");
            }
            t += "\n";
        }
        t += "END_DATA\n";
        assert_same(&read_as(&t, "rt.cgats", SpectrumKind::Reflectance), &w, &specs);
    }
}

// ---------------------------------------------------------------------------------------
// No panics on arbitrary input
// ---------------------------------------------------------------------------------------

fn all_option_sets() -> Vec<IngestOptions> {
    let mut v = Vec::new();
    for kind in [SpectrumKind::Reflectance, SpectrumKind::Illuminant] {
        for format in [
            None,
            Some(Format::Csv),
            Some(Format::Json),
            Some(Format::Cgats),
        ] {
            v.push(IngestOptions {
                kind,
                scale: Scale::Auto,
                strict: false,
                format,
            });
        }
    }
    v
}

/// Reads `bytes` every way; whatever is accepted must resample without panicking to finite
/// values or a clear error.
fn never_panics(bytes: &[u8]) {
    for opts in all_option_sets() {
        if let Ok(got) = read_bytes(bytes, Path::new("fuzz.txt"), &opts) {
            for s in &got.spectra {
                if let Ok((out, _)) = to_grid(s, &Grid::default(), &ResampleOptions::default()) {
                    assert!(out.values.iter().all(|v| v.is_finite()));
                }
            }
        } else if let Err(e) = read_bytes(bytes, Path::new("fuzz.txt"), &opts) {
            assert!(
                e.errors().count() >= 1,
                "an IngestError without an error diagnostic"
            );
        }
    }
}

/// The valid fixtures, to damage.
fn fixtures() -> Vec<Vec<u8>> {
    [
        "good/spectra.json",
        "good/i1pro_colorchecker.txt",
        "good/argyll_percent.ti3",
        "good/long_semicolon_bom_crlf.csv",
        "good/irregular_grid.json",
    ]
    .iter()
    .map(|f| std::fs::read(repo().join("tests/data/ingest").join(f)).unwrap())
    .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..600)) {
        never_panics(&bytes);
    }

    #[test]
    fn format_like_text_never_panics(text in "[0-9.,;\t \n\r\"#eE+-{}\\[\\]:a-zA-Z_]{0,400}") {
        never_panics(text.as_bytes());
    }

    #[test]
    fn damaged_valid_files_never_panic(which in 0usize..5, edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8), cut in any::<prop::sample::Index>()) {
        let mut bytes = fixtures()[which].clone();
        for (at, b) in edits {
            let i = at.index(bytes.len());
            bytes[i] = b;
        }
        never_panics(&bytes);
        let c = cut.index(bytes.len());
        never_panics(&bytes[..c]);
    }
}

#[test]
fn deeply_nested_json_is_an_error_not_a_stack_overflow() {
    let deep = "[".repeat(100_000);
    let e = read_bytes(
        deep.as_bytes(),
        Path::new("deep.json"),
        &IngestOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("deep.json"), "{e}");
}

/// A file of a million bad rows stops after `MAX_DIAGNOSTICS` problems with one error saying
/// so: its diagnostics cost neither memory nor a screenful per row.
#[test]
fn millions_of_bad_rows_stop_after_the_diagnostic_limit() {
    use sharp_spectra::ingest::csv::MAX_DIAGNOSTICS;
    let mut text = String::from("wavelength_nm,x\n");
    for i in 0..200_000 {
        text.push_str(&format!("bad{i},0.5\n"));
    }
    let e = read_bytes(text.as_bytes(), Path::new("bad.csv"), &illuminant_opts()).unwrap_err();
    // The limit, the "stopping" error, and at most the per-spectrum checks that follow.
    let n = e.diagnostics.len();
    assert!(
        (MAX_DIAGNOSTICS + 1..=MAX_DIAGNOSTICS + 3).contains(&n),
        "{n} diagnostics"
    );
    let stop = e.diagnostics[MAX_DIAGNOSTICS].to_string();
    assert!(stop.contains("stopping here"), "{stop}");
    // The first problem is the first bad row, line 2.
    assert!(
        e.diagnostics[0].to_string().contains(":2:"),
        "{}",
        e.diagnostics[0]
    );
}
