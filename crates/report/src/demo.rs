//! `sharp demo`: the whole pipeline on bundled data. For each light (D65, A, F2 and their
//! mixture) it fits sharp bases for the textured Cornell box, renders the scene with every
//! colour carrier on the same paths, measures cost and per-pixel CIEDE2000 against the full
//! spectral render, and writes bundles, images, `report.json`, `report.html` and the plot.

use crate::compare::{d65_adapted_de_map, reference_white};
use crate::de_map::{de_map_png, nice_scale};
use crate::fit_scene::SceneFits;
use crate::gpu_section::{GpuPlan, gpu_section};
use crate::model::{DemoReport, HELD_OUT_SET, LightSection, Row};
use crate::plot_basis::BasisPanel;
use crate::progress::Progress;
use crate::published::published_de;
use crate::published::published_for;
use crate::render_bench::{BenchCase, bench_render};
use crate::{DemoError, html, plot};
use crate::{plot_basis, plot_m};
use sharp_basis::Solver;
use sharp_basis::evaluate::{EvalOptions, LabReference, evaluate};
use sharp_colour::{Observer, RgbSpace};
use sharp_model::error_stats_of_present;
use sharp_pipeline::FitRun;
use sharp_spectra::Grid;
use sharp_trace::dispatch::{CarrierChoice, render_carrier};
use sharp_trace::image_out::{exr_bytes, png_bytes_srgb, xyz_to_rgb_image};
use sharp_trace::integrator::PathSettings;
use sharp_trace::render::{RenderSettings, XyzImage};
use sharp_trace::scene_file::{LoadOptions, load_scene};
use sharp_trace::setup::carrier_inputs;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What a demo run does; [`DemoPlan::full`] and [`DemoPlan::quick`] are the two presets.
#[derive(Clone, Debug)]
pub struct DemoPlan {
    /// Image width and height.
    pub size: (u32, u32),
    /// Samples per pixel of the equal-sample renders.
    pub spp: u32,
    /// Maximum path depth (Mitsuba convention).
    pub max_depth: u32,
    /// Sharp m values fitted and rendered.
    pub sharp_m: Vec<usize>,
    /// m values of the Drew-Finlayson baseline.
    pub drew_finlayson_m: Vec<usize>,
    /// Scene light choices, in report order.
    pub lights: Vec<String>,
    /// Two-bounce pairs of each fit's evaluation.
    pub two_bounce_pairs: usize,
    /// Renders per carrier (the fastest counts).
    pub repeats: u32,
    /// The GPU section (the quad bench, small); `None` leaves it out.
    pub gpu: Option<GpuPlan>,
}

impl DemoPlan {
    /// The default run: 256 x 256, 32 spp, m = 3..9, a few minutes on two cores.
    pub fn full() -> Self {
        DemoPlan {
            size: (256, 256),
            spp: 32,
            max_depth: 6,
            sharp_m: (3..=9).collect(),
            drew_finlayson_m: vec![6, 8],
            lights: ["d65", "a", "f2", "mix"].map(String::from).to_vec(),
            two_bounce_pairs: 20_000,
            repeats: 2,
            gpu: Some(GpuPlan::default()),
        }
    }

    /// `--quick`: 96 x 96, 4 spp, m = 4, 6, 8; under a minute, for CI.
    pub fn quick() -> Self {
        DemoPlan {
            size: (96, 96),
            spp: 4,
            sharp_m: vec![4, 6, 8],
            drew_finlayson_m: vec![6],
            two_bounce_pairs: 5_000,
            repeats: 1,
            ..DemoPlan::full()
        }
    }
}

/// The scene the demo renders: the textured measured Cornell box of `config/scenes/`.
pub fn default_scene() -> PathBuf {
    let relative = Path::new("config/scenes/cornell_box_textured.toml");
    if relative.exists() {
        return relative.to_path_buf();
    }
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(relative)
}

struct Case {
    row: Row,
    choice: CarrierChoice,
    basis: Option<FitRun>,
}

