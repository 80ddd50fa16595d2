//! `sharp demo --quick`, then the report opened as a person would: headless Chromium loads
//! `report.html`, takes a screenshot, and the test checks the page rendered (screenshot not
//! blank, every image loaded, no console errors) and that the page shows report.json's numbers.

use std::path::{Path, PathBuf};
use std::process::Command;

fn sharp() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sharp"))
}

fn chromium() -> Option<PathBuf> {
    for c in [
        "/usr/bin/chromium",
        "/usr/bin/chromium-browser",
        "/usr/bin/google-chrome",
    ] {
        if Path::new(c).exists() {
            return Some(PathBuf::from(c));
        }
    }
    None
}

fn browser(exe: &Path, profile: &Path) -> Command {
    let mut c = Command::new(exe);
    c.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--hide-scrollbars",
        "--allow-file-access-from-files",
        "--virtual-time-budget=10000",
        "--enable-logging=stderr",
        "--v=0",
    ]);
    c.arg(format!("--user-data-dir={}", profile.display()));
    c
}

/// Fraction of pixels that differ from the top-left pixel.
fn non_background_fraction(png_path: &Path) -> f64 {
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(png_path).unwrap(),
    ));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let px: Vec<&[u8]> = buf[..info.buffer_size()].chunks(channels).collect();
    let bg = px[0];
    px.iter().filter(|p| **p != bg).count() as f64 / px.len() as f64
}

/// The adapter name of a GPU run, HTML-escaped as the page writes it.
fn r_name(run: &serde_json::Value) -> String {
    run["adapter"]["name"]
        .as_str()
        .unwrap()
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[test]
fn quick_demo_report_renders_in_headless_chromium() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo");
    let status = sharp()
        .args(["demo", "--quick", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success(), "sharp demo --quick failed");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();

    // The page shows report.json's numbers: every p99 of every row appears, formatted as on the page.
    let lights = json["lights"].as_array().unwrap();
    assert_eq!(lights.len(), 4, "D65, A, F2 and the mixture");
    let mut checked = 0;
    for light in lights {
        for row in light["rows"].as_array().unwrap() {
            if let Some(p99) = row["de00"]["p99"].as_f64() {
                assert!(p99.is_finite());
                assert!(
                    html.contains(&format!("/ {p99:.2} /")),
                    "p99 {p99} of a row missing from the page"
                );
                checked += 1;
            }
        }
    }
    assert!(checked >= 12, "only {checked} rows carry dE00 numbers");
    for img in ["plot.svg", "plot.png"] {
        assert!(out.join(img).exists(), "{img} missing");
    }
    // The GPU section: the quad bench (ambient, 4 lights) where an adapter exists, else a note.
    let gpu = &json["gpu"];
    match gpu["status"].as_str().unwrap() {
        "ok" => {
            let runs = gpu["runs"].as_array().unwrap();
            let lightings: Vec<&str> = runs
                .iter()
                .map(|r| r["lighting"].as_str().unwrap())
                .collect();
            assert_eq!(lightings, ["ambient", "4 lights"]);
            for r in runs {
                assert_eq!(r["scene"], "quad");
                let kinds: Vec<&str> = r["rows"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|row| row["representation"].as_str().unwrap())
                    .collect();
                assert!(
                    kinds.contains(&"rgb")
                        && kinds.contains(&"sharp")
                        && kinds.contains(&"spectral")
                );
                // The bench's default packings, the half-float ones over RGB in rgba16f.
                for packing in ["rgba32f-3", "rgba32f-4", "rgba16f-4", "rgba32ui-h8"] {
                    let row = r["rows"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .find(|row| row["representation"] == "sharp" && row["packing"] == packing)
                        .unwrap_or_else(|| panic!("no sharp {packing} row in the GPU section"));
                    if packing == "rgba32ui-h8" {
                        assert_eq!(row["relative_to"], "rgb rgba16f-3", "{row}");
                    }
                }
            }
            assert!(html.contains("GPU: the seed's textured quad"));
            assert!(html.contains(&r_name(&runs[0])));
        }
        "no GPU adapter" => assert!(gpu["message"].as_str().unwrap().contains("no GPU adapter")),
        s => panic!("GPU section status {s}"),
    }

    let Some(exe) = chromium() else {
        eprintln!(
            "SKIPPED: chromium not installed (apt-get install chromium); the page was not opened"
        );
        return;
    };
    let url = format!("file://{}", out.join("report.html").display());
    let shot = dir.path().join("shot.png");
    let profile = dir.path().join("profile");
    let run = browser(&exe, &profile)
        .arg("--window-size=1280,2400")
        .arg(format!("--screenshot={}", shot.display()))
        .arg(&url)
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&run.stderr).to_string();
    assert!(shot.exists(), "chromium wrote no screenshot: {log}");
    let fraction = non_background_fraction(&shot);
    assert!(
        fraction > 0.05,
        "screenshot is nearly blank ({:.3} of pixels differ from the background)",
        fraction
    );

    let dom = browser(&exe, &dir.path().join("profile2"))
        .arg("--dump-dom")
        .arg(&url)
        .output()
        .unwrap();
    let dom_text = String::from_utf8_lossy(&dom.stdout);
    let log2 = String::from_utf8_lossy(&dom.stderr).to_string();
    let marker = dom_text
        .split("data-images=\"")
        .nth(1)
        .and_then(|s| s.split('"').next())
        .unwrap_or_else(|| panic!("the page's load script did not run: {log2}"));
    let (ok, total) = marker.split_once('/').unwrap();
    assert!(
        total.parse::<usize>().unwrap() >= 10,
        "too few images on the page: {marker}"
    );
    assert_eq!(ok, total, "not every image loaded: {marker}");
    for line in log.lines().chain(log2.lines()) {
        let console = line.contains(":CONSOLE") || line.contains("Uncaught");
        assert!(
            !(console && (line.contains("Error") || line.contains("Uncaught"))),
            "console error: {line}"
        );
    }
    eprintln!(
        "report rendered: {marker} images loaded, {:.0}% of the screenshot drawn",
        fraction * 100.0
    );
}
