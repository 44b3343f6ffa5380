//! Shape lights in scene files (Tanaka–Takahashi 1991, §4.5): loaded with
//! errors that name the light and the key, seen by camera rays, never
//! occluding, and shaded as the library shades them.

mod common;

use std::path::Path;

use arealight::{Kernel, Method, ShadingPoint};
use arealight_render::render::{render, Renderer, Visible};
use arealight_render::{RenderSettings, Scene, SceneError, ShadowMode};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// The shared minimal scene (a grey floor under one square light).
const GOOD: &str = include_str!("data/minimal.toml");

fn load(text: &str) -> Result<Scene, SceneError> {
    Scene::from_toml_str(text, Path::new(env!("CARGO_TARGET_TMPDIR")), "shapes.toml")
}

/// The minimal scene with its quad light replaced by `light`.
fn with_light(light: &str) -> String {
    let at = GOOD.find("[[lights]]").unwrap();
    format!("{}[[lights]]\n{light}\n", &GOOD[..at])
}

const SPHERE: &str =
    "type = \"sphere\"\nradiance = [3.0, 3.0, 3.0]\ncenter = [0.0, 1.2, 0.0]\nradius = 0.3";

#[test]
fn every_shape_type_loads() {
    for light in [
        SPHERE,
        "type = \"disk\"\nradiance = [1, 1, 1]\ncenter = [0, 2, 0]\nnormal = [0, -1, 0]\nradius = 0.4\nsegments = 32",
        "type = \"cylinder\"\nradiance = [1, 1, 1]\np0 = [-0.5, 1.5, 0]\np1 = [0.5, 1.5, 0]\nradius = 0.05\ncaps = false\ntolerance = 1e-5",
        "type = \"box\"\nradiance = [1, 1, 1]\nmin = [-0.2, 0.5, -0.2]\nmax = [0.2, 0.9, 0.2]\nrotate = [0, 30, 0]\ntranslate = [0.1, 0, 0]",
    ] {
        let scene = load(&with_light(light)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(scene.lights.len(), 0);
        assert_eq!(scene.shape_lights.len(), 1);
        assert!(!scene.shape_lights[0].display.triangles.is_empty());
    }
}

#[test]
fn bad_shapes_name_the_light_and_key() {
    let cases = [
        (SPHERE.replace("radius = 0.3", "radius = 0.0"), "lights[0].radius"),
        (SPHERE.replace("radius = 0.3", ""), "lights[0].radius"),
        (format!("{SPHERE}\ntolerance = 1e-4\nsegments = 16"), "not both"),
        (format!("{SPHERE}\nnormal = [0, 1, 0]"), "lights[0].normal"),
        (
            "type = \"disk\"\nradiance = [1, 1, 1]\ncenter = [0, 2, 0]\nnormal = [0, 0, 0]\nradius = 0.4".into(),
            "lights[0].normal",
        ),
        (
            "type = \"cylinder\"\nradiance = [1, 1, 1]\np0 = [0, 1, 0]\np1 = [0, 1, 0]\nradius = 0.1".into(),
            "lights[0].p1",
        ),
        (
            "type = \"box\"\nradiance = [1, 1, 1]\nmin = [0, 1, 0]\nmax = [1, 0.5, 1]".into(),
            "lights[0].max",
        ),
        (
            "type = \"mesh\"\nradiance = [1, 1, 1]\nfile = \"missing.obj\"".into(),
            "lights[0].file",
        ),
    ];
    for (light, expected) in cases {
        let error = load(&with_light(&light)).expect_err("rejected").to_string();
        assert!(error.starts_with("shapes.toml:"), "{error}");
        assert!(
            error.contains(expected),
            "{error:?} does not name {expected:?}"
        );
    }
}

#[test]
fn an_open_mesh_is_refused_and_a_closed_convex_one_loads() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("shape_lights");
    std::fs::create_dir_all(&dir).unwrap();
    // A tetrahedron, faces counter-clockwise seen from outside.
    let closed = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    std::fs::write(dir.join("tetra.obj"), closed).unwrap();
    // A unit cube without its top face.
    let open = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
                f 1 4 3 2\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
    std::fs::write(dir.join("open.obj"), open).unwrap();
    let scene = |file: &str| {
        let text = with_light(&format!(
            "type = \"mesh\"\nradiance = [1, 1, 1]\nfile = \"{file}\"\ntranslate = [0, 1, 0]"
        ));
        Scene::from_toml_str(&text, &dir, "shapes.toml")
    };
    let tetra = scene("tetra.obj").unwrap();
    assert!(matches!(
        tetra.shape_lights[0].shape,
        arealight::ShapeLight::Polyhedron(_)
    ));
    // Declared closed (the default), an open mesh is refused by name.
    let error = scene("open.obj").expect_err("open mesh").to_string();
    assert!(
        error.contains("lights[0].file")
            && error.contains("not closed")
            && error.contains("closed = false"),
        "{error}"
    );
    // Declared open, it loads and emits from each face's front.
    let text = with_light(
        "type = \"mesh\"\nradiance = [1, 1, 1]\nfile = \"open.obj\"\nclosed = false\ntranslate = [0, 1, 0]",
    );
    let open = Scene::from_toml_str(&text, &dir, "shapes.toml").unwrap();
    assert!(matches!(
        open.shape_lights[0].shape,
        arealight::ShapeLight::Mesh(_)
    ));
    // A closed mesh that is not convex (an L-shaped prism) loads face by
    // face.
    std::fs::write(dir.join("l.obj"), L_PRISM_OBJ).unwrap();
    let l = scene("l.obj").unwrap();
    assert!(matches!(
        l.shape_lights[0].shape,
        arealight::ShapeLight::Mesh(_)
    ));
}

