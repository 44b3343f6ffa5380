//! Shadows in the renderer: exact shadows against shadow rays at random
//! points of the shadowed scenes, determinism, and bad input.

mod common;

use std::path::Path;

use arealight::Method;
use arealight_render::paper;
use arealight_render::{
    render, RenderError, RenderSettings, Renderer, Scene, ShadowMode, SurfacePoint, Visible,
};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

const MINIMAL: &str = include_str!("data/minimal.toml");

/// Surface points seen through random film positions.
fn random_points(renderer: &Renderer, scene: &Scene, count: usize, seed: u64) -> Vec<SurfacePoint> {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let (w, h) = (
        scene.resolution.width as f64,
        scene.resolution.height as f64,
    );
    let mut points = Vec::new();
    while points.len() < count {
        if let Visible::Surface(p) = renderer.trace(rng.gen::<f64>() * w, rng.gen::<f64>() * h) {
            points.push(p);
        }
    }
    points
}

#[test]
fn exact_shadows_agree_with_many_shadow_rays_at_random_points() {
    // D and S over the visible part of each light (Tanaka & Takahashi 1997)
    // against the shadow-ray estimator with 32 independent batches of 256
    // samples: within 5 standard errors of the batch mean.
    let mut compared = 0;
    let mut shadowed = 0;
    for (name, count) in [("room-shadows", 100), ("fig9-shadows", 100)] {
        let scene = paper::find(name).unwrap().load().unwrap();
        let common::ShadowRenderers {
            exact,
            unshadowed,
            batches,
        } = common::ShadowRenderers::new(&scene);
        // Random points, kept so that at least half of them are shadowed
        // from some light: the penumbrae are what is tested.
        let in_shadow = |p: &SurfacePoint| {
            (0..scene.lights.len()).any(|l| {
                exact.light_factors(p, l).unwrap().diffuse
                    < unshadowed.light_factors(p, l).unwrap().diffuse - 1e-9
            })
        };
        let candidates = random_points(&exact, &scene, 40 * count, 7);
        let (dark, lit): (Vec<_>, Vec<_>) = candidates.into_iter().partition(in_shadow);
        let points: Vec<_> = dark
            .into_iter()
            .take(count / 2)
            .chain(lit.into_iter().take(count / 2))
            .collect();
        assert_eq!(points.len(), count, "{name}: too few shadowed points");
        for point in points {
            for light in 0..scene.lights.len() {
                let want = exact.light_factors(&point, light).unwrap();
                let free = unshadowed.light_factors(&point, light).unwrap();
                if want.diffuse < free.diffuse - 1e-9 {
                    shadowed += 1;
                }
                let estimates: Vec<_> = batches
                    .iter()
                    .map(|r| r.light_factors(&point, light).unwrap())
                    .collect();
                common::assert_within_five_standard_errors(
                    want,
                    &estimates,
                    1e-9,
                    &format!("{name}, light {light}, P = {:?}", point.position),
                );
                compared += 1;
            }
        }
    }
    assert!(compared >= 200);
    // The comparison means something: many of the pairs are in shadow.
    assert!(shadowed >= 100, "only {shadowed} shadowed pairs");
}

#[test]
fn ratio_estimator_is_exact_where_unshadowed_and_close_in_penumbrae() {
    let scene = paper::find("room-shadows").unwrap().load().unwrap();
    let settings = RenderSettings::for_scene(&scene);
    let exact = Renderer::new(&scene, &settings).unwrap();
    let ratio = Renderer::new(
        &scene,
        &RenderSettings {
            shadows: ShadowMode::Ratio {
                samples: 1024,
                seed: 1,
            },
            ..settings
        },
    )
    .unwrap();
    let unshadowed = Renderer::new(
        &scene,
        &RenderSettings {
            shadows: ShadowMode::None,
            ..settings
        },
    )
    .unwrap();
    for point in random_points(&exact, &scene, 60, 3) {
        let (e, r, u) = (
            exact.light_factors(&point, 0).unwrap(),
            ratio.light_factors(&point, 0).unwrap(),
            unshadowed.light_factors(&point, 0).unwrap(),
        );
        if e == u {
            // Nothing hides the light: every shadow ray gets through.
            assert_eq!(r.diffuse, u.diffuse);
        }
        assert!((r.diffuse - e.diffuse).abs() < 0.05 * u.diffuse + 1e-12);
    }
}

