//! Fuzz the cgats reader of `sharp_spectra::ingest` (and the resampler behind it): arbitrary bytes
//! must give spectra or diagnostics, never a panic, and an accepted file must resample to
//! finite values.
#![no_main]

#[path = "text_common.rs"]
mod text_common;

use libfuzzer_sys::fuzz_target;
use sharp_spectra::ingest::Format;

fuzz_target!(|data: &[u8]| {
    text_common::run(data, Format::Cgats, "fuzz.cgats");
});
