//! Every shading method through the library API, on one shading point: the
//! analytic methods agree to their tolerance, the sampling baselines
//! approach them as K and N grow.
//!
//! `cargo run --release -p arealight --example methods [-- EXPONENT]`
//! (default exponent 64: a glossy floor under a square ceiling light).

use arealight::{DVec3, Kernel, Method, PolygonLight, ShadingPoint};

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let exponent: f64 = match std::env::args().nth(1) {
        Some(text) => text
            .parse()
            .map_err(|e| format!("exponent {text:?}: {e}"))?,
        None => 64.0,
    };
    // A 1 × 1 light at height 2, counter-clockwise seen from below: it faces down.
    let light = PolygonLight::new(vec![
        DVec3::new(-0.5, -0.5, 2.0),
        DVec3::new(-0.5, 0.5, 2.0),
        DVec3::new(0.5, 0.5, 2.0),
        DVec3::new(0.5, -0.5, 2.0),
    ])?;
    // A floor point seen from a viewer whose mirror direction passes near
    // the light's edge: the highlight is partly on the light.
    let point = ShadingPoint::new(
        DVec3::new(0.3, 0.0, 0.0),
        DVec3::Z,
        DVec3::new(-0.6, 0.1, 1.0),
    )?;
    let mut methods = vec![
        Method::Exact,
        Method::Chebyshev { tolerance: 1e-6 },
        Method::Chebyshev { tolerance: 1e-9 },
    ];
    methods.extend([16, 256, 4096].map(|count| Method::Points { count }));
    methods.extend([16, 256, 4096].map(|samples| Method::MonteCarlo { samples, seed: 1 }));
    // The reference: the exact recurrence for integer exponents (it takes
    // no other), the Chebyshev method at its finest tolerance otherwise.
    let reference = if exponent.fract() == 0.0 {
        Method::Exact
    } else {
        Method::Chebyshev {
            // The finest tolerance the method supports.
            tolerance: 1e-10,
        }
    };
    let truth = Kernel::new(exponent, reference)?.shade(&light, &point);
    println!(
        "n = {exponent}: D = {:.12}, S = {:.12} (reference: {reference})",
        truth.diffuse, truth.specular
    );
    println!(
        "{:<44} {:>14} {:>14} {:>10} {:>10}",
        "method", "D", "S", "|ΔD|", "|ΔS|"
    );
    for method in methods {
        let kernel = match Kernel::new(exponent, method) {
            Ok(kernel) => kernel,
            Err(error) => {
                println!("{:<44} {error}", method.to_string());
                continue;
            }
        };
        let s = kernel.shade(&light, &point);
        println!(
            "{:<44} {:>14.10} {:>14.10} {:>10.1e} {:>10.1e}",
            method.to_string(),
            s.diffuse,
            s.specular,
            (s.diffuse - truth.diffuse).abs(),
            (s.specular - truth.specular).abs()
        );
    }
    Ok(())
}
