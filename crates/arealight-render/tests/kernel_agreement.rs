//! Rendered pixels against direct kernel evaluation.
//!
//! The test traces its own camera rays (pinhole formula written out here),
//! intersects the floor plane analytically, and shades with
//! `arealight::Kernel` directly: radiance = Σ L (k_d R_d D + k_s R_s S)
//! (Tanaka–Takahashi 1991, eq. 9–11). The renderer's image must agree.

use arealight::{Kernel, Method, PolygonLight, ShadingPoint};
use arealight_render::sampling::PixelPattern;
use arealight_render::{render, RenderSettings, Renderer, Scene, Visible};
use glam::DVec3;

const SCENE: &str = r#"
[camera]
position = [0.3, 1.2, 2.5]
look_at = [0.0, 0.0, -0.5]
up = [0.0, 1.0, 0.0]
vertical_fov = 60.0
resolution = [64, 48]

[materials.floor]
diffuse = [0.8, 0.5, 0.3]
specular = [0.9, 0.9, 1.0]
kd = 0.6
ks = 0.4
exponent = 20.0

[[objects]]
type = "quad"
material = "floor"
origin = [-10.0, 0.0, 10.0]
edge_u = [20.0, 0.0, 0.0]
edge_v = [0.0, 0.0, -20.0]

[[lights]]
type = "quad"
radiance = [4.0, 3.0, 2.0]
origin = [-0.5, 1.5, -1.5]
edge_u = [1.0, 0.0, 0.0]
edge_v = [0.0, 0.0, 0.8]

[[lights]]
type = "star"
radiance = [0.5, 1.0, 2.0]
center = [1.0, 1.0, -0.5]
normal = [-0.3, -1.0, 0.1]
points = 5
outer_radius = 0.4
inner_radius = 0.15
"#;

struct Reference {
    eye: DVec3,
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    tan_half: f64,
    lights: Vec<(PolygonLight, DVec3)>,
}

impl Reference {
    fn new(scene: &Scene) -> Self {
        // The camera frame from the file's numbers, independently of the renderer.
        let eye = DVec3::new(0.3, 1.2, 2.5);
        let forward = (DVec3::new(0.0, 0.0, -0.5) - eye).normalize();
        let right = forward.cross(DVec3::Y).normalize();
        let up = right.cross(forward);
        let lights = scene
            .lights
            .iter()
            .map(|l| (l.polygon.clone(), l.radiance))
            .collect();
        Self {
            eye,
            forward,
            right,
            up,
            tan_half: (30.0_f64).to_radians().tan(),
            lights,
        }
    }

    /// The floor point seen through film point (x, y) of a w × h image.
    fn floor_point(&self, x: f64, y: f64, w: u32, h: u32) -> Option<DVec3> {
        let aspect = w as f64 / h as f64;
        let sx = (2.0 * x / w as f64 - 1.0) * aspect * self.tan_half;
        let sy = (1.0 - 2.0 * y / h as f64) * self.tan_half;
        let d = (self.forward + sx * self.right + sy * self.up).normalize();
        let t = -self.eye.y / d.y;
        (t > 0.0).then(|| self.eye + t * d)
    }

    /// (diffuse, specular) radiance at floor point p by the kernel.
    fn shade(&self, kernel: &Kernel, p: DVec3) -> (DVec3, DVec3) {
        let point = ShadingPoint::new(p, DVec3::Y, self.eye - p).unwrap();
        let (rd, rs) = (DVec3::new(0.8, 0.5, 0.3), DVec3::new(0.9, 0.9, 1.0));
        let mut diffuse = DVec3::ZERO;
        let mut specular = DVec3::ZERO;
        for (light, radiance) in &self.lights {
            let s = kernel.shade(light, &point);
            diffuse += *radiance * 0.6 * s.diffuse * rd;
            specular += *radiance * 0.4 * s.specular * rs;
        }
        (diffuse, specular)
    }
}

