//! Writing format v1: explicit little-endian layout, sections in a fixed order, no padding
//! except zeros to 8-byte boundaries, so that the same bundle always gives the same bytes.

use crate::bundle::{Bundle, NamedCoefficients};
use crate::display_space::DisplaySpace;
use crate::layout::*;
use nalgebra::DMatrix;

/// Appends little-endian values to a byte buffer.
#[derive(Default)]
pub(crate) struct Writer {
    pub(crate) buf: Vec<u8>,
}

impl Writer {
    pub(crate) fn u16(&mut self, v: u16) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub(crate) fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub(crate) fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub(crate) fn f64(&mut self, v: f64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub(crate) fn len_u32(&mut self, n: usize) {
        // Sizes were validated to fit (names and tables far below 4 GiB).
        self.u32(u32::try_from(n).expect("bundle size fits in u32"));
    }
    pub(crate) fn str(&mut self, s: &str) {
        self.len_u32(s.len());
        self.buf.extend_from_slice(s.as_bytes());
    }
    /// Row-major: row 0 first (nalgebra stores column-major, the file does not).
    pub(crate) fn matrix(&mut self, m: &DMatrix<f64>) {
        for r in 0..m.nrows() {
            for c in 0..m.ncols() {
                self.f64(m[(r, c)]);
            }
        }
    }
}

fn table(t: &[NamedCoefficients], m: usize) -> Vec<u8> {
    let mut w = Writer::default();
    w.len_u32(t.len());
    w.len_u32(m);
    for e in t {
        w.str(&e.name);
        for &c in &e.coeffs {
            w.f64(c);
        }
    }
    w.buf
}

/// The payload of every section this writer emits, in file order.
fn sections(b: &Bundle) -> Vec<(Tag, Vec<u8>)> {
    let p = &b.parts;
    let grid = p.basis.grid;
    let n = grid.len();
    let m = p.basis.m();
    let mut out = Vec::new();

    let mut w = Writer::default();
    w.str(&p.tool_version);
    w.str(&p.observer);
    w.str(&p.white.reference);
    for v in p.white.white_xyz {
        w.f64(v);
    }
    w.str(&p.white.cat);
    w.f64(p.white.xyz_scale);
    out.push((TAG_INFO, w.buf));

    let mut w = Writer::default();
    w.f64(grid.start_nm());
    w.f64(grid.end_nm());
    w.f64(grid.step_nm());
    w.len_u32(n);
    out.push((TAG_GRID, w.buf));

    let mut w = Writer::default();
    w.len_u32(n);
    w.matrix(&p.cmfs);
    out.push((TAG_CMFS, w.buf));

    let mut w = Writer::default();
    w.len_u32(n);
    w.len_u32(m);
    w.matrix(&p.basis.q);
    w.matrix(&p.basis.t);
    w.matrix(&p.basis.basis);
    w.matrix(&p.basis.pinv);
    out.push((TAG_BASE, w.buf));

    let mut w = Writer::default();
    w.len_u32(DisplaySpace::ALL.len());
    w.len_u32(m);
    for s in DisplaySpace::ALL {
        w.str(s.name());
        w.matrix(&p.display[s.index()]);
    }
    out.push((TAG_DISP, w.buf));

    out.push((TAG_LGHT, table(&p.lights, m)));
    out.push((TAG_MATL, table(&p.materials, m)));

    // serde_json writes struct fields in declaration order, BTreeMaps sorted, and floats as the
    // shortest round-tripping decimal: deterministic.
    let report = serde_json::to_vec(&p.report).expect("a FitReport always serialises");
    out.push((TAG_REPT, report));

    if !p.two_bounce_pairs.is_empty() {
        let mut w = Writer::default();
        w.len_u32(p.two_bounce_pairs.len());
        for &(j, k) in &p.two_bounce_pairs {
            w.u32(j);
            w.u32(k);
        }
        out.push((TAG_PAIR, w.buf));
    }

    if let Some(s) = &p.spectra {
        let mut w = Writer::default();
        w.len_u32(n);
        w.len_u32(s.lights.len());
        w.len_u32(s.materials.len());
        for row in s.lights.iter().chain(&s.materials) {
            for &v in row {
                w.f64(v);
            }
        }
        out.push((TAG_SPEC, w.buf));
    }
    out
}

fn align(x: usize) -> usize {
    x.div_ceil(SECTION_ALIGN) * SECTION_ALIGN
}

/// Lays out a file from section payloads (in the given order) with the given version: header,
/// table, 8-byte aligned sections, CRC-32. Public within the crate so tests of forward
/// compatibility can build files with extra sections the same way.
pub(crate) fn assemble(major: u16, minor: u16, sections: &[(Tag, Vec<u8>)]) -> Vec<u8> {
    let table_end = HEADER_LEN + TABLE_ENTRY_LEN * sections.len();
    let mut offsets = Vec::with_capacity(sections.len());
    let mut pos = align(table_end);
    for (_, payload) in sections {
        offsets.push(pos);
        pos = align(pos + payload.len());
    }
    let total = pos + CHECKSUM_LEN;

    let mut w = Writer {
        buf: Vec::with_capacity(total),
    };
    w.buf.extend_from_slice(&MAGIC);
    w.u16(major);
    w.u16(minor);
    w.len_u32(sections.len());
    w.u64(total as u64);
    for ((tag, payload), &off) in sections.iter().zip(&offsets) {
        w.buf.extend_from_slice(tag);
        w.u32(0);
        w.u64(off as u64);
        w.u64(payload.len() as u64);
    }
    for ((_, payload), &off) in sections.iter().zip(&offsets) {
        w.buf.resize(off, 0);
        w.buf.extend_from_slice(payload);
    }
    w.buf.resize(total - CHECKSUM_LEN, 0);
    let crc = crate::checksum::crc32(&w.buf);
    w.u32(crc);
    w.buf
}

/// The bytes of `b` in format v1.0.
pub(crate) fn encode(b: &Bundle) -> Vec<u8> {
    assemble(FORMAT_MAJOR, FORMAT_MINOR, &sections(b))
}
