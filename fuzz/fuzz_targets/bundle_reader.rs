//! Fuzz `Bundle::from_bytes`. Random bytes almost never pass the CRC-32, which would leave the
//! section decoder unexplored, so every input is tried three ways: as it is; with its file
//! length and CRC repaired (the decoder proper sees arbitrary sections); and as edits
//! (offset, byte) applied to a valid example bundle, then repaired (near-valid files, where
//! offsets and counts are almost right). Each must be an `Ok` or an `Err`, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sharp_bundle::{crc32, example_bundle, Bundle};
use std::sync::OnceLock;

fn repaired(mut v: Vec<u8>) -> Vec<u8> {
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
        // Whatever is accepted must encode again (and to something that reads back).
        let again = b.to_bytes();
        assert!(Bundle::from_bytes(&again).is_ok(), "re-encoded bundle does not read back");
    }
}

fuzz_target!(|data: &[u8]| {
    check(data);
    check(&repaired(data.to_vec()));
    let mut edited = example().to_vec();
    for chunk in data.chunks_exact(3) {
        let at = u16::from_le_bytes([chunk[0], chunk[1]]) as usize % edited.len();
        edited[at] = chunk[2];
    }
    if let Some(&cut) = data.first() {
        // Occasionally also shorten the file (every 16th first byte).
        if cut % 16 == 0 {
            let keep = edited.len() - (data.len() % edited.len());
            edited.truncate(keep.max(1));
        }
    }
    check(&repaired(edited));
});
