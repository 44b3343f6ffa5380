//! Pixel sampling converges on edges, and does not depend on threads.
//!
//! A bright wall meets a dark floor; a level camera sees the seam cross a
//! pixel row at 61 % of its height (a regular k × k grid puts half of
//! that row's samples on each side at both 4 and 16 spp, so its error
//! does not fall between them). Each rendered edge pixel is compared with
//! its integral computed here, independently of the sampler: per column
//! of a fine midpoint rule in x, the seam is found by bisection on what
//! the camera ray sees, and the smooth radiance on either side of it is
//! integrated by the midpoint rule in y. The mean error over the edge
//! pixels must fall by a clear factor from 4 to 16 to 64 spp.

use arealight_render::{render, Image, RenderSettings, Renderer, Scene, Visible};

/// Image size; the seam crosses row [`SEAM_ROW`] at [`SEAM_FRACTION`] of
/// its height.
const WIDTH: u32 = 96;
const HEIGHT: u32 = 24;
const SEAM_ROW: u32 = 16;
const SEAM_FRACTION: f64 = 0.61;
/// Vertical field of view, degrees.
const FOV: f64 = 50.0;
/// Distance from the camera to the wall.
const WALL_DISTANCE: f64 = 2.0;

/// The scene, with the camera rolled by `roll` degrees about its view
/// direction (0: the seam is horizontal in the image).
fn scene(roll: f64) -> Scene {
    // Pinhole projection (the camera's documented convention: film y
    // grows downward, ndc_y = 1 − 2y/H, ray = forward + tan(fov/2) ndc_y up):
    // the seam at depth d and height −h below the eye has ndc_y = −h /
    // (d tan(fov/2)).
    let y = SEAM_ROW as f64 + SEAM_FRACTION;
    let ndc_y = 1.0 - 2.0 * y / HEIGHT as f64;
    let eye_height = -ndc_y * WALL_DISTANCE * (0.5 * FOV).to_radians().tan();
    let (s, c) = roll.to_radians().sin_cos();
    let text = format!(
        r#"
[camera]
position = [0.0, {eye_height}, 0.0]
look_at = [0.0, {eye_height}, -1.0]
up = [{s}, {c}, 0.0]
vertical_fov = {FOV}
resolution = [{WIDTH}, {HEIGHT}]

[materials.floor]
diffuse = [0.1, 0.1, 0.1]
kd = 0.8
exponent = 8.0

[materials.wall]
diffuse = [0.9, 0.9, 0.9]
kd = 0.7
exponent = 12.0

[[objects]]
type = "quad"
material = "floor"
origin = [-10.0, 0.0, 5.0]
edge_u = [20.0, 0.0, 0.0]
edge_v = [0.0, 0.0, -{floor_depth}]

[[objects]]
type = "quad"
material = "wall"
origin = [-10.0, 0.0, -{WALL_DISTANCE}]
edge_u = [20.0, 0.0, 0.0]
edge_v = [0.0, 10.0, 0.0]

[[lights]]
type = "quad"
radiance = [15.0, 15.0, 15.0]
origin = [-0.5, 1.5, -1.5]
edge_u = [1.0, 0.0, 0.0]
edge_v = [0.0, 0.0, 1.0]
"#,
        floor_depth = 5.0 + WALL_DISTANCE,
    );
    Scene::from_toml_str(&text, ".", "seam.toml").unwrap()
}

/// Which mesh the ray through film point `(x, y)` sees (floor 0, wall 1).
fn seen(renderer: &Renderer<'_>, x: f64, y: f64) -> usize {
    match renderer.trace(x, y) {
        Visible::Surface(point) => point.mesh,
        other => panic!("({x}, {y}) sees {other:?}"),
    }
}

/// The seam's film y on the vertical line x, between `top` (wall) and
/// `bottom` (floor), by bisection to 1e-9 pixels. (Within f32 rounding
/// of the seam a ray may pass between the two meshes: counted as floor.)
fn seam_y(renderer: &Renderer<'_>, x: f64, mut top: f64, mut bottom: f64) -> f64 {
    while bottom - top > 1e-9 {
        let mid = 0.5 * (top + bottom);
        let wall = matches!(renderer.trace(x, mid), Visible::Surface(p) if p.mesh == 1);
        if wall {
            top = mid;
        } else {
            bottom = mid;
        }
    }
    0.5 * (top + bottom)
}

