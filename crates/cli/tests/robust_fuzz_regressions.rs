//! Every input the fuzzers (`fuzz/`) ever crashed on, replayed through the same code the fuzz
//! targets run. A crash found by `cargo fuzz run` is fixed, then its input is copied to
//! `fuzz/regressions/<target>/` so it stays fixed.

#[path = "../../../fuzz/fuzz_targets/bundle_case.rs"]
mod bundle_case;
#[path = "../../../fuzz/fuzz_targets/text_common.rs"]
mod text_common;

use sharp_spectra::ingest::Format;
use std::path::{Path, PathBuf};

fn regressions(target: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fuzz/regressions")
        .join(target);
    let mut files: Vec<PathBuf> = match std::fs::read_dir(&dir) {
        Ok(rd) => rd
            .map(|e| e.unwrap().path())
            .filter(|p| p.is_file())
            .collect(),
        Err(_) => Vec::new(),
    };
    files.sort();
    files
}

#[test]
fn bundle_reader_regressions() {
    let files = regressions("bundle_reader");
    assert!(
        !files.is_empty(),
        "fuzz/regressions/bundle_reader holds at least the grid-step overflow"
    );
    for f in files {
        println!("replaying {}", f.display());
        bundle_case::run(&std::fs::read(&f).unwrap());
    }
}

#[test]
fn text_parser_regressions() {
    for (target, format, name) in [
        ("csv_parser", Format::Csv, "fuzz.csv"),
        ("json_parser", Format::Json, "fuzz.json"),
        ("cgats_parser", Format::Cgats, "fuzz.cgats"),
    ] {
        for f in regressions(target) {
            println!("replaying {}", f.display());
            text_common::run(&std::fs::read(&f).unwrap(), format, name);
        }
    }
}

/// The first fuzz crash, in words: a bundle whose GRID section has a step so small that the
/// sample count overflows `usize` (`Grid::new` did `steps as usize + 1`). Now an error.
#[test]
fn a_grid_with_a_vanishing_step_is_an_error() {
    assert!(sharp_spectra::Grid::new(400.0, 700.0, 1e-20).is_err());
    assert!("400:700:1e-20".parse::<sharp_spectra::Grid>().is_err());
}
