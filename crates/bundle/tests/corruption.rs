//! The reader rejects every damaged file with an error (never a panic), and names the problem.

mod common;

use common::*;
use proptest::prelude::*;
use sharp_bundle::{Bundle, DecodeError, example_bundle};

fn decode_err(bytes: &[u8]) -> DecodeError {
    match Bundle::from_bytes(bytes) {
        Ok(_) => panic!("accepted a damaged file"),
        Err(e) => e.decode_error().expect("a decode error").clone(),
    }
}

#[test]
fn every_truncation_is_rejected() {
    let bytes = example_bundle().to_bytes();
    assert!(Bundle::from_bytes(&bytes).is_ok());
    for len in 0..bytes.len() {
        let e = decode_err(&bytes[..len]);
        assert!(
            matches!(e, DecodeError::Truncated { .. }),
            "truncation to {len} bytes gave {e} instead of 'truncated'"
        );
    }
}

#[test]
fn every_single_byte_change_is_rejected() {
    let bytes = example_bundle().to_bytes();
    for pos in 0..bytes.len() {
        for flip in [0x01u8, 0x10, 0x80, 0xFF] {
            let mut bad = bytes.clone();
            bad[pos] ^= flip;
            let e = decode_err(&bad);
            // Which error depends on where the byte is; in the checksummed body it is the CRC.
            if (12..bytes.len() - 4).contains(&pos) && !(16..24).contains(&pos) {
                assert!(
                    matches!(e, DecodeError::ChecksumMismatch { .. }),
                    "byte {pos} ^ {flip:#x}: {e}"
                );
            }
        }
    }
}

proptest! {
    #[test]
    fn random_damage_never_panics(pos in any::<prop::sample::Index>(), value in any::<u8>(), cut in any::<prop::sample::Index>()) {
        let bytes = example_bundle().to_bytes();
        let mut bad = bytes.clone();
        let p = pos.index(bad.len());
        prop_assume!(bad[p] != value);
        bad[p] = value;
        prop_assert!(Bundle::from_bytes(&bad).is_err());
        let c = cut.index(bytes.len());
        prop_assert!(Bundle::from_bytes(&bytes[..c]).is_err());
    }

    #[test]
    fn arbitrary_bytes_never_panic(data in prop::collection::vec(any::<u8>(), 0..512)) {
        prop_assert!(Bundle::from_bytes(&data).is_err());
        let mut with_magic = b"\x89SHARP\r\n\x01\x00".to_vec();
        with_magic.extend_from_slice(&data);
        prop_assert!(Bundle::from_bytes(&with_magic).is_err());
    }
}

#[test]
fn wrong_magic_is_named() {
    let mut bytes = example_bundle().to_bytes();
    bytes[1] = b'X';
    let e = decode_err(&bytes);
    assert!(matches!(e, DecodeError::BadMagic { .. }));
    assert!(e.to_string().contains("not a .sharp bundle"), "{e}");
    let zip = b"PK\x03\x04 this is a zip file, not a bundle".to_vec();
    assert!(matches!(decode_err(&zip), DecodeError::BadMagic { .. }));
}

#[test]
fn unknown_major_version_is_refused_even_with_a_valid_checksum() {
    let (_, minor, s) = split(&example_bundle().to_bytes());
    let bytes = join(2, minor, &s);
    let e = decode_err(&bytes);
    assert_eq!(
        e,
        DecodeError::UnsupportedVersion {
            major: 2,
            minor: 0,
            supported: 1
        }
    );
    assert!(
        e.to_string()
            .contains("format version 2.0 is not supported"),
        "{e}"
    );
}

#[test]
fn checksum_mismatch_and_trailing_data_are_named() {
    let bytes = example_bundle().to_bytes();
    let mut bad = bytes.clone();
    let n = bad.len();
    bad[n - 1] ^= 0x55;
    let e = decode_err(&bad);
    assert!(e.to_string().contains("checksum mismatch"), "{e}");
    let mut long = bytes.clone();
    long.push(0);
    let e = decode_err(&long);
    assert!(e.to_string().contains("trailing data"), "{e}");
}

#[test]
fn errors_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.sharp");
    let bytes = example_bundle().to_bytes();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let msg = Bundle::read(&path).unwrap_err().to_string();
    assert!(msg.starts_with(&path.display().to_string()), "{msg}");
    assert!(msg.contains("truncated"), "{msg}");
    let missing = dir.path().join("missing.sharp");
    let msg = Bundle::read(&missing).unwrap_err().to_string();
    assert!(msg.contains("missing.sharp"), "{msg}");
}

/// Rewrites one f64 of a section (with a valid checksum) and returns the reader's error.
fn with_f64(tag: &[u8; 4], at: usize, v: f64) -> DecodeError {
    let (ma, mi, mut s) = split(&example_bundle().to_bytes());
    section(&mut s, tag)[at..at + 8].copy_from_slice(&v.to_le_bytes());
    decode_err(&join(ma, mi, &s))
}

#[test]
fn non_finite_numbers_are_rejected_with_a_valid_checksum() {
    // BASE: u32 n, u32 m, then Q row-major: byte 8 is Q[0][0].
    for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = with_f64(b"BASE", 8, v);
        assert!(
            matches!(&e, DecodeError::NonFinite { section, .. } if section == "BASE"),
            "{e}"
        );
    }
    // LGHT: count, m, then name "E" (u32 1 + 'E') and its coefficients.
    let e = with_f64(b"LGHT", 8 + 4 + 1, f64::NAN);
    assert!(e.to_string().contains("coefficients of 'E'"), "{e}");
    assert!(e.to_string().contains("not finite"), "{e}");
}

