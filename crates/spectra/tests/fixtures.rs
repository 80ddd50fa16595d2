//! The ingest fixtures of `tests/data/ingest/` (made by `scripts/make_fixtures.py`), driven by
//! its `EXPECTED.csv`: every bad file fails with an error on the line (and column) listed,
//! every good file reads, every warn file warns; good files hold the values of the bundled
//! tables they were cut from.

use sharp_spectra::ingest::{IngestOptions, Scale, read_path};
use sharp_spectra::load::load_file;
use sharp_spectra::{Grid, Severity, SpectrumKind, TabulatedSpectrum};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn ingest_dir() -> PathBuf {
    root().join("tests/data/ingest")
}

fn kind(s: &str) -> SpectrumKind {
    if s == "illuminant" {
        SpectrumKind::Illuminant
    } else {
        SpectrumKind::Reflectance
    }
}

#[test]
fn expected_outcomes() {
    let mut rdr = csv::Reader::from_path(ingest_dir().join("EXPECTED.csv")).unwrap();
    let mut checked = 0;
    for row in rdr.records() {
        let row = row.unwrap();
        let (file, k, outcome, line, column) = (&row[0], &row[1], &row[2], &row[3], &row[4]);
        let mut opts = IngestOptions::for_kind(kind(k));
        if file.ends_with("argyll_percent.ti3") {
            opts.scale = Scale::Percent;
        }
        let report = load_file(&ingest_dir().join(file), &Grid::default(), &opts);
        let shown: Vec<String> = report.diagnostics.iter().map(|d| d.to_string()).collect();
        let want_sev = if outcome.starts_with("error") {
            Severity::Error
        } else if outcome.starts_with("warning") {
            Severity::Warning
        } else {
            assert!(
                report.diagnostics.is_empty(),
                "{file}: expected no diagnostics, got {shown:?}"
            );
            checked += 1;
            continue;
        };
        if want_sev == Severity::Error {
            assert!(
                report.has_errors(),
                "{file}: expected an error, got {shown:?}"
            );
        } else {
            assert!(
                !report.has_errors(),
                "{file}: expected only warnings, got {shown:?}"
            );
        }
        let relevant: Vec<_> = report
            .diagnostics
            .iter()
            .filter(|d| d.severity == want_sev)
            .collect();
        assert!(!relevant.is_empty(), "{file}: {shown:?}");
        assert!(
            relevant
                .iter()
                .all(|d| d.file.as_deref() == Some(ingest_dir().join(file).as_path())),
            "{file}: {shown:?}"
        );
        if !line.is_empty() {
            let lines: Vec<usize> = line.split('|').map(|l| l.parse().unwrap()).collect();
            let col: Option<usize> = column.parse().ok();
            let hit = relevant.iter().any(|d| {
                d.line.is_some_and(|l| lines.contains(&l))
                    && col.is_none_or(|c| d.column == Some(c))
            });
            assert!(
                hit,
                "{file}: expected line {line} column {column:?}, got {shown:?}"
            );
            // The first diagnostic a user sees names the expected line.
            assert!(
                relevant[0].line.is_some_and(|l| lines.contains(&l)),
                "{file}: first message {:?}",
                shown
            );
        }
        checked += 1;
    }
    assert!(checked >= 50, "only {checked} fixtures listed");
}

fn bundled(rel: &str) -> Vec<TabulatedSpectrum> {
    read_path(
        &root().join("spectra").join(rel),
        &IngestOptions {
            scale: Scale::Fraction,
            ..IngestOptions::for_kind(SpectrumKind::Illuminant)
        },
    )
    .unwrap()
    .spectra
}

fn good(name: &str, opts: &IngestOptions) -> Vec<TabulatedSpectrum> {
    let got = read_path(&ingest_dir().join("good").join(name), opts)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(got.warnings.is_empty(), "{name}: {:?}", got.warnings);
    got.spectra
}

/// `value of reference at nm` (exact wavelength match).
fn at(s: &TabulatedSpectrum, nm: f64) -> f64 {
    let i = s
        .wavelengths_nm
        .iter()
        .position(|&w| (w - nm).abs() < 1e-9)
        .unwrap();
    s.values[i]
}

fn assert_same_samples(got: &TabulatedSpectrum, reference: &TabulatedSpectrum, tol: f64) {
    for (w, v) in got.wavelengths_nm.iter().zip(&got.values) {
        let r = at(reference, *w);
        assert!((v - r).abs() <= tol, "{} at {w}: {v} vs {r}", got.name);
    }
}