/// An L-shaped prism (the L = [0,2]² minus [1,2]², y up over [0, 1]),
/// faces counter-clockwise seen from outside.
const L_PRISM_OBJ: &str = "v 0 0 0\nv 2 0 0\nv 2 0 1\nv 1 0 1\nv 1 0 2\nv 0 0 2\n\
v 0 1 0\nv 2 1 0\nv 2 1 1\nv 1 1 1\nv 1 1 2\nv 0 1 2\n\
f 1 2 3 4 5 6\nf 7 12 11 10 9 8\n\
f 1 7 8 2\nf 2 8 9 3\nf 3 9 10 4\nf 4 10 11 5\nf 5 11 12 6\nf 6 12 7 1\n";

#[test]
fn camera_sees_the_sphere_and_the_floor_is_shaded_as_the_library_shades_it() {
    let scene = load(&with_light(SPHERE)).unwrap();
    let settings = RenderSettings {
        method: Method::Exact,
        ..RenderSettings::for_scene(&scene)
    };
    let renderer = Renderer::new(&scene, &settings).unwrap();
    let mut saw_light = false;
    let mut compared = 0;
    let material = &scene.materials[0];
    let kernel = Kernel::new(material.exponent, Method::Exact).unwrap();
    let lamp = &scene.shape_lights[0];
    for j in 0..settings.height {
        for i in 0..settings.width {
            let (x, y) = (i as f64 + 0.5, j as f64 + 0.5);
            match renderer.trace(x, y) {
                Visible::ShapeLight { front, .. } => {
                    assert!(front, "a closed light shows its emitting side");
                    saw_light = true;
                }
                Visible::Surface(point) => {
                    let eye = scene.camera.position();
                    let p = ShadingPoint::new(point.position, point.normal, eye - point.position)
                        .unwrap();
                    let s = lamp.shape.shade(&kernel, &p);
                    let expected = lamp.radiance
                        * (material.kd * s.diffuse * material.diffuse
                            + material.ks * s.specular * material.specular);
                    let got = renderer.radiance(x, y);
                    let total = got.diffuse + got.specular;
                    assert!((total - expected).length() < 1e-9 * expected.length().max(1.0));
                    compared += 1;
                }
                _ => {}
            }
        }
    }
    assert!(saw_light && compared > 100, "{saw_light} {compared}");
}

#[test]
fn a_disk_seen_from_behind_shows_nothing() {
    let disk = "type = \"disk\"\nradiance = [5, 5, 5]\ncenter = [0, 0.5, 0]\nnormal = [0, -1, 0]\nradius = 0.8";
    let scene = load(&with_light(disk)).unwrap();
    let renderer = Renderer::new(&scene, &RenderSettings::for_scene(&scene)).unwrap();
    let (w, h) = (scene.resolution.width, scene.resolution.height);
    let mut hits = 0;
    for j in 0..h {
        for i in 0..w {
            if let Visible::ShapeLight { front, .. } =
                renderer.trace(i as f64 + 0.5, j as f64 + 0.5)
            {
                // The camera at y = 1 looks down on the disk's back.
                assert!(!front);
                hits += 1;
            }
        }
    }
    assert!(hits > 10);
}

