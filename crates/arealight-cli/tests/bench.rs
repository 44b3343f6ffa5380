//! `arealight bench --quick`: the paper's §4.4 comparison (Tanaka–Takahashi
//! 1991, Fig. 10) at a tiny size. Checks that it runs, that its files are
//! complete and agree, that the baselines' errors fall as K and N grow, and
//! that the Chebyshev image is within its tolerance's a priori bound.

use std::path::Path;
use std::process::{Command, Output};

use arealight_render::paper;
use glam::DVec3;
use serde_json::Value;

fn bench(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_arealight"))
        .arg("bench")
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

/// The rows of `family` in `case`, in order.
fn rows<'a>(case: &'a Value, family: &str) -> Vec<&'a Value> {
    case["rows"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["family"] == family)
        .collect()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// The largest radiance error the Chebyshev tolerance allows, computed
/// here from the scene: |S − S_exact| ≤ tol for each light, so per channel
/// c the error is at most tol · Σ_lights L_c · max_materials k_s R_s,c
/// (D is Lambert's closed form in both modes).
fn chebyshev_bound(case: &str, tolerance: f64) -> f64 {
    // The sharp case only raises Fig. 8's exponent: same lights and weights.
    let file = if case == "fig9" { "fig9" } else { "fig8-n64" };
    let scene = paper::find(file).unwrap().load().unwrap();
    let radiance: DVec3 = scene.lights.iter().map(|l| l.radiance).sum();
    let weight = scene
        .materials
        .iter()
        .map(|m| m.ks * m.specular)
        .fold(DVec3::ZERO, DVec3::max);
    tolerance * (radiance * weight).max_element()
}

#[test]
fn quick_bench_writes_consistent_outputs_with_falling_errors() {
    let dir = tempfile::tempdir().unwrap();
    let o = bench(&["--quick", "--out", "out"], dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.path().join("out");
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("bench.json")).unwrap()).unwrap();
    let cases = json["cases"].as_array().unwrap();
    let names: Vec<&str> = cases.iter().map(|c| c["case"].as_str().unwrap()).collect();
    assert_eq!(names, ["fig9", "fig8-n64", "fig8-n1000"]);
    let tolerance = num(&json["plan"]["tolerance"]);
    assert_eq!(tolerance, 1e-6);
    let mut row_count = 0;
    for case in cases {
        let name = case["case"].as_str().unwrap();
        let all = case["rows"].as_array().unwrap();
        row_count += all.len();
        // Every row: repeated renders, a median among them, finite errors.
        for r in all {
            let runs: Vec<f64> = r["timing"]["runs_s"]
                .as_array()
                .unwrap()
                .iter()
                .map(num)
                .collect();
            assert_eq!(runs.len(), 2, "{name}: {r}");
            let median = num(&r["timing"]["median_s"]);
            assert!(runs.iter().all(|&t| t > 0.0) && median > 0.0, "{r}");
            assert!(num(&r["rmse"]) <= num(&r["max_abs"]), "{r}");
        }
        // The reference is exact mode; its own error is zero.
        let exact = rows(case, "exact");
        assert_eq!(exact.len(), 1);
        assert_eq!(num(&exact[0]["max_abs"]), 0.0);
        // Errors fall from the first to the last row of each baseline.
        for family in ["points", "monte_carlo"] {
            let family_rows = rows(case, family);
            assert!(family_rows.len() >= 3, "{name} {family}");
            let (first, last) = (family_rows[0], family_rows[family_rows.len() - 1]);
            assert!(num(&first["parameter"]) < num(&last["parameter"]));
            for metric in ["rmse", "max_abs"] {
                assert!(
                    num(&last[metric]) < num(&first[metric]),
                    "{name} {family} {metric}: {} then {}",
                    first[metric],
                    last[metric]
                );
            }
        }
        // The paper's first point count (Tanaka–Takahashi 1991, §4.4): 84
        // in total, a third per stripe of Fig. 9's flag.
        let points = rows(case, "points");
        assert_eq!(num(&points[0]["parameter"]), 84.0);
        let lights = num(&case["lights"]);
        assert_eq!(num(&points[0]["per_light"]) * lights, 84.0);
        // The Chebyshev image is within its a priori bound (plus the f32
        // rounding of both images' radiance).
        let chebyshev = rows(case, "chebyshev");
        let error = num(&chebyshev[0]["max_abs"]);
        let peak = num(&case["peak"]);
        let bound = chebyshev_bound(name, tolerance);
        assert!((num(&case["chebyshev_bound"]) - bound).abs() <= 1e-12 * bound);
        let rounding = 4.0 * peak * f32::EPSILON as f64;
        assert!(
            error <= bound + rounding,
            "{name}: Chebyshev max error {error:e} > bound {bound:e} + {rounding:e}"
        );
        // Baselines are far coarser than that at the sizes tried.
        assert!(num(&points[0]["max_abs"]) > 100.0 * (bound + rounding));
        // Every row but the Chebyshev one was timed in alternation with
        // one to five Chebyshev renders after each of its own.
        for row in case["rows"].as_array().unwrap() {
            let own = row["timing"]["runs_s"].as_array().unwrap().len();
            let alongside = &row["chebyshev_alongside"];
            if row["family"] == "chebyshev" {
                assert!(alongside.is_null());
            } else {
                let count = alongside["runs_s"].as_array().unwrap().len();
                assert!((own..=5 * own).contains(&count), "{own} and {count}: {row}");
            }
        }
        // D alone was timed, on as many renders as the rows.
        let diffuse_only = &case["diffuse_only"];
        assert!(num(&diffuse_only["median_s"]) > 0.0);
        assert_eq!(diffuse_only["runs_s"].as_array().unwrap().len(), 2);
        // Three speedups: points at max abs, Monte Carlo at RMSE (two targets).
        assert_eq!(case["speedups"].as_array().unwrap().len(), 3);
    }
    // bench.csv: a header, one line per row and two per case (the rays
    // alone, and D alone).
    let csv = std::fs::read_to_string(out.join("bench.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + row_count + 2 * cases.len(), "{csv}");
    for family in ["primary_rays", "diffuse_only"] {
        let tag = format!(",{family},");
        assert_eq!(
            lines.iter().filter(|l| l.contains(&tag)).count(),
            cases.len()
        );
    }
    let columns = lines[0].split(',').count();
    assert!(lines.iter().all(|l| l.split(',').count() == columns));
    assert!(lines[0].starts_with("case,family,method,parameter"));
    // bench.md names the command and links the plot.
    let md = std::fs::read_to_string(out.join("bench.md")).unwrap();
    assert!(md.contains("arealight bench --quick --out out"), "{md}");
    assert!(md.contains("![Error against render time](bench.png)"));
    // bench.png decodes, one column of panels per case, and is not blank.
    let decoder = png::Decoder::new(std::fs::File::open(out.join("bench.png")).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut pixels).unwrap();
    assert_eq!(info.width, 3 * 600);
    let dark = pixels
        .chunks(3)
        .filter(|p| p.iter().all(|&v| v < 64))
        .count();
    assert!(dark > 1000, "{dark} dark pixels");
    // The summary on stdout.
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("Equal-error speedups"), "{stdout}");
    assert!(stdout.contains("Total bench time"), "{stdout}");
    // It reports measurements; it does not grade them against targets.
    assert!(json.get("goals").is_none(), "{}", json["goals"]);
    for text in [&stdout[..], &md[..]] {
        for word in ["Targets", "verdict", "NOT met", "required"] {
            assert!(!text.contains(word), "{word:?} in {text}");
        }
    }
    // Only the four outputs are left in the directory (no temporary files).
    let mut files: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(files, ["bench.csv", "bench.json", "bench.md", "bench.png"]);
}

