//! The bundle checksum: CRC-32 (IEEE 802.3 polynomial, the one of zlib, PNG and Python's
//! `zlib.crc32`) of every byte before the last four, stored little-endian in the last four.
//!
//! CRC-32 detects every single-bit error and every burst of up to 32 bits, so any one changed
//! byte anywhere in a file is caught; it guards against corruption, not tampering.

use crate::layout::CHECKSUM_LEN;

/// CRC-32 of `bytes`.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut h = crc32fast::Hasher::new();
    h.update(bytes);
    h.finalize()
}

/// The CRC-32 stored in the last four bytes of an encoded bundle (`bytes.len() >= 4`).
pub(crate) fn stored_crc(bytes: &[u8]) -> u32 {
    let t = &bytes[bytes.len() - CHECKSUM_LEN..];
    u32::from_le_bytes([t[0], t[1], t[2], t[3]])
}
