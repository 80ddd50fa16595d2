//! `sharp convert`: scene lights, materials and textures to sharp coefficients (the
//! build-pipeline step), and `sharp bench convert`.

use crate::output::{warn, write_atomic};
use anyhow::{Context, bail};
use sharp_bundle::Bundle;
use sharp_convert::{ConvertRequest, Projector, RgbEncoding, TableFormat, convert, is_up_to_date};
use std::path::PathBuf;
use std::process::ExitCode;

/// Table encoding.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Format {
    /// Pretty JSON with the manifest.
    Json,
    /// Little-endian binary (layout in docs/CODEGEN.md).
    Bin,
    /// CSV with a manifest comment line.
    Csv,
}

/// Encoding of RGB inputs.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum RgbEncodingArg {
    /// Linear values (of the --rgb-space).
    Linear,
    /// sRGB transfer function (8-bit images, colour pickers).
    Srgb,
    /// Rec. 2020 OETF (ITU-R BT.2020).
    Rec2020,
    /// Gamma 2.6 (DCI-P3, SMPTE RP 431-2).
    Gamma26,
    /// ACEScct (log-encoded ACES AP1).
    Acescct,
}

/// Layout of coefficient textures.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum TextureLayoutArg {
    /// One f32 channel per coefficient, `sharp.0`..`sharp.{m-1}` (`<stem>.sharp.exr`).
    Channels,
    /// ceil(m/4) RGBA f32 layers `c<j>.R/G/B/A`, as `sharp codegen --texture-fetch` reads
    /// them (`<stem>.sharp.rgba.exr`).
    Rgba,
    /// ceil(m/8) layers of four UINT channels `h<l>.R/G/B/A`, two IEEE half floats each
    /// (coefficient 8l+2c low, 8l+2c+1 high), as `sharp_fetch_h8` reads them
    /// (`<stem>.sharp.h8.exr`).
    #[value(name = "rgba32ui-h8")]
    Rgba32uiH8,
}

/// Arguments of `sharp convert`.
#[derive(clap::Args)]
#[command(after_help = "Examples:
  sharp convert scene.sharp --materials scene_materials.csv --lights D65 --out coeffs.json
  sharp convert scene.sharp --materials colorchecker24 --format bin --out chips.bin --verbose
  sharp convert scene.sharp --rgb-texture albedo.png --rgb-encoding srgb --out textures.json
  sharp convert scene.sharp --rgb 0.2,0.6,0.3 --rgb-space acescg --rgb-encoding linear --out c.json
  sharp convert scene.sharp scene.gltf --out converted/")]
