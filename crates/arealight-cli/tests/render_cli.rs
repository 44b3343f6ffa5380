//! `arealight render` as a user runs it: exit codes, messages, files.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The shared minimal scene (a grey floor under one square light).
const SCENE: &str = include_str!("../../arealight-render/tests/data/minimal.toml");

fn arealight(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_arealight"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

fn setup(scene: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.toml");
    std::fs::write(&path, scene).unwrap();
    (dir, path)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Files in `dir` other than the scene.
fn outputs(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "scene.toml" && !n.ends_with(".obj"))
        .collect();
    names.sort();
    names
}

#[test]
fn renders_png_with_a_summary_line() {
    let (dir, _) = setup(SCENE);
    let o = arealight(
        &[
            "render",
            "scene.toml",
            "-o",
            "out.png",
            "--spp",
            "4",
            "--threads",
            "2",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(stdout.lines().count(), 1, "{stdout}");
    assert!(
        stdout.contains("32x24, 4 spp") && stdout.contains("evaluations/s"),
        "{stdout}"
    );
    // A real PNG of the scene's size.
    let decoder = png::Decoder::new(std::fs::File::open(dir.path().join("out.png")).unwrap());
    let reader = decoder.read_info().unwrap();
    assert_eq!((reader.info().width, reader.info().height), (32, 24));
    assert_eq!(outputs(dir.path()), vec!["out.png"]);
}

#[test]
fn size_flags_and_exr_layers() {
    let (dir, _) = setup(SCENE);
    let o = arealight(
        &[
            "render",
            "scene.toml",
            "-o",
            "out.exr",
            "--width",
            "16",
            "--layers",
            "--exposure",
            "-1",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("16x12"));
    let bytes = std::fs::read(dir.path().join("out.exr")).unwrap();
    // The OpenEXR magic number, and the layer channels in the header.
    assert_eq!(&bytes[..4], &[0x76, 0x2f, 0x31, 0x01]);
    let header = String::from_utf8_lossy(&bytes[..2000.min(bytes.len())]);
    assert!(
        header.contains("diffuse.R") && header.contains("specular.B"),
        "{header}"
    );
}

#[test]
fn same_bits_whatever_the_thread_count() {
    let (dir, _) = setup(SCENE);
    for (threads, name) in [("1", "one.exr"), ("3", "three.exr")] {
        let o = arealight(
            &[
                "render",
                "scene.toml",
                "-o",
                name,
                "--spp",
                "5",
                "--threads",
                threads,
            ],
            dir.path(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let one = std::fs::read(dir.path().join("one.exr")).unwrap();
    let three = std::fs::read(dir.path().join("three.exr")).unwrap();
    assert_eq!(one, three);
}

#[test]
fn method_and_tolerance_are_checked() {
    let (dir, _) = setup(SCENE);
    let ok = arealight(
        &["render", "scene.toml", "-o", "e.png", "--method", "exact"],
        dir.path(),
    );
    assert!(ok.status.success(), "{}", stderr(&ok));
    let ok = arealight(
        &["render", "scene.toml", "-o", "c.png", "--tolerance", "1e-8"],
        dir.path(),
    );
    assert!(ok.status.success(), "{}", stderr(&ok));
    for (args, words) in [
        (vec!["--method", "simpson"], "simpson"),
        (
            vec!["--method", "exact", "--tolerance", "1e-6"],
            "--tolerance",
        ),
        (vec!["--tolerance", "-1"], "tolerance"),
    ] {
        let mut all = vec!["render", "scene.toml", "-o", "bad.png"];
        all.extend(args);
        let o = arealight(&all, dir.path());
        assert!(!o.status.success());
        assert!(stderr(&o).contains(words), "{}", stderr(&o));
    }
    assert_eq!(outputs(dir.path()), vec!["c.png", "e.png"]);
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

/// Runs a failing render and checks: non-zero exit, the message, no panic,
/// no output file.
fn fails(scene: &str, args: &[&str], words: &[&str]) {
    let (dir, _) = setup(scene);
    std::fs::write(
        dir.path().join("flat.obj"),
        "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n",
    )
    .unwrap();
    let mut all = vec!["render", "scene.toml"];
    if !args.contains(&"-o") {
        all.extend(["-o", "out.png"]);
    }
    all.extend_from_slice(args);
    let o = arealight(&all, dir.path());
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for w in words {
        assert!(err.contains(w), "{err:?} lacks {w:?}");
    }
    assert!(
        outputs(dir.path()).is_empty(),
        "left {:?}",
        outputs(dir.path())
    );
}

#[test]
fn malformed_toml() {
    fails(
        &SCENE.replace("[camera]", "[camera"),
        &[],
        &["scene.toml:1:"],
    );
}

#[test]
fn unknown_key() {
    let scene = SCENE.replace("kd = 0.7", "kd = 0.7\ngloss = 1");
    fails(
        &scene,
        &[],
        &[
            &format!("scene.toml:{}:", line_of(&scene, "gloss")),
            "gloss",
        ],
    );
}

#[test]
fn missing_mesh_file() {
    let scene = format!(
        "{SCENE}\n[[objects]]\ntype = \"mesh\"\nmaterial = \"grey\"\nfile = \"gone.obj\"\n"
    );
    let at = format!("scene.toml:{}:", line_of(&scene, "gone.obj"));
    fails(&scene, &[], &[&at, "objects[1].file", "gone.obj"]);
}

#[test]
fn degenerate_mesh() {
    let scene = format!(
        "{SCENE}\n[[objects]]\ntype = \"mesh\"\nmaterial = \"grey\"\nfile = \"flat.obj\"\n"
    );
    fails(&scene, &[], &["flat.obj", "degenerate"]);
}

#[test]
fn non_planar_light() {
    let scene = format!(
        "{SCENE}\n[[lights]]\nradiance = [1.0, 1.0, 1.0]\nvertices = [[0, 2, 0], [1, 2, 0], [1, 2.5, 1], [0, 2, 1]]\n"
    );
    fails(&scene, &[], &["lights[1].vertices", "not planar"]);
}

#[test]
fn zero_size_image() {
    fails(SCENE, &["--width", "0", "--height", "0"], &["no pixels"]);
    fails(
        &SCENE.replace("[32, 24]", "[32, 0]"),
        &[],
        &["camera.resolution", "no pixels"],
    );
}

#[test]
fn output_in_a_missing_directory() {
    fails(
        SCENE,
        &["-o", "no/such/dir/out.png"],
        &["no/such/dir", "does not exist"],
    );
}

#[test]
fn unknown_output_format() {
    fails(SCENE, &["-o", "out.jpg"], &["jpg"]);
}

#[test]
fn missing_scene_file() {
    let dir = tempfile::tempdir().unwrap();
    let o = arealight(&["render", "nothere.toml", "-o", "out.png"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("nothere.toml"));
}