#[test]
fn cgats_files_hold_the_colorchecker() {
    let cc = bundled("reflectances/colorchecker24.csv");
    let refl = IngestOptions::default();
    let i1 = good("i1pro_colorchecker.txt", &refl);
    assert_eq!(i1.len(), 24);
    let names: Vec<String> = "ABCD"
        .chars()
        .flat_map(|r| (1..=6).map(move |c| format!("{r}{c}")))
        .collect();
    assert_eq!(i1.iter().map(|s| s.name.clone()).collect::<Vec<_>>(), names);
    for (s, r) in i1.iter().zip(&cc) {
        assert_eq!(s.wavelengths_nm.len(), 36);
        assert_same_samples(s, r, 1e-12);
    }
    // ArgyllCMS percent file: SPECTRAL_NORM 100 is honoured under Auto, --percent gives the same.
    for scale in [Scale::Auto, Scale::Percent] {
        let ti3 = good(
            "argyll_percent.ti3",
            &IngestOptions {
                scale,
                ..IngestOptions::default()
            },
        );
        let names: Vec<&str> = ti3.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "dark skin",
                "light skin",
                "blue sky",
                "foliage",
                "blue flower",
                "bluish green"
            ]
        );
        for (s, r) in ti3.iter().zip(&cc) {
            assert_same_samples(s, r, 1e-12);
        }
    }
}

#[test]
fn long_csvs_hold_the_cornell_walls() {
    let walls = bundled("reflectances/cornell_box.csv");
    for f in [
        "long_semicolon_bom_crlf.csv",
        "long_semicolon_decimal_comma.csv",
    ] {
        let got = good(f, &IngestOptions::default());
        assert_eq!(
            got.iter().map(|s| s.name.as_str()).collect::<Vec<_>>(),
            ["cornell-white", "cornell-green", "cornell-red"]
        );
        for (s, r) in got.iter().zip(&walls) {
            assert_eq!(s.wavelengths_nm, r.wavelengths_nm, "{f}");
            assert_eq!(s.values, r.values, "{f}");
        }
    }
}

#[test]
fn json_files_hold_their_sources() {
    let tcs = bundled("reflectances/cie133_tcs.csv");
    let got = good("spectra.json", &IngestOptions::default());
    assert_eq!(
        got.iter().map(|s| s.name.as_str()).collect::<Vec<_>>(),
        ["TCS01", "TCS02", "TCS03", "TCS04"]
    );
    for (s, r) in got.iter().zip(&tcs) {
        assert_eq!(s, r);
    }
    let led = bundled("illuminants/LED-B1.csv");
    let got = good(
        "single_illuminant.json",
        &IngestOptions::for_kind(SpectrumKind::Illuminant),
    );
    assert_eq!(got, led);
    let irr = good("irregular_grid.json", &IngestOptions::default());
    assert_eq!(irr[0].name, "orange (irregular)");
    assert_eq!(irr[0].wavelengths_nm.len(), 28);
}

#[test]
fn percent_and_strict_switch_the_outcome() {
    let warn = ingest_dir().join("warn");
    let g = Grid::default();
    let pct = load_file(
        &warn.join("percent_reflectance.csv"),
        &g,
        &IngestOptions {
            scale: Scale::Percent,
            ..Default::default()
        },
    );
    assert!(pct.diagnostics.is_empty(), "{:?}", pct.diagnostics);
    assert!((pct.spectra[0].values[0] - 0.5).abs() < 0.05);
    let frac = load_file(
        &ingest_dir().join("good/argyll_percent.ti3"),
        &g,
        &IngestOptions {
            scale: Scale::Fraction,
            ..Default::default()
        },
    );
    assert!(
        !frac.has_errors()
            && frac
                .diagnostics
                .iter()
                .any(|d| d.message.contains("exceeds 1.5"))
    );
    let strict = load_file(
        &warn.join("narrow_range_450_650.csv"),
        &g,
        &IngestOptions {
            strict: true,
            ..Default::default()
        },
    );
    assert!(strict.has_errors());
    let noise = load_file(
        &warn.join("negative_reflectance_noise.csv"),
        &g,
        &IngestOptions::default(),
    );
    assert_eq!(noise.spectra[0].values[60], 0.0, "700 nm clamped to 0");
}