/// Midpoint rule of `f` over `[a, b]` with `n` points.
fn midpoint(a: f64, b: f64, n: usize, f: impl Fn(f64) -> f64) -> f64 {
    let h = (b - a) / n as f64;
    (0..n).map(|i| f(a + (i as f64 + 0.5) * h)).sum::<f64>() * h
}

/// Summed RGB radiance at a film point.
fn value(renderer: &Renderer<'_>, x: f64, y: f64) -> f64 {
    renderer.radiance(x, y).total().element_sum()
}

/// The pixel's integral: columns by the midpoint rule; in each, the seam
/// (if it crosses) splits the column into two smooth parts, each
/// integrated by the midpoint rule.
fn pixel_integral(renderer: &Renderer<'_>, px: u32, py: u32) -> f64 {
    const COLUMNS: usize = 24;
    const ROWS: usize = 24;
    let (top, bottom) = (py as f64, py as f64 + 1.0);
    midpoint(px as f64, px as f64 + 1.0, COLUMNS, |x| {
        let part = |a: f64, b: f64| midpoint(a, b, ROWS, |y| value(renderer, x, y));
        match (seen(renderer, x, top), seen(renderer, x, bottom)) {
            (1, 0) => {
                let s = seam_y(renderer, x, top, bottom);
                part(top, s) + part(s, bottom)
            }
            (a, b) if a == b => part(top, bottom),
            (a, b) => panic!("column {x} sees {a} above {b}"),
        }
    })
}

/// Pixels the seam crosses: the corners see different surfaces.
fn edge_pixels(renderer: &Renderer<'_>) -> Vec<(u32, u32)> {
    let mut pixels = Vec::new();
    for py in 0..HEIGHT {
        for px in 0..WIDTH {
            let corners = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
                .map(|(dx, dy)| seen(renderer, px as f64 + dx, py as f64 + dy));
            if corners.iter().any(|&c| c != corners[0]) {
                pixels.push((px, py));
            }
        }
    }
    pixels
}

fn render_at(scene: &Scene, spp: u32, threads: usize) -> Image {
    let settings = RenderSettings {
        spp,
        threads,
        ..RenderSettings::for_scene(scene)
    };
    render(scene, &settings, &|_| {}).unwrap().image
}

/// Mean absolute error over `pixels` of the image at each spp.
fn errors(scene: &Scene, pixels: &[(u32, u32)], reference: &[f64], spp: &[u32]) -> Vec<f64> {
    spp.iter()
        .map(|&n| {
            let image = render_at(scene, n, 0);
            pixels
                .iter()
                .zip(reference)
                .map(|(&(x, y), r)| {
                    let p = image.radiance[image.index(x, y)];
                    (p.iter().map(|&c| c as f64).sum::<f64>() - r).abs()
                })
                .sum::<f64>()
                / pixels.len() as f64
        })
        .collect()
}

/// The edge pixels, their integrals, and the jump across the seam.
fn reference(scene: &Scene) -> (Vec<(u32, u32)>, Vec<f64>, f64) {
    let renderer = Renderer::new(scene, &RenderSettings::for_scene(scene)).unwrap();
    let pixels = edge_pixels(&renderer);
    let integrals = pixels
        .iter()
        .map(|&(x, y)| pixel_integral(&renderer, x, y))
        .collect();
    let (x, y) = (WIDTH as f64 / 2.0, SEAM_ROW as f64 + SEAM_FRACTION);
    let jump = value(&renderer, x, y - 0.01) - value(&renderer, x, y + 0.01);
    (pixels, integrals, jump)
}

const SPP: [u32; 3] = [4, 16, 64];

/// Each step of 4× the samples must cut the mean edge error by at least
/// this. A scrambled (0, m, 2)-net has one sample in each horizontal strip
/// of height 1/N, uniform within it, so on a horizontal edge the error is
/// (jump) × O(1/N): a factor 4 per step in expectation; on a slanted edge
/// the RMS error falls as N^−3/4 (factor 2.8). The regular grid's error
/// does not fall at all from 4 to 16 here.
const MIN_FACTOR: f64 = 2.5;