#[test]
fn shape_lights_cast_shadows_like_polygon_lights() {
    // A small quad between the floor and the light: in exact mode it
    // darkens the floor under every light type, and `none` ignores it.
    const OCCLUDER: &str = "[[objects]]\ntype = \"quad\"\nmaterial = \"grey\"\n\
origin = [-0.2, 0.6, 0.2]\nedge_u = [0.4, 0.0, 0.0]\nedge_v = [0.0, 0.0, -0.4]\n\n";
    let with_occluder = |light: &str| {
        let at = GOOD.find("[[lights]]").unwrap();
        format!("{}{OCCLUDER}[[lights]]\n{light}\n", &GOOD[..at])
    };
    let quad = &GOOD[GOOD.find("[[lights]]").unwrap() + "[[lights]]\n".len()..];
    let images = |text: &str| {
        let scene = load(text).unwrap();
        let settings = RenderSettings::for_scene(&scene);
        assert_eq!(settings.shadows, ShadowMode::Exact);
        let unshadowed = RenderSettings {
            shadows: ShadowMode::None,
            ..settings
        };
        let exact = render(&scene, &settings, &|_| {}).unwrap();
        let none = render(&scene, &unshadowed, &|_| {}).unwrap();
        (exact, none)
    };
    // Exact mode integrates the pieces an occluder may clip, whose curved
    // polygons are made for the tolerance without cancellation, `none` the
    // whole outline: each within the light's tolerance t of its true D and
    // S, so where the occluder hides nothing the two may differ by up to
    // 2 t times the radiance (3; kd + ks = 1 on the grey floor).
    let curved = |t: f64| 2.0 * 3.0 * t;
    for (light, excess) in [
        (SPHERE, curved(arealight::DEFAULT_SHAPE_TOLERANCE)),
        (quad, 0.0),
        (DISK, curved(1e-6)),
        (TUBE, curved(1e-6)),
        (BOX, 0.0),
    ] {
        let (exact, none) = images(&with_occluder(light));
        let darker = exact
            .image
            .radiance
            .iter()
            .zip(&none.image.radiance)
            .filter(|(a, b)| a[1] < 0.9 * b[1])
            .count();
        let brighter = exact
            .image
            .radiance
            .iter()
            .zip(&none.image.radiance)
            .filter(|(a, b)| a[1] > b[1] * (1.0 + 1e-9) + 1e-12 + excess as f32)
            .count();
        assert!(darker > 10, "{light}: the occluder casts no shadow");
        assert_eq!(brighter, 0, "{light}: shadows only take light away");
        assert!(exact.stats.booleans > 0, "{light}");
    }
}

const DISK: &str = "type = \"disk\"\nradiance = [3, 3, 3]\ncenter = [0.1, 1.4, 0]\nnormal = [0, -1, 0.2]\nradius = 0.35\ntolerance = 1e-6";
const TUBE: &str = "type = \"cylinder\"\nradiance = [3, 3, 3]\np0 = [-0.6, 1.3, 0.1]\np1 = [0.6, 1.3, -0.1]\nradius = 0.08\ntolerance = 1e-6";
const BOX: &str = "type = \"box\"\nradiance = [3, 3, 3]\nmin = [-0.25, 1.1, -0.25]\nmax = [0.25, 1.4, 0.25]\nrotate = [10, 30, 0]";