#[test]
fn tiled_exact_render_equals_shading_each_pixel_alone() {
    // With exact shadows, render() lets a tile's shared candidate query
    // stand in for the per-point queries it shows to be empty; pixel()
    // queries every point on its own. The images must agree bit for bit,
    // in lit tiles, penumbrae, and tiles cut by the image's edge.
    for (name, width, height, spp) in [("fig9-shadows", 61, 45, 1), ("room-shadows", 40, 30, 2)] {
        let scene = paper::find(name).unwrap().load().unwrap();
        let settings = RenderSettings {
            width,
            height,
            spp,
            shadows: ShadowMode::Exact,
            ..RenderSettings::for_scene(&scene)
        };
        let tiled = assert_tiles_equal_pixels_alone(&scene, &settings, name);
        assert!(
            tiled.shadowed > 20,
            "{name}: only {} shadowed pixels",
            tiled.shadowed
        );
        assert!(tiled.booleans > 0, "{name}: no penumbra");
    }
}

/// What [`assert_tiles_equal_pixels_alone`] counted.
struct Tiled {
    /// Pixels shaded alone that needed a boolean or were wholly hidden.
    shadowed: u64,
    /// Booleans of the tiled render.
    booleans: u64,
}

/// Renders `scene` with `settings` (exact shadows) and asserts that every
/// pixel of the tiled image equals, bit for bit, the pixel shaded alone.
fn assert_tiles_equal_pixels_alone(scene: &Scene, settings: &RenderSettings, name: &str) -> Tiled {
    let renderer = Renderer::new(scene, settings).unwrap();
    let rendering = renderer.render(&|_| {}).unwrap();
    let image = &rendering.image;
    let mut shadowed = 0;
    for y in 0..settings.height {
        for x in 0..settings.width {
            let alone = renderer.pixel(x, y);
            let total = alone.radiance.total();
            let want = [total.x as f32, total.y as f32, total.z as f32];
            assert_eq!(
                image.radiance[image.index(x, y)],
                want,
                "{name}: pixel ({x}, {y})"
            );
            shadowed += u64::from(alone.stats.booleans + alone.stats.covered > 0);
        }
    }
    Tiled {
        shadowed,
        booleans: rendering.stats.booleans,
    }
}

