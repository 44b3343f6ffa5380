//! Seconds per image for every paper scene at 1024×768, 1 sample per
//! pixel, scene load included; and the cost of the sub-pixel pattern.
//! Kernel evaluations per image are printed once per scene, so
//! evaluations per second follow from the reported time.
//!
//! Also the setup of a shadowed render of a detailed mesh: welding,
//! adjacency and BVHs for a teapot of 640 000 triangles.
//!
//! `cargo bench -p arealight-render --bench render`

use std::sync::OnceLock;

use arealight_render::accel::Accel;
use arealight_render::sampling::PixelPattern;
use arealight_render::shadow::ShadowCasters;
use arealight_render::{paper, render, RenderSettings, Renderer, Scene};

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

/// Newell's teapot at Bézier resolution 100 (32 patches × 100² quads × 2 =
/// 640 000 triangles) under one square light, loaded once.
fn detailed_scene() -> &'static Scene {
    static SCENE: OnceLock<Scene> = OnceLock::new();
    SCENE.get_or_init(|| {
        let data = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/data");
        let text = r#"
[camera]
position = [0.0, 1.9, 5.0]
look_at = [0.0, 0.75, 0.0]
up = [0.0, 1.0, 0.0]
vertical_fov = 38.0
resolution = [64, 48]

[materials.pot]
diffuse = [0.5, 0.5, 0.5]
kd = 1.0

[[objects]]
type = "bezier"
material = "pot"
file = "teapot.bpt"
resolution = 100
scale = 0.5
rotate = [-90.0, 0.0, 0.0]

[[lights]]
type = "quad"
radiance = [1.0, 1.0, 1.0]
origin = [-1.0, 4.0, -1.0]
edge_u = [2.0, 0.0, 0.0]
edge_v = [0.0, 0.0, 2.0]
"#;
        Scene::from_toml_str(text, data, "detailed teapot").expect("scene loads")
    })
}

/// Welding the detailed teapot, linking its triangles and building the
/// shadow BVH ([`ShadowCasters::build`]).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn shadow_casters_640k_triangles() -> usize {
    ShadowCasters::build(detailed_scene())
        .expect("welds")
        .set()
        .len()
}

/// The camera rays' BVH over the same triangles ([`Accel::build`]).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn camera_accel_640k_triangles() -> usize {
    Accel::build(detailed_scene()).triangle_count()
}

/// Everything before the first pixel of a shadowed render of it
/// ([`Renderer::new`], on every core).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn renderer_setup_640k_triangles() -> u32 {
    let scene = detailed_scene();
    let renderer = Renderer::new(scene, &RenderSettings::for_scene(scene)).expect("prepares");
    renderer.accel().triangle_count() as u32
}
