//! The diffuse factor D against the independent reference integrator.

mod common;

use arealight::Method;
use proptest::prelude::*;

proptest! {
    #![proptest_config(common::seeded(256))]

    /// D = (1/π) ∫_{Ω⁺} N·u dω (Tanaka–Takahashi 1991, eq. 11), computed by
    /// Lambert's formula (eq. 12), on random quads, stars, triangles and
    /// polygons with collinear or repeated vertices, including points
    /// behind the light and horizons that cut it.
    #[test]
    fn diffuse_matches_reference(config in common::config()) {
        let d = config.shade(1.0, Method::Exact).diffuse;
        let reference = config.reference_diffuse();
        prop_assert!(
            (d - reference).abs() < common::AGREEMENT,
            "D = {} vs reference {} (difference {:e})", d, reference, d - reference
        );
    }

    /// D does not depend on the method chosen for S.
    #[test]
    fn diffuse_is_the_same_for_every_method(config in common::config(), n in 0u32..=200) {
        let exact = config.shade(f64::from(n), Method::Exact).diffuse;
        let chebyshev = config.shade(f64::from(n), Method::Chebyshev { tolerance: arealight::DEFAULT_TOLERANCE }).diffuse;
        prop_assert_eq!(exact, chebyshev);
    }
}