/// Scenes with a quad in the light's plane sharing an edge with the
/// light, and a box that shadows the wall. Pixels seeing that quad lie in
/// the light's plane up to rounding; in a tile they made the shared volume
/// a sliver that missed the box. Found by a randomised comparison of
/// tiled renders against pixels shaded alone.
const LIGHT_PLANE_NEIGHBOURS: [&str; 2] = [
    r#"[camera]
position = [-0.5, 2.2, 3.8]
look_at = [0.0, 0.8, -1.25]
up = [0.0, 1.0, 0.0]
vertical_fov = 60.0
resolution = [28, 28]

[materials.grey]
diffuse = [0.5, 0.5, 0.5]

[[objects]]
type = "quad"
material = "grey"
origin = [-2.0, 0.0, -3.0]
edge_u = [4.0, 0.0, 0.0]
edge_v = [0.0, 3.0, 0.0]

[[objects]]
type = "quad"
material = "grey"
origin = [0.25, 1.25, -2.25]
edge_u = [0.5, -0.5, 0.0]
edge_v = [0.0, -0.5, 0.75]

[[objects]]
type = "box"
material = "grey"
min = [-1.25, 0.0, -3.0]
max = [-0.75, 1.0, -2.5]

[[lights]]
type = "quad"
radiance = [5.0, 5.0, 5.0]
origin = [-0.25, 1.75, -2.25]
edge_u = [0.5, -0.5, 0.0]
edge_v = [0.0, -0.5, 0.75]
"#,
    r#"[camera]
position = [-0.75, 1.6, 4.0]
look_at = [0.0, 0.2, -1.75]
up = [0.0, 1.0, 0.0]
vertical_fov = 55.0
resolution = [28, 33]

[materials.grey]
diffuse = [0.5, 0.5, 0.5]

[[objects]]
type = "quad"
material = "grey"
origin = [-2.0, 0.0, -3.0]
edge_u = [4.0, 0.0, 0.0]
edge_v = [0.0, 3.0, 0.0]

[[objects]]
type = "quad"
material = "grey"
origin = [0.75, 3.0, -1.5]
edge_u = [0.5, 0.5, 0.0]
edge_v = [0.0, -0.75, 0.5]

[[objects]]
type = "box"
material = "grey"
min = [0.05, 2.2, -1.7]
max = [0.45, 2.6, -1.3]

[[lights]]
type = "quad"
radiance = [5.0, 5.0, 5.0]
origin = [0.25, 2.5, -1.5]
edge_u = [0.5, 0.5, 0.0]
edge_v = [0.0, -0.75, 0.5]
"#,
];

#[test]
fn tiles_agree_with_pixels_alone_next_to_a_quad_in_the_lights_plane() {
    for (i, text) in LIGHT_PLANE_NEIGHBOURS.iter().enumerate() {
        let scene = load(text).unwrap();
        let settings = RenderSettings {
            spp: 1,
            shadows: ShadowMode::Exact,
            ..RenderSettings::for_scene(&scene)
        };
        let tiled = assert_tiles_equal_pixels_alone(&scene, &settings, &format!("scene {i}"));
        // The box's shadow on the wall is there.
        assert!(tiled.shadowed > 0, "scene {i}: no shadow");
    }
}

/// How many pixels of [`assert_every_pixel_agrees_with_rays`] were fully
/// lit by light 0 and how many were partly or wholly hidden from it.
struct Agreement {
    lit: u32,
    hidden: u32,
}

/// Checks that at every pixel centre of `scene` (light 0) the exact D and S
/// lie within 5 standard errors of 32 batches of 256 shadow rays.
fn assert_every_pixel_agrees_with_rays(scene: &Scene) -> Agreement {
    let common::ShadowRenderers {
        exact,
        unshadowed,
        batches,
    } = common::ShadowRenderers::new(scene);
    let mut agreement = Agreement { lit: 0, hidden: 0 };
    for y in 0..scene.resolution.height {
        for x in 0..scene.resolution.width {
            let Visible::Surface(point) = exact.trace(x as f64 + 0.5, y as f64 + 0.5) else {
                continue;
            };
            let want = exact.light_factors(&point, 0).unwrap();
            let free = unshadowed.light_factors(&point, 0).unwrap();
            agreement.lit += u32::from(free.diffuse > 0.0 && want.diffuse == free.diffuse);
            agreement.hidden += u32::from(want.diffuse < free.diffuse - 1e-9);
            let estimates: Vec<_> = batches
                .iter()
                .map(|r| r.light_factors(&point, 0).unwrap())
                .collect();
            common::assert_within_five_standard_errors(
                want,
                &estimates,
                1e-9,
                &format!("pixel ({x}, {y}), P = {:?}", point.position),
            );
        }
    }
    agreement
}

