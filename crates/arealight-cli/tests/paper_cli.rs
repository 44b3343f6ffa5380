//! `arealight paper`: every figure from the built-in scenes, from anywhere.

use std::process::Command;

#[test]
fn renders_every_figure_into_a_new_directory() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("figures");
    let o = Command::new(env!("CARGO_BIN_EXE_arealight"))
        .args(["paper", "--out"])
        .arg(&out)
        .args(["--width", "32", "--height", "24"])
        // Run from a directory without the scene files.
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let expected = [
        "fig5a",
        "fig5b",
        "fig6a",
        "fig6b",
        "fig8-n16",
        "fig8-n4",
        "fig8-n64",
        "fig9",
        "fig9-shadows",
        "room-shadows",
    ];
    let mut files: Vec<String> = expected.iter().map(|n| format!("{n}.png")).collect();
    files.sort();
    assert_eq!(names, files);
    let stdout = String::from_utf8_lossy(&o.stdout);
    // One summary line per figure and a total.
    assert_eq!(stdout.lines().count(), expected.len() + 1, "{stdout}");
    assert!(stdout.contains("Fig. 9") && stdout.contains("evaluations/s"));
}

#[test]
fn only_and_list_select_figures() {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_arealight"))
        .args(["paper", "--out", "x", "--list"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success());
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 10);
    let o = Command::new(env!("CARGO_BIN_EXE_arealight"))
        .args(["paper", "--out", "x", "--only", "fig11"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("fig11"));
    assert!(!dir.path().join("x").exists());
}

#[test]
fn bad_shadow_modes_are_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    for (mode, words) in [("rays:0", "at least 1"), ("soft", "unknown shadow mode")] {
        let o = Command::new(env!("CARGO_BIN_EXE_arealight"))
            .args([
                "paper",
                "--out",
                "x",
                "--only",
                "fig9-shadows",
                "--shadows",
                mode,
            ])
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1));
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(
            stderr.contains("--shadows") && stderr.contains(words),
            "{stderr}"
        );
        assert!(!dir.path().join("x").join("fig9-shadows.png").exists());
    }
}