#[test]
fn bad_arguments_fail_before_any_work_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    for (args, message) in [
        (
            &["--quick", "--out", "x", "--only", "fig10"][..],
            "fig9, fig8-n64, fig8-n1000",
        ),
        (
            &["--quick", "--out", "x", "--repeats", "0"][..],
            "--repeats",
        ),
        (&["--quick", "--out", "x", "--width", "0"][..], "no pixels"),
        (
            &["--quick", "--out", "x", "--max-row-ratio", "-1"][..],
            "--max-row-ratio",
        ),
        (
            &["--quick", "--out", "x", "--tolerance", "0"][..],
            "--tolerance",
        ),
    ] {
        let o = bench(args, dir.path());
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(stderr.contains(message), "{args:?}: {stderr}");
        assert!(!dir.path().join("x").exists(), "{args:?}");
    }
    // An output path that is a file.
    std::fs::write(dir.path().join("file"), "").unwrap();
    let o = bench(&["--quick", "--out", "file"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("file"));
}

#[test]
fn only_selects_cases() {
    let dir = tempfile::tempdir().unwrap();
    let o = bench(&["--quick", "--out", "o", "--only", "fig8-n64"], dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("o/bench.json")).unwrap())
            .unwrap();
    let cases = json["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 1);
    assert_eq!(cases[0]["case"], "fig8-n64");
    assert_eq!(num(&cases[0]["exponents"][0]), 64.0);
}

#[test]
fn quick_shadow_bench_reports_rows_and_equal_error_from_them() {
    let dir = tempfile::tempdir().unwrap();
    let o = bench(&["--shadows", "--quick", "--out", "out"], dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.path().join("out");
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("shadows.json")).unwrap()).unwrap();
    let rows = json["rows"].as_array().unwrap();
    let names: Vec<&str> = rows
        .iter()
        .map(|r| r["shadows"].as_str().unwrap())
        .collect();
    // --quick measures one row per family.
    assert_eq!(names, ["exact", "rays:4", "ratio:4"]);
    // Exact shadows against the exact-recurrence reference: the Chebyshev
    // tolerance's error only; the sampled rows are noisier.
    let error = |i: usize| num(&rows[i]["rel_rmse"]);
    assert!(error(0) < 1e-5, "{}", error(0));
    assert!(error(1) > error(0) && error(2) > error(0));
    assert!(num(&rows[0]["booleans"]) > 0.0);
    assert_eq!(num(&rows[0]["ratio_to_exact"]), 1.0);
    let equal = json["equal_error"].as_array().unwrap();
    for (e, row) in equal.iter().zip(&rows[1..]) {
        // One row each: its time bounds the equal-error time, from above
        // when it reaches the error and from below when it does not.
        let kind = e["cost"]["kind"].as_str().unwrap();
        let reached = error(0).max(1e-3) >= num(&row["rel_rmse"]);
        assert_eq!(kind, if reached { "at_most" } else { "not_reached" }, "{e}");
        assert_eq!(num(&e["speedup_of_exact"]), num(&row["ratio_to_exact"]));
    }
    let markdown = std::fs::read_to_string(out.join("shadows.md")).unwrap();
    assert!(markdown.contains("| ratio:4 |"), "{markdown}");
}
