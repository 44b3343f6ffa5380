//! Prints how the specular tables are built for a range of exponents and
//! tolerances: grid, degree, measured error, build time (from the kernel's
//! table report).
//!
//! `cargo run --release -p arealight --example table_report`

use std::time::Instant;

use arealight::{Coordinates, Kernel, Method};

fn main() -> Result<(), arealight::Error> {
    println!("| n | tolerance | coordinates | grid | degree | target | measured | build ms |");
    println!("|---|---|---|---|---|---|---|---|");
    for tolerance in [1e-3, 1e-6, 1e-9] {
        for n in [
            0.0, 0.5, 1.0, 2.5, 4.0, 7.3, 16.0, 64.0, 256.0, 1024.0, 1e4, 1e5,
        ] {
            let start = Instant::now();
            let kernel = Kernel::new(n, Method::Chebyshev { tolerance })?;
            let ms = start.elapsed().as_secs_f64() * 1e3;
            let Some(r) = kernel.table_report() else {
                continue;
            };
            let coords = match r.coordinates {
                Coordinates::Angular { .. } => "angular",
                Coordinates::Logarithmic { .. } => "logarithmic",
            };
            println!(
                "| {n} | {tolerance:e} | {coords} | {} | {} | {:.1e} | {:.1e} | {ms:.1} |",
                r.grid, r.degree, r.target_error, r.measured_error
            );
        }
    }
    Ok(())
}