/// A room 4 × 3 × 4 with a box on its floor and a quad light set into its
/// ceiling (in the ceiling's plane, overlapping it), every point moved by
/// `shift`.
fn room_with_a_ceiling_light(shift: [f64; 3]) -> Scene {
    let at =
        |x: f64, y: f64, z: f64| format!("[{}, {}, {}]", x + shift[0], y + shift[1], z + shift[2]);
    let quad = |origin: String, u: &str, v: &str| {
        format!(
            "[[objects]]\ntype = \"quad\"\nmaterial = \"grey\"\norigin = {origin}\n\
             edge_u = {u}\nedge_v = {v}\n\n"
        )
    };
    let mut text = format!(
        "[camera]\nposition = {}\nlook_at = {}\nup = [0.0, 1.0, 0.0]\nvertical_fov = 70.0\n\
         resolution = [12, 9]\n\n[render]\nshadows = \"exact\"\n\n\
         [materials.grey]\ndiffuse = [0.6, 0.6, 0.6]\nspecular = [1.0, 1.0, 1.0]\n\
         kd = 0.7\nks = 0.3\nexponent = 10.0\n\n",
        at(0.0, 1.5, 1.9),
        at(0.0, 1.2, -2.0)
    );
    // Floor, ceiling (facing down), back and side walls.
    text += &quad(at(-2.0, 0.0, 2.0), "[4.0, 0.0, 0.0]", "[0.0, 0.0, -4.0]");
    text += &quad(at(-2.0, 3.0, -2.0), "[4.0, 0.0, 0.0]", "[0.0, 0.0, 4.0]");
    text += &quad(at(-2.0, 0.0, -2.0), "[4.0, 0.0, 0.0]", "[0.0, 3.0, 0.0]");
    text += &quad(at(-2.0, 0.0, 2.0), "[0.0, 0.0, -4.0]", "[0.0, 3.0, 0.0]");
    text += &quad(at(2.0, 0.0, -2.0), "[0.0, 0.0, 4.0]", "[0.0, 3.0, 0.0]");
    text += &format!(
        "[[objects]]\ntype = \"box\"\nmaterial = \"grey\"\nmin = {}\nmax = {}\n\n\
         [[lights]]\ntype = \"quad\"\nradiance = [5.0, 5.0, 5.0]\norigin = {}\n\
         edge_u = [1.0, 0.0, 0.0]\nedge_v = [0.0, 0.0, 1.0]\n",
        at(-0.4, 0.0, -0.9),
        at(0.4, 0.9, -0.1),
        at(-0.5, 3.0, -1.5)
    );
    Scene::from_toml_str(
        &text,
        Path::new(env!("CARGO_TARGET_TMPDIR")),
        "ceiling.toml",
    )
    .unwrap()
}

#[test]
fn a_ceiling_around_its_light_does_not_shadow_it_far_from_the_origin() {
    // The ceiling lies in the light's plane: exact shadows drop it, and
    // shadow rays must stop short of it too. Near the origin and 2000 to
    // 4000 room sizes away, where f32 rounds the ceiling off the light's
    // plane by ~1e-4 (before the rays' end window grew with the
    // coordinates, the shifted room's rays were blocked by the ceiling at
    // most pixels), every pixel's exact D and S lie within 5 standard
    // errors of the shadow rays', and most of the room is lit.
    for shift in [[0.0, 0.0, 0.0], [3000.3, 2000.7, -4000.1]] {
        let scene = room_with_a_ceiling_light(shift);
        let agreement = assert_every_pixel_agrees_with_rays(&scene);
        assert!(
            agreement.lit > 40,
            "{shift:?}: {} pixels fully lit",
            agreement.lit
        );
        assert!(
            agreement.hidden > 3,
            "{shift:?}: {} pixels in shadow",
            agreement.hidden
        );
    }
}

