//! One input of the `bundle_reader` target (shared with the regression test
//! `crates/cli/tests/robust_fuzz_regressions.rs`, which replays `fuzz/regressions/`).
//!
//! Random bytes almost never pass the CRC-32, which would leave the section decoder
//! unexplored, so every input is tried three ways: as it is; with its file length and CRC
//! repaired (the decoder proper sees arbitrary sections); and as edits (offset, byte) applied
//! to a valid example bundle, then repaired (near-valid files, where offsets and counts are
//! almost right). Each must be an `Ok` or an `Err`, never a panic.

use sharp_bundle::{Bundle, crc32, example_bundle};
use std::sync::OnceLock;

/// Sets the header's file length (bytes 16..24) and the trailing CRC-32 to match `v`.
pub fn repaired(mut v: Vec<u8>) -> Vec<u8> {
    if v.len() >= 24 {
        let len = v.len() as u64;
        v[16..24].copy_from_slice(&len.to_le_bytes());
    }
    if v.len() >= 4 {
        let n = v.len() - 4;
        let crc = crc32(&v[..n]);
        v[n..].copy_from_slice(&crc.to_le_bytes());
    }
    v
}

fn example() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| example_bundle().to_bytes())
}

fn check(bytes: &[u8]) {
    if let Ok(b) = Bundle::from_bytes(bytes) {
        // Whatever is accepted must encode again, to something that reads back.
        let again = b.to_bytes();
        assert!(
            Bundle::from_bytes(&again).is_ok(),
            "re-encoded bundle does not read back"
        );
    }
}

/// Runs one fuzz input.
pub fn run(data: &[u8]) {
    check(data);
    check(&repaired(data.to_vec()));
    let mut edited = example().to_vec();
    for chunk in data.chunks_exact(3) {
        let at = u16::from_le_bytes([chunk[0], chunk[1]]) as usize % edited.len();
        edited[at] = chunk[2];
    }
    // Every 16th first byte also shortens the file.
    if data.first().is_some_and(|b| b % 16 == 0) {
        let keep = edited.len() - (data.len() % edited.len());
        edited.truncate(keep.max(1));
    }
    check(&repaired(edited));
}
