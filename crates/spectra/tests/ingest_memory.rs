//! Reading a CSV takes memory proportional to the data kept, not ~34 bytes per input byte
//! (every field of every line materialised before parsing, as before issue 11).
//!
//! The measurement runs in a child process (this test binary re-executed with an environment
//! variable) so that the peak resident set (VmHWM of `/proc/self/status`) is that of the read
//! alone, not of other tests.

use sharp_spectra::ingest::{IngestOptions, read_path};
use std::io::Write;
use std::path::Path;

const CHILD_ENV: &str = "SHARP_INGEST_MEMORY_CHILD";

fn vm_hwm_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// A wide CSV of about `target` bytes: 400-700 nm every 5 nm, 40 spectra per row.
fn write_csv(path: &Path, target: usize) -> usize {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let cols = 40;
    let mut header = String::from("wavelength_nm");
    for c in 0..cols {
        header += &format!(",s{c}");
    }
    header.push('\n');
    let mut total = header.len();
    f.write_all(header.as_bytes()).unwrap();
    // Rows at a fine wavelength step (0.0003 nm), so that one wide file reaches the size.
    let mut nm = 400.0f64;
    let mut i = 0u64;
    while total < target {
        let mut row = format!("{nm:.4}");
        for c in 0..cols {
            let v = ((i * 31 + c) % 997) as f64 / 1000.0;
            row += &format!(",{v:.4}");
        }
        row.push('\n');
        total += row.len();
        f.write_all(row.as_bytes()).unwrap();
        nm += 0.0003;
        i += 1;
    }
    total
}

#[test]
fn csv_ingest_peak_memory_is_a_small_multiple_of_the_file() {
    if std::env::var_os(CHILD_ENV).is_some() {
        return; // the child runs `child_reads_the_file` only
    }
    if vm_hwm_kib().is_none() {
        eprintln!("no /proc/self/status: skipped");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("big.csv");
    let bytes = write_csv(&path, 50 << 20);
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "child_reads_the_file",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(CHILD_ENV, &path)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let line = stdout
        .lines()
        .find_map(|l| l.split_once("PEAK_DELTA_KIB=").map(|(_, v)| v))
        .unwrap_or_else(|| panic!("no measurement in {stdout}"));
    let delta_kib: u64 = line.trim().parse().unwrap();
    let ratio = (delta_kib * 1024) as f64 / bytes as f64;
    eprintln!(
        "CSV of {:.1} MB: peak RSS grew by {:.1} MB while reading, {ratio:.2} bytes per input byte",
        bytes as f64 / 1e6,
        delta_kib as f64 * 1024.0 / 1e6
    );
    // Data kept: the text (1 byte per byte) plus, per value of ~7 input bytes, a raw sample
    // and its validated copy. Before the fix this was ~34.
    assert!(ratio < 12.0, "{ratio:.2} bytes of memory per input byte");
}

#[test]
fn child_reads_the_file() {
    let Some(path) = std::env::var_os(CHILD_ENV) else {
        return;
    };
    let before = vm_hwm_kib().unwrap();
    let opts = IngestOptions::default();
    let got = read_path(Path::new(&path), &opts);
    let after = vm_hwm_kib().unwrap();
    match got {
        Ok(g) => assert_eq!(g.spectra.len(), 40),
        Err(e) => panic!(
            "{}",
            e.diagnostics
                .iter()
                .take(3)
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join("\n")
        ),
    }
    println!("\nPEAK_DELTA_KIB={}", after.saturating_sub(before));
}