pub struct Args {
    /// The `.sharp` bundle.
    pub bundle: PathBuf,
    /// A glTF 2.0 scene (`.gltf` or `.glb`): its materials' base colours are converted and
    /// the glTF is written to the directory `--out` with the `EXT_sharp_spectral` extension
    /// (docs/GLTF.md).
    pub scene: Option<PathBuf>,
    /// Materials: names inside the bundle, spectra files (CSV, JSON, CGATS), or library
    /// reflectance sets (colorchecker24, ...).
    #[arg(long, num_args = 1.., value_delimiter = ',')]
    pub materials: Vec<String>,
    /// Lights: names inside the bundle, spectra files, or library illuminants (D65, F2, ...).
    #[arg(long, num_args = 1.., value_delimiter = ',')]
    pub lights: Vec<String>,
    /// RGB albedo colours "r,g,b" (0..1), upsampled to reflectances by Jakob-Hanika 2019
    /// (in --rgb-space, under its white illuminant).
    #[arg(long, num_args = 1..)]
    pub rgb: Vec<String>,
    /// Encoding of RGB inputs (required with any RGB input).
    #[arg(long, value_enum)]
    pub rgb_encoding: Option<RgbEncodingArg>,
    /// RGB space of every RGB input: srgb-linear, rec2020, acescg or dci-p3 (P3 primaries,
    /// D65 white), each upsampled under its own white illuminant.
    #[arg(long, default_value = "srgb-linear")]
    pub rgb_space: String,
    /// Multispectral OpenEXR textures (channels named by wavelength: `400nm`, `405nm`, ...).
    #[arg(long, num_args = 1..)]
    pub spectral_texture: Vec<PathBuf>,
    /// One multispectral texture as single-channel images (EXR or grey PNG), the wavelength
    /// in each file name (`wall_400nm.exr`).
    #[arg(long, num_args = 1..)]
    pub spectral_stack: Vec<PathBuf>,
    /// RGB textures (PNG, OpenEXR with R, G, B), upsampled per pixel like --rgb.
    #[arg(long, num_args = 1..)]
    pub rgb_texture: Vec<PathBuf>,
    /// Directory of the coefficient textures `<stem>.sharp.exr` [default: OUT's directory].
    #[arg(long)]
    pub texture_dir: Option<PathBuf>,
    /// Layout of the coefficient textures (docs/EXR.md).
    #[arg(long, value_enum, default_value = "channels")]
    pub texture_layout: TextureLayoutArg,
    /// Output table (written atomically).
    #[arg(long)]
    pub out: PathBuf,
    /// Table encoding.
    #[arg(long, value_enum, default_value = "json")]
    pub format: Format,
    /// Print one warning per input outside the bundle's fit (default: a summary when there
    /// are more than three).
    #[arg(long)]
    pub verbose: bool,
    /// Fail on any warning, including inputs outside the bundle's fit.
    #[arg(long)]
    pub strict: bool,
    /// Do nothing when OUT's manifest matches the current bundle, inputs and options.
    #[arg(long)]
    pub if_changed: bool,
}

/// Runs `sharp convert`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(scene) = &args.scene {
        return run_gltf(&args, scene);
    }
    if args.materials.is_empty()
        && args.lights.is_empty()
        && args.rgb.is_empty()
        && args.spectral_texture.is_empty()
        && args.spectral_stack.is_empty()
        && args.rgb_texture.is_empty()
    {
        bail!("nothing to convert: give --materials, --lights, --rgb or a texture");
    }
    // Before any work: no output may be an input (bundle, spectra files, textures).
    let mut inputs: Vec<PathBuf> = vec![args.bundle.clone()];
    inputs.extend(
        args.materials
            .iter()
            .chain(&args.lights)
            .map(PathBuf::from)
            .filter(|p| p.exists()),
    );
    inputs.extend(args.spectral_texture.iter().cloned());
    inputs.extend(args.spectral_stack.iter().cloned());
    inputs.extend(args.rgb_texture.iter().cloned());
    crate::output::check_outputs(&[&args.out], &inputs)?;
    crate::output::check_writable(&args.out)?;
    let rgb_space = sharp_colour::RgbSpace::by_name(&args.rgb_space).with_context(|| {
        format!(
            "--rgb-space {}: unknown RGB space (expected srgb-linear, rec2020, acescg or dci-p3)",
            args.rgb_space
        )
    })?;
    let bundle = Bundle::read(&args.bundle)?;
    let request = ConvertRequest {
        bundle_path: args.bundle.clone(),
        materials: args.materials,
        lights: args.lights,
        format: match args.format {
            Format::Json => TableFormat::Json,
            Format::Bin => TableFormat::Bin,
            Format::Csv => TableFormat::Csv,
        },
        strict: args.strict,
        rgb: args.rgb,
        rgb_encoding: args.rgb_encoding.map(|e| match e {
            RgbEncodingArg::Linear => RgbEncoding::Linear,
            RgbEncodingArg::Srgb => RgbEncoding::Srgb,
            RgbEncodingArg::Rec2020 => RgbEncoding::Rec2020,
            RgbEncodingArg::Gamma26 => RgbEncoding::Gamma26,
            RgbEncodingArg::Acescct => RgbEncoding::Acescct,
        }),
        rgb_space,
        texture_dir: args
            .texture_dir
            .clone()
            .unwrap_or_else(|| sharp_convert::default_texture_dir(&args.out)),
        texture_layout: match args.texture_layout {
            TextureLayoutArg::Channels => sharp_convert::texture::TextureLayout::Channels,
            TextureLayoutArg::Rgba => sharp_convert::texture::TextureLayout::Rgba,
            TextureLayoutArg::Rgba32uiH8 => sharp_convert::texture::TextureLayout::Rgba32uiH8,
        },
        spectral_textures: args.spectral_texture,
        spectral_stack: args.spectral_stack,
        rgb_textures: args.rgb_texture,
    };
    if args.if_changed && args.out.is_file() {
        let manifest = request.manifest(&bundle)?;
        let existing = sharp_io::read_bounded(&args.out, sharp_io::InputKind::Table)?;
        if is_up_to_date(&existing, &manifest)
            && sharp_convert::table::texture_outputs_exist(&existing)
        {
            eprintln!("up to date: {}", args.out.display());
            return Ok(ExitCode::SUCCESS);
        }
    }
    let output = convert(&bundle, &request)?;
    for w in &output.warnings {
        warn(w);
    }
    print_outside_fit(&output, args.verbose);
    // Texture names come from the inputs: none may land on an input, or on the table.
    let mut texture_paths: Vec<&PathBuf> = vec![&args.out];
    texture_paths.extend(output.textures.iter().map(|(p, _)| p));
    crate::output::check_outputs(&texture_paths, &inputs)?;
    for (path, bytes) in &output.textures {
        write_atomic(path, bytes)?;
    }
    // The table goes last: its manifest then only ever describes outputs that exist.
    write_atomic(&args.out, &output.table)?;
    let outside = output.entries.iter().filter(|e| !e.in_fit).count();
    eprintln!(
        "wrote {} ({} entries, {} outside the fit, {} textures)",
        args.out.display(),
        output.entries.len(),
        outside,
        output.textures.len()
    );
    Ok(ExitCode::SUCCESS)
}

