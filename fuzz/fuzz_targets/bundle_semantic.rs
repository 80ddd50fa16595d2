//! Semantic fields of a bundle mutated *with a valid checksum and layout*, so that only the
//! reader's semantic checks stand between the bytes and the program: INFO strings and numbers
//! (tool version, observer, white reference, white XYZ, adaptation, k), the grid, n and m,
//! table counts and name lengths, and report figures. The sections are re-laid out and the
//! CRC-32 recomputed, as an attacker would. The reader must return `Ok` or `Err`, never
//! panic; whatever it accepts must satisfy the documented limits and read back after
//! re-encoding.
//!
//! Run: `cd fuzz && cargo fuzz run -s none bundle_semantic`.

#![no_main]

use libfuzzer_sys::fuzz_target;
use sharp_bundle::layout::{MAX_M, MAX_SAMPLES, OBSERVERS};
use sharp_bundle::{Bundle, crc32, example_bundle};
use std::sync::OnceLock;

type Section = ([u8; 4], Vec<u8>);

fn example() -> &'static [Section] {
    static S: OnceLock<Vec<Section>> = OnceLock::new();
    S.get_or_init(|| split(&example_bundle().to_bytes()))
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().unwrap())
}

fn split(bytes: &[u8]) -> Vec<Section> {
    let count = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    (0..count)
        .map(|i| {
            let e = 24 + 24 * i;
            let tag: [u8; 4] = bytes[e..e + 4].try_into().unwrap();
            let (off, len) = (u64_at(bytes, e + 8) as usize, u64_at(bytes, e + 16) as usize);
            (tag, bytes[off..off + len].to_vec())
        })
        .collect()
}

/// Lays sections out as the writer does (format v1.0) and appends the CRC-32.
fn join(sections: &[Section]) -> Vec<u8> {
    let align = |x: usize| x.div_ceil(8) * 8;
    let table_end = 24 + 24 * sections.len();
    let mut offsets = Vec::new();
    let mut at = align(table_end);
    for (_, p) in sections {
        offsets.push(at);
        at = align(at + p.len());
    }
    let total = at + 4;
    let mut v = vec![0u8; at];
    v[..8].copy_from_slice(&[0x89, b'S', b'H', b'A', b'R', b'P', b'\r', b'\n']);
    v[8..10].copy_from_slice(&1u16.to_le_bytes());
    v[12..16].copy_from_slice(&(sections.len() as u32).to_le_bytes());
    v[16..24].copy_from_slice(&(total as u64).to_le_bytes());
    for (i, ((tag, p), off)) in sections.iter().zip(&offsets).enumerate() {
        let e = 24 + 24 * i;
        v[e..e + 4].copy_from_slice(tag);
        v[e + 8..e + 16].copy_from_slice(&(*off as u64).to_le_bytes());
        v[e + 16..e + 24].copy_from_slice(&(p.len() as u64).to_le_bytes());
        v[*off..off + p.len()].copy_from_slice(p);
    }
    let crc = crc32(&v);
    v.extend_from_slice(&crc.to_le_bytes());
    v
}

/// Reads the fuzz input as a stream of choices.
struct Choices<'a>(&'a [u8]);

impl Choices<'_> {
    fn byte(&mut self) -> u8 {
        let (b, rest) = self.0.split_first().map(|(b, r)| (*b, r)).unwrap_or((0, &[]));
        self.0 = rest;
        b
    }
    fn bytes(&mut self, n: usize) -> Vec<u8> {
        let n = n.min(self.0.len());
        let (a, b) = self.0.split_at(n);
        self.0 = b;
        a.to_vec()
    }
    fn f64(&mut self) -> f64 {
        const SPECIAL: [f64; 12] = [
            0.0, -0.0, 1.0, -1.0, 0.95047, 1.08883, 1e300, -1e300, 1e-300, f64::NAN,
            f64::INFINITY, 0.0078125,
        ];
        match self.byte() {
            b if (b as usize) < SPECIAL.len() * 16 => SPECIAL[b as usize % SPECIAL.len()],
            _ => {
                let mut raw = [0u8; 8];
                raw.copy_from_slice(&{
                    let mut v = self.bytes(8);
                    v.resize(8, 0);
                    v
                });
                f64::from_le_bytes(raw)
            }
        }
    }
    fn u32(&mut self) -> u32 {
        const SPECIAL: [u32; 10] = [0, 1, 2, 3, 61, 64, 65, 10_000, 10_001, 89_601];
        match self.byte() {
            b if b < 200 => SPECIAL[b as usize % SPECIAL.len()],
            _ => {
                let mut v = self.bytes(4);
                v.resize(4, 0);
                u32::from_le_bytes(v.try_into().unwrap())
            }
        }
    }
    fn string(&mut self, known: &[&str]) -> Vec<u8> {
        let b = self.byte();
        if (b as usize) < known.len() * 32 {
            known[b as usize % known.len()].as_bytes().to_vec()
        } else {
            let n = self.byte() as usize;
            self.bytes(n)
        }
    }
}

