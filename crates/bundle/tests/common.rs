//! A second, independent implementation of the v1 container layout (from docs/FORMAT.md), used
//! to hand-build files the writer would never produce: extra sections, newer minor versions,
//! corrupted contents with a valid checksum.
#![allow(dead_code)]

/// One section: tag and payload.
pub type Section = ([u8; 4], Vec<u8>);

/// Splits a file into (major, minor, sections in table order). Panics on malformed input: the
/// inputs are files the writer produced.
pub fn split(bytes: &[u8]) -> (u16, u16, Vec<Section>) {
    assert_eq!(&bytes[..8], b"\x89SHARP\r\n");
    let major = u16::from_le_bytes([bytes[8], bytes[9]]);
    let minor = u16::from_le_bytes([bytes[10], bytes[11]]);
    let count = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let mut out = Vec::new();
    for i in 0..count {
        let e = 24 + 24 * i;
        let tag: [u8; 4] = bytes[e..e + 4].try_into().unwrap();
        let off = u64::from_le_bytes(bytes[e + 8..e + 16].try_into().unwrap()) as usize;
        let len = u64::from_le_bytes(bytes[e + 16..e + 24].try_into().unwrap()) as usize;
        out.push((tag, bytes[off..off + len].to_vec()));
    }
    (major, minor, out)
}

/// Builds a file: header, table, sections at 8-byte boundaries, CRC-32 (zlib) of all before.
pub fn join(major: u16, minor: u16, sections: &[Section]) -> Vec<u8> {
    let align = |x: usize| x.div_ceil(8) * 8;
    let mut pos = align(24 + 24 * sections.len());
    let mut offs = Vec::new();
    for (_, p) in sections {
        offs.push(pos);
        pos = align(pos + p.len());
    }
    let total = pos + 4;
    let mut b = Vec::new();
    b.extend_from_slice(b"\x89SHARP\r\n");
    b.extend_from_slice(&major.to_le_bytes());
    b.extend_from_slice(&minor.to_le_bytes());
    b.extend_from_slice(&(sections.len() as u32).to_le_bytes());
    b.extend_from_slice(&(total as u64).to_le_bytes());
    for ((tag, p), off) in sections.iter().zip(&offs) {
        b.extend_from_slice(tag);
        b.extend_from_slice(&0u32.to_le_bytes());
        b.extend_from_slice(&(*off as u64).to_le_bytes());
        b.extend_from_slice(&(p.len() as u64).to_le_bytes());
    }
    for ((_, p), off) in sections.iter().zip(&offs) {
        b.resize(*off, 0);
        b.extend_from_slice(p);
    }
    b.resize(total - 4, 0);
    fix_crc_append(b)
}

/// Appends the CRC-32 of `b`.
pub fn fix_crc_append(mut b: Vec<u8>) -> Vec<u8> {
    let mut h = crc32fast::Hasher::new();
    h.update(&b);
    let c = h.finalize();
    b.extend_from_slice(&c.to_le_bytes());
    b
}

/// Recomputes the trailing CRC-32 of a complete file in place.
pub fn refresh_crc(b: &mut [u8]) {
    let n = b.len() - 4;
    let mut h = crc32fast::Hasher::new();
    h.update(&b[..n]);
    let c = h.finalize();
    b[n..].copy_from_slice(&c.to_le_bytes());
}

/// The payload of section `tag`.
pub fn section<'a>(s: &'a mut [Section], tag: &[u8; 4]) -> &'a mut Vec<u8> {
    &mut s
        .iter_mut()
        .find(|(t, _)| t == tag)
        .expect("section present")
        .1
}
