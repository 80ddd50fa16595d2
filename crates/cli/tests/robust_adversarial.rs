//! Issue 11 through the `sharp` binary: outputs written as if an attacker chose their names
//! and paths, inputs read as if an attacker chose their size and contents.
//!
//! Every test checks the damage that the defect did (the bytes of a symlink's target, the
//! type of a FIFO, the input of a same-file output), not only the exit status.

#![cfg(unix)]

use sharp_bundle::{Bundle, crc32, example_bundle};
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn sharp() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_sharp"));
    c.env_remove("SHARP_MAX_INPUT_BYTES");
    c
}

fn run(c: &mut Command) -> (Output, String) {
    let out = c.output().unwrap();
    assert_ne!(out.status.code(), Some(101), "sharp panicked: {out:?}");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    (out, stderr)
}

const CSV: &str = "wavelength_nm,tile\n400,0.10\n410,0.11\n420,0.12\n430,0.13\n440,0.14\n450,0.15\n460,0.16\n470,0.17\n480,0.18\n490,0.19\n500,0.20\n510,0.21\n520,0.22\n530,0.23\n540,0.24\n550,0.25\n560,0.26\n570,0.27\n580,0.28\n590,0.29\n600,0.30\n610,0.31\n620,0.32\n630,0.33\n640,0.34\n650,0.35\n660,0.36\n670,0.37\n680,0.38\n690,0.39\n700,0.40\n";

fn csv_in(dir: &Path) -> PathBuf {
    let p = dir.join("a.csv");
    std::fs::write(&p, CSV).unwrap();
    p
}

fn import(input: &Path, out: &Path) -> (Output, String) {
    run(sharp()
        .args(["spectra", "import"])
        .arg(input)
        .arg("--out")
        .arg(out))
}

fn bundle_in(dir: &Path) -> PathBuf {
    let p = dir.join("b.sharp");
    std::fs::write(&p, example_bundle().to_bytes()).unwrap();
    p
}

// ---------------------------------------------------------------- planted symlinks

/// The old writer used `.NAME.tmp-PID`: symlinks planted at every PID the child can get must
/// not be written through.
#[test]
fn symlinks_planted_at_predictable_temporary_names_are_not_followed() {
    let dir = tempfile::tempdir().unwrap();
    let input = csv_in(dir.path());
    let victim = dir.path().join("victim.txt");
    std::fs::write(&victim, b"precious bytes").unwrap();
    let out = dir.path().join("out.csv");
    let last: u32 = std::fs::read_to_string("/proc/sys/kernel/ns_last_pid")
        .ok()
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or(1);
    for pid in last..last + 400 {
        let _ = std::os::unix::fs::symlink(&victim, dir.path().join(format!(".out.csv.tmp-{pid}")));
    }
    let (o, err) = import(&input, &out);
    assert!(o.status.success(), "{err}");
    assert_eq!(std::fs::read(&victim).unwrap(), b"precious bytes");
    let written = std::fs::read_to_string(&out).unwrap();
    assert!(written.contains("tile"), "{written}");
}

/// A symlink at the output path itself is replaced as a link: its target keeps its bytes.
#[test]
fn a_symlink_output_is_replaced_and_its_target_is_unchanged() {
    let dir = tempfile::tempdir().unwrap();
    let input = csv_in(dir.path());
    let victim = dir.path().join("victim.txt");
    std::fs::write(&victim, b"precious bytes").unwrap();
    let out = dir.path().join("out.csv");
    std::os::unix::fs::symlink(&victim, &out).unwrap();
    let (o, err) = import(&input, &out);
    assert!(o.status.success(), "{err}");
    assert_eq!(std::fs::read(&victim).unwrap(), b"precious bytes");
    assert!(std::fs::symlink_metadata(&out).unwrap().is_file());
}

// ---------------------------------------------------------------- FIFOs and devices

#[test]
fn a_fifo_output_is_refused_and_stays_a_fifo() {
    let dir = tempfile::tempdir().unwrap();
    let input = csv_in(dir.path());
    let fifo = dir.path().join("out.csv");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let t = Instant::now();
    let (o, err) = import(&input, &fifo);
    assert!(!o.status.success());
    assert!(t.elapsed() < Duration::from_secs(20), "blocked on the FIFO");
    assert!(err.contains("FIFO") && err.contains("out.csv"), "{err}");
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
}

