//! Nothing half-done: `sharp fit` and `sharp convert` killed at any moment (SIGKILL, SIGINT)
//! leave at the output path either the previous complete file or nothing, never a partial
//! one. Outputs are written to a hidden temporary file beside the target and renamed over it;
//! the only thing a kill can leave behind is that hidden `.<name>.sharp-tmp-<pid>-<random>` file, never
//! something at the output path.

use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The binary, with SIGINT and SIGTERM at their default disposition whatever this test
/// inherited: a shell without job control (`nohup`, `cmd &`, some CI runners) starts its
/// children with SIGINT ignored, and an ignored SIGINT would let every interrupted fit run to
/// completion.
fn sharp() -> Command {
    use std::os::unix::process::CommandExt;
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_sharp"));
    // SAFETY: `signal` is async-signal-safe, and nothing else runs between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            libc::signal(libc::SIGINT, libc::SIG_DFL);
            libc::signal(libc::SIGTERM, libc::SIG_DFL);
            Ok(())
        });
    }
    cmd
}

fn inspect_ok(path: &Path) -> bool {
    sharp()
        .arg("inspect")
        .arg(path)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .unwrap()
        .success()
}

#[derive(Clone, Copy, Debug)]
enum Signal {
    Kill,
    Int,
}

/// Sends `signal` after `delay`; returns whether the child was still running (so the signal
/// interrupted it) and how it ended.
fn interrupt(mut child: Child, delay: Duration, signal: Signal) -> bool {
    std::thread::sleep(delay);
    let running = child.try_wait().unwrap().is_none();
    match signal {
        Signal::Kill => {
            let _ = child.kill();
        }
        Signal::Int => {
            let _ = Command::new("kill")
                .arg("-INT")
                .arg(child.id().to_string())
                .status();
        }
    }
    let status = child.wait().unwrap();
    assert_ne!(status.code(), Some(101), "sharp panicked on {signal:?}");
    running && (status.signal().is_some() || !status.success())
}

/// Files in `dir` other than `keep`; each must be a hidden temporary of the output.
fn leftovers(dir: &Path, keep: &[&str], out_name: &str) -> usize {
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        if keep.contains(&name.as_str()) {
            continue;
        }
        assert!(
            name.starts_with(&format!(".{out_name}.sharp-tmp-")),
            "unexpected file '{name}' beside the output after a kill"
        );
        n += 1;
    }
    n
}

/// A fit that runs for about a second or more on this machine: 10 lights x 1269 materials,
/// m = 12, second bounces.
fn big_fit(out: &Path) -> Command {
    let mut c = sharp();
    c.args([
        "fit",
        "--lights",
        "D65,A,F2,F7,F11,FL3.1,FL3.8,LED-B1,LED-RGB1,HP1",
        "--materials",
        "munsell1269",
        "--m",
        "12",
        "--out",
    ])
    .arg(out)
    .stdout(Stdio::null())
    .stderr(Stdio::null());
    c
}

const DELAYS_MS: [u64; 7] = [0, 10, 50, 150, 400, 900, 2000];

#[test]
fn a_killed_fit_leaves_the_previous_bundle_or_none() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("scene.sharp");
    // The previous output: a small complete bundle.
    let st = sharp()
        .args([
            "fit",
            "--lights",
            "D65",
            "--materials",
            "colorchecker24",
            "--m",
            "3",
            "--out",
        ])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .unwrap();
    assert!(st.success());
    let previous = std::fs::read(&out).unwrap();
    assert!(inspect_ok(&out));

    let mut interrupted = 0;
    let mut temps = 0;
    for signal in [Signal::Kill, Signal::Int] {
        for ms in DELAYS_MS {
            std::fs::write(&out, &previous).unwrap();
            let child = big_fit(&out).spawn().unwrap();
            let was_running = interrupt(child, Duration::from_millis(ms), signal);
            interrupted += was_running as usize;
            let now = std::fs::read(&out).expect("the previous bundle must still be there");
            if was_running {
                assert!(
                    now == previous,
                    "{signal:?} after {ms} ms changed the output while the fit was running"
                );
            }
            assert!(
                inspect_ok(&out),
                "{signal:?} after {ms} ms: the output does not validate"
            );
            temps += leftovers(dir.path(), &["scene.sharp"], "scene.sharp");
        }
    }
    println!(
        "{interrupted} of {} runs interrupted mid-fit; {temps} hidden temporary files left",
        2 * DELAYS_MS.len()
    );
    assert!(
        interrupted >= 6,
        "the fit finished too fast to be interrupted ({interrupted} interrupted runs)"
    );

    // No previous file: a kill leaves nothing (or, had it finished, a complete bundle).
    std::fs::remove_file(&out).unwrap();
    for ms in [0, 100, 500] {
        let child = big_fit(&out).spawn().unwrap();
        let was_running = interrupt(child, Duration::from_millis(ms), Signal::Kill);
        if was_running {
            assert!(
                !out.exists(),
                "a fit killed after {ms} ms left {}",
                out.display()
            );
        } else {
            assert!(inspect_ok(&out));
        }
    }
}