fn close(a: [f32; 3], b: DVec3, what: &str) {
    for c in 0..3 {
        let (x, y) = (a[c] as f64, b[c]);
        assert!(
            (x - y).abs() <= 2e-5 * y.abs().max(1e-3),
            "{what}: rendered {a:?}, kernel {b}"
        );
    }
}

fn scene() -> Scene {
    Scene::from_toml_str(SCENE, ".", "agreement.toml").unwrap()
}

#[test]
fn one_sample_pixels_equal_the_kernel_at_the_pixel_centre() {
    let scene = scene();
    let reference = Reference::new(&scene);
    let kernel = Kernel::new(20.0, Method::default()).unwrap();
    let settings = RenderSettings::for_scene(&scene);
    let image = render(&scene, &settings, &|_| {}).unwrap().image;
    let renderer = Renderer::new(&scene, &settings).unwrap();
    let mut checked = 0;
    for y in (0..48).step_by(3) {
        for x in (0..64).step_by(3) {
            let Some(p) = reference.floor_point(x as f64 + 0.5, y as f64 + 0.5, 64, 48) else {
                continue;
            };
            // Skip pixels whose ray meets a light before the floor.
            if !matches!(
                renderer.trace(x as f64 + 0.5, y as f64 + 0.5),
                Visible::Surface(_)
            ) {
                continue;
            }
            let (diffuse, specular) = reference.shade(&kernel, p);
            let i = image.index(x, y);
            close(image.diffuse[i], diffuse, "diffuse");
            close(image.specular[i], specular, "specular");
            close(image.radiance[i], diffuse + specular, "radiance");
            checked += 1;
        }
    }
    assert!(checked > 250, "only {checked} floor pixels checked");
}

#[test]
fn four_samples_average_the_kernel_at_the_pixels_pattern() {
    let scene = scene();
    let reference = Reference::new(&scene);
    let kernel = Kernel::new(20.0, Method::default()).unwrap();
    let settings = RenderSettings {
        spp: 4,
        width: 32,
        height: 24,
        ..RenderSettings::for_scene(&scene)
    };
    let image = render(&scene, &settings, &|_| {}).unwrap().image;
    for (x, y) in [(3u32, 20u32), (16, 18), (28, 22), (10, 12)] {
        let mut sum = DVec3::ZERO;
        // The pixel's own samples (a scrambled Sobol' net: one sample per
        // quadrant).
        let pattern = PixelPattern::new(x, y, 4);
        let mut quadrants: Vec<(bool, bool)> = Vec::new();
        for o in pattern.offsets() {
            quadrants.push((o.x < 0.5, o.y < 0.5));
            let p = reference
                .floor_point(x as f64 + o.x, y as f64 + o.y, 32, 24)
                .unwrap();
            let (d, s) = reference.shade(&kernel, p);
            sum += d + s;
        }
        quadrants.sort();
        quadrants.dedup();
        assert_eq!(quadrants.len(), 4, "pixel ({x}, {y})");
        close(
            image.radiance[image.index(x, y)],
            sum / 4.0,
            "4-sample mean",
        );
    }
}

#[test]
fn visible_lights_show_their_radiance_from_the_front_only() {
    // Looking up at the quad light from below (its front) and down on it
    // from above (its back).
    let from = |y: f64| {
        let text = SCENE
            .replace(
                "position = [0.3, 1.2, 2.5]",
                &format!("position = [0.0, {y}, -1.1]"),
            )
            .replace("look_at = [0.0, 0.0, -0.5]", "look_at = [0.0, 1.5, -1.1]")
            .replace("up = [0.0, 1.0, 0.0]", "up = [0.0, 0.0, -1.0]");
        let scene = Scene::from_toml_str(&text, ".", "lights.toml").unwrap();
        let image = render(&scene, &RenderSettings::for_scene(&scene), &|_| {})
            .unwrap()
            .image;
        image.radiance[image.index(32, 24)]
    };
    assert_eq!(from(0.5), [4.0, 3.0, 2.0]);
    assert_eq!(from(2.5), [0.0, 0.0, 0.0]);
}

