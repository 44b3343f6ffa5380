//! `arealight query`: JSON lines in, JSON lines out, errors in place.

mod common;

use common::run;

use arealight::{DVec3, Kernel, Method, PolygonLight, Region, ShadingPoint};

const LIGHT: &str = "[[-0.5,-0.5,2],[-0.5,0.5,2],[0.5,0.5,2],[0.5,-0.5,2]]";

fn query(view: &str, exponent: f64, method: &str) -> String {
    format!(
        r#"{{"point":[0.2,0.1,0],"normal":[0,0,2],"view":{view},"light":{LIGHT},"exponent":{exponent},"method":"{method}"}}"#
    )
}

#[test]
fn answers_match_the_library_in_order() {
    let views = ["[0.3,0,1]", "[-1,0.5,1]", "[0,0,1]"];
    let input: String = views
        .iter()
        .map(|v| query(v, 64.0, "exact") + "\n")
        .collect();
    let (ok, lines) = run(&input);
    assert!(ok);
    assert_eq!(lines.len(), 3);
    let light = PolygonLight::new(vec![
        DVec3::new(-0.5, -0.5, 2.0),
        DVec3::new(-0.5, 0.5, 2.0),
        DVec3::new(0.5, 0.5, 2.0),
        DVec3::new(0.5, -0.5, 2.0),
    ])
    .unwrap();
    let kernel = Kernel::new(64.0, Method::Exact).unwrap();
    let views = [
        DVec3::new(0.3, 0.0, 1.0),
        DVec3::new(-1.0, 0.5, 1.0),
        DVec3::new(0.0, 0.0, 1.0),
    ];
    for (line, view) in lines.iter().zip(views) {
        let point = ShadingPoint::new(DVec3::new(0.2, 0.1, 0.0), DVec3::Z, view).unwrap();
        let expected = kernel.shade(&light, &point);
        assert_eq!(line["diffuse"].as_f64().unwrap(), expected.diffuse);
        assert_eq!(line["specular"].as_f64().unwrap(), expected.specular);
    }
}

