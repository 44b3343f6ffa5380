//! Tanaka–Takahashi 1991, §4, Fig. 5(a) → Fig. 6(a): moving the viewpoint
//! left moves the highlight on the floor but not the diffusely lit region.
//! Checked on the geometry (world positions on the floor), not on images.

use arealight_render::paper;
use arealight_render::{render, RenderSettings, Renderer, Scene, SurfacePoint, Visible};
use glam::DVec3;

fn load(name: &str) -> Scene {
    paper::find(name).unwrap().load().unwrap()
}

fn floor_mesh(scene: &Scene) -> usize {
    scene.meshes.iter().position(|m| m.name == "floor").unwrap()
}

/// The point where the mirror ray from the eye to the light's centre
/// meets the floor y = 0: the centre of the ideal highlight.
fn mirror_point(eye: DVec3, light_centre: DVec3) -> DVec3 {
    let image = DVec3::new(light_centre.x, -light_centre.y, light_centre.z);
    let t = eye.y / (eye.y - image.y);
    eye + t * (image - eye)
}

fn light_centre(scene: &Scene) -> DVec3 {
    let v = scene.lights[0].polygon.vertices();
    v.iter().copied().sum::<DVec3>() / v.len() as f64
}

/// A world-space grid over the floor.
fn floor_grid() -> Vec<DVec3> {
    let mut points = Vec::new();
    for i in 0..=80 {
        for k in 0..=190 {
            points.push(DVec3::new(
                -2.0 + 4.0 * i as f64 / 80.0,
                0.0,
                1.5 - 9.5 * k as f64 / 190.0,
            ));
        }
    }
    points
}

fn floor_point(scene: &Scene, position: DVec3) -> SurfacePoint {
    let mesh = floor_mesh(scene);
    SurfacePoint {
        position,
        normal: DVec3::Y,
        geometric_normal: DVec3::Y,
        mesh,
        material: scene.meshes[mesh].material,
        triangle: 0,
    }
}

#[test]
fn diffuse_field_on_the_floor_is_the_same_from_both_viewpoints() {
    let (a, b) = (load("fig5a"), load("fig6a"));
    assert!((a.camera.position() - b.camera.position()).length() > 1.0);
    let settings = RenderSettings::for_scene(&a);
    let (ra, rb) = (
        Renderer::new(&a, &settings).unwrap(),
        Renderer::new(&b, &settings).unwrap(),
    );
    let mut lit = 0;
    for p in floor_grid() {
        let (da, db) = (
            ra.shade(&floor_point(&a, p)).diffuse,
            rb.shade(&floor_point(&b, p)).diffuse,
        );
        assert_eq!(da, db, "diffuse radiance at {p} depends on the viewpoint");
        lit += usize::from(da.x > 0.0);
    }
    assert!(lit > 1000);
}

#[test]
fn highlight_moves_with_the_viewpoint_as_mirror_geometry_predicts() {
    let mut peaks = Vec::new();
    for name in ["fig5a", "fig6a"] {
        let scene = load(name);
        let renderer = Renderer::new(&scene, &RenderSettings::for_scene(&scene)).unwrap();
        let peak = floor_grid()
            .into_iter()
            .map(|p| (p, renderer.shade(&floor_point(&scene, p)).specular.x))
            .fold(
                (DVec3::ZERO, f64::MIN),
                |best, c| if c.1 > best.1 { c } else { best },
            )
            .0;
        let expected = mirror_point(scene.camera.position(), light_centre(&scene));
        // The lobe is broad, so its peak sits near (not at) the mirror point.
        assert!(
            (peak - expected).length() < 0.35,
            "{name}: highlight at {peak}, mirror point {expected}"
        );
        peaks.push(peak);
    }
    // Moving the eye 1.2 to the left moves the highlight left by
    // 1.2 (1 − t), t = h_eye / (h_eye + h_light) ≈ 0.35: about 0.78.
    let shift = peaks[1].x - peaks[0].x;
    assert!(shift < -0.5, "highlight moved by {shift} in x");
}

/// The same claims on the rendered images: trace each pixel to its floor
/// point and compare where the brightest diffuse and specular pixels are.
#[test]
fn rendered_images_show_the_same_lit_region_and_a_moved_highlight() {
    let mut diffuse_peaks = Vec::new();
    let mut specular_peaks = Vec::new();
    for name in ["fig5a", "fig6a"] {
        let scene = load(name);
        let settings = RenderSettings {
            width: 128,
            height: 96,
            ..RenderSettings::for_scene(&scene)
        };
        let image = render(&scene, &settings, &|_| {}).unwrap().image;
        let renderer = Renderer::new(&scene, &settings).unwrap();
        let floor = floor_mesh(&scene);
        let mut best_d = (DVec3::ZERO, f32::MIN);
        let mut best_s = (DVec3::ZERO, f32::MIN);
        for y in 0..96 {
            for x in 0..128 {
                let Visible::Surface(p) = renderer.trace(x as f64 + 0.5, y as f64 + 0.5) else {
                    continue;
                };
                if p.mesh != floor {
                    continue;
                }
                let i = image.index(x, y);
                if image.diffuse[i][0] > best_d.1 {
                    best_d = (p.position, image.diffuse[i][0]);
                }
                if image.specular[i][0] > best_s.1 {
                    best_s = (p.position, image.specular[i][0]);
                }
            }
        }
        // D on a floor parallel to a symmetric light peaks right below it.
        let below = light_centre(&scene) * DVec3::new(1.0, 0.0, 1.0);
        assert!(
            (best_d.0 - below).length() < 0.3,
            "{name}: brightest diffuse at {}",
            best_d.0
        );
        diffuse_peaks.push(best_d.0);
        specular_peaks.push(best_s.0);
    }
    assert!((diffuse_peaks[0] - diffuse_peaks[1]).length() < 0.3);
    assert!(
        specular_peaks[1].x - specular_peaks[0].x < -0.5,
        "{specular_peaks:?}"
    );
}