#[test]
fn exact_shape_shadows_agree_with_many_shadow_rays() {
    // The exact visible part of each shape light (Tanaka & Takahashi 1997,
    // for the §4.5 shapes) against the renderer's shadow rays, which stop
    // at the light's surface: 32 independent batches of 256 samples, within
    // 5 standard errors of their mean, at floor points half of which the
    // quad and the box shadow.
    const BLOCKERS: &str = "[[objects]]\ntype = \"quad\"\nmaterial = \"grey\"\n\
origin = [-0.3, 0.7, 0.3]\nedge_u = [0.35, 0.05, 0.0]\nedge_v = [0.0, 0.0, -0.45]\n\n\
[[objects]]\ntype = \"box\"\nmaterial = \"grey\"\nmin = [0.15, 0.0, -0.2]\nmax = [0.45, 0.5, 0.1]\n\n";
    let sphere = SPHERE.to_string() + "\ntolerance = 1e-6";
    std::fs::write(
        Path::new(env!("CARGO_TARGET_TMPDIR")).join("l-light.obj"),
        L_PRISM_OBJ,
    )
    .unwrap();
    let mesh = "type = \"mesh\"\nradiance = [3, 3, 3]\nfile = \"l-light.obj\"\nscale = 0.25\nrotate = [20, 40, 0]\ntranslate = [-0.2, 1.1, -0.2]";
    let mut shadowed = 0;
    for light in [sphere.as_str(), DISK, TUBE, BOX, mesh] {
        let at = GOOD.find("[[lights]]").unwrap();
        let text = format!("{}{BLOCKERS}[[lights]]\n{light}\n", &GOOD[..at]);
        let scene = load(&text).unwrap();
        let common::ShadowRenderers {
            exact,
            unshadowed: free,
            batches,
        } = common::ShadowRenderers::new(&scene);
        let mut rng = Pcg64Mcg::seed_from_u64(11);
        let (mut dark, mut lit) = (0, 0);
        let mut tries = 0;
        while (dark < 12 || lit < 6) && tries < 20_000 {
            tries += 1;
            let (x, y) = (rng.gen::<f64>() * 32.0, rng.gen::<f64>() * 24.0);
            let Visible::Surface(point) = exact.trace(x, y) else {
                continue;
            };
            let want = exact.shape_light_factors(&point, 0).unwrap();
            let all = free.shape_light_factors(&point, 0).unwrap();
            let in_shadow = want.diffuse < all.diffuse - 1e-6;
            if (in_shadow && dark >= 12) || (!in_shadow && lit >= 6) {
                continue;
            }
            if in_shadow {
                dark += 1;
            } else {
                lit += 1;
            }
            let estimates: Vec<_> = batches
                .iter()
                .map(|r| r.shape_light_factors(&point, 0).unwrap())
                .collect();
            common::assert_within_five_standard_errors(
                want,
                &estimates,
                2e-6,
                &format!("{light}\nP = {:?}", point.position),
            );
        }
        assert!(
            dark >= 12 && lit >= 6,
            "{light}: {dark} shadowed, {lit} lit points"
        );
        shadowed += dark;
    }
    assert!(shadowed >= 60);
}

#[test]
fn ratio_estimator_is_exact_where_lit_and_between_in_shadow() {
    // Heitz, Hill & McGuire 2018 for shape lights: the exact unshadowed D
    // and S times the visible fraction the shadow rays measure; where no
    // ray is blocked that is the unshadowed value itself.
    const BLOCKER: &str = "[[objects]]\ntype = \"quad\"\nmaterial = \"grey\"\n\
origin = [-0.1, 0.6, 0.1]\nedge_u = [0.15, 0.0, 0.0]\nedge_v = [0.0, 0.0, -0.15]\n\n";
    for light in [SPHERE, DISK, TUBE, BOX] {
        let at = GOOD.find("[[lights]]").unwrap();
        let scene = load(&format!("{}{BLOCKER}[[lights]]\n{light}\n", &GOOD[..at])).unwrap();
        let base = RenderSettings {
            method: Method::Exact,
            ..RenderSettings::for_scene(&scene)
        };
        let with = |shadows| Renderer::new(&scene, &RenderSettings { shadows, ..base }).unwrap();
        let (exact, free) = (with(ShadowMode::Exact), with(ShadowMode::None));
        let ratio = with(ShadowMode::Ratio {
            samples: 64,
            seed: 1,
        });
        let (mut lit, mut dark, mut missed) = (0, 0, 0);
        for j in 0..24 {
            for i in 0..32 {
                let Visible::Surface(point) = exact.trace(i as f64 + 0.5, j as f64 + 0.5) else {
                    continue;
                };
                let e = exact.shape_light_factors(&point, 0).unwrap();
                let f = free.shape_light_factors(&point, 0).unwrap();
                let r = ratio.shape_light_factors(&point, 0).unwrap();
                assert!(r.diffuse <= f.diffuse * (1.0 + 1e-12) + 1e-15, "{light}");
                if (e.diffuse - f.diffuse).abs() <= 1e-4 && f.diffuse > 1e-6 {
                    // A lit point (exact and unshadowed agree within the
                    // shape's tolerance): every ray sees the light, so the
                    // ratio is 1 and the result the unshadowed one.
                    lit += 1;
                    if (r.diffuse - f.diffuse).abs() > 1e-12 * f.diffuse {
                        missed += 1;
                    }
                } else if e.diffuse < 0.9 * f.diffuse {
                    dark += 1;
                    assert!(r.diffuse < f.diffuse, "{light}: ratio sees no shadow");
                }
            }
        }
        eprintln!("{lit} lit ({missed} with a blocked ray), {dark} shadowed");
        assert!(lit > 50 && dark > 5, "{light}: {lit} lit, {dark} shadowed");
        assert!(missed * 50 <= lit, "{light}: {missed} of {lit} lit points");
    }
}