#[test]
fn a_device_output_is_refused_and_stays_a_device() {
    let dir = tempfile::tempdir().unwrap();
    let input = csv_in(dir.path());
    let (o, err) = import(&input, Path::new("/dev/null"));
    assert!(!o.status.success());
    assert!(err.contains("character device"), "{err}");
    let b = bundle_in(dir.path());
    let (o, err) =
        run(sharp()
            .arg("codegen")
            .arg(&b)
            .args(["--lang", "wgsl", "--out", "/dev/null"]));
    assert!(
        !o.status.success() && err.contains("character device"),
        "{err}"
    );
    assert!(
        std::fs::symlink_metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device()
    );
    // A directory is refused too (not replaced, not written into).
    let sub = dir.path().join("sub");
    std::fs::create_dir(&sub).unwrap();
    let (o, err) = import(&input, &sub);
    assert!(!o.status.success() && err.contains("directory"), "{err}");
    assert!(std::fs::read_dir(&sub).unwrap().next().is_none());
}

// ---------------------------------------------------------------- same file

#[test]
fn an_output_that_is_an_input_is_refused_and_the_input_is_unchanged() {
    let dir = tempfile::tempdir().unwrap();
    let input = csv_in(dir.path());
    let hard = dir.path().join("hard.csv");
    std::fs::hard_link(&input, &hard).unwrap();
    let soft = dir.path().join("soft.csv");
    std::os::unix::fs::symlink(&input, &soft).unwrap();
    let dotted = dir.path().join(".").join("a.csv");
    for out in [&input, &hard, &soft, &dotted] {
        let (o, err) = import(&input, out);
        assert!(!o.status.success(), "{}", out.display());
        assert!(err.contains("is also an input"), "{err}");
        assert_eq!(std::fs::read_to_string(&input).unwrap(), CSV);
    }
    // The directory holding the input, as the output.
    let (o, err) = import(&input, dir.path());
    assert!(!o.status.success());
    assert!(
        err.contains("contains the input") || err.contains("directory"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&input).unwrap(), CSV);
}

#[test]
fn codegen_and_convert_refuse_to_overwrite_their_bundle() {
    let dir = tempfile::tempdir().unwrap();
    let b = bundle_in(dir.path());
    let before = std::fs::read(&b).unwrap();
    let (o, err) = run(sharp()
        .arg("codegen")
        .arg(&b)
        .args(["--lang", "wgsl", "--out"])
        .arg(&b));
    assert!(
        !o.status.success() && err.contains("is also an input"),
        "{err}"
    );
    let link = dir.path().join("link.sharp");
    std::os::unix::fs::symlink(&b, &link).unwrap();
    let (o, err) = run(sharp()
        .arg("convert")
        .arg(&b)
        .args(["--materials", "grey", "--out"])
        .arg(&link));
    assert!(
        !o.status.success() && err.contains("is also an input"),
        "{err}"
    );
    assert_eq!(std::fs::read(&b).unwrap(), before);
}

// ---------------------------------------------------------------- unbounded reads

#[test]
fn dev_zero_is_refused_quickly_by_every_reader() {
    let t = Instant::now();
    for args in [
        vec!["spectra", "check", "/dev/zero"],
        vec!["inspect", "/dev/zero"],
        vec![
            "eval",
            "/dev/zero",
            "--lights",
            "D65",
            "--materials",
            "colorchecker24",
        ],
    ] {
        let (o, err) = run(sharp().args(&args));
        assert!(!o.status.success(), "{args:?}");
        assert!(
            err.contains("/dev/zero") && err.contains("character device"),
            "{args:?}: {err}"
        );
    }
    assert!(t.elapsed() < Duration::from_secs(30), "{:?}", t.elapsed());
}

