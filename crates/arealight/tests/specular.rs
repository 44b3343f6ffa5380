//! The specular factor S: exact mode against the reference integrator, the
//! Chebyshev method against exact mode and against the reference.

mod common;

use arealight::{Kernel, Method};
use common::Config3;
use proptest::collection::vec;
use proptest::prelude::*;

/// S by the kernel for each configuration.
fn speculars(kernel: &Kernel, configs: &[Config3]) -> Vec<f64> {
    configs
        .iter()
        .map(|c| {
            let (light, point) = c.build();
            kernel.shade(&light, &point).specular
        })
        .collect()
}

/// Chebyshev and exact S agree within the Chebyshev tolerance (its stated
/// absolute error bound), plus the exact mode's rounding.
fn chebyshev_within_tolerance_of_exact(
    n: u32,
    tolerance: f64,
    configs: &[Config3],
) -> Result<(), TestCaseError> {
    let exponent = f64::from(n);
    let exact = Kernel::new(exponent, Method::Exact).unwrap();
    let chebyshev = Kernel::new(exponent, Method::Chebyshev { tolerance }).unwrap();
    let pairs = speculars(&exact, configs)
        .into_iter()
        .zip(speculars(&chebyshev, configs));
    for (k, (e, c)) in pairs.enumerate() {
        prop_assert!(
            (c - e).abs() <= tolerance + common::EXACT_ROUNDING,
            "n = {}, tolerance {:e}, config {}: Chebyshev {} vs exact {} (error {:e})",
            n,
            tolerance,
            k,
            c,
            e,
            c - e
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(common::seeded(200))]

    /// S = ((n+1)/2π) ∫_{Ω⁺} max(0, E_r·u)^n dω (Tanaka–Takahashi 1991,
    /// eq. 9 and 14) by the exact recurrence (Arvo 1995), against the
    /// reference, for integer n up to 64.
    #[test]
    fn exact_specular_matches_reference(config in common::config(), n in 0u32..=64) {
        let s = config.shade(f64::from(n), Method::Exact).specular;
        let reference = config.reference_specular(f64::from(n));
        prop_assert!(
            (s - reference).abs() < common::AGREEMENT,
            "n = {}: S = {} vs reference {} (difference {:e})", n, s, reference, s - reference
        );
    }
}

proptest! {
    #![proptest_config(common::seeded(300))]

    /// The Chebyshev method (Tanaka–Takahashi 1991, eq. 21–25) meets its
    /// default tolerance 1e-6 against the exact recurrence, for integer n
    /// log-uniform in [0, 1e4], eight configurations per exponent.
    #[test]
    fn chebyshev_meets_default_tolerance_against_exact(
        n in common::log_uniform_exponent(1e4),
        configs in vec(common::config(), 8),
    ) {
        chebyshev_within_tolerance_of_exact(n, arealight::DEFAULT_TOLERANCE, &configs)?;
    }

    /// The same with the tight tolerance 1e-9.
    #[test]
    fn chebyshev_meets_tight_tolerance_against_exact(
        n in common::log_uniform_exponent(1e4),
        configs in vec(common::config(), 8),
    ) {
        chebyshev_within_tolerance_of_exact(n, 1e-9, &configs)?;
    }
}

proptest! {
    #![proptest_config(common::seeded(100))]

    /// For non-integer n, where no exact mode exists, the Chebyshev method
    /// meets its tolerance (default and 1e-9) against the reference.
    #[test]
    fn chebyshev_meets_tolerance_against_reference_for_real_exponents(
        config in common::config(),
        n in 0.0..=64.0f64,
    ) {
        let reference = config.reference_specular(n);
        for tolerance in [arealight::DEFAULT_TOLERANCE, 1e-9] {
            let s = config.shade(n, Method::Chebyshev { tolerance }).specular;
            prop_assert!(
                (s - reference).abs() <= tolerance + common::REFERENCE_ERROR,
                "n = {}, tolerance {:e}: S = {} vs reference {} (error {:e})",
                n, tolerance, s, reference, s - reference
            );
        }
    }
}