fn put_str(v: &mut Vec<u8>, s: &[u8]) {
    v.extend_from_slice(&(s.len() as u32).to_le_bytes());
    v.extend_from_slice(s);
}

fn mutate(sections: &mut [Section], c: &mut Choices) {
    let find = |s: &mut [Section], tag: &[u8; 4]| s.iter().position(|(t, _)| t == tag);
    match c.byte() % 6 {
        0 => {
            // INFO rebuilt from chosen fields.
            let Some(i) = find(sections, b"INFO") else { return };
            let mut v = Vec::new();
            put_str(&mut v, &c.string(&["sharp example", "sharp 0.1.0", "\x1b[2Jevil", ""]));
            put_str(&mut v, &c.string(&["cie1931-2", "cie1964-10", "CIE1931-2", "cie1931-X"]));
            put_str(&mut v, &c.string(&["d65", "none", "first-light:E", "first-light:nope"]));
            for _ in 0..3 {
                v.extend_from_slice(&c.f64().to_le_bytes());
            }
            put_str(&mut v, &c.string(&["bradford", "cat02", "von-kries", "none", "xyz"]));
            v.extend_from_slice(&c.f64().to_le_bytes());
            sections[i].1 = v;
        }
        1 => {
            // GRID: any start, end, step, n.
            let Some(i) = find(sections, b"GRID") else { return };
            let mut v = Vec::new();
            for _ in 0..3 {
                v.extend_from_slice(&c.f64().to_le_bytes());
            }
            v.extend_from_slice(&c.u32().to_le_bytes());
            sections[i].1 = v;
        }
        2 => {
            // A count in CMFS, BASE, DISP, LGHT, MATL, PAIR or SPEC.
            let tags = [b"CMFS", b"BASE", b"DISP", b"LGHT", b"MATL", b"PAIR", b"SPEC"];
            let tag = tags[c.byte() as usize % tags.len()];
            let Some(i) = find(sections, tag) else { return };
            let word = c.byte() as usize % 3;
            let value = c.u32();
            let p = &mut sections[i].1;
            if p.len() >= 4 * (word + 1) {
                p[4 * word..4 * word + 4].copy_from_slice(&value.to_le_bytes());
            }
        }
        3 => {
            // A name length or name bytes in a table.
            let tag = if c.byte() % 2 == 0 { b"LGHT" } else { b"MATL" };
            let Some(i) = find(sections, tag) else { return };
            let p = &mut sections[i].1;
            if p.len() >= 12 {
                if c.byte() % 2 == 0 {
                    let len = c.u32();
                    p[8..12].copy_from_slice(&len.to_le_bytes());
                } else {
                    let at = 12 + c.byte() as usize % 8;
                    if at < p.len() {
                        p[at] = c.byte();
                    }
                }
            }
        }
        4 => {
            // A number of the report JSON replaced by a chosen one.
            let Some(i) = find(sections, b"REPT") else { return };
            let text = String::from_utf8_lossy(&sections[i].1).into_owned();
            let keys = ["\"cond_t\":", "\"cost\":", "\"two_bounce_weight\":", "\"median\":", "\"max\":", "\"seconds\":", "\"m\":"];
            let key = keys[c.byte() as usize % keys.len()];
            if let Some(at) = text.find(key) {
                let start = at + key.len();
                let end = start
                    + text[start..]
                        .find(|ch: char| ch == ',' || ch == '}')
                        .unwrap_or(0);
                let v = c.f64();
                let repl = if v.is_finite() { format!("{v:?}") } else { "-1e308".into() };
                let new = format!("{}{repl}{}", &text[..start], &text[end..]);
                sections[i].1 = new.into_bytes();
            }
        }
        _ => {
            // Raw bytes spliced into a section.
            let i = c.byte() as usize % sections.len();
            let p = &mut sections[i].1;
            if !p.is_empty() {
                let at = (c.byte() as usize * 7) % p.len();
                p[at] = c.byte();
            }
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let mut sections = example().to_vec();
    let mut c = Choices(data);
    for _ in 0..1 + data.first().map_or(0, |b| b % 4) {
        mutate(&mut sections, &mut c);
    }
    let bytes = join(&sections);
    if let Ok(b) = Bundle::from_bytes(&bytes) {
        assert!(b.grid().len() <= MAX_SAMPLES, "accepted n = {}", b.grid().len());
        assert!(b.m() <= MAX_M, "accepted m = {}", b.m());
        assert!(OBSERVERS.contains(&b.observer()), "accepted observer {:?}", b.observer());
        assert!(b.white().white_xyz.iter().all(|v| v.is_finite() && *v > 0.0));
        assert!(b.tool_version().bytes().all(|x| (0x20..=0x7e).contains(&x)));
        let again = b.to_bytes();
        assert!(Bundle::from_bytes(&again).is_ok(), "re-encoded bundle does not read back");
    }
});