fn new_row(light: &str, representation: &str, m: Option<usize>) -> Row {
    Row {
        representation: representation.to_string(),
        m,
        relative_cost: None,
        seconds: None,
        spp: None,
        de00: None,
        pairs_one_bounce: None,
        pairs_two_bounce: None,
        held_out_one_bounce: None,
        cond_t: None,
        published: published_for(light, representation, m),
        image: None,
        de_map: None,
    }
}

/// One-bounce dE00 of a fitted basis under its own light on `held_out` reflectances (Lab
/// after adaptation to D65, as every demo figure).
fn held_out_one_bounce(
    fit: &FitRun,
    light: &sharp_trace::spectrum_source::NamedSpectrum,
    held_out: &sharp_spectra::SpectrumSet,
    observer: &Observer,
) -> Result<Option<crate::model::DeStats>, DemoError> {
    let grid = fit.outcome.basis.grid;
    let mut lights = sharp_spectra::SpectrumSet::new(grid, sharp_spectra::SpectrumKind::Illuminant);
    lights.spectra.push(sharp_spectra::SampledSpectrum::new(
        light.name.clone(),
        grid,
        light.values.clone(),
    ));
    let opts = EvalOptions {
        lab_reference: LabReference::D65Adapted,
        two_bounce_pairs: 0,
        baselines: Vec::new(),
        ..EvalOptions::default()
    };
    let errors = evaluate(&fit.outcome.basis, &lights, held_out, observer, &opts)
        .map_err(|e| DemoError(format!("held-out evaluation: {e}")))?;
    Ok(errors.first().map(|l| l.sharp.one_bounce))
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), DemoError> {
    sharp_io::write_atomic(path, bytes).map_err(|e| DemoError(format!("{}: {e}", path.display())))
}