#[test]
fn inconsistent_contents_are_rejected_with_a_valid_checksum() {
    let (ma, mi, s0) = split(&example_bundle().to_bytes());
    let check = |edit: &dyn Fn(&mut Vec<Section>), expect: &str| {
        let mut s = s0.clone();
        edit(&mut s);
        let e = decode_err(&join(ma, mi, &s));
        assert!(
            e.to_string().contains(expect),
            "expected '{expect}', got: {e}"
        );
    };
    // m of the light table disagrees with the basis.
    check(
        &|s| section(s, b"LGHT")[4..8].copy_from_slice(&2u32.to_le_bytes()),
        "LGHT: m is 2, expected 3",
    );
    // A light count larger than the section can hold.
    check(
        &|s| section(s, b"LGHT")[0..4].copy_from_slice(&1000u32.to_le_bytes()),
        "do not fit",
    );
    // Grid n disagrees with start/end/step.
    check(
        &|s| section(s, b"GRID")[24..28].copy_from_slice(&8u32.to_le_bytes()),
        "sample count is 8, expected 7",
    );
    // A basis entry that is no longer Q T.
    check(
        &|s| {
            let base = section(s, b"BASE");
            let at = 8 + 8 * (7 * 3 + 3 * 3); // first entry of Q~
            let v = f64::from_le_bytes(base[at..at + 8].try_into().unwrap()) + 0.01;
            base[at..at + 8].copy_from_slice(&v.to_le_bytes());
        },
        "differs from Q T",
    );
    // Trailing bytes inside a section of the current minor version.
    check(
        &|s| section(s, b"INFO").extend_from_slice(&[0; 8]),
        "INFO: section is",
    );
    // Missing and duplicated sections.
    check(
        &|s| s.retain(|(t, _)| t != b"MATL"),
        "required section MATL is missing",
    );
    check(
        &|s| {
            let d = s[0].clone();
            s.push(d);
        },
        "appears twice",
    );
    // Report that is not JSON, and one whose m disagrees.
    check(
        &|s| *section(s, b"REPT") = b"{not json".to_vec(),
        "report JSON is invalid",
    );
    check(
        &|s| {
            let r = String::from_utf8(section(s, b"REPT").clone()).unwrap();
            *section(s, b"REPT") = r.replacen("\"m\":3", "\"m\":4", 1).into_bytes();
        },
        "report says m = 4",
    );
    // A pair index past the materials.
    check(
        &|s| section(s, b"PAIR")[4..8].copy_from_slice(&9u32.to_le_bytes()),
        "refers past the 2 materials",
    );
    // Invalid UTF-8 in a name.
    check(&|s| section(s, b"LGHT")[12] = 0xFF, "not valid UTF-8");
}

#[test]
fn overlapping_sections_are_rejected() {
    let mut bytes = example_bundle().to_bytes();
    // Point the second table entry's offset at the first section.
    let first_off: [u8; 8] = bytes[24 + 8..24 + 16].try_into().unwrap();
    bytes[48 + 8..48 + 16].copy_from_slice(&first_off);
    refresh_crc(&mut bytes);
    let e = decode_err(&bytes);
    assert!(e.to_string().contains("overlap"), "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]
    // Past the checksum: a file another program wrote with a valid CRC but wrong contents.
    // Changing or cutting any byte of any section must give Ok or a clear error, never a panic.
    #[test]
    fn damaged_sections_with_a_valid_checksum_never_panic(
        which in any::<prop::sample::Index>(), at in any::<prop::sample::Index>(),
        value in any::<u8>(), cut in any::<bool>(),
    ) {
        let (ma, mi, mut s) = split(&example_bundle().to_bytes());
        let i = which.index(s.len());
        let payload = &mut s[i].1;
        let p = at.index(payload.len());
        if cut { payload.truncate(p); } else { payload[p] = value; }
        match Bundle::from_bytes(&join(ma, mi, &s)) {
            Ok(b) => prop_assert!(b.to_rgb(sharp_bundle::DisplaySpace::Xyz).iter().all(|v| v.is_finite())),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}

#[test]
fn every_section_byte_change_and_cut_with_a_valid_checksum_is_handled() {
    let (ma, mi, s0) = split(&example_bundle().to_bytes());
    let mut rejected = 0;
    let mut total = 0;
    for i in 0..s0.len() {
        for p in 0..s0[i].1.len() {
            for edit in 0..3 {
                let mut s = s0.clone();
                match edit {
                    0 => s[i].1[p] ^= 0xFF,
                    1 => s[i].1[p] ^= 0x01,
                    _ => s[i].1.truncate(p),
                }
                total += 1;
                // Ok is allowed (e.g. a changed character of a name); a panic is not.
                if Bundle::from_bytes(&join(ma, mi, &s)).is_err() {
                    rejected += 1;
                }
            }
        }
    }
    // Every cut of a section is an error (contents no longer fit), so at least a third.
    assert!(rejected * 3 >= total, "{rejected} of {total} rejected");
}
