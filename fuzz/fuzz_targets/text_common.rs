//! Shared by the text-parser targets and by the regression test
//! `crates/cli/tests/robust_fuzz_regressions.rs` (which replays `fuzz/regressions/`): read
//! the bytes as one forced format, and bring every spectrum that reads onto two grids, so the
//! resampler sees whatever the parser accepts.

use sharp_spectra::ingest::{Format, IngestOptions, Scale, read_bytes};
use sharp_spectra::resample::{ResampleOptions, to_grid};
use sharp_spectra::{Grid, SpectrumKind};
use std::path::Path;

/// The first byte picks kind, scale and strictness; the rest is the file.
pub fn run(data: &[u8], format: Format, name: &str) {
    let Some((&flags, body)) = data.split_first() else {
        return;
    };
    let opts = IngestOptions {
        kind: if flags & 1 == 0 {
            SpectrumKind::Reflectance
        } else {
            SpectrumKind::Illuminant
        },
        scale: match (flags >> 1) % 3 {
            0 => Scale::Auto,
            1 => Scale::Fraction,
            _ => Scale::Percent,
        },
        strict: flags & 0x40 != 0,
        // Sniffing is part of the surface too: the high bit lets the reader choose.
        format: if flags & 0x80 == 0 {
            Some(format)
        } else {
            None
        },
    };
    let Ok(got) = read_bytes(body, Path::new(name), &opts) else {
        return;
    };
    for grid in [
        Grid::default(),
        Grid::new(380.0, 780.0, 1.0).expect("valid grid"),
    ] {
        for s in &got.spectra {
            if let Ok((out, _)) = to_grid(
                s,
                &grid,
                &ResampleOptions {
                    strict: opts.strict,
                    ..Default::default()
                },
            ) {
                assert!(
                    out.values.iter().all(|v| v.is_finite()),
                    "non-finite resampled value from an accepted file"
                );
                assert_eq!(out.values.len(), grid.len());
            }
        }
    }
}