#[test]
fn oversize_inputs_are_refused_before_reading_with_the_limit_and_how_to_raise_it() {
    let dir = tempfile::tempdir().unwrap();
    // Sparse: 300 MB of size, no disk.
    let big = dir.path().join("big.csv");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(300 << 20)
        .unwrap();
    let t = Instant::now();
    let (o, err) = run(sharp().args(["spectra", "check"]).arg(&big));
    assert!(!o.status.success());
    assert!(
        err.contains("big.csv") && err.contains("256 MiB") && err.contains("SHARP_MAX_INPUT_BYTES"),
        "{err}"
    );
    let big_bundle = dir.path().join("big.sharp");
    std::fs::File::create(&big_bundle)
        .unwrap()
        .set_len(2 << 30)
        .unwrap();
    let (o, err) = run(sharp().arg("inspect").arg(&big_bundle));
    assert!(!o.status.success() && err.contains("1024 MiB"), "{err}");
    // Under the limit but not a bundle: refused on the magic, after reading 8 bytes.
    let zeros = dir.path().join("zeros.sharp");
    std::fs::File::create(&zeros)
        .unwrap()
        .set_len(500 << 20)
        .unwrap();
    let (o, err) = run(sharp().arg("inspect").arg(&zeros));
    assert!(
        !o.status.success() && err.contains("not a .sharp bundle"),
        "{err}"
    );
    assert!(t.elapsed() < Duration::from_secs(20), "{:?}", t.elapsed());
    // The environment variable changes the limit.
    let small = csv_in(dir.path());
    let (o, err) = run(sharp()
        .env("SHARP_MAX_INPUT_BYTES", "16")
        .args(["spectra", "check"])
        .arg(&small));
    assert!(!o.status.success() && err.contains("16 bytes"), "{err}");
}

// ---------------------------------------------------------------- duplicate JSON keys

#[test]
fn duplicate_json_keys_are_errors_with_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "spectra.json",
            "{\"spectra\": [{\"name\": \"a\", \"wavelengths_nm\": [400, 700], \"values\": [0.1, 0.2]}],\n \"spectra\": []}\n",
            "\"spectra\"",
            ":2:2:",
        ),
        (
            "name.json",
            "{\"name\": \"a\",\n \"name\": \"b\", \"wavelengths_nm\": [400, 700], \"values\": [0.1, 0.2]}\n",
            "\"name\"",
            ":2:2:",
        ),
        (
            "values.json",
            "{\"name\": \"a\", \"wavelengths_nm\": [400, 700], \"values\": [0.1, 0.2],\n  \"values\": [0.3, 0.4]}\n",
            "\"values\"",
            ":2:3:",
        ),
    ];
    for (file, text, key, at) in cases {
        let p = dir.path().join(file);
        std::fs::write(&p, text).unwrap();
        let (o, _) = run(sharp().args(["spectra", "check"]).arg(&p));
        let stdout = String::from_utf8_lossy(&o.stdout);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{file}: {stdout}");
        assert!(
            err.contains("duplicate key") && err.contains(key) && err.contains(at),
            "{file}: {err}"
        );
    }
}

// ---------------------------------------------------------------- crafted bundles

/// Offset and length of section `tag` in bundle bytes.
fn section(bytes: &[u8], tag: &[u8; 4]) -> (usize, usize) {
    let count = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    for i in 0..count {
        let e = 24 + 24 * i;
        if &bytes[e..e + 4] == tag {
            let off = u64::from_le_bytes(bytes[e + 8..e + 16].try_into().unwrap()) as usize;
            let len = u64::from_le_bytes(bytes[e + 16..e + 24].try_into().unwrap()) as usize;
            return (off, len);
        }
    }
    panic!("no section");
}

fn recompute_checksum(bytes: &mut [u8]) {
    let body = bytes.len() - 4;
    let c = crc32(&bytes[..body]);
    bytes[body..].copy_from_slice(&c.to_le_bytes());
}

/// Offsets in INFO: the three strings, then white XYZ, then the CAT string, then k.
struct Info {
    tool: (usize, usize),
    observer: (usize, usize),
    white: usize,
    k: usize,
}

fn info(bytes: &[u8]) -> Info {
    let (mut at, _) = section(bytes, b"INFO");
    let mut s = || {
        let len = u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        let r = (at + 4, len);
        at += 4 + len;
        r
    };
    let tool = s();
    let observer = s();
    let _reference = s();
    let white = at;
    at += 24;
    let mut s = || {
        let len = u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        at += 4 + len;
    };
    s();
    Info {
        tool,
        observer,
        white,
        k: at,
    }
}

