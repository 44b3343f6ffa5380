//! Helpers shared by the renderer's shadow tests.

use arealight::{Method, Shading};
use arealight_render::render::Renderer;
use arealight_render::{RenderSettings, Scene, ShadowMode};

/// Independent shadow-ray batches per comparison.
pub const BATCHES: u64 = 32;

/// Renderers of one scene for comparing exact shadows with shadow rays:
/// all with the exact recurrence for S (integer exponents), so that the
/// comparison is not limited by the Chebyshev tolerance.
pub struct ShadowRenderers<'s> {
    /// Exact shadows.
    pub exact: Renderer<'s>,
    /// No shadows.
    pub unshadowed: Renderer<'s>,
    /// [`BATCHES`] renderers with 256 shadow rays each, seeds 0, 1, ...
    pub batches: Vec<Renderer<'s>>,
}

impl<'s> ShadowRenderers<'s> {
    /// The renderers of `scene`, whose shadow mode must be exact.
    pub fn new(scene: &'s Scene) -> Self {
        let exact_settings = RenderSettings {
            method: Method::Exact,
            ..RenderSettings::for_scene(scene)
        };
        assert_eq!(exact_settings.shadows, ShadowMode::Exact);
        let with = |shadows| {
            let settings = RenderSettings {
                shadows,
                ..exact_settings
            };
            Renderer::new(scene, &settings).unwrap()
        };
        Self {
            exact: with(ShadowMode::Exact),
            unshadowed: with(ShadowMode::None),
            batches: (0..BATCHES)
                .map(|seed| with(ShadowMode::Rays { samples: 256, seed }))
                .collect(),
        }
    }
}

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
