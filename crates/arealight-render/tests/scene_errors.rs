//! Bad scene input: every case is an error naming the file, the line and
//! the field (or the referenced file), never a panic.

use std::path::Path;

use arealight_render::{RenderSettings, Scene, SceneError, SceneErrorCause};

/// The shared minimal scene (a grey floor under one square light).
const GOOD: &str = include_str!("data/minimal.toml");

fn load(text: &str) -> Result<Scene, SceneError> {
    Scene::from_toml_str(text, Path::new(env!("CARGO_TARGET_TMPDIR")), "bad.toml")
}

/// Loads `text`, expects an error, and checks that its message names the
/// file, the line and the given words.
fn expect_error(text: &str, line: usize, words: &[&str]) -> SceneError {
    let error = load(text).expect_err("the scene should be rejected");
    let message = error.to_string();
    assert!(
        message.starts_with(&format!("bad.toml:{line}:")),
        "wrong place: {message}"
    );
    for word in words {
        assert!(
            message.contains(word),
            "{message:?} does not mention {word:?}"
        );
    }
    error
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

#[test]
fn the_good_scene_loads() {
    let scene = load(GOOD).unwrap();
    assert_eq!(scene.meshes.len(), 1);
    assert_eq!(scene.lights.len(), 1);
}

#[test]
fn malformed_toml_names_the_line() {
    let text = GOOD.replace("vertical_fov = 50.0", "vertical_fov = = 50.0");
    let error = expect_error(&text, line_of(&text, "= ="), &[]);
    assert!(matches!(*error.cause, SceneErrorCause::Syntax(_)));
}

#[test]
fn unknown_keys_are_rejected_with_their_name() {
    let text = GOOD.replace("exponent = 10.0", "exponent = 10.0\nshininess = 3.0");
    expect_error(&text, line_of(&text, "shininess"), &["shininess"]);
    let text = GOOD.replace("[camera]", "[camera]\nzoom = 2");
    expect_error(&text, line_of(&text, "zoom"), &["zoom"]);
}

#[test]
fn wrong_types_name_the_field() {
    let text = GOOD.replace("vertical_fov = 50.0", "vertical_fov = \"wide\"");
    expect_error(&text, line_of(&text, "wide"), &["vertical_fov"]);
    let text = GOOD.replace("origin = [-1.0, 0.0, 1.0]", "origin = [-1.0, 0.0]");
    expect_error(&text, line_of(&text, "[-1.0, 0.0]"), &["origin"]);
}

#[test]
fn fields_of_another_type_are_rejected() {
    let text = GOOD.replace(
        "edge_v = [0.0, 0.0, -2.0]",
        "edge_v = [0.0, 0.0, -2.0]\nfile = \"x.obj\"",
    );
    expect_error(
        &text,
        line_of(&text, "x.obj"),
        &["objects[0].file", "does not apply to type quad"],
    );
}

#[test]
fn energy_fractions_must_sum_to_one() {
    // Tanaka–Takahashi 1991, eq. 9–11: k_d + k_s = 1.
    let text = GOOD.replace("ks = 0.3", "ks = 0.5");
    expect_error(
        &text,
        line_of(&text, "kd = 0.7"),
        &["materials.grey.kd", "kd + ks = 1.2"],
    );
    // One given: the other follows.
    let text = GOOD.replace("ks = 0.3\n", "");
    let scene = load(&text).unwrap();
    assert!((scene.materials[0].ks - 0.3).abs() < 1e-15);
}

#[test]
fn reflectances_and_exponents_out_of_range_are_rejected() {
    let text = GOOD.replace("diffuse = [0.5, 0.5, 0.5]", "diffuse = [0.5, 1.5, 0.5]");
    expect_error(
        &text,
        line_of(&text, "1.5"),
        &["materials.grey.diffuse", "[0, 1]"],
    );
    let text = GOOD.replace("exponent = 10.0", "exponent = -2.0");
    expect_error(&text, line_of(&text, "-2.0"), &["materials.grey.exponent"]);
}

#[test]
fn unknown_material_is_named() {
    let text = GOOD.replace("material = \"grey\"", "material = \"gray\"");
    expect_error(
        &text,
        line_of(&text, "\"gray\""),
        &["objects[0].material", "gray"],
    );
}

#[test]
fn non_planar_lights_are_rejected() {
    let text = GOOD.replace(
        "type = \"quad\"\nradiance = [3.0, 3.0, 3.0]\norigin = [-0.5, 2.0, -0.5]\nedge_u = [1.0, 0.0, 0.0]\nedge_v = [0.0, 0.0, 1.0]",
        "radiance = [3.0, 3.0, 3.0]\nvertices = [[0.0, 2.0, 0.0], [1.0, 2.0, 0.0], [1.0, 2.3, 1.0], [0.0, 2.0, 1.0]]",
    );
    expect_error(
        &text,
        line_of(&text, "vertices = "),
        &["lights[0].vertices", "not planar"],
    );
}

/// An uneven bow tie in the plane y = 2: edges 0 (v0→v1) and 2 (v2→v3)
/// cross. Its Newell area is not zero, so only a simplicity check can
/// refuse it.
const BOW_TIE: &str = "[[0.0, 2.0, 0.0], [2.0, 2.0, 1.0], [2.0, 2.0, 0.0], [0.0, 2.0, 2.0]]";

#[test]
fn self_intersecting_lights_and_polygons_are_rejected() {
    // A light: the scene error names the file, line and field, and the
    // kernel's error the crossing.
    let text = GOOD.replace(
        "type = \"quad\"\nradiance = [3.0, 3.0, 3.0]\norigin = [-0.5, 2.0, -0.5]\nedge_u = [1.0, 0.0, 0.0]\nedge_v = [0.0, 0.0, 1.0]",
        &format!("radiance = [3.0, 3.0, 3.0]\nvertices = {BOW_TIE}"),
    );
    let error = expect_error(
        &text,
        line_of(&text, "vertices = "),
        &["lights[0].vertices", "self-intersecting"],
    );
    assert!(matches!(*error.cause, SceneErrorCause::Light(_)), "{error}");
    // A polygon object, by the same rule.
    let text = format!(
        "{GOOD}\n[[objects]]\ntype = \"polygon\"\nmaterial = \"grey\"\nvertices = {BOW_TIE}\n"
    );
    let error = expect_error(
        &text,
        line_of(&text, BOW_TIE),
        &["objects[1].vertices", "self-intersecting"],
    );
    assert!(matches!(*error.cause, SceneErrorCause::Light(_)), "{error}");
}

#[test]
fn star_lights_need_a_sensible_number_of_points() {
    let star = |points: u32| {
        GOOD.replace(
            "type = \"quad\"\nradiance = [3.0, 3.0, 3.0]\norigin = [-0.5, 2.0, -0.5]\nedge_u = [1.0, 0.0, 0.0]\nedge_v = [0.0, 0.0, 1.0]",
            &format!(
                "type = \"star\"\nradiance = [3.0, 3.0, 3.0]\ncenter = [0.0, 2.0, 0.0]\n\
                 normal = [0.0, -1.0, 0.0]\npoints = {points}\nouter_radius = 0.5\ninner_radius = 0.2"
            ),
        )
    };
    let scene = load(&star(5)).unwrap();
    assert_eq!(scene.lights[0].polygon.vertices().len(), 10);
    for points in [1, 1_000_000] {
        let text = star(points);
        expect_error(
            &text,
            line_of(&text, "points = "),
            &["lights[0].points", "2 to 512"],
        );
    }
}

#[test]
fn zero_size_images_are_rejected() {
    let text = GOOD.replace("resolution = [32, 24]", "resolution = [0, 24]");
    expect_error(
        &text,
        line_of(&text, "resolution"),
        &["camera.resolution", "no pixels"],
    );
    // And as a render setting.
    let scene = load(GOOD).unwrap();
    let settings = RenderSettings {
        height: 0,
        ..RenderSettings::for_scene(&scene)
    };
    assert!(arealight_render::render(&scene, &settings, &|_| {}).is_err());
}

#[test]
fn bad_camera_is_named() {
    let text = GOOD.replace("look_at = [0.0, 0.0, 0.0]", "look_at = [0.0, 1.0, 3.0]");
    expect_error(&text, line_of(&text, "look_at"), &["camera.look_at"]);
}

fn with_mesh(file: &str) -> String {
    format!("{GOOD}\n[[objects]]\ntype = \"mesh\"\nmaterial = \"grey\"\nfile = \"{file}\"\n")
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("scene_errors_{name}"));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn load_in(dir: &Path, text: &str) -> Result<Scene, SceneError> {
    let path = dir.join("bad.toml");
    std::fs::write(&path, text).unwrap();
    Scene::load(&path)
}

#[test]
fn missing_mesh_file_is_named() {
    let dir = temp_dir("missing");
    let text = with_mesh("meshes/nothere.obj");
    let error = load_in(&dir, &text).unwrap_err();
    let message = error.to_string();
    assert!(
        matches!(*error.cause, SceneErrorCause::Io { .. }),
        "{message}"
    );
    assert!(
        message.contains(&format!("bad.toml:{}:", line_of(&text, "nothere"))),
        "{message}"
    );
    assert!(
        message.contains("objects[1].file") && message.contains("nothere.obj"),
        "{message}"
    );
}

#[test]
fn unreadable_mesh_file_is_named() {
    // A directory where a file is expected cannot be read.
    let dir = temp_dir("unreadable");
    std::fs::create_dir_all(dir.join("adir.obj")).unwrap();
    let error = load_in(&dir, &with_mesh("adir.obj")).unwrap_err();
    assert!(
        matches!(*error.cause, SceneErrorCause::Io { .. }),
        "{error}"
    );
    assert!(error.to_string().contains("adir.obj"));
}

#[test]
fn nan_vertices_in_meshes_are_named() {
    let dir = temp_dir("nan");
    std::fs::write(
        dir.join("nan.obj"),
        "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    let error = load_in(&dir, &with_mesh("nan.obj")).unwrap_err();
    let message = error.to_string();
    assert!(
        message.contains("nan.obj") && message.contains("vertex 1 is not finite"),
        "{message}"
    );
}

#[test]
fn degenerate_triangles_in_meshes_are_named() {
    let dir = temp_dir("degenerate");
    std::fs::write(
        dir.join("flat.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 4\n",
    )
    .unwrap();
    let error = load_in(&dir, &with_mesh("flat.obj")).unwrap_err();
    let message = error.to_string();
    assert!(
        message.contains("flat.obj") && message.contains("triangle 1 is degenerate"),
        "{message}"
    );
}

#[test]
fn malformed_bezier_files_name_their_line() {
    let dir = temp_dir("bezier");
    std::fs::write(dir.join("bad.bpt"), "1\n3 3\n0 0 0\n1 1 x\n").unwrap();
    let text = format!(
        "{GOOD}\n[[objects]]\ntype = \"bezier\"\nmaterial = \"grey\"\nfile = \"bad.bpt\"\n"
    );
    let message = load_in(&dir, &text).unwrap_err().to_string();
    assert!(
        message.contains("bad.bpt") && message.contains("line 4"),
        "{message}"
    );
}

#[test]
fn relative_paths_resolve_against_the_scene_file() {
    let dir = temp_dir("relative");
    std::fs::create_dir_all(dir.join("m")).unwrap();
    std::fs::write(
        dir.join("m/tri.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n",
    )
    .unwrap();
    let scene = load_in(&dir, &with_mesh("m/tri.obj")).unwrap();
    assert_eq!(scene.meshes.len(), 2);
    assert!(scene.meshes[1].normals.is_some());
}

#[test]
fn missing_scene_file_is_named() {
    let error = Scene::load("/nonexistent/dir/scene.toml").unwrap_err();
    assert!(error.to_string().contains("/nonexistent/dir/scene.toml"));
}

#[test]
fn mtl_materials_keep_the_files_phong_weights() {
    // k_d R_d = Kd and k_s R_s = Ks, split by the largest components; n = Ns.
    let dir = temp_dir("mtl");
    std::fs::write(
        dir.join("pot.obj"),
        "mtllib pot.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl glaze\nf 1 2 3\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("pot.mtl"),
        "newmtl glaze\nKd 0.6 0.3 0.15\nKs 0.2 0.2 0.2\nNs 32\n",
    )
    .unwrap();
    let text = format!("{GOOD}\n[[objects]]\ntype = \"mesh\"\nfile = \"pot.obj\"\n");
    let scene = load_in(&dir, &text).unwrap();
    let m = &scene.materials[scene.meshes[1].material];
    assert!((m.kd + m.ks - 1.0).abs() < 1e-15);
    assert!((m.kd * m.diffuse - glam::DVec3::new(0.6, 0.3, 0.15)).length() < 1e-6);
    assert!((m.ks * m.specular - glam::DVec3::splat(0.2)).length() < 1e-6);
    assert_eq!(m.exponent, 32.0);
    // Without MTL and without `material`: an error naming the field.
    std::fs::write(dir.join("bare.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let text = format!("{GOOD}\n[[objects]]\ntype = \"mesh\"\nfile = \"bare.obj\"\n");
    let message = load_in(&dir, &text).unwrap_err().to_string();
    assert!(message.contains("objects[1].material"), "{message}");
}

#[test]
fn boxes_polygons_and_transforms_build_meshes() {
    let text = format!(
        "{GOOD}\n[[objects]]\ntype = \"box\"\nmaterial = \"grey\"\nmin = [0, 0, 0]\nmax = [1, 2, 3]\n\
         translate = [10, 0, 0]\nscale = 2.0\n\
         \n[[objects]]\ntype = \"polygon\"\nmaterial = \"grey\"\n\
         vertices = [[0, 0, 0], [2, 0, 0], [2, 2, 0], [1, 1, 0], [0, 2, 0]]\nrotate = [90, 0, 0]\n"
    );
    let scene = load(&text).unwrap();
    let cube = &scene.meshes[1];
    assert_eq!(cube.triangles.len(), 12);
    let hi = cube
        .positions
        .iter()
        .copied()
        .fold(glam::DVec3::MIN, glam::DVec3::max);
    assert!(
        (hi - glam::DVec3::new(12.0, 4.0, 6.0)).length() < 1e-12,
        "{hi}"
    );
    let polygon = &scene.meshes[2];
    // The kernel's triangulation covers the outline's area, 3 (shoelace);
    // vertex (1, 1) lies on the diagonal from (2, 0) to (0, 2), so no
    // triangle needs it.
    let area: f64 = polygon
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| polygon.positions[i as usize]);
            0.5 * (b - a).cross(c - a).length()
        })
        .sum();
    assert!((area - 3.0).abs() < 1e-12, "{area}");
    assert!(polygon.triangles.len() <= 3);
    // Rotated 90° about x: the polygon's y becomes z.
    assert!(polygon.positions.iter().all(|p| p.y.abs() < 1e-12));
    // A box with max ≤ min is named.
    let bad = GOOD.to_string()
        + "\n[[objects]]\ntype = \"box\"\nmaterial = \"grey\"\nmin = [0, 0, 0]\nmax = [1, 0, 3]\n";
    let message = load(&bad).unwrap_err().to_string();
    assert!(message.contains("objects[1].max"), "{message}");
}
