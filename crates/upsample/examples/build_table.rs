//! Rebuilds a Jakob-Hanika coefficient table:
//! `cargo run --release -p sharp-upsample --example build_table -- srgb-linear 32 spectra/jakob_hanika/srgb-linear_32.jh`

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 4 {
        eprintln!("usage: build_table SPACE RES OUT");
        std::process::exit(2);
    }
    let res: usize = match args[2].parse() {
        Ok(r) => r,
        Err(_) => {
            eprintln!("error: RES must be an integer, got '{}'", args[2]);
            std::process::exit(2);
        }
    };
    let t0 = std::time::Instant::now();
    let (table, report) = match sharp_upsample::CoefficientTable::build(&args[1], res) {
        Ok(v) => v,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let bytes = table.to_bytes();
    // the project's one atomic writer: exclusive temporary, fsync, rename, no links followed
    if let Err(e) = sharp_io::write_atomic(std::path::Path::new(&args[3]), &bytes) {
        eprintln!("error: {}: {e}", args[3]);
        std::process::exit(1);
    }
    println!(
        "{}: {} entries for {} in {:.1} s, max fit residual {:.2e} (CIE76, excluding black), {} bytes",
        args[3],
        report.entries,
        table.space,
        t0.elapsed().as_secs_f64(),
        report.max_residual,
        bytes.len()
    );
}