#[test]
fn images_are_bit_identical_for_any_thread_count() {
    let scene = scene();
    let base = RenderSettings {
        spp: 3,
        ..RenderSettings::for_scene(&scene)
    };
    let one = render(&scene, &RenderSettings { threads: 1, ..base }, &|_| {}).unwrap();
    let two = render(&scene, &RenderSettings { threads: 2, ..base }, &|_| {}).unwrap();
    let five = render(&scene, &RenderSettings { threads: 5, ..base }, &|_| {}).unwrap();
    let bits = |r: &arealight_render::Rendering| -> Vec<u32> {
        r.image
            .radiance
            .iter()
            .flatten()
            .map(|v| v.to_bits())
            .collect()
    };
    assert_eq!(bits(&one), bits(&two));
    assert_eq!(bits(&one), bits(&five));
    assert_eq!(one.stats, two.stats);
}

#[test]
fn diffuse_only_materials_match_the_kernel_diffuse_factor() {
    let text = SCENE.replace("kd = 0.6\nks = 0.4", "kd = 1.0");
    let scene = Scene::from_toml_str(&text, ".", "diffuse.toml").unwrap();
    let reference = Reference::new(&scene);
    let kernel = Kernel::new(1.0, Method::default()).unwrap();
    let image = render(&scene, &RenderSettings::for_scene(&scene), &|_| {})
        .unwrap()
        .image;
    for (x, y) in [(5u32, 40u32), (32, 30), (60, 44)] {
        let p = reference
            .floor_point(x as f64 + 0.5, y as f64 + 0.5, 64, 48)
            .unwrap();
        let point = ShadingPoint::new(p, DVec3::Y, reference.eye - p).unwrap();
        let expected: DVec3 = reference
            .lights
            .iter()
            .map(|(light, l)| *l * kernel.shade(light, &point).diffuse * DVec3::new(0.8, 0.5, 0.3))
            .sum();
        let i = image.index(x, y);
        close(image.radiance[i], expected, "diffuse-only");
        assert_eq!(image.specular[i], [0.0; 3]);
    }
}

#[test]
fn sampling_baselines_also_approximate_d_on_diffuse_only_materials() {
    // Points and Monte Carlo replace the light for D as well as S, so a
    // diffuse-only material must not fall back to Lambert's closed form.
    let text = SCENE.replace("kd = 0.6\nks = 0.4", "kd = 1.0");
    let scene = Scene::from_toml_str(&text, ".", "diffuse.toml").unwrap();
    let reference = Reference::new(&scene);
    let method = Method::Points { count: 4 };
    let kernel = Kernel::new(1.0, method).unwrap();
    let mut settings = RenderSettings::for_scene(&scene);
    settings.method = method;
    let image = render(&scene, &settings, &|_| {}).unwrap().image;
    let (x, y) = (32u32, 30u32);
    let p = reference
        .floor_point(x as f64 + 0.5, y as f64 + 0.5, 64, 48)
        .unwrap();
    let point = ShadingPoint::new(p, DVec3::Y, reference.eye - p).unwrap();
    let shade = |d: &dyn Fn(&arealight::PolygonLight) -> f64| -> DVec3 {
        reference
            .lights
            .iter()
            .map(|(light, l)| *l * d(light) * DVec3::new(0.8, 0.5, 0.3))
            .sum()
    };
    let points = shade(&|light| kernel.shade(light, &point).diffuse);
    let lambert = shade(&|light| arealight::diffuse(light, &point));
    assert!(
        (points - lambert).length() > 1e-6,
        "4 points should differ from Lambert"
    );
    close(
        image.radiance[image.index(x, y)],
        points,
        "points:4 diffuse-only",
    );
}
