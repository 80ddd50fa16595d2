//! Reading format v1: every length and offset is checked before it is used, so that a
//! truncated, corrupted or hostile file gives an error naming the problem, never a panic or a
//! huge allocation.

use crate::bundle::{
    Bundle, BundleParts, FitSpectra, NamedCoefficients, WhiteAdaptation, validate,
};
use crate::display_space::DisplaySpace;
use crate::error::DecodeError;
use crate::layout::*;
use nalgebra::DMatrix;
use sharp_model::{FitReport, SharpBasis};
use sharp_spectra::Grid;
use std::collections::BTreeMap;

fn inconsistent(section: &str, problem: impl Into<String>) -> DecodeError {
    DecodeError::Inconsistent {
        section: section.to_string(),
        problem: problem.into(),
    }
}

fn u16_at(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}
fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().expect("4 bytes"))
}
fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().expect("8 bytes"))
}

/// A cursor over one section's payload.
struct Reader<'a> {
    section: String,
    data: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn new(tag: &Tag, data: &'a [u8]) -> Self {
        Reader {
            section: tag_str(tag),
            data,
            pos: 0,
        }
    }

    fn err(&self, problem: impl Into<String>) -> DecodeError {
        inconsistent(&self.section, problem)
    }

    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], DecodeError> {
        let left = self.data.len() - self.pos;
        if n > left {
            return Err(self.err(format!(
                "section is {} bytes but {what} needs {n} bytes at offset {} ({left} left)",
                self.data.len(),
                self.pos
            )));
        }
        let s = &self.data[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn u32(&mut self, what: &str) -> Result<u32, DecodeError> {
        Ok(u32::from_le_bytes(
            self.take(4, what)?.try_into().expect("4 bytes"),
        ))
    }

    fn count(&mut self, what: &str) -> Result<usize, DecodeError> {
        Ok(self.u32(what)? as usize)
    }

    fn f64(&mut self, what: &str) -> Result<f64, DecodeError> {
        let v = f64::from_le_bytes(self.take(8, what)?.try_into().expect("8 bytes"));
        if !v.is_finite() {
            return Err(DecodeError::NonFinite {
                section: self.section.clone(),
                what: what.to_string(),
                value: v,
            });
        }
        Ok(v)
    }

    fn f64s(&mut self, count: usize, what: &str) -> Result<Vec<f64>, DecodeError> {
        self.ensure(count, 8, what)?;
        (0..count)
            .map(|i| self.f64(&format!("{what}[{i}]")))
            .collect()
    }

    fn str(&mut self, what: &str) -> Result<String, DecodeError> {
        let len = self.count(&format!("length of {what}"))?;
        if len > MAX_NAME_BYTES {
            return Err(self.err(format!(
                "{what} is {len} bytes long (at most {MAX_NAME_BYTES})"
            )));
        }
        let bytes = self.take(len, what)?;
        String::from_utf8(bytes.to_vec())
            .map_err(|_| self.err(format!("{what} is not valid UTF-8")))
    }

    /// Row-major `rows x cols` matrix.
    fn matrix(
        &mut self,
        rows: usize,
        cols: usize,
        what: &str,
    ) -> Result<DMatrix<f64>, DecodeError> {
        let count = rows
            .checked_mul(cols)
            .ok_or_else(|| self.err(format!("{what} too large")))?;
        let v = self.f64s(count, what)?;
        Ok(DMatrix::from_row_slice(rows, cols, &v))
    }

    /// Fails early when `count` items of at least `item_bytes` each cannot fit in what is
    /// left, so a corrupted count never triggers a huge allocation.
    fn ensure(&self, count: usize, item_bytes: usize, what: &str) -> Result<(), DecodeError> {
        let left = self.data.len() - self.pos;
        match count.checked_mul(item_bytes) {
            Some(need) if need <= left => Ok(()),
            _ => Err(self.err(format!(
                "{what}: {count} items of {item_bytes} bytes do not fit in the {left} bytes left"
            ))),
        }
    }

    /// A section of a newer minor version may have fields appended; otherwise trailing bytes
    /// mean the sizes inside disagree with the section length.
    fn finish(&self, newer_minor: bool) -> Result<(), DecodeError> {
        if self.pos != self.data.len() && !newer_minor {
            return Err(self.err(format!(
                "section is {} bytes but its contents end at {}",
                self.data.len(),
                self.pos
            )));
        }
        Ok(())
    }
}

fn expect_eq(r: &Reader, what: &str, got: usize, expected: usize) -> Result<(), DecodeError> {
    if got != expected {
        return Err(r.err(format!("{what} is {got}, expected {expected}")));
    }
    Ok(())
}

fn read_table(
    tag: &Tag,
    data: &[u8],
    m: usize,
    newer: bool,
) -> Result<Vec<NamedCoefficients>, DecodeError> {
    let mut r = Reader::new(tag, data);
    let count = r.count("entry count")?;
    let mm = r.count("m")?;
    expect_eq(&r, "m", mm, m)?;
    if count > MAX_TABLE_ENTRIES {
        return Err(r.err(format!("{count} entries (at most {MAX_TABLE_ENTRIES})")));
    }
    r.ensure(count, 4 + 8 * m, "entries")?;
    let mut out = Vec::with_capacity(count);
    for i in 0..count {
        let name = r.str(&format!("name of entry {i}"))?;
        let coeffs = r.f64s(m, &format!("coefficients of '{name}'"))?;
        out.push(NamedCoefficients { name, coeffs });
    }
    r.finish(newer)?;
    Ok(out)
}

/// Parses and validates a whole file.
pub(crate) fn decode(bytes: &[u8]) -> Result<Bundle, DecodeError> {
    let len = bytes.len();
    let truncated = |what: &str, needed: usize| DecodeError::Truncated {
        what: what.to_string(),
        needed: needed as u64,
        len: len as u64,
    };
    let head = &bytes[..len.min(MAGIC.len())];
    if head != &MAGIC[..head.len()] {
        return Err(DecodeError::BadMagic {
            found: head
                .iter()
                .map(|b| format!("{b:02x}"))
                .collect::<Vec<_>>()
                .join(" "),
        });
    }
    if len < 12 {
        return Err(truncated("the magic and version", 12));
    }
    let (major, minor) = (u16_at(bytes, 8), u16_at(bytes, 10));
    if major != FORMAT_MAJOR {
        return Err(DecodeError::UnsupportedVersion {
            major,
            minor,
            supported: FORMAT_MAJOR,
        });
    }
    if len < HEADER_LEN + CHECKSUM_LEN {
        return Err(truncated(
            "the header and checksum",
            HEADER_LEN + CHECKSUM_LEN,
        ));
    }
    let declared = u64_at(bytes, 16);
    if declared > len as u64 {
        return Err(DecodeError::Truncated {
            what: "the file length declared in the header".into(),
            needed: declared,
            len: len as u64,
        });
    }
    if declared < len as u64 {
        return Err(inconsistent(
            "header",
            format!("the header declares {declared} bytes but the file has {len} (trailing data)"),
        ));
    }
    let body = len - CHECKSUM_LEN;
    let stored = u32_at(bytes, body);
    let computed = crate::checksum::crc32(&bytes[..body]);
    if stored != computed {
        return Err(DecodeError::ChecksumMismatch { stored, computed });
    }

    // Section table.
    let count = u32_at(bytes, 12);
    if count > MAX_SECTIONS {
        return Err(inconsistent(
            "table",
            format!("{count} sections (at most {MAX_SECTIONS})"),
        ));
    }
    let table_end = HEADER_LEN + TABLE_ENTRY_LEN * count as usize;
    if table_end > body {
        return Err(truncated("the section table", table_end + CHECKSUM_LEN));
    }
    let mut found: BTreeMap<Tag, &[u8]> = BTreeMap::new();
    let mut spans: Vec<(u64, u64, Tag)> = Vec::new();
    for i in 0..count as usize {
        let e = HEADER_LEN + TABLE_ENTRY_LEN * i;
        let tag: Tag = bytes[e..e + 4].try_into().expect("4 bytes");
        let off = u64_at(bytes, e + 8);
        let slen = u64_at(bytes, e + 16);
        let end = off.checked_add(slen).filter(|&x| x <= body as u64);
        let Some(end) = end.filter(|_| off >= table_end as u64) else {
            return Err(inconsistent(
                "table",
                format!(
                    "section {} at offset {off} with length {slen} lies outside the data area {table_end}..{body}",
                    tag_str(&tag)
                ),
            ));
        };
        if found
            .insert(tag, &bytes[off as usize..end as usize])
            .is_some()
        {
            return Err(inconsistent(
                "table",
                format!("section {} appears twice", tag_str(&tag)),
            ));
        }
        spans.push((off, end, tag));
    }
    spans.sort();
    for w in spans.windows(2) {
        if w[1].0 < w[0].1 {
            return Err(inconsistent(
                "table",
                format!(
                    "sections {} and {} overlap",
                    tag_str(&w[0].2),
                    tag_str(&w[1].2)
                ),
            ));
        }
    }
    for tag in REQUIRED_TAGS {
        if !found.contains_key(&tag) {
            return Err(inconsistent(
                "table",
                format!("required section {} is missing", tag_str(&tag)),
            ));
        }
    }
    let newer = minor > FORMAT_MINOR;
    let sec = |t: Tag| found[&t];

    // INFO
    let mut r = Reader::new(&TAG_INFO, sec(TAG_INFO));
    let tool_version = r.str("tool version")?;
    let observer = r.str("observer name")?;
    let reference = r.str("white reference")?;
    let white_xyz = [r.f64("white X")?, r.f64("white Y")?, r.f64("white Z")?];
    let cat = r.str("adaptation transform")?;
    let xyz_scale = r.f64("XYZ scale")?;
    r.finish(newer)?;
    let white = WhiteAdaptation {
        reference,
        white_xyz,
        cat,
        xyz_scale,
    };

    // GRID
    let mut r = Reader::new(&TAG_GRID, sec(TAG_GRID));
    let (start, end, step) = (r.f64("start_nm")?, r.f64("end_nm")?, r.f64("step_nm")?);
    let n = r.count("sample count")?;
    r.finish(newer)?;
    if n > MAX_SAMPLES {
        return Err(r.err(format!(
            "sample count n = {n} is above the limit of {MAX_SAMPLES} samples"
        )));
    }
    let grid = Grid::new(start, end, step).map_err(|e| r.err(e.to_string()))?;
    expect_eq(&r, "sample count", n, grid.len())?;

    // CMFS
    let mut r = Reader::new(&TAG_CMFS, sec(TAG_CMFS));
    let nn = r.count("n")?;
    expect_eq(&r, "sample count", nn, n)?;
    let cmfs = r.matrix(n, 3, "colour-matching functions")?;
    r.finish(newer)?;

    // BASE
    let mut r = Reader::new(&TAG_BASE, sec(TAG_BASE));
    let nn = r.count("n")?;
    expect_eq(&r, "sample count", nn, n)?;
    let m = r.count("m")?;
    if m == 0 || m > n || m > MAX_M {
        return Err(r.err(format!(
            "m = {m} must be between 1 and n = {n} and at most {MAX_M}"
        )));
    }
    let q = r.matrix(n, m, "Q")?;
    let t = r.matrix(m, m, "T")?;
    let basis = r.matrix(n, m, "sharp basis")?;
    let pinv = r.matrix(m, n, "pseudoinverse")?;
    r.finish(newer)?;
    let basis = SharpBasis {
        grid,
        q,
        t,
        basis,
        pinv,
    };

    // DISP
    let mut r = Reader::new(&TAG_DISP, sec(TAG_DISP));
    let count = r.count("matrix count")?;
    if count > 64 {
        return Err(r.err(format!("{count} display matrices (at most 64)")));
    }
    let mm = r.count("m")?;
    expect_eq(&r, "m", mm, m)?;
    r.ensure(count, 4 + 24 * m, "matrices")?;
    let mut display: [Option<DMatrix<f64>>; 4] = Default::default();
    for _ in 0..count {
        let name = r.str("space name")?;
        let mat = r.matrix(3, m, &format!("matrix '{name}'"))?;
        match DisplaySpace::ALL.iter().find(|s| s.name() == name) {
            Some(s) if display[s.index()].is_some() => {
                return Err(r.err(format!("matrix '{name}' appears twice")));
            }
            Some(s) => display[s.index()] = Some(mat),
            None if newer => {}
            None => return Err(r.err(format!("unknown space '{name}'"))),
        }
    }
    r.finish(newer)?;
    let mut mats = Vec::with_capacity(4);
    for s in DisplaySpace::ALL {
        mats.push(
            display[s.index()]
                .take()
                .ok_or_else(|| r.err(format!("matrix '{}' is missing", s.name())))?,
        );
    }
    let display: [DMatrix<f64>; 4] = mats.try_into().expect("four matrices");

    let lights = read_table(&TAG_LGHT, sec(TAG_LGHT), m, newer)?;
    let materials = read_table(&TAG_MATL, sec(TAG_MATL), m, newer)?;

    let report: FitReport = serde_json::from_slice(sec(TAG_REPT))
        .map_err(|e| inconsistent("REPT", format!("report JSON is invalid: {e}")))?;

    let mut two_bounce_pairs = Vec::new();
    if let Some(data) = found.get(&TAG_PAIR) {
        let mut r = Reader::new(&TAG_PAIR, data);
        let count = r.count("pair count")?;
        if count > MAX_PAIRS {
            return Err(r.err(format!("{count} pairs (at most {MAX_PAIRS})")));
        }
        r.ensure(count, 8, "pairs")?;
        two_bounce_pairs.reserve(count);
        for _ in 0..count {
            two_bounce_pairs.push((r.u32("pair j")?, r.u32("pair k")?));
        }
        r.finish(newer)?;
    }

    let mut spectra = None;
    if let Some(data) = found.get(&TAG_SPEC) {
        let mut r = Reader::new(&TAG_SPEC, data);
        let nn = r.count("n")?;
        expect_eq(&r, "sample count", nn, n)?;
        let nl = r.count("light count")?;
        let nm = r.count("material count")?;
        r.ensure(nl.saturating_add(nm), 8 * n, "spectra")?;
        let lights = (0..nl)
            .map(|i| r.f64s(n, &format!("light spectrum {i}")))
            .collect::<Result<_, _>>()?;
        let materials = (0..nm)
            .map(|i| r.f64s(n, &format!("material spectrum {i}")))
            .collect::<Result<_, _>>()?;
        r.finish(newer)?;
        spectra = Some(FitSpectra { lights, materials });
    }

    let parts = BundleParts {
        tool_version,
        observer,
        cmfs,
        white,
        basis,
        display,
        lights,
        materials,
        two_bounce_pairs,
        spectra,
        report,
    };
    validate(&parts)?;
    Ok(Bundle {
        format_version: (major, minor),
        parts,
        checksum: stored,
    })
}

/// The checks of the values a writer can produce, beyond sizes and finiteness (which
/// `validate` checks): limits on n, m, table sizes and name lengths, known observer and
/// adaptation names, a white reference that is `d65`, `none` or `first-light:<first light>`,
/// a finite positive white XYZ normalised to Y = 1, k = 1 / sum(y_bar) of the stored CMFs,
/// non-negative report figures, and a tool version of printable ASCII. `validate` runs them
/// for both [`crate::Bundle::new`] (so the writer cannot exceed them) and the reader.
pub(crate) fn check_semantics(p: &BundleParts) -> Result<(), DecodeError> {
    let info = |problem: String| inconsistent("INFO", problem);
    let shown = |s: &str| {
        sharp_io::escape_for_terminal(&s.chars().take(60).collect::<String>()).into_owned()
    };
    let tv = &p.tool_version;
    if tv.is_empty()
        || tv.len() > MAX_TOOL_VERSION_BYTES
        || !tv.bytes().all(|b| (0x20..=0x7e).contains(&b))
    {
        return Err(info(format!(
            "tool version \"{}\" must be 1 to {MAX_TOOL_VERSION_BYTES} printable ASCII characters",
            shown(tv)
        )));
    }
    if !OBSERVERS.contains(&p.observer.as_str()) {
        return Err(info(format!(
            "unknown observer \"{}\" (known: {})",
            shown(&p.observer),
            OBSERVERS.join(", ")
        )));
    }
    let w = &p.white;
    if !ADAPTATIONS.contains(&w.cat.as_str()) {
        return Err(info(format!(
            "unknown adaptation transform \"{}\" (known: {})",
            shown(&w.cat),
            ADAPTATIONS.join(", ")
        )));
    }
    match w.reference.as_str() {
        "d65" if w.cat != "none" => {}
        "none" if w.cat == "none" => {}
        r if r.starts_with("first-light:") && w.cat != "none" => {
            let name = &r["first-light:".len()..];
            if p.lights.first().map(|l| l.name.as_str()) != Some(name) {
                return Err(info(format!(
                    "white reference \"{}\" does not name the first light",
                    shown(r)
                )));
            }
        }
        r => {
            return Err(info(format!(
                "white reference \"{}\" with adaptation \"{}\" (expected d65 or first-light:<name> with a transform, or none with none)",
                shown(r),
                shown(&w.cat)
            )));
        }
    }
    let [x, y, z] = w.white_xyz;
    let ok = |v: f64| v.is_finite() && v > 0.0 && v <= MAX_WHITE_XZ;
    if !(ok(x) && ok(z) && (y - 1.0).abs() <= 1e-9) {
        return Err(info(format!(
            "white XYZ ({x}, {y}, {z}) must be finite and positive with Y = 1 (X, Z at most {MAX_WHITE_XZ:e})"
        )));
    }
    let n = p.basis.grid.len();
    if n > MAX_SAMPLES {
        return Err(inconsistent(
            "GRID",
            format!("sample count n = {n} is above the limit of {MAX_SAMPLES} samples"),
        ));
    }
    let m = p.basis.q.ncols();
    if m > MAX_M {
        return Err(inconsistent(
            "BASE",
            format!("m = {m} is above the limit of {MAX_M}"),
        ));
    }
    if p.cmfs.nrows() == n && p.cmfs.ncols() == 3 {
        let y_sum: f64 = p.cmfs.column(1).iter().sum();
        let k = w.xyz_scale;
        if !(y_sum > 0.0 && (k * y_sum - 1.0).abs() <= 1e-9) {
            return Err(info(format!(
                "XYZ scale k = {k:e} is not 1 / sum(y_bar) = {:e} of the stored colour-matching functions",
                1.0 / y_sum
            )));
        }
    }
    for (section, table) in [("LGHT", &p.lights), ("MATL", &p.materials)] {
        if table.len() > MAX_TABLE_ENTRIES {
            return Err(inconsistent(
                section,
                format!("{} entries (at most {MAX_TABLE_ENTRIES})", table.len()),
            ));
        }
        if let Some(e) = table.iter().find(|e| e.name.len() > MAX_NAME_BYTES) {
            return Err(inconsistent(
                section,
                format!(
                    "name \"{}...\" is {} bytes long (at most {MAX_NAME_BYTES})",
                    shown(&e.name),
                    e.name.len()
                ),
            ));
        }
    }
    if p.two_bounce_pairs.len() > MAX_PAIRS {
        return Err(inconsistent(
            "PAIR",
            format!("{} pairs (at most {MAX_PAIRS})", p.two_bounce_pairs.len()),
        ));
    }
    let r = &p.report;
    let rept = |what: &str, v: f64| -> Result<(), DecodeError> {
        if !v.is_finite() {
            Err(DecodeError::NonFinite {
                section: "REPT".into(),
                what: what.to_string(),
                value: v,
            })
        } else if v >= 0.0 {
            Ok(())
        } else {
            Err(inconsistent(
                "REPT",
                format!("{what} = {v} must be finite and non-negative"),
            ))
        }
    };
    rept("cond_t", r.cond_t)?;
    if r.cond_t < 1.0 - 1e-9 {
        return Err(inconsistent(
            "REPT",
            format!(
                "cond_t = {} is below 1 (a condition number is at least 1)",
                r.cond_t
            ),
        ));
    }
    rept("two_bounce_weight", r.two_bounce_weight)?;
    rept("cost", r.cost)?;
    if let Some(t) = r.seconds {
        rept("seconds", t)?;
    }
    for le in &r.per_light {
        let mut all = vec![("sharp", &le.sharp)];
        all.extend(le.baselines.iter().map(|(n, e)| (n.as_str(), e)));
        for (repr, e) in all {
            for (b, st) in [
                ("one_bounce", Some(&e.one_bounce)),
                ("two_bounce", e.two_bounce.as_ref()),
            ] {
                if let Some(st) = st {
                    for (f, v) in [("median", st.median), ("p99", st.p99), ("max", st.max)] {
                        rept(&format!("{}/{}/{b}/{f}", shown(&le.light), shown(repr)), v)?;
                    }
                }
            }
        }
    }
    if let Some(a) = &r.auto_m {
        rept("auto_m/target_de", a.target_de)?;
        for (mm, v) in &a.tried {
            rept(&format!("auto_m/tried m={mm}"), *v)?;
        }
    }
    Ok(())
}