#[test]
fn coincident_surfaces_do_not_shadow_each_other() {
    // The floor given twice (at height 1, where f32 hit points carry
    // rounding), a box standing on it (its bottom face in the
    // floor's plane) and a second box standing on the first (sharing part
    // of a face). The f32 hit point falls a hair behind the other copy of
    // its surface about half the time; there the exact shadow was the
    // whole light, while shadow rays, which skip hits closer than 1e-6 of
    // the scene, saw it. Triangles parallel to the receiver whose plane
    // passes that close are passed over in the same way.
    let scene = Scene::from_toml_str(
        r#"
[camera]
position = [0.0, 3.0, 3.0]
look_at = [0.0, 1.3, -1.0]
up = [0.0, 1.0, 0.0]
vertical_fov = 50.0
resolution = [32, 24]

[materials.grey]
diffuse = [0.5, 0.5, 0.5]
specular = [1.0, 1.0, 1.0]
kd = 0.5
ks = 0.5
exponent = 8.0

[[objects]]
type = "quad"
material = "grey"
origin = [-2.0, 1.0, 1.0]
edge_u = [4.0, 0.0, 0.0]
edge_v = [0.0, 0.0, -4.0]

[[objects]]
type = "quad"
material = "grey"
origin = [-2.0, 1.0, 1.0]
edge_u = [4.0, 0.0, 0.0]
edge_v = [0.0, 0.0, -4.0]

[[objects]]
type = "box"
material = "grey"
min = [-0.6, 1.0, -1.4]
max = [0.2, 1.5, -0.6]

[[objects]]
type = "box"
material = "grey"
min = [-0.4, 1.5, -1.2]
max = [0.0, 1.8, -0.8]

[[lights]]
type = "quad"
radiance = [5.0, 5.0, 5.0]
origin = [-0.2, 3.0, -1.5]
edge_u = [1.0, 0.0, 0.0]
edge_v = [0.0, 0.0, 1.0]
"#,
        Path::new("."),
        "coincident.toml",
    )
    .unwrap();
    let Agreement { lit, hidden } = assert_every_pixel_agrees_with_rays(&scene);
    // The boxes do cast shadows, and most of the floor is lit.
    assert!(hidden > 0 && lit > 200, "{hidden} shadowed, {lit} lit");
    // Tiles pass the same triangles over.
    let settings = RenderSettings {
        spp: 1,
        shadows: ShadowMode::Exact,
        ..RenderSettings::for_scene(&scene)
    };
    assert_tiles_equal_pixels_alone(&scene, &settings, "coincident");
}

#[test]
fn a_smooth_closed_mesh_hides_what_lies_behind_its_own_faces() {
    // A cube with corner normals (interpolated): near an edge the shading
    // normal's horizon lets in light from behind the face's own plane,
    // which the cube's far faces hide (the rays agree). Culling the back
    // faces of the receiver's own solid let that light through: found by a
    // randomised comparison against shadow rays.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let mut obj = String::new();
    for k in 0..8 {
        let (x, y, z) = (k & 1, (k >> 1) & 1, (k >> 2) & 1);
        obj += &format!(
            "v {x} {y} {z}\nvn {} {} {}\n",
            2 * x - 1,
            2 * y - 1,
            2 * z - 1
        );
    }
    for face in [
        "1 3 4 2", "5 6 8 7", "1 2 6 5", "3 7 8 4", "1 5 7 3", "2 4 8 6",
    ] {
        let corners: Vec<String> = face.split(' ').map(|i| format!("{i}//{i}")).collect();
        obj += &format!("f {}\n", corners.join(" "));
    }
    std::fs::write(dir.join("smooth-cube.obj"), obj).unwrap();
    let scene = Scene::from_toml_str(
        r#"
[camera]
position = [0.0, 1.5, 3.0]
look_at = [0.0, 0.5, -1.0]
up = [0.0, 1.0, 0.0]
vertical_fov = 50.0
resolution = [32, 24]

[materials.grey]
diffuse = [0.5, 0.5, 0.5]
specular = [1.0, 1.0, 1.0]
kd = 0.5
ks = 0.5
exponent = 8.0

[[objects]]
type = "mesh"
material = "grey"
file = "smooth-cube.obj"
smooth = true
scale = 0.75
translate = [-0.375, 0.0, -1.5]

[[lights]]
type = "quad"
radiance = [5.0, 5.0, 5.0]
origin = [-0.5, 2.0, -1.5]
edge_u = [1.0, 0.0, 0.0]
edge_v = [0.0, 0.0, 1.0]
"#,
        dir,
        "smooth-cube.toml",
    )
    .unwrap();
    let Agreement { hidden, .. } = assert_every_pixel_agrees_with_rays(&scene);
    // Some points do see the light partly through the cube's own body.
    assert!(hidden > 0);
}

