//! A headless wgpu renderer for sharp: the seed's GPU test (a full-screen textured quad whose
//! texels are measured reflectances, lit by ambient light or by N lights, each pixel the sum
//! over lights of light x material mapped to display RGB) rendered with RGB, with m sharp
//! coefficients through the shader code `sharp_codegen` generates, and with 61 spectral
//! samples, on one adapter; timed per frame and checked against an f64 CPU reference.
//!
//! | module | idea |
//! |---|---|
//! | [`device`] | adapter and device, timestamp support |
//! | [`scene`] | the quad: palette, texels, lights, per-pixel weights (f64) |
//! | [`representation`] | RGB / sharp m / spectral, packings, texture bytes |
//! | [`carriers`] | texture and light values of each representation, its f64 CPU model |
//! | [`textures`] | packing values into layers, upload |
//! | [`storage`] | the same layers in storage buffers, split under the binding limit |
//! | [`shaders`] | the quad's WGSL (appended to the generated sharp module) |
//! | [`pipeline`] | render pipeline, frames, read-back |
//! | [`timing`] | timestamp queries, wall time |
//! | [`reference`] | the f64 spectral reference, dE00 statistics |
//! | [`bases`] | bundles from files or fitted in process |
//! | [`bench`] | the whole table (`sharp bench gpu`) |
//! | [`cornell`] | the textured Cornell box from its scene file: atlas, vertices, light samples |
//! | [`box_shaders`] | the box's WGSL: shadow maps, shading per representation, G-buffer |
//! | [`box_pass`] | the box's GPU resources, shadow-map passes and shading pass |
//! | [`box_bench`] | the box's table and its f64 reference from the read-back G-buffer |
//!
//! ```no_run
//! use sharp_gpu::{Gpu, GpuError, QuadScene, Lighting, Packing, TexelFormat, carriers, bench};
//! let gpu = match Gpu::new() {
//!     Ok(g) => g,
//!     Err(GpuError::NoAdapter(why)) => { eprintln!("SKIPPED: {why}"); return; }
//!     Err(e) => panic!("{e}"),
//! };
//! let scene = QuadScene::new(64, 48, Lighting::Lights(4)).unwrap();
//! let bundle = sharp_gpu::bases::fit_bundle(&scene, 6).unwrap();
//! let carrier = carriers::sharp(&scene, &bundle, "fit-m6").unwrap();
//! let packing = Packing { format: TexelFormat::Rgba32f, per_texel: 3 };
//! let (row, image) = bench::render_once(&gpu, &scene, &carrier, packing, 3).unwrap();
//! println!("{} ms, dE00 p99 {}", row.ms_per_frame, row.de00.p99);
//! assert_eq!(image.len(), 64 * 48);
//! ```

pub mod bases;
pub mod bench;
pub mod box_bench;
pub mod box_pass;
pub mod box_shaders;
pub mod carriers;
pub mod cornell;
pub mod device;
mod error;
pub mod pipeline;
pub mod reference;
pub mod representation;
pub mod scene;
pub mod shaders;
pub mod storage;
pub mod textures;
pub mod timing;

pub use cornell::{BoxOptions, BoxScene};
pub use device::{AdapterSummary, Gpu};
pub use error::GpuError;
pub use representation::{
    Packing, Representation, SPECTRAL_SAMPLES, Storage, TexelFormat, texture_bytes,
};
pub use scene::{Lighting, QuadScene, SceneSpectra};
pub use timing::TimingSource;