fn crafted(dir: &Path, name: &str, patch: impl FnOnce(&mut Vec<u8>)) -> PathBuf {
    let mut bytes = example_bundle().to_bytes();
    patch(&mut bytes);
    recompute_checksum(&mut bytes);
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

#[test]
fn crafted_bundles_with_valid_checksums_are_refused_by_their_contents() {
    let dir = tempfile::tempdir().unwrap();
    let huge_n = crafted(dir.path(), "huge_n.sharp", |b| {
        // n = 89,601 on 300-1000 nm at 0.0078125 nm: a consistent grid that made eval
        // allocate 64 GB.
        let (g, _) = section(b, b"GRID");
        b[g..g + 8].copy_from_slice(&300f64.to_le_bytes());
        b[g + 8..g + 16].copy_from_slice(&1000f64.to_le_bytes());
        b[g + 16..g + 24].copy_from_slice(&0.0078125f64.to_le_bytes());
        b[g + 24..g + 28].copy_from_slice(&89_601u32.to_le_bytes());
    });
    let observer = crafted(dir.path(), "observer.sharp", |b| {
        let (at, len) = info(b).observer;
        assert_eq!(&b[at..at + len], b"cie1931-2");
        b[at..at + len].copy_from_slice(b"cie1931-X");
    });
    let white = crafted(dir.path(), "white.sharp", |b| {
        let at = info(b).white;
        b[at..at + 8].copy_from_slice(&(-0.95f64).to_le_bytes());
    });
    let k = crafted(dir.path(), "k.sharp", |b| {
        let at = info(b).k;
        b[at..at + 8].copy_from_slice(&1e300f64.to_le_bytes());
    });
    let escape = crafted(dir.path(), "escape.sharp", |b| {
        let (at, len) = info(b).tool;
        let evil = b"\x1b[2J\x1b]0;pwn\x07a";
        assert_eq!(len, evil.len(), "tool version is 'sharp example'");
        b[at..at + len].copy_from_slice(evil);
    });
    let report = crafted(dir.path(), "report.sharp", |b| {
        let (at, len) = section(b, b"REPT");
        let text = String::from_utf8(b[at..at + len].to_vec()).unwrap();
        let needle = "\"cost\":";
        let i = text.find(needle).unwrap() + needle.len();
        // Same length: the number becomes -99...9.
        let len = text[i..].find([',', '}']).unwrap();
        assert!(len >= 2, "{text}");
        b[at + i] = b'-';
        for x in &mut b[at + i + 1..at + i + len] {
            *x = b'9';
        }
    });
    let t = Instant::now();
    for (p, expected) in [
        (&huge_n, "above the limit of 2001 samples"),
        (&observer, "unknown observer"),
        (&white, "white XYZ"),
        (&k, "XYZ scale"),
        (&escape, "tool version"),
        (&report, "cost"),
    ] {
        let checked = Bundle::read(p).unwrap_err().to_string();
        assert!(checked.contains(expected), "{}: {checked}", p.display());
        for cmd in [vec!["inspect".to_string()], vec!["eval".into()]] {
            let mut c = sharp();
            c.args(&cmd).arg(p);
            if cmd[0] == "eval" {
                c.args(["--lights", "D65", "--materials", "colorchecker24"]);
            }
            let (o, err) = run(&mut c);
            assert!(!o.status.success(), "{cmd:?} {}", p.display());
            assert!(err.contains(expected), "{cmd:?} {}: {err}", p.display());
            assert!(
                !o.stderr.contains(&0x1b) && !o.stdout.contains(&0x1b),
                "raw escape printed: {err}"
            );
        }
    }
    assert!(t.elapsed() < Duration::from_secs(60), "{:?}", t.elapsed());
}

/// Names inside a valid bundle reach the terminal escaped.
#[test]
fn inspect_escapes_control_characters_of_names() {
    let dir = tempfile::tempdir().unwrap();
    let mut parts = example_bundle().parts().clone();
    let evil = "grey\x1b[31m\u{9b}1m";
    let i = parts
        .materials
        .iter()
        .position(|m| m.name == "grey")
        .unwrap();
    parts.materials[i].name = evil.into();
    let j = parts
        .report
        .materials
        .iter()
        .position(|m| m == "grey")
        .unwrap();
    parts.report.materials[j] = evil.into();
    let b = Bundle::new(parts).unwrap();
    let p = dir.path().join("names.sharp");
    std::fs::write(&p, b.to_bytes()).unwrap();
    let (o, err) = run(sharp().arg("inspect").arg(&p));
    assert!(o.status.success(), "{err}");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("grey\\x1b[31m\\u{9b}1m"), "{stdout}");
    assert!(!o.stdout.contains(&0x1b) && !stdout.contains('\u{9b}'));
}