/// `sharp convert BUNDLE SCENE.gltf|glb --out DIR`.
fn run_gltf(args: &Args, scene: &std::path::Path) -> anyhow::Result<ExitCode> {
    let ext = scene
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    if !matches!(ext.as_deref(), Some("gltf" | "glb")) {
        bail!(
            "{}: a scene to convert must be a .gltf or .glb file",
            scene.display()
        );
    }
    if !(args.materials.is_empty()
        && args.lights.is_empty()
        && args.rgb.is_empty()
        && args.spectral_texture.is_empty()
        && args.spectral_stack.is_empty()
        && args.rgb_texture.is_empty())
    {
        bail!(
            "a glTF scene is converted on its own: drop --materials, --lights, --rgb and the texture options"
        );
    }
    if args.out.exists() && !args.out.is_dir() {
        bail!(
            "--out {}: with a glTF scene, --out is a directory",
            args.out.display()
        );
    }
    let inputs = [args.bundle.clone(), scene.to_path_buf()];
    crate::output::check_outputs(
        &[&args.out.join(scene.file_name().unwrap_or_default())],
        &inputs,
    )?;
    let bundle = Bundle::read(&args.bundle)?;
    let output = sharp_convert::gltf::convert_gltf(&bundle, scene, &args.out)?;
    for w in &output.warnings {
        warn(w);
    }
    let paths: Vec<&PathBuf> = output.files.iter().map(|(p, _)| p).collect();
    crate::output::check_outputs(&paths, &inputs)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("{}: cannot create the output directory", args.out.display()))?;
    for (path, bytes) in &output.files {
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("{}: cannot create directory", parent.display()))?;
        }
        write_atomic(path, bytes)?;
    }
    eprintln!(
        "wrote {} ({} materials, {} with a coefficient texture, {} files)",
        paths
            .last()
            .map(|p| p.display().to_string())
            .unwrap_or_default(),
        output.materials,
        output.textured,
        output.files.len()
    );
    Ok(ExitCode::SUCCESS)
}

