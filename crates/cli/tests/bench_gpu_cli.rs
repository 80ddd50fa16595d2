//! `sharp bench gpu` end to end: the JSON shape on a small quad and a small Cornell box, and
//! bad input rejected before any GPU work. Skips (prints SKIPPED) when the machine has no GPU adapter.

use std::process::{Command, Output};

/// Exit status of `sharp bench gpu` when no adapter exists.
const NO_ADAPTER_EXIT: i32 = 3;

fn sharp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sharp"))
        .args(args)
        .env("XDG_RUNTIME_DIR", "/tmp")
        .output()
        .expect("run sharp")
}

#[test]
fn bench_gpu_json_shape() {
    let o = sharp(&[
        "bench", "gpu", "--json", "--size", "64x48", "--frames", "3", "--lights", "4", "--m", "4,8",
    ]);
    if o.status.code() == Some(NO_ADAPTER_EXIT) {
        println!(
            "SKIPPED: no GPU adapter: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        return;
    }
    assert!(
        o.status.success(),
        "sharp bench gpu failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON on stdout");
    assert_eq!(v["scene"], "quad");
    assert_eq!(v["size"], serde_json::json!([64, 48]));
    assert_eq!(v["frames"], 3);
    assert!(["timestamp", "wall"].contains(&v["timing"].as_str().unwrap()));
    for k in ["name", "backend", "device_type", "driver"] {
        assert!(v["adapter"][k].is_string(), "adapter.{k}");
    }
    let rows = v["rows"].as_array().unwrap();
    let kinds: Vec<&str> = rows
        .iter()
        .map(|r| r["representation"].as_str().unwrap())
        .collect();
    assert!(kinds.contains(&"rgb") && kinds.contains(&"sharp") && kinds.contains(&"spectral"));
    for r in rows {
        for k in ["m", "texture_bytes", "ms_per_frame", "relative_cost"] {
            assert!(r[k].is_number(), "row key {k}: {r}");
        }
        assert!(r["packing"].is_string());
        // Every timed frame is reported, and the row's time is their median.
        let frames: Vec<f64> = r["frame_ms"]
            .as_array()
            .unwrap_or_else(|| panic!("frame_ms: {r}"))
            .iter()
            .map(|f| f.as_f64().unwrap())
            .collect();
        assert_eq!(frames.len(), 3, "{r}");
        assert!(frames.iter().all(|f| f.is_finite() && *f > 0.0), "{r}");
        let mut sorted = frames.clone();
        sorted.sort_by(f64::total_cmp);
        assert_eq!(r["ms_per_frame"].as_f64().unwrap(), sorted[1], "{r}");
        for k in ["median", "p99", "max"] {
            let d = r["de00"][k].as_f64().unwrap();
            assert!(d.is_finite() && d >= 0.0, "{r}");
        }
        // texture bytes = w * h * ceil(values / per_texel) * bytes per texel (RGB: one layer).
        let m = r["m"].as_u64().unwrap();
        let name = r["packing"].as_str().unwrap();
        // Storage-buffer rows (spectral only) name their packing `buffer-<packing>`.
        let packing = match name.strip_prefix("buffer-") {
            Some(p) => {
                assert_eq!(
                    (&r["representation"], &r["storage"]),
                    (&"spectral".into(), &"buffer".into()),
                    "{r}"
                );
                p
            }
            None => {
                assert_eq!(r["storage"], "texture", "{r}");
                name
            }
        };
        // `rgba32f-3` .. `rgba16f-4`, or `rgba32ui-h8` (eight half floats in 16 bytes).
        let (per_texel, bpt): (u64, u64) = if packing == "rgba32ui-h8" {
            (8, 16)
        } else if packing.starts_with("rgba32f") {
            (packing[8..].parse().unwrap(), 16)
        } else {
            (packing[8..].parse().unwrap(), 8)
        };
        // Float rows over the RGB row of their format; half-float rows over the cheapest RGB
        // texel format in the run (rgba16f here).
        let want_base = if packing == "rgba32ui-h8" {
            "rgb rgba16f-3".to_string()
        } else {
            format!("rgb {}-3", &packing[..7])
        };
        assert_eq!(r["relative_to"], want_base.as_str(), "{r}");
        let layers = if r["representation"] == "rgb" {
            1
        } else {
            m.div_ceil(per_texel)
        };
        assert_eq!(r["texture_bytes"].as_u64().unwrap(), 64 * 48 * layers * bpt);
    }
    let ms: Vec<u64> = rows
        .iter()
        .filter(|r| r["representation"] == "sharp")
        .map(|r| r["m"].as_u64().unwrap())
        .collect();
    assert_eq!(
        ms,
        [4, 4, 4, 4, 8, 8, 8, 8],
        "one row per m and default packing"
    );
    let h8: Vec<&serde_json::Value> = rows
        .iter()
        .filter(|r| r["packing"] == "rgba32ui-h8")
        .collect();
    // RGB, m = 4, m = 8 (one texel each) and spectral (8 layers) in the half-float packing.
    let layers: Vec<u64> = h8.iter().map(|r| r["layers"].as_u64().unwrap()).collect();
    assert_eq!(layers, [1, 1, 1, 8], "{h8:?}");
    let spectral: Vec<(&str, u64)> = rows
        .iter()
        .filter(|r| r["representation"] == "spectral")
        .map(|r| {
            (
                r["packing"].as_str().unwrap(),
                r["layers"].as_u64().unwrap(),
            )
        })
        .collect();
    // Spectral in each texel format's texture, then from storage buffers (32-bit floats and
    // the half-float packing; there are no 16-bit float storage buffers).
    assert_eq!(
        spectral,
        [
            ("rgba32f-4", 16),
            ("rgba16f-4", 16),
            ("rgba32ui-h8", 8),
            ("buffer-rgba32f-4", 16),
            ("buffer-rgba32ui-h8", 8)
        ]
    );
    assert!(
        rows.iter()
            .filter(|r| r["representation"] == "spectral")
            .all(|r| r["m"] == 61)
    );
}

#[test]
fn bench_gpu_cornell_box_json_shape() {
    let o = sharp(&[
        "bench",
        "gpu",
        "--scene",
        "cornell_box",
        "--json",
        "--size",
        "48x36",
        "--frames",
        "2",
        "--m",
        "5",
        "--packing",
        "rgba32f-3,rgba32f-4",
        "--light-samples-side",
        "1",
        "--shadow-size",
        "256",
    ]);
    if o.status.code() == Some(NO_ADAPTER_EXIT) {
        println!(
            "SKIPPED: no GPU adapter: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        return;
    }
    assert!(
        o.status.success(),
        "sharp bench gpu --scene cornell_box failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON on stdout");
    assert_eq!(v["scene"], "cornell_box");
    assert_eq!(v["size"], serde_json::json!([48, 36]));
    let b = &v["cornell_box"];
    // One sample per light triangle: the box's light quad is two triangles.
    assert_eq!(b["light_samples"], 2);
    assert_eq!(b["shadow_map_size"], 256);
    // Atlas: two 64 x 64 chip textures and one 24 x 24 stacked, plus a row of constants.
    assert_eq!(b["atlas"], serde_json::json!([64, 153]));
    let counted: u64 = [
        "pixels_compared",
        "pixels_emitter",
        "pixels_background",
        "pixels_unlit",
    ]
    .iter()
    .map(|k| b[*k].as_u64().unwrap())
    .sum();
    assert_eq!(counted, 48 * 36);
    let rows = v["rows"].as_array().unwrap();
    let shape: Vec<(String, u64, String)> = rows
        .iter()
        .map(|r| {
            (
                r["representation"].as_str().unwrap().to_string(),
                r["m"].as_u64().unwrap(),
                r["packing"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    let want = [
        ("rgb", 3, "rgba32f-3"),
        ("sharp", 5, "rgba32f-3"),
        ("sharp", 5, "rgba32f-4"),
        ("spectral", 61, "rgba32f-4"),
    ];
    assert_eq!(
        shape,
        want.map(|(a, m, p)| (a.to_string(), m, p.to_string()))
    );
    for (r, layers) in rows.iter().zip([1u64, 2, 2, 16]) {
        assert_eq!(
            r["texture_bytes"].as_u64().unwrap(),
            64 * 153 * layers * 16,
            "{r}"
        );
        assert!(r["ms_per_frame"].as_f64().unwrap() > 0.0);
        for k in ["median", "p99", "max"] {
            let d = r["de00"][k].as_f64().unwrap();
            assert!(d.is_finite() && d >= 0.0, "{r}");
        }
        let added = r["de00_added_by_gpu"].as_array().unwrap();
        assert!(
            added.iter().all(|d| d.as_f64().unwrap().abs() < 0.01),
            "{r}"
        );
    }
}

#[test]
fn bench_gpu_rejects_bad_input() {
    for args in [
        &["bench", "gpu", "--size", "64"][..],
        &["bench", "gpu", "--m", "0"],
        &["bench", "gpu", "--lights", "99"],
        &["bench", "gpu", "--packing", "rgba8-4"],
        &["bench", "gpu", "--scene", "teapot"],
        &["bench", "gpu", "--frames", "0"],
        &[
            "bench",
            "gpu",
            "--scene",
            "/nonexistent/box.toml",
            "--m",
            "4",
        ],
        &[
            "bench",
            "gpu",
            "--scene",
            "cornell_box",
            "--shadow-size",
            "1",
            "--m",
            "4",
        ],
    ] {
        let o = sharp(args);
        assert!(!o.status.success(), "{args:?} should fail");
        assert_ne!(o.status.code(), Some(101), "{args:?} panicked");
        assert!(!o.stderr.is_empty());
    }
}

#[test]
fn bench_gpu_cornell_box_half_float_packing() {
    let o = sharp(&[
        "bench",
        "gpu",
        "--scene",
        "cornell_box",
        "--json",
        "--size",
        "48x36",
        "--frames",
        "1",
        "--m",
        "8",
        "--packing",
        "rgba32ui-h8",
        "--light-samples-side",
        "1",
        "--shadow-size",
        "256",
    ]);
    if o.status.code() == Some(NO_ADAPTER_EXIT) {
        println!(
            "SKIPPED: no GPU adapter: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        return;
    }
    assert!(
        o.status.success(),
        "sharp bench gpu --scene cornell_box --packing rgba32ui-h8 failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON on stdout");
    let rows = v["rows"].as_array().unwrap();
    let shape: Vec<(&str, u64, u64)> = rows
        .iter()
        .map(|r| {
            assert_eq!(r["packing"], "rgba32ui-h8", "{r}");
            // Only the half-float packing in the run: its own RGB row is the baseline.
            assert_eq!(r["relative_to"], "rgb rgba32ui-h8", "{r}");
            (
                r["representation"].as_str().unwrap(),
                r["m"].as_u64().unwrap(),
                r["layers"].as_u64().unwrap(),
            )
        })
        .collect();
    // RGB and sharp m = 8 in one texel, 61 samples in eight.
    assert_eq!(shape, [("rgb", 3, 1), ("sharp", 8, 1), ("spectral", 61, 8)]);
    for r in rows {
        let layers = r["layers"].as_u64().unwrap();
        assert_eq!(r["texture_bytes"].as_u64().unwrap(), 64 * 153 * layers * 16);
        let added = r["de00_added_by_gpu"].as_array().unwrap();
        // Half-float texels: the median and p99 change by well under 0.01 dE00.
        for d in &added[..2] {
            assert!(d.as_f64().unwrap().abs() < 0.01, "{r}");
        }
        assert!(added[2].as_f64().unwrap().is_finite(), "{r}");
    }
}

/// With only OpenGL (`WGPU_BACKEND=gl`; on this machine an llvmpipe GL adapter, which cannot
/// render to rgba32float) the bench either runs or says there is no usable adapter (exit 3):
/// never a pipeline error.
#[test]
fn bench_gpu_on_opengl_only_runs_or_reports_no_usable_adapter() {
    let o = Command::new(env!("CARGO_BIN_EXE_sharp"))
        .args([
            "bench",
            "gpu",
            "--json",
            "--size",
            "32x24",
            "--frames",
            "1",
            "--m",
            "4",
            "--no-spectral",
            "--packing",
            "rgba32f-4",
        ])
        .env("XDG_RUNTIME_DIR", "/tmp")
        .env("WGPU_BACKEND", "gl")
        .output()
        .expect("run sharp");
    let stderr = String::from_utf8_lossy(&o.stderr);
    match o.status.code() {
        Some(NO_ADAPTER_EXIT) => {
            assert!(
                stderr.contains("no GPU adapter") || stderr.contains("WGPU_BACKEND"),
                "{stderr}"
            );
            assert!(!stderr.contains("pipeline"), "{stderr}");
            println!("OpenGL only: {}", stderr.trim());
        }
        Some(0) => {
            let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
            assert_eq!(v["adapter"]["backend"], "Gl");
            println!("OpenGL adapter usable: {}", v["adapter"]);
        }
        other => panic!("exit {other:?} with only OpenGL:\n{stderr}"),
    }
}