// ---------------------------------------------------------------- stale temporaries

#[test]
fn stale_temporaries_of_killed_writes_are_removed() {
    let dir = tempfile::tempdir().unwrap();
    let input = csv_in(dir.path());
    let out = dir.path().join("out.csv");
    // A PID that has exited.
    let mut child = Command::new("true").spawn().unwrap();
    let dead = child.id();
    child.wait().unwrap();
    let stale = [
        dir.path()
            .join(format!(".out.csv.sharp-tmp-{dead}-0123456789abcdef")),
        dir.path().join(format!(".out.csv.tmp-{dead}")),
    ];
    let alive = dir.path().join(format!(
        ".out.csv.sharp-tmp-{}-0123456789abcdef",
        std::process::id()
    ));
    for p in stale.iter().chain([&alive]) {
        std::fs::write(p, b"half a file").unwrap();
    }
    let (o, err) = import(&input, &out);
    assert!(o.status.success(), "{err}");
    for p in &stale {
        assert!(!p.exists(), "{} was not removed", p.display());
    }
    assert!(
        alive.exists(),
        "a temporary of a running process was removed"
    );
    let left: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".out.csv") && !n.contains(&std::process::id().to_string()))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

// ---------------------------------------------------------------- review of 2026-12-25

const OBJ: &str =
    "o quad\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\no lamp\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf 1 2 3\n";

/// A one-triangle scene lit by a lamp whose spectrum is a file beside it.
fn small_scene(dir: &Path) -> PathBuf {
    std::fs::write(dir.join("s.obj"), OBJ).unwrap();
    let mut lamp = String::from("wavelength_nm,lamp\n");
    for w in (380..=780).step_by(5) {
        lamp += &format!("{w},1.0\n");
    }
    std::fs::write(dir.join("lamp.csv"), lamp).unwrap();
    let toml = "obj = \"s.obj\"\n[camera]\nposition = [0.3, 0.3, -3.0]\nlook_at = [0.3, 0.3, 0.0]\n\
                vfov_deg = 40.0\n[light]\ndefault = \"file\"\nluminance = 15.0\n\
                [light.choices]\nfile = [\"lamp.csv\"]\n[materials.white]\nreflectance = 0.5\n\
                [materials.lamp]\nemission = \"light\"\n[objects]\nquad = \"white\"\nlamp = \"lamp\"\n";
    let p = dir.join("s.toml");
    std::fs::write(&p, toml).unwrap();
    p
}

/// Every input of the scene, with its bytes, to check nothing was overwritten.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    ["s.toml", "s.obj", "lamp.csv"]
        .iter()
        .map(|n| (dir.join(n), std::fs::read(dir.join(n)).unwrap()))
        .collect()
}

#[test]
fn codegen_blobs_may_not_overwrite_the_bundle_the_output_or_each_other() {
    let dir = tempfile::tempdir().unwrap();
    let b = bundle_in(dir.path());
    let before = std::fs::read(&b).unwrap();
    let out = dir.path().join("u.wgsl");
    let blob = dir.path().join("x.bin");
    for (flag, path, other) in [
        ("--uniform-blob", &b, None),
        ("--table-blob", &b, None),
        ("--uniform-blob", &out, None),
        ("--uniform-blob", &blob, Some(("--table-blob", &blob))),
    ] {
        let mut c = sharp();
        c.arg("codegen")
            .arg(&b)
            .args(["--lang", "wgsl", "--uniform", flag])
            .arg(path)
            .arg("--out")
            .arg(&out);
        if let Some((f, p)) = other {
            c.arg(f).arg(p);
        }
        let (o, err) = run(&mut c);
        assert!(!o.status.success(), "{flag} {}", path.display());
        assert!(
            err.contains("is also an input") || err.contains("is named twice as an output"),
            "{err}"
        );
        assert_eq!(std::fs::read(&b).unwrap(), before);
        assert!(!out.exists() && !blob.exists());
    }
}