/// Arguments of `sharp bench convert`.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Bundle whose pseudoinverse is used; without it, a 6 x 61 matrix (m = 6 on 400:700:5).
    #[arg(long)]
    pub bundle: Option<PathBuf>,
    /// Spectra converted per run.
    #[arg(long, default_value_t = 1_000_000)]
    pub count: usize,
    /// Spectra per matrix-matrix product.
    #[arg(long, default_value_t = 4096)]
    pub batch: usize,
    /// Runs (the best is reported).
    #[arg(long, default_value_t = 3)]
    pub runs: usize,
}

/// Runs `sharp bench convert`.
pub fn run_bench(args: BenchArgs) -> anyhow::Result<ExitCode> {
    if args.count == 0 || args.batch == 0 || args.runs == 0 {
        bail!("--count, --batch and --runs must be positive");
    }
    let (projector, what) = match &args.bundle {
        Some(p) => {
            let b = Bundle::read(p)?;
            (Projector::from_bundle(&b), p.display().to_string())
        }
        None => (
            Projector::new(nalgebra::DMatrix::from_fn(6, 61, |r, c| {
                ((r * 61 + c) as f64 * 0.37).sin() * 0.1
            })),
            "synthetic m = 6, n = 61".to_string(),
        ),
    };
    // A pool of 65536 distinct spectra (32 MB at n = 61), cycled: larger than the caches, so
    // memory traffic is part of the measurement.
    let t = sharp_convert::bench::measure(&projector, args.count, 65_536, args.batch, args.runs);
    outln!(
        "sharp bench convert: {} spectra, n = {}, m = {} ({what}), one thread, best of {}",
        t.spectra,
        t.n,
        t.m,
        args.runs
    );
    outln!("| path | spectra/s per core |");
    outln!("|---|---|");
    outln!(
        "| batched ({} spectra per matrix-matrix product) | {:.3e} |",
        t.batch,
        t.batched_per_second
    );
    outln!(
        "| one matrix-vector product per spectrum | {:.3e} |",
        t.single_per_second
    );
    if cfg!(debug_assertions) {
        outln!(
            "note: this binary has debug assertions on; build with --release for representative numbers"
        );
    }
    let rel = (t.checksum_batched - t.checksum_single).abs() / t.checksum_single.abs().max(1e-300);
    outln!(
        "(output sums agree to {rel:.1e} relative: {:.6e} vs {:.6e})",
        t.checksum_batched,
        t.checksum_single
    );
    Ok(ExitCode::SUCCESS)
}

/// Inputs outside the bundle's fit: each one with `--verbose` (or when there are few), else a
/// summary with the worst cases, so a pipeline log stays readable.
fn print_outside_fit(output: &sharp_convert::ConvertOutput, verbose: bool) {
    const SHOWN: usize = 3;
    if verbose || output.outside_fit.len() <= SHOWN {
        for w in &output.outside_fit {
            warn(w);
        }
        return;
    }
    let mut outside: Vec<&sharp_convert::Entry> = output
        .entries
        .iter()
        .filter(|e| !e.in_fit && e.estimate.is_some())
        .collect();
    outside.sort_by(|a, b| {
        let de = |e: &sharp_convert::Entry| e.estimate.as_ref().map_or(0.0, |x| x.max_de00);
        de(b).total_cmp(&de(a))
    });
    let worst: Vec<String> = outside
        .iter()
        .take(SHOWN)
        .filter_map(|e| {
            e.estimate.as_ref().map(|x| {
                format!(
                    "{} '{}' max ΔE00 {:.3} (against '{}')",
                    e.role.name(),
                    e.name,
                    x.max_de00,
                    x.worst_partner
                )
            })
        })
        .collect();
    warn(format!(
        "{} inputs are not in the bundle's fit, so its accuracy claim does not cover them; \
         worst one-bounce errors: {}; --verbose lists every one",
        output.outside_fit.len(),
        worst.join(", ")
    ));
}
