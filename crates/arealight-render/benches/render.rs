//! Seconds per image for every paper scene at 1024×768, 1 sample per
//! pixel, scene load included; and the cost of the sub-pixel pattern.
//! Kernel evaluations per image are printed once per scene, so
//! evaluations per second follow from the reported time.
//!
//! `cargo bench -p arealight-render --bench render`

use arealight_render::sampling::PixelPattern;
use arealight_render::{paper, render, RenderSettings};

fn main() {
    for s in paper::scenes() {
        let scene = s.load().expect("built-in scene loads");
        let settings = RenderSettings {
            width: 1024,
            height: 768,
            spp: 1,
            ..RenderSettings::for_scene(&scene)
        };
        let stats = render(&scene, &settings, &|_| {}).expect("renders").stats;
        println!(
            "{:10} {} lights, {} kernel evaluations per image",
            s.name,
            scene.lights.len(),
            stats.evaluations
        );
    }
    divan::main();
}

const NAMES: [&str; 8] = [
    "fig5a", "fig5b", "fig6a", "fig6b", "fig8-n4", "fig8-n16", "fig8-n64", "fig9",
];

/// Load + BVH + kernels + all pixels, on every core.
#[divan::bench(args = NAMES, sample_count = 5, sample_size = 1)]
fn paper_scene_1024x768(bencher: divan::Bencher, name: &str) {
    let paper = paper::find(name).expect("known scene");
    bencher.bench(|| {
        let scene = paper.load().expect("loads");
        let settings = RenderSettings {
            width: 1024,
            height: 768,
            spp: 1,
            ..RenderSettings::for_scene(&scene)
        };
        render(&scene, &settings, &|_| {})
            .expect("renders")
            .stats
            .evaluations
    });
}

/// Scene load alone (parsing, tessellation, validation).
#[divan::bench(args = NAMES)]
fn load_only(name: &str) -> usize {
    paper::find(name)
        .expect("known scene")
        .load()
        .expect("loads")
        .triangle_count()
}

/// The sub-pixel pattern alone: 16 scrambled Sobol' samples for each of
/// 1024 pixels (divide by 16 384 for the time per sample).
#[divan::bench]
fn pixel_pattern_16spp_1024_pixels() -> f64 {
    let mut sum = 0.0;
    for i in 0..1024u32 {
        let pattern = PixelPattern::new(divan::black_box(i % 32), i / 32, 16);
        sum += pattern.offsets().map(|o| o.x + o.y).sum::<f64>();
    }
    sum
}