#[test]
fn culling_the_back_faces_of_closed_meshes_changes_no_shading() {
    // The renderer culls back faces of solids (the room's box) for points
    // outside them; the library's shade_occluded gets every triangle of
    // the scene, both sides, and culls nothing. Tanaka & Takahashi 1997:
    // D and S over the uncovered part of the light.
    let scene = paper::find("room-shadows").unwrap().load().unwrap();
    let settings = RenderSettings {
        method: Method::Exact,
        ..RenderSettings::for_scene(&scene)
    };
    let renderer = Renderer::new(&scene, &settings).unwrap();
    let unshadowed = Renderer::new(
        &scene,
        &RenderSettings {
            shadows: ShadowMode::None,
            ..settings
        },
    )
    .unwrap();
    // Points of the penumbrae and umbrae first (half), then others.
    let dark = |p: &SurfacePoint| {
        (0..scene.lights.len()).any(|l| {
            renderer.light_factors(p, l).unwrap().diffuse
                < unshadowed.light_factors(p, l).unwrap().diffuse - 1e-9
        })
    };
    let (shade, light): (Vec<_>, Vec<_>) = random_points(&renderer, &scene, 3000, 5)
        .into_iter()
        .partition(dark);
    let points: Vec<_> = shade
        .into_iter()
        .take(60)
        .chain(light.into_iter().take(40))
        .collect();
    let mut shadowed = 0;
    for point in points {
        // Every triangle but the receiver's own (which never shadows it).
        let triangles: Vec<[arealight::DVec3; 3]> = scene
            .meshes
            .iter()
            .enumerate()
            .flat_map(|(mesh, m)| {
                m.triangles
                    .iter()
                    .enumerate()
                    .filter(move |&(t, _)| (mesh, t) != (point.mesh, point.triangle))
                    .map(|(_, t)| t.map(|i| m.positions[i as usize]))
            })
            .collect();
        let material = &scene.materials[point.material];
        let kernel = arealight::Kernel::new(material.exponent, Method::Exact).unwrap();
        let view = scene.camera.position() - point.position;
        let p = arealight::ShadingPoint::new(point.position, point.normal, view).unwrap();
        for (l, light) in scene.lights.iter().enumerate() {
            let culled = renderer.light_factors(&point, l).unwrap();
            let all = kernel
                .shade_occluded(&light.polygon, &p, &triangles)
                .unwrap();
            let free = kernel.shade(&light.polygon, &p);
            shadowed += usize::from(all.diffuse < free.diffuse - 1e-9);
            for (what, x, y) in [
                ("D", culled.diffuse, all.diffuse),
                ("S", culled.specular, all.specular),
            ] {
                assert!(
                    (x - y).abs() <= 1e-9 * (1.0 + y.abs()),
                    "light {l}, P = {:?}: {what} culled {x}, every triangle {y}",
                    point.position
                );
            }
        }
    }
    assert!(shadowed >= 50, "only {shadowed} shadowed pairs");
}

