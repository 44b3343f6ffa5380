//! Helpers shared by the `arealight query` tests.

use std::io::Write;
use std::process::{Command, Stdio};

/// Runs `arealight query` on `input`: whether it exited successfully,
/// and its output lines parsed as JSON.
pub fn run(input: &str) -> (bool, Vec<serde_json::Value>) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_arealight"))
        .arg("query")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("binary runs");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let output = child.wait_with_output().unwrap();
    let lines = String::from_utf8(output.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).expect("each output line is JSON"))
        .collect();
    (output.status.success(), lines)
}

/// Asserts that a query's answer `line` gives `want`'s D and S to 1e-12.
pub fn assert_matches(line: &serde_json::Value, want: arealight::Shading) {
    let got_d = line["diffuse"].as_f64().unwrap();
    let got_s = line["specular"].as_f64().unwrap();
    assert!(
        (got_d - want.diffuse).abs() <= 1e-12,
        "{got_d} vs {}",
        want.diffuse
    );
    assert!(
        (got_s - want.specular).abs() <= 1e-12,
        "{got_s} vs {}",
        want.specular
    );
}