#[test]
fn files_a_scene_names_are_inputs_of_fit_render_and_bench_render() {
    use std::ffi::OsString;
    let dir = tempfile::tempdir().unwrap();
    let scene = small_scene(dir.path());
    let before = snapshot(dir.path());
    let d = |n: &str| dir.path().join(n);
    let small = ["--spp", "1", "--size", "8x8"];
    let mut fit: Vec<OsString> = vec!["fit".into(), "--scene".into(), scene.clone().into()];
    fit.extend(["--m", "3", "--out"].map(OsString::from));
    fit.push(d("s.obj").into());
    let mut render: Vec<OsString> = vec!["render".into(), scene.clone().into()];
    render.extend(["--carrier", "spectral"].map(OsString::from));
    render.extend(small.map(OsString::from));
    render.extend([
        "--out".into(),
        d("r.exr").into(),
        "--spectral-out".into(),
        d("lamp.csv").into(),
    ]);
    let bench_report_to = |target: PathBuf| -> Vec<OsString> {
        let mut v: Vec<OsString> = vec!["bench".into(), "render".into(), scene.clone().into()];
        v.extend(["--m", "3"].map(OsString::from));
        v.extend(small.map(OsString::from));
        v.extend(["--json-out".into(), target.into()]);
        v
    };
    let cases: Vec<Vec<OsString>> = vec![
        // The OBJ as the bundle of a scene fit.
        fit,
        // The lamp's spectrum file as the spectral EXR of a render.
        render,
        // The scene file itself as bench render's JSON report, refused before any fit.
        bench_report_to(scene.clone()),
        // The OBJ as bench render's JSON report.
        bench_report_to(d("s.obj")),
    ];
    for args in cases {
        let (o, err) = run(sharp().args(&args));
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(err.contains("is also an input"), "{args:?}: {err}");
        assert!(
            !err.contains("fitting"),
            "{args:?} did work before refusing: {err}"
        );
        for (p, bytes) in &before {
            assert_eq!(&std::fs::read(p).unwrap(), bytes, "{} changed", p.display());
        }
    }
    assert!(!d("r.exr").exists() && !d("r.png").exists());
    // bench render checks that its report can be written before it starts.
    let (o, err) = run(sharp()
        .arg("bench")
        .arg("render")
        .arg(&scene)
        .args(["--m", "3", "--json-out"])
        .arg(d("no/such/dir/r.json")));
    assert!(!o.status.success() && err.contains("no/such/dir"), "{err}");
    assert!(!err.contains("fitting"), "{err}");
}

#[test]
fn a_light_file_on_the_command_line_is_relative_to_the_current_directory() {
    let dir = tempfile::tempdir().unwrap();
    let scene = small_scene(dir.path());
    let here = tempfile::tempdir().unwrap();
    std::fs::copy(dir.path().join("lamp.csv"), here.path().join("my_lamp.csv")).unwrap();
    let out = here.path().join("r.exr");
    let (o, err) = run(sharp()
        .current_dir(here.path())
        .arg("render")
        .arg(&scene)
        .args([
            "--carrier",
            "rgb",
            "--light",
            "my_lamp.csv",
            "--spp",
            "1",
            "--size",
            "8x8",
            "--out",
        ])
        .arg(&out));
    assert!(o.status.success(), "{err}");
    assert!(out.exists());
}

#[test]
fn a_gltf_uri_may_not_leave_its_directory_through_a_symlink() {
    let dir = tempfile::tempdir().unwrap();
    let b = bundle_in(dir.path());
    let secret = dir.path().join("secret.txt");
    std::fs::write(&secret, b"host secret").unwrap();
    let g = dir.path().join("g");
    std::fs::create_dir(&g).unwrap();
    std::os::unix::fs::symlink(&secret, g.join("pw.bin")).unwrap();
    std::fs::write(
        g.join("s.gltf"),
        r#"{"asset":{"version":"2.0"},"materials":[],"buffers":[{"uri":"pw.bin","byteLength":11}]}"#,
    )
    .unwrap();
    let out = dir.path().join("out");
    let (o, err) = run(sharp()
        .arg("convert")
        .arg(&b)
        .arg(g.join("s.gltf"))
        .arg("--out")
        .arg(&out));
    assert!(!o.status.success(), "{err}");
    assert!(err.contains("leads outside the glTF's directory"), "{err}");
    assert!(!out.exists(), "output written");
}