#[test]
fn shadowed_images_do_not_depend_on_the_thread_count() {
    let scene = paper::find("room-shadows").unwrap().load().unwrap();
    for shadows in [
        ShadowMode::Exact,
        ShadowMode::Rays {
            samples: 4,
            seed: 0,
        },
    ] {
        let base = RenderSettings {
            width: 48,
            height: 36,
            shadows,
            ..RenderSettings::for_scene(&scene)
        };
        let one = render(&scene, &RenderSettings { threads: 1, ..base }, &|_| {}).unwrap();
        let two = render(&scene, &RenderSettings { threads: 2, ..base }, &|_| {}).unwrap();
        assert_eq!(one.image, two.image, "{shadows}");
    }
}

#[test]
fn a_box_on_the_floor_darkens_the_floor_beside_it() {
    // The exact-shadow render against the unshadowed one: the shadowed image
    // is nowhere brighter and somewhere much darker.
    let scene = paper::find("room-shadows").unwrap().load().unwrap();
    let settings = RenderSettings {
        width: 64,
        height: 48,
        ..RenderSettings::for_scene(&scene)
    };
    let lit = render(
        &scene,
        &RenderSettings {
            shadows: ShadowMode::None,
            ..settings
        },
        &|_| {},
    )
    .unwrap();
    let shadowed = render(&scene, &settings, &|_| {}).unwrap();
    let mut darker = 0;
    for (a, b) in lit.image.radiance.iter().zip(&shadowed.image.radiance) {
        for c in 0..3 {
            assert!(
                b[c] <= a[c] * (1.0 + 1e-6) + 1e-7,
                "{b:?} brighter than {a:?}"
            );
        }
        if b[1] < 0.5 * a[1] {
            darker += 1;
        }
    }
    assert!(darker > 10, "{darker} pixels in shadow");
    assert!(shadowed.stats.booleans > 0);
}

fn load(text: &str) -> Result<Scene, arealight_render::SceneError> {
    Scene::from_toml_str(text, Path::new(env!("CARGO_TARGET_TMPDIR")), "bad.toml")
}

#[test]
fn bad_shadow_modes_name_the_field_and_line() {
    for (mode, words) in [
        ("rays:0", "at least 1"),
        ("ratio:0", "at least 1"),
        ("soft", "unknown shadow mode `soft`"),
        ("rays:many", "positive integer"),
    ] {
        let text = MINIMAL.replace(
            "[materials.grey]",
            &format!("[render]\nshadows = \"{mode}\"\n\n[materials.grey]"),
        );
        let message = load(&text).unwrap_err().to_string();
        assert!(message.starts_with("bad.toml:8:"), "{message}");
        assert!(message.contains("render.shadows"), "{message}");
        assert!(message.contains(words), "{message}");
    }
}

#[test]
fn a_mesh_that_cannot_be_welded_is_an_error_only_with_shadows() {
    // Two corners 5e-7 apart in a mesh 1000 wide: a valid (thin) triangle
    // that welding merges.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    std::fs::write(
        dir.join("sliver.obj"),
        "v 0 0 0\nv 1000 0 0\nv 0 0.0000005 0\nf 1 2 3\n",
    )
    .unwrap();
    let text = MINIMAL.replace(
        "[[lights]]",
        "[[objects]]\nname = \"sliver\"\ntype = \"mesh\"\nmaterial = \"grey\"\n\
         file = \"sliver.obj\"\n\n[[lights]]",
    );
    let scene = load(&text).unwrap();
    let settings = RenderSettings::for_scene(&scene);
    match Renderer::new(&scene, &settings) {
        Err(RenderError::Weld { mesh, error }) => {
            let message = error.to_string();
            assert!(message.starts_with(&format!("{mesh}: ")), "{message}");
            assert!(message.contains("triangle 0"), "{message}");
            assert!(message.contains("cannot be welded"), "{message}");
        }
        other => panic!("expected a weld error, got {:?}", other.map(|_| ())),
    }
    let none = RenderSettings {
        shadows: ShadowMode::None,
        ..settings
    };
    assert!(Renderer::new(&scene, &none).is_ok());
}