#[test]
fn chebyshev_is_the_default_and_agrees_with_exact() {
    let input = format!(
        "{}\n{}\n",
        query("[0.3,0,1]", 16.0, "exact"),
        query("[0.3,0,1]", 16.0, "chebyshev").replace(r#","method":"chebyshev""#, "")
    );
    let (ok, lines) = run(&input);
    assert!(ok);
    let exact = lines[0]["specular"].as_f64().unwrap();
    let cheb = lines[1]["specular"].as_f64().unwrap();
    assert!(exact > 0.01);
    assert!((exact - cheb).abs() <= 1e-6, "{exact} vs {cheb}");
}

#[test]
fn bad_lines_get_errors_in_place_and_a_failing_exit_code() {
    let good = query("[0.3,0,1]", 4.0, "chebyshev");
    let input = [
        good.clone(),
        "{not json".to_string(),
        good.replace(LIGHT, "[[0,0,2],[1,0,2],[1,1,3],[0,1,2]]"),
        good.replace("\"exponent\":4", "\"exponent\":-1"),
        query("[0.3,0,1]", 4.5, "exact"),
        good.replace("[0,0,2]", "[0,0,0]"),
        good.replace("\"method\"", "\"colour\""),
        good.clone(),
    ]
    .join("\n");
    let (ok, lines) = run(&input);
    assert!(!ok);
    assert_eq!(lines.len(), 8);
    assert!(lines[0].get("diffuse").is_some());
    assert!(lines[7].get("specular").is_some());
    let error = |i: usize| lines[i]["error"].as_str().unwrap().to_string();
    assert!(
        error(1).starts_with("line 2: invalid query"),
        "{}",
        error(1)
    );
    assert!(error(2).starts_with("line 3: light:") && error(2).contains("not planar"));
    assert!(error(3).starts_with("line 4:") && error(3).contains("exponent"));
    assert!(error(4).starts_with("line 5:") && error(4).contains("integer"));
    assert!(error(5).starts_with("line 6:") && error(5).contains("normal has zero length"));
    assert!(error(6).starts_with("line 7:") && error(6).contains("colour"));
}

#[test]
fn a_bow_tie_outline_is_refused_as_self_intersecting() {
    // Edges 1–2 and 3–0 of this uneven bow-tie cross.
    let bow = "[[0,0,2],[2,1,2],[2,0,2],[0,1.5,2]]";
    let good = query("[0.3,0,1]", 4.0, "exact");
    let input = [good.clone(), good.replace(LIGHT, bow)].join("\n");
    let (ok, lines) = run(&input);
    assert!(!ok, "a bow-tie must fail the run");
    assert!(lines[0].get("diffuse").is_some());
    let error = lines[1]["error"].as_str().unwrap();
    assert!(
        error.starts_with("line 2: light:") && error.contains("self-intersecting"),
        "{error}"
    );
    assert!(error.contains("0–1") && error.contains("2–3"), "{error}");
}

#[test]
fn a_region_with_a_hole_is_the_outline_minus_the_hole() {
    // The outline of LIGHT with a clockwise square hole around the point's
    // zenith: the answer is the library's for the same region, and D is
    // the outline's minus the hole's.
    let hole = "[[-0.2,-0.2,2],[0.2,-0.2,2],[0.2,0.2,2],[-0.2,0.2,2]]";
    let region = format!("[{LIGHT},{hole}]");
    let good = query("[0.3,0,1]", 8.0, "exact");
    let hole_ccw = "[[-0.2,-0.2,2],[-0.2,0.2,2],[0.2,0.2,2],[0.2,-0.2,2]]";
    let input = [
        good.replace(LIGHT, &region),
        good.clone(),
        good.replace(LIGHT, hole_ccw),
        // A "hole" outside its outer boundary is refused.
        good.replace(
            LIGHT,
            &format!("[{LIGHT},[[3,3,2],[3.5,3,2],[3.5,3.5,2],[3,3.5,2]]]"),
        ),
        // Neither points nor contours.
        good.replace(LIGHT, "[1,2,3]"),
    ]
    .join("\n");
    let (ok, lines) = run(&input);
    assert!(!ok);
    let value = |i: usize, key: &str| lines[i][key].as_f64().unwrap();
    for key in ["diffuse", "specular"] {
        let difference = value(1, key) - value(2, key);
        assert!(
            (value(0, key) - difference).abs() < 1e-12,
            "{key}: {} vs {difference}",
            value(0, key)
        );
    }
    assert!(value(2, "diffuse") > 0.01, "the hole is seen");
    let error = lines[3]["error"].as_str().unwrap();
    assert!(
        error.starts_with("line 4: light:") && error.contains("not inside an outer boundary"),
        "{error}"
    );
    let error = lines[4]["error"].as_str().unwrap();
    assert!(
        error.starts_with("line 5: invalid query") && error.contains("list of contours"),
        "{error}"
    );
    let square = |h: f64, s: f64| {
        vec![
            DVec3::new(-s, -s, h),
            DVec3::new(-s, s, h),
            DVec3::new(s, s, h),
            DVec3::new(s, -s, h),
        ]
    };
    let library = Region::new(vec![square(2.0, 0.5), {
        let mut hole = square(2.0, 0.2);
        hole.reverse();
        hole
    }])
    .unwrap();
    let point = ShadingPoint::new(
        DVec3::new(0.2, 0.1, 0.0),
        DVec3::Z,
        DVec3::new(0.3, 0.0, 1.0),
    )
    .unwrap();
    let expected = Kernel::new(8.0, Method::Exact)
        .unwrap()
        .shade(&library, &point);
    assert!((value(0, "diffuse") - expected.diffuse).abs() < 1e-15);
    assert!((value(0, "specular") - expected.specular).abs() < 1e-15);
}

#[test]
fn occluders_give_the_kernel_on_the_hand_built_visible_region() {
    // The unit square light at height 2 over the square occluder
    // [-0.1, 0.15]² at height 1 (two triangles, one reversed), seen from
    // P = (0.05, -0.02, 0): the shadow is [-0.25, 0.25] × [-0.18, 0.32]
    // (x' = 2x − p), so the visible region is the light with that hole.
    let c = |x: f64, y: f64| format!("[{x},{y},1]");
    let occluders = format!(
        "[[{},{},{}],[{},{},{}]]",
        c(-0.1, -0.1),
        c(0.15, -0.1),
        c(0.15, 0.15),
        c(-0.1, -0.1),
        c(-0.1, 0.15),
        c(0.15, 0.15)
    );
    let line = format!(
        r#"{{"point":[0.05,-0.02,0],"normal":[0.1,0,1],"view":[0.3,-0.2,1],"light":{LIGHT},"exponent":20,"method":"exact","occluders":{occluders}}}"#
    );
    let (ok, lines) = run(&(line + "\n"));
    assert!(ok, "{lines:?}");
    let at = |x: f64, y: f64| DVec3::new(x, y, 2.0);
    let region = Region::new(vec![
        vec![at(-0.5, -0.5), at(-0.5, 0.5), at(0.5, 0.5), at(0.5, -0.5)],
        vec![
            at(-0.25, -0.18),
            at(0.25, -0.18),
            at(0.25, 0.32),
            at(-0.25, 0.32),
        ],
    ])
    .unwrap();
    let point = ShadingPoint::new(
        DVec3::new(0.05, -0.02, 0.0),
        DVec3::new(0.1, 0.0, 1.0),
        DVec3::new(0.3, -0.2, 1.0),
    )
    .unwrap();
    let want = Kernel::new(20.0, Method::Exact)
        .unwrap()
        .shade(&region, &point);
    common::assert_matches(&lines[0], want);
}

#[test]
fn bad_occluders_are_errors_in_place() {
    let good = query("[0,0,1]", 8.0, "exact");
    let nan_like = good.replace(
        r#""method":"exact""#,
        r#""method":"exact","occluders":[[[0,0,1],[1,0,1],[0,1e999,1]]]"#,
    );
    let short = good.replace(
        r#""method":"exact""#,
        r#""method":"exact","occluders":[[[0,0,1],[1,0,1]]]"#,
    );
    let (ok, lines) = run(&format!("{good}\n{nan_like}\n{short}\n"));
    assert!(!ok);
    assert!(lines[0]["diffuse"].is_f64());
    let second = lines[1]["error"].as_str().unwrap();
    assert!(second.starts_with("line 2: "), "{second}");
    let third = lines[2]["error"].as_str().unwrap();
    assert!(third.starts_with("line 3: invalid query"), "{third}");
}