#[test]
fn a_closed_stdout_ends_the_command_without_a_panic() {
    let mut child = sharp()
        .args([
            "spectra",
            "xyz",
            "munsell1269",
            "--illuminant",
            "D65",
            "--json",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away at once, like `| head -c 0`
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_ne!(out.status.code(), Some(101), "{err}");
}

#[test]
fn a_grid_too_narrow_for_a_white_is_an_error_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("z.sharp");
    let (o, err) = run(sharp()
        .args([
            "fit",
            "--lights",
            "D65",
            "--materials",
            "colorchecker24",
            "--m",
            "1",
            "--grid",
            "400:410:5",
            "--out",
        ])
        .arg(&out));
    assert!(!o.status.success());
    assert!(
        err.contains("grid 400:410:5") && err.contains("D65"),
        "{err}"
    );
    // The message says it once.
    assert_eq!(err.matches("needs D65 as its white").count(), 1, "{err}");
    assert!(!out.exists());
}

#[test]
fn exposure_must_be_a_finite_number_of_stops() {
    let dir = tempfile::tempdir().unwrap();
    let scene = small_scene(dir.path());
    let out = dir.path().join("r.exr");
    for bad in ["nan", "inf", "1e308", "65"] {
        let (o, err) = run(sharp()
            .arg("render")
            .arg(&scene)
            .args([
                "--carrier",
                "rgb",
                "--spp",
                "1",
                "--size",
                "8x8",
                "--exposure",
                bad,
                "--out",
            ])
            .arg(&out));
        assert!(!o.status.success(), "--exposure {bad} accepted");
        assert!(err.contains("--exposure"), "{err}");
        assert!(!out.exists());
    }
}

/// [`small_scene`] whose OBJ takes its materials from an MTL beside it.
fn scene_with_mtl(dir: &Path) -> PathBuf {
    let scene = small_scene(dir);
    std::fs::write(dir.join("s.obj"), format!("mtllib s.mtl\n{OBJ}")).unwrap();
    std::fs::write(dir.join("s.mtl"), "newmtl white\nKd 0.5 0.5 0.5\n").unwrap();
    scene
}

#[test]
fn the_mtl_of_a_scene_is_an_input_and_meshes_are_read_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_with_mtl(dir.path());
    let mtl = std::fs::read(dir.path().join("s.mtl")).unwrap();
    let (o, err) = run(sharp()
        .args(["fit", "--scene"])
        .arg(&scene)
        .args(["--m", "3", "--out"])
        .arg(dir.path().join("s.mtl")));
    assert!(
        !o.status.success() && err.contains("is also an input"),
        "{err}"
    );
    assert_eq!(std::fs::read(dir.path().join("s.mtl")).unwrap(), mtl);
    // A device as the OBJ, or as its MTL: refused at once, not read forever.
    for (obj, what) in [("/dev/zero", "/dev/zero"), ("s2.obj", "/dev/zero")] {
        std::fs::write(
            dir.path().join("s2.obj"),
            format!("mtllib /dev/zero\n{OBJ}"),
        )
        .unwrap();
        let toml = std::fs::read_to_string(&scene)
            .unwrap()
            .replace("\"s.obj\"", &format!("\"{obj}\""));
        let bad = dir.path().join("bad.toml");
        std::fs::write(&bad, toml).unwrap();
        let start = Instant::now();
        let (o, err) = run(sharp()
            .arg("render")
            .arg(&bad)
            .args(["--carrier", "rgb", "--spp", "1", "--size", "8x8", "--out"])
            .arg(dir.path().join("r.exr")));
        assert!(!o.status.success(), "{obj}");
        assert!(
            err.contains(what) && err.contains("not a regular file"),
            "{obj}: {err}"
        );
        assert!(start.elapsed() < Duration::from_secs(20));
    }
}