fn assert_falls(errors: &[f64], factor: f64, what: &str) {
    for pair in errors.windows(2) {
        assert!(
            pair[1] * factor <= pair[0],
            "{what}: mean edge error at {SPP:?} spp is {errors:?}, not falling by {factor}× per step"
        );
    }
}

#[test]
fn error_on_a_horizontal_seam_falls_with_spp() {
    let scene = scene(0.0);
    let (pixels, integrals, jump) = reference(&scene);
    // The set-up: only the seam row is an edge, crossed at 61 %.
    assert!(pixels.iter().all(|&(_, y)| y == SEAM_ROW), "{pixels:?}");
    assert_eq!(pixels.len(), WIDTH as usize);
    let renderer = Renderer::new(&scene, &RenderSettings::for_scene(&scene)).unwrap();
    let s = seam_y(&renderer, 10.5, SEAM_ROW as f64, SEAM_ROW as f64 + 1.0);
    assert!(
        (s - (SEAM_ROW as f64 + SEAM_FRACTION)).abs() < 1e-4,
        "seam at {s}"
    );
    assert!(jump > 0.5, "jump {jump}");
    let errors = errors(&scene, &pixels, &integrals, &SPP);
    assert_falls(&errors, MIN_FACTOR, "horizontal seam");
    // And the error is of the expected size: at most a jump × 1/N.
    for (e, n) in errors.iter().zip(SPP) {
        assert!(*e <= jump / n as f64, "{e} at {n} spp, jump {jump}");
    }
    // The check discriminates: the regular k × k grid of cell centres,
    // averaged here through the same camera rays, does not fall from 4 to
    // 16 spp on this seam (both put 2/4 of the seam row's samples on the
    // wall, against 61 % of its area).
    let grid = |k: u32| -> f64 {
        pixels
            .iter()
            .zip(&integrals)
            .map(|(&(x, y), r)| {
                let cell = |i: u32| (i as f64 + 0.5) / k as f64;
                let sum: f64 = (0..k * k)
                    .map(|i| value(&renderer, x as f64 + cell(i % k), y as f64 + cell(i / k)))
                    .sum();
                (sum / (k * k) as f64 - r).abs()
            })
            .sum::<f64>()
            / pixels.len() as f64
    };
    let (grid4, grid16) = (grid(2), grid(4));
    assert!(grid16 * MIN_FACTOR > grid4, "grid: {grid4} then {grid16}");
    assert!(
        errors[1] * MIN_FACTOR < grid16,
        "{errors:?} against the grid's {grid16}"
    );
}

#[test]
fn error_on_a_slanted_seam_falls_with_spp() {
    // Rolled 7°: the seam drops about twelve rows across the image.
    let scene = scene(7.0);
    let (pixels, integrals, _) = reference(&scene);
    assert!(pixels.len() >= WIDTH as usize, "{}", pixels.len());
    let errors = errors(&scene, &pixels, &integrals, &SPP);
    assert_falls(&errors, MIN_FACTOR, "slanted seam");
}

#[test]
fn images_do_not_depend_on_the_thread_count() {
    let scene = scene(7.0);
    for spp in [1, 5, 16] {
        let one = render_at(&scene, spp, 1);
        let two = render_at(&scene, spp, 2);
        let bits = |image: &Image| -> Vec<u32> {
            image
                .radiance
                .iter()
                .chain(&image.diffuse)
                .chain(&image.specular)
                .flat_map(|p| p.map(f32::to_bits))
                .collect()
        };
        assert_eq!(bits(&one), bits(&two), "{spp} spp");
    }
}

#[test]
fn casting_alone_counts_the_renders_rays_and_hits() {
    let scene = scene(7.0);
    let settings = RenderSettings {
        spp: 5,
        ..RenderSettings::for_scene(&scene)
    };
    let renderer = Renderer::new(&scene, &settings).unwrap();
    let rendered = renderer.render(&|_| {}).unwrap().stats;
    let cast = renderer.cast(&|_| {}).unwrap();
    assert_eq!(cast.rays, u64::from(WIDTH * HEIGHT * 5));
    assert_eq!(cast.rays, rendered.rays);
    assert_eq!(cast.shading_points, rendered.shading_points);
    assert_eq!(cast.evaluations, 0);
    assert_eq!(rendered.evaluations, rendered.shading_points);
}