/// Runs the demo into `out_dir` and returns what it measured (also written as report.json).
pub fn run_demo(
    out_dir: &Path,
    scene: &Path,
    plan: &DemoPlan,
    quick: bool,
) -> Result<DemoReport, DemoError> {
    let started = Instant::now();
    // Nothing the demo writes may land on its scene, and a read-only location fails now, not
    // after minutes of fitting and rendering.
    sharp_io::check_outputs(&[out_dir], &[scene]).map_err(|e| DemoError(e.to_string()))?;
    // Nor on any file the scene names (its OBJ, MTL, spectrum files).
    let scene_files = load_scene(
        scene,
        &LoadOptions {
            grid: Grid::default(),
            light: None,
            observer: "cie1931-2".into(),
        },
    )
    .map_err(|e| DemoError(e.to_string()))?
    .files;
    sharp_io::check_outputs(&[out_dir], &scene_files).map_err(|e| DemoError(e.to_string()))?;
    for sub in ["bundles", "renders", "maps"] {
        std::fs::create_dir_all(out_dir.join(sub)).map_err(|e| {
            DemoError(format!(
                "{}: cannot create directory: {e}",
                out_dir.join(sub).display()
            ))
        })?;
    }
    // The GPU section first: opening the adapter may set XDG_RUNTIME_DIR, which must happen
    // before the renderer's threads exist.
    let gpu = match &plan.gpu {
        Some(g) => Some(gpu_section(g)?),
        None => None,
    };
    let grid = Grid::default();
    let observer = Observer::cie1931_2(&grid);
    let space = RgbSpace::srgb();
    let settings = RenderSettings {
        width: plan.size.0,
        height: plan.size.1,
        spp: plan.spp,
        seed: 1,
        path: PathSettings {
            max_depth: plan.max_depth,
            ..PathSettings::default()
        },
        progress: false,
    };
    let fits_per_light = plan.sharp_m.len() + plan.drew_finlayson_m.len();
    let renders_per_light = (fits_per_light + 3) * plan.repeats as usize + 1;
    let mut bar = Progress::new(
        Some((plan.lights.len() * (fits_per_light + renders_per_light)) as u64),
        "demo: loading the scene",
    );
    let mut sections = Vec::new();
    let mut bundles = Vec::new();
    let mut notes = Vec::new();
    let mut scene_name = String::new();
    let mut panels: Vec<BasisPanel> = Vec::new();
    let held_out = sharp_spectra::library::reflectances(HELD_OUT_SET, &grid)
        .map_err(|e| DemoError(format!("held-out set {HELD_OUT_SET}: {e}")))?;
    for light in &plan.lights {
        let opts = LoadOptions {
            grid,
            light: Some(light.clone()),
            observer: observer.name.clone(),
        };
        let loaded = load_scene(scene, &opts).map_err(|e| DemoError(e.to_string()))?;
        scene_name = loaded.name.clone();
        let label = if light == "mix" {
            "mix".to_string()
        } else {
            light.to_uppercase()
        };
        let mut cases = vec![Case {
            row: new_row(&label, "rgb", None),
            choice: CarrierChoice::Rgb,
            basis: None,
        }];
        let fits = plan
            .sharp_m
            .iter()
            .map(|&m| ("sharp", m, Solver::Reduced))
            .chain(
                plan.drew_finlayson_m
                    .iter()
                    .map(|&m| ("drew-finlayson", m, Solver::DrewFinlayson)),
            );
        // Only the reduced fits share the series; Drew-Finlayson fits are fitted on their own.
        let m_max = plan.sharp_m.iter().copied().max().unwrap_or(1);
        let mut scene_fits = SceneFits::new(&loaded, &observer, plan.two_bounce_pairs, m_max)?;
        for (representation, m, solver) in fits {
            bar.message(format!("{label}: fitting {representation} m = {m}"));
            let fit = scene_fits.fit(m, solver)?;
            let file = format!(
                "bundles/{light}_{}{m}.sharp",
                if solver == Solver::Reduced {
                    "m"
                } else {
                    "df_m"
                }
            );
            fit.bundle
                .write_atomic(&out_dir.join(&file))
                .map_err(|e| DemoError(e.to_string()))?;
            bundles.push(file);
            let mut row = new_row(&label, representation, Some(m));
            row.cond_t = Some(fit.outcome.cond_t);
            row.held_out_one_bounce =
                held_out_one_bounce(&fit, &loaded.light, &held_out, &observer)?;
            let errors = &fit.report.per_light[0];
            row.pairs_one_bounce = Some(errors.sharp.one_bounce);
            row.pairs_two_bounce = errors.sharp.two_bounce;
            if representation == "sharp" {
                // The baselines evaluated on the same pairs as this fit.
                if cases[0].row.pairs_one_bounce.is_none()
                    && let Some(rgb) = errors.baselines.get("rgb")
                {
                    cases[0].row.pairs_one_bounce = Some(rgb.one_bounce);
                    cases[0].row.pairs_two_bounce = rgb.two_bounce;
                }
                if let Some(pca) = errors.baselines.get("pca") {
                    let mut p = new_row(&label, "pca", Some(m));
                    p.pairs_one_bounce = Some(pca.one_bounce);
                    p.pairs_two_bounce = pca.two_bounce;
                    cases.push(Case {
                        row: p,
                        choice: CarrierChoice::Rgb,
                        basis: None,
                    });
                }
            }
            if representation == "sharp"
                && (published_de(&label, m).is_some() || Some(&m) == plan.sharp_m.last())
                && !panels
                    .iter()
                    .any(|p: &BasisPanel| p.title.starts_with(&format!("{label},")))
            {
                panels.push(BasisPanel {
                    title: format!("{label}, m = {m}: sharp basis functions"),
                    basis: fit.outcome.basis.clone(),
                });
            }
            cases.push(Case {
                row,
                choice: CarrierChoice::Sharp(m),
                basis: Some(fit),
            });
            bar.inc(1);
        }
        // Rendered cases: RGB, every fitted basis, spectral (the reference), hero.
        let plain = carrier_inputs(&loaded, &grid, &observer, &space, None)
            .map_err(|e| DemoError(e.to_string()))?;
        let mut bench_cases = vec![BenchCase {
            choice: CarrierChoice::Rgb,
            inputs: plain.clone(),
        }];
        let mut bench_index = vec![Some(0)];
        for case in cases.iter().skip(1) {
            match &case.basis {
                Some(fit) => {
                    let b = fit.bundle.basis();
                    let inputs = carrier_inputs(&loaded, &grid, &observer, &space, Some(b))
                        .map_err(|e| DemoError(e.to_string()))?;
                    bench_index.push(Some(bench_cases.len()));
                    bench_cases.push(BenchCase {
                        choice: case.choice,
                        inputs,
                    });
                }
                None => bench_index.push(None),
            }
        }
        let spectral_at = bench_cases.len();
        bench_cases.push(BenchCase {
            choice: CarrierChoice::Spectral,
            inputs: plain.clone(),
        });
        bench_cases.push(BenchCase {
            choice: CarrierChoice::Hero,
            inputs: plain.clone(),
        });
        cases.push(Case {
            row: new_row(&label, "spectral", Some(grid.len())),
            choice: CarrierChoice::Spectral,
            basis: None,
        });
        bench_index.push(Some(spectral_at));
        let light_xyz = observer.light_to_xyz(&loaded.light.values).to_array();
        let report = bench_render(
            &loaded.name,
            &loaded.scene,
            &bench_cases,
            &settings,
            plan.repeats,
            light_xyz,
            |l, _| {
                bar.message(format!("{label}: rendered {l}"));
                bar.inc(1);
            },
        )
        .map_err(|e| DemoError(e.to_string()))?;
        let rgb_seconds = report.carriers[0].seconds;
        let reference = report.carriers[spectral_at]
            .image
            .clone()
            .ok_or_else(|| DemoError("no spectral image".into()))?;
        let white = reference_white(&reference, light_xyz);

        // Hero wavelengths at equal time: as many samples as fit in the time of sharp at the
        // largest m rendered (about the RGB time).
        let hero_at = spectral_at + 1;
        let target = bench_cases
            .iter()
            .zip(&report.carriers)
            .filter(|(c, _)| matches!(c.choice, CarrierChoice::Sharp(_)))
            .map(|(_, r)| r.seconds)
            .next_back()
            .unwrap_or(rgb_seconds);
        let hero_spp =
            ((plan.spp as f64 * target / report.carriers[hero_at].seconds).round() as u32).max(1);
        bar.message(format!("{label}: hero at equal time ({hero_spp} spp)"));
        let hero = render_carrier(
            CarrierChoice::Hero,
            &loaded.scene,
            &plain,
            &RenderSettings {
                spp: hero_spp,
                ..settings
            },
        )
        .map_err(|e| DemoError(e.to_string()))?;
        bar.inc(1);
        let mut hero_row = new_row(&label, "hero", None);
        hero_row.spp = Some(hero_spp);
        hero_row.seconds = Some(hero.seconds);
        hero_row.relative_cost = Some(hero.seconds / rgb_seconds);
        let mut images: Vec<(Row, XyzImage)> = Vec::new();
        for (case, index) in cases.into_iter().zip(bench_index) {
            let mut row = case.row;
            match index {
                Some(i) => {
                    let r = &report.carriers[i];
                    row.seconds = Some(r.seconds);
                    row.relative_cost = Some(r.seconds / rgb_seconds);
                    row.spp = Some(plan.spp);
                    let image = r
                        .image
                        .clone()
                        .ok_or_else(|| DemoError("a render kept no image".into()))?;
                    images.push((row, image));
                }
                None => images.push((
                    row,
                    XyzImage {
                        pixels: Vec::new(),
                        ..reference.clone()
                    },
                )),
            }
        }
        images.push((hero_row, hero.image));
        // Every map of a light on one scale, RGB's p99 (what a user compares against), so the
        // maps compare pixel for pixel; worse representations clip at it.
        let des: Vec<Option<Vec<Option<f64>>>> = images
            .iter()
            .map(|(_, image)| {
                (!image.pixels.is_empty())
                    .then(|| d65_adapted_de_map(&reference, &image.pixels, white))
            })
            .collect();
        let shared_scale = nice_scale(
            images
                .iter()
                .zip(&des)
                .filter(|((row, _), _)| row.representation == "rgb")
                .filter_map(|(_, de)| de.as_ref().and_then(|d| error_stats_of_present(d)))
                .map(|d| d.p99)
                .fold(0.5, f64::max),
        );
        let mut rows = Vec::new();
        for ((mut row, image), de) in images.into_iter().zip(des) {
            if let Some(de) = de {
                row.de00 = error_stats_of_present(&de);
                let stem = match row.m {
                    Some(m) if row.representation != "spectral" => {
                        format!("{light}_{}_m{m}", row.representation)
                    }
                    _ => format!("{light}_{}", row.representation),
                };
                let (rgb, _) = xyz_to_rgb_image(&image, &space);
                write(
                    &out_dir.join(format!("renders/{stem}.exr")),
                    &exr_bytes(&rgb, &space).map_err(|e| DemoError(e.to_string()))?,
                )?;
                write(
                    &out_dir.join(format!("renders/{stem}.png")),
                    &png_bytes_srgb(&rgb, 0.0).map_err(|e| DemoError(e.to_string()))?,
                )?;
                row.image = Some(format!("renders/{stem}.png"));
                if row.representation != "spectral" {
                    let png = de_map_png(image.width, image.height, &de, shared_scale)
                        .map_err(|e| DemoError(e.to_string()))?;
                    write(&out_dir.join(format!("maps/{stem}.png")), &png)?;
                    row.de_map = Some(format!("maps/{stem}.png"));
                }
            }
            rows.push(row);
        }
        sections.push(LightSection { light: label, rows });
    }
    bar.finish();
    notes.push(
        "PCA rows (Peercy 1993, m x m light matrices) are evaluated on the fit's colour pairs only: the path tracer has no m x m matrix carrier.".into(),
    );
    notes.push(format!(
        "Hero-wavelength rows render as many samples as fit in the time of the sharp render at m = {}; their error is mostly noise.",
        plan.sharp_m.last().copied().unwrap_or(0)
    ));
    // The Mitsuba 3 comparison, when its script has run (optional; the demo never runs it).
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    notes.extend(crate::peer::peer_notes(
        &crate::peer::results_path(&repo),
        crate::peer::mitsuba_installed(&repo),
    ));
    let mut report = DemoReport {
        tool_version: format!("sharp {}", env!("CARGO_PKG_VERSION")),
        quick,
        scene: scene_name,
        size: [plan.size.0, plan.size.1],
        spp: plan.spp,
        max_depth: plan.max_depth,
        lab_reference: "after Bradford adaptation to D65".into(),
        lights: sections,
        plot_svg: "plot.svg".into(),
        plot_png: "plot.png".into(),
        plot_m_png: "plot_m.png".into(),
        basis_png: "basis.png".into(),
        bundles,
        seconds_total: 0.0,
        notes,
        gpu,
    };
    let plot_err = |what: &str, e: String| DemoError(format!("drawing the {what} plot: {e}"));
    let (svg, png) = plot::speed_plot(&report).map_err(|e| plot_err("speed", e))?;
    write(&out_dir.join("plot.svg"), svg.as_bytes())?;
    write(&out_dir.join("plot.png"), &png)?;
    let (svg, png) =
        plot_m::p99_against_m_plot(&report).map_err(|e| plot_err("p99 against m", e))?;
    write(&out_dir.join("plot_m.svg"), svg.as_bytes())?;
    write(&out_dir.join("plot_m.png"), &png)?;
    let (svg, png) = plot_basis::basis_plot(&panels).map_err(|e| plot_err("basis", e))?;
    write(&out_dir.join("basis.svg"), svg.as_bytes())?;
    write(&out_dir.join("basis.png"), &png)?;
    report.seconds_total = started.elapsed().as_secs_f64();
    let json = serde_json::to_string_pretty(&report).map_err(|e| DemoError(e.to_string()))?;
    write(&out_dir.join("report.json"), format!("{json}\n").as_bytes())?;
    write(
        &out_dir.join("report.html"),
        html::report_html(&report).as_bytes(),
    )?;
    Ok(report)
}
