//! Fuzz `sharp_bundle::Bundle::from_bytes` (see `bundle_case.rs` for how inputs are used).
#![no_main]

#[path = "bundle_case.rs"]
mod bundle_case;

libfuzzer_sys::fuzz_target!(|data: &[u8]| bundle_case::run(data));