#[test]
fn export_mitsuba_may_not_overwrite_a_file_the_scene_names_or_write_through_a_symlink() {
    let dir = tempfile::tempdir().unwrap();
    let scene = small_scene(dir.path());
    let bundle = dir.path().join("b.sharp");
    let (o, err) = run(sharp()
        .args(["fit", "--scene"])
        .arg(&scene)
        .args(["--m", "1", "--nonnegative", "--out"])
        .arg(&bundle));
    assert!(o.status.success(), "{err}");
    // The lamp's spectrum file named like an export file, in the output directory.
    let out = dir.path().join("e");
    std::fs::create_dir(&out).unwrap();
    let lamp = std::fs::read(dir.path().join("lamp.csv")).unwrap();
    std::fs::write(out.join("spectral.xml"), &lamp).unwrap();
    let (o, err) = run(sharp()
        .args(["export", "mitsuba"])
        .arg(&scene)
        .arg("--light")
        .arg(out.join("spectral.xml"))
        .arg("--bundle")
        .arg(&bundle)
        .args(["--size", "8x8", "--out"])
        .arg(&out));
    assert!(
        !o.status.success() && err.contains("is also an input"),
        "{err}"
    );
    assert_eq!(std::fs::read(out.join("spectral.xml")).unwrap(), lamp);
    // A `meshes` directory that is a symlink to elsewhere.
    let out2 = dir.path().join("e2");
    let victim = dir.path().join("victim");
    std::fs::create_dir_all(&out2).unwrap();
    std::fs::create_dir(&victim).unwrap();
    std::os::unix::fs::symlink(&victim, out2.join("meshes")).unwrap();
    let (o, err) = run(sharp()
        .args(["export", "mitsuba"])
        .arg(&scene)
        .arg("--bundle")
        .arg(&bundle)
        .args(["--size", "8x8", "--out"])
        .arg(&out2));
    assert!(
        !o.status.success() && err.contains("is a symbolic link"),
        "{err}"
    );
    assert_eq!(std::fs::read_dir(&victim).unwrap().count(), 0);
}

#[test]
fn the_demo_refuses_an_output_directory_holding_a_file_its_scene_names() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d");
    std::fs::create_dir_all(out.join("renders")).unwrap();
    let scene = small_scene(&out.join("renders"));
    let obj = std::fs::read(out.join("renders/s.obj")).unwrap();
    let (o, err) = run(sharp()
        .arg("demo")
        .arg("--quick")
        .arg("--scene")
        .arg(&scene)
        .arg("--out")
        .arg(&out));
    assert!(!o.status.success());
    assert!(err.contains("contains the input"), "{err}");
    assert_eq!(std::fs::read(out.join("renders/s.obj")).unwrap(), obj);
}

#[test]
fn a_failing_stdout_is_an_error_not_a_panic() {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let (o, err) = run(sharp()
        .args([
            "spectra",
            "xyz",
            "colorchecker24",
            "--illuminant",
            "D65",
            "--json",
        ])
        .stdout(full));
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("standard output: No space left on device"),
        "{err}"
    );
}

#[test]
fn convert_refuses_a_table_named_like_one_of_its_textures() {
    let dir = tempfile::tempdir().unwrap();
    let scene = small_scene(dir.path());
    let d = |n: &str| dir.path().join(n);
    let (o, err) = run(sharp()
        .args(["fit", "--scene"])
        .arg(&scene)
        .args(["--m", "1", "--out"])
        .arg(d("b.sharp")));
    assert!(o.status.success(), "{err}");
    let (o, err) = run(sharp()
        .arg("render")
        .arg(&scene)
        .args([
            "--carrier",
            "spectral",
            "--size",
            "8x6",
            "--spp",
            "1",
            "--out",
        ])
        .arg(d("sp.exr"))
        .arg("--spectral-out")
        .arg(d("wall.exr")));
    assert!(o.status.success(), "{err}");
    let (o, err) = run(sharp()
        .arg("convert")
        .arg(d("b.sharp"))
        .arg("--spectral-texture")
        .arg(d("wall.exr"))
        .arg("--out")
        .arg(d("wall.sharp.exr")));
    assert!(!o.status.success(), "{err}");
    assert!(err.contains("is named twice as an output"), "{err}");
    assert!(!d("wall.sharp.exr").exists());
}
