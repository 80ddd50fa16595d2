//! No input may panic: arbitrary bytes, and text built from each format's significant
//! characters (which reaches much deeper into the parsers than random bytes), go through
//! every parser and through resampling.

use proptest::prelude::*;
use sharp_spectra::ingest::{Format, IngestOptions, Scale, read_bytes};
use sharp_spectra::resample::{ResampleOptions, to_grid};
use sharp_spectra::{Grid, SpectrumKind};
use std::path::Path;

fn all_options() -> Vec<IngestOptions> {
    let mut v = Vec::new();
    for format in [
        Some(Format::Csv),
        Some(Format::Json),
        Some(Format::Cgats),
        None,
    ] {
        for kind in [SpectrumKind::Reflectance, SpectrumKind::Illuminant] {
            for (scale, strict) in [(Scale::Auto, false), (Scale::Percent, true)] {
                v.push(IngestOptions {
                    kind,
                    scale,
                    strict,
                    format,
                });
            }
        }
    }
    v
}

/// Reads `bytes` every way, and resamples whatever reads, on a few grids.
fn exercise(bytes: &[u8]) {
    let grids = [
        Grid::default(),
        "380:780:1".parse().unwrap(),
        "300:1000:20".parse().unwrap(),
    ];
    for opts in all_options() {
        if let Ok(got) = read_bytes(bytes, Path::new("fuzz.txt"), &opts) {
            for s in &got.spectra {
                for g in &grids {
                    if let Ok((out, _)) = to_grid(s, g, &ResampleOptions::default()) {
                        assert!(
                            out.values.iter().all(|v| v.is_finite()),
                            "non-finite output"
                        );
                    }
                }
            }
        }
    }
}

fn text_from(alphabet: &'static [&'static str]) -> impl Strategy<Value = String> {
    prop::collection::vec(prop::sample::select(alphabet), 0..300).prop_map(|v| v.concat())
}

const CSV_PIECES: &[&str] = &[
    ",", ";", "\t", " ", "\n", "\r\n", "\"", "\"\"", "#", "nm", "a", "b c", "400", "405", "410",
    "0.5", "-0.001", "-5", "1e400", "NaN", "inf", "0,5", "1200", "250", "\u{feff}", "é", "400nm",
    "R",
];
const JSON_PIECES: &[&str] = &[
    "{",
    "}",
    "[",
    "]",
    ":",
    ",",
    " ",
    "\n",
    "\"",
    "\\",
    "\\u",
    "d83d",
    "\"name\"",
    "\"spectra\"",
    "\"kind\"",
    "\"wavelengths_nm\"",
    "\"values\"",
    "\"illuminant\"",
    "\"a\"",
    "400",
    "500",
    "0.5",
    "-1",
    "1e999",
    "NaN",
    "-Infinity",
    "true",
    "null",
    "01",
    "1.",
];
const CGATS_PIECES: &[&str] = &[
    "CGATS.17\n",
    "BEGIN_DATA_FORMAT",
    "END_DATA_FORMAT",
    "BEGIN_DATA",
    "END_DATA",
    "NUMBER_OF_FIELDS",
    "NUMBER_OF_SETS",
    "SPECTRAL_NORM",
    "SAMPLE_ID",
    "SAMPLE_NAME",
    "SPECTRAL_NM400",
    "nm410",
    "SPECTRAL_420",
    " ",
    "\t",
    "\n",
    "\"",
    "#",
    "1",
    "2",
    "3",
    "0.5",
    "x",
    "-0.3",
    "100",
    "0",
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..2000)) {
        exercise(&bytes);
    }

    #[test]
    fn csv_like_text_never_panics(t in text_from(CSV_PIECES)) {
        exercise(t.as_bytes());
    }

    #[test]
    fn json_like_text_never_panics(t in text_from(JSON_PIECES)) {
        exercise(t.as_bytes());
    }

    #[test]
    fn cgats_like_text_never_panics(t in text_from(CGATS_PIECES)) {
        exercise(t.as_bytes());
    }

    /// Valid wide CSVs with random wavelengths and values: reading never panics and what is
    /// accepted is strictly increasing, finite and within 300-1000 nm.
    #[test]
    fn accepted_spectra_satisfy_the_invariants(
        rows in prop::collection::vec((250.0f64..1100.0, -1.0f64..200.0), 0..40)
    ) {
        let mut text = String::from("nm,s\n");
        for (w, v) in &rows {
            text.push_str(&format!("{w},{v}\n"));
        }
        exercise(text.as_bytes());
        if let Ok(got) = read_bytes(text.as_bytes(), Path::new("r.csv"), &IngestOptions::default()) {
            for s in got.spectra {
                prop_assert!(s.wavelengths_nm.windows(2).all(|w| w[1] > w[0]));
                prop_assert!(s.wavelengths_nm.iter().all(|w| (300.0..=1000.0).contains(w)));
                prop_assert!(s.values.iter().all(|v| v.is_finite() && *v >= 0.0));
            }
        }
    }
}

#[test]
fn utf16_with_bom_reads() {
    let text = "nm,a\n400,0.5\n500,0.25\n";
    let mut bytes = vec![0xFF, 0xFE];
    for u in text.encode_utf16() {
        bytes.extend_from_slice(&u.to_le_bytes());
    }
    let got = read_bytes(&bytes, Path::new("u.csv"), &IngestOptions::default()).unwrap();
    assert_eq!(got.spectra[0].values, vec![0.5, 0.25]);
}
