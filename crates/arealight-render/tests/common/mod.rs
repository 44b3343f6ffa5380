//! Helpers shared by the renderer's shadow tests.

use arealight::Shading;

/// Asserts that the exact D and S agree with the means of independent
/// shadow-ray batches within 5 standard errors (of the batch mean) plus
/// `slack`; `context` names the case in the failure message.
pub fn assert_within_five_standard_errors(
    exact: Shading,
    batches: &[Shading],
    slack: f64,
    context: &str,
) {
    let diffuse: Vec<f64> = batches.iter().map(|s| s.diffuse).collect();
    let specular: Vec<f64> = batches.iter().map(|s| s.specular).collect();
    for (what, value, values) in [
        ("D", exact.diffuse, diffuse),
        ("S", exact.specular, specular),
    ] {
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
        let se = (var / n).sqrt();
        assert!(
            (value - mean).abs() <= 5.0 * se + slack,
            "{context}: {what} exact {value}, rays {mean} ± {se}"
        );
    }
}