#[test]
fn a_killed_convert_leaves_the_previous_table_or_none() {
    let dir = tempfile::tempdir().unwrap();
    let bundle = dir.path().join("b.sharp");
    let st = sharp()
        .args([
            "fit",
            "--lights",
            "D65,F11",
            "--materials",
            "colorchecker24",
            "--m",
            "6",
            "--pairs",
            "500",
            "--out",
        ])
        .arg(&bundle)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .unwrap();
    assert!(st.success());
    let table: PathBuf = dir.path().join("table.json");
    let convert = |what: &str| {
        let mut c = sharp();
        c.arg("convert")
            .arg(&bundle)
            .args(["--materials", what, "--lights", "D65", "F11", "--out"])
            .arg(&table);
        c.stdout(Stdio::null()).stderr(Stdio::null());
        c
    };
    assert!(convert("colorchecker24").status().unwrap().success());
    let previous = std::fs::read(&table).unwrap();
    serde_json::from_slice::<serde_json::Value>(&previous).expect("a complete JSON table");
    let mut interrupted = 0;
    for signal in [Signal::Kill, Signal::Int] {
        for ms in [0u64, 2, 5, 10, 20, 40, 80] {
            std::fs::write(&table, &previous).unwrap();
            let child = convert("munsell1269").spawn().unwrap();
            let was_running = interrupt(child, Duration::from_millis(ms), signal);
            interrupted += was_running as usize;
            let now = std::fs::read(&table).expect("the previous table must still be there");
            if was_running {
                assert!(
                    now == previous,
                    "{signal:?} after {ms} ms changed the table while convert ran"
                );
            }
            // Whatever is there is a complete JSON document.
            serde_json::from_slice::<serde_json::Value>(&now)
                .unwrap_or_else(|e| panic!("{signal:?} after {ms} ms: partial table ({e})"));
            leftovers(dir.path(), &["b.sharp", "table.json"], "table.json");
        }
    }
    println!("{interrupted} of 14 convert runs interrupted");
    assert!(
        interrupted >= 2,
        "convert finished too fast to be interrupted"
    );
}

/// A fit of about a second, killed at moments spread around its own end, so that some kills
/// land while the bundle is being written: the output is always the previous bundle or the
/// complete new one.
#[test]
fn a_fit_killed_around_its_write_leaves_a_complete_bundle() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("scene.sharp");
    let medium = |out: &Path| {
        let mut c = sharp();
        c.args([
            "fit",
            "--lights",
            "D65,F11,LED-RGB1",
            "--materials",
            "colorchecker24",
            "--m",
            "6",
            "--pairs",
            "2000",
            "--out",
        ])
        .arg(out);
        c.stdout(Stdio::null()).stderr(Stdio::null());
        c
    };
    assert!(medium(&out).status().unwrap().success());
    let new_bundle = std::fs::read(&out).unwrap();
    let st = sharp()
        .args([
            "fit",
            "--lights",
            "D65",
            "--materials",
            "colorchecker24",
            "--m",
            "3",
            "--out",
        ])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .unwrap();
    assert!(st.success());
    let previous = std::fs::read(&out).unwrap();
    let t0 = Instant::now();
    assert!(
        medium(&dir.path().join("t.sharp"))
            .status()
            .unwrap()
            .success()
    );
    let took = t0.elapsed();
    std::fs::remove_file(dir.path().join("t.sharp")).unwrap();
    let (mut kept, mut replaced) = (0, 0);
    for (i, f) in [0.6, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.7, 2.0, 3.0]
        .iter()
        .enumerate()
    {
        std::fs::write(&out, &previous).unwrap();
        let signal = if i % 2 == 0 {
            Signal::Kill
        } else {
            Signal::Int
        };
        interrupt(medium(&out).spawn().unwrap(), took.mul_f64(*f), signal);
        let now = std::fs::read(&out).expect("an output must be there");
        if now == previous {
            kept += 1;
        } else {
            assert!(
                now == new_bundle,
                "{signal:?} at {f} x {took:?}: the output is neither the previous nor the complete new bundle"
            );
            replaced += 1;
        }
        assert!(inspect_ok(&out));
        leftovers(dir.path(), &["scene.sharp"], "scene.sharp");
    }
    println!(
        "fit of {took:?} killed around its end: {kept} kept the previous bundle, {replaced} had completed"
    );
}
