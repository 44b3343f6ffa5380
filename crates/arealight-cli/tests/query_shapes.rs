//! `arealight query` with shape lights: the sphere's closed forms through
//! the command line, and errors that name the field.

mod common;

use common::run;

#[test]
fn sphere_closed_forms_through_the_command_line() {
    // P at the origin, the sphere's centre at height 2 and 0.5 sideways;
    // N tilted so the sphere is above the horizon; E_r towards the centre.
    let (c, r) = ([0.5f64, 0.0, 2.0], 0.3f64);
    let d = (c[0] * c[0] + c[2] * c[2]).sqrt();
    let axis = [c[0] / d, 0.0, c[2] / d];
    let n = [0.1f64, 0.2, 1.0];
    let n_len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    let cos_theta = (n[0] * axis[0] + n[1] * axis[1] + n[2] * axis[2]) / n_len;
    // A view whose mirror about N is the axis: E = 2 (N·a) N − a.
    let nu = [n[0] / n_len, n[1] / n_len, n[2] / n_len];
    let view: Vec<f64> = (0..3).map(|i| 2.0 * cos_theta * nu[i] - axis[i]).collect();
    let gamma = (r / d).asin();
    let mut input = String::new();
    for &(exponent, tolerance) in &[(1.0, 1e-4), (16.0, 1e-6), (256.0, 1e-6), (4096.0, 1e-4)] {
        input += &format!(
            r#"{{"point":[0,0,0],"normal":{n:?},"view":{view:?},"exponent":{exponent},"method":"exact","light":{{"type":"sphere","center":{c:?},"radius":{r},"tolerance":{tolerance}}}}}"#
        );
        input += "\n";
    }
    let (ok, lines) = run(&input);
    assert!(ok, "{lines:?}");
    for (line, &(exponent, tolerance)) in
        lines
            .iter()
            .zip(&[(1.0, 1e-4), (16.0, 1e-6), (256.0, 1e-6), (4096.0, 1e-4)])
    {
        // Form factor of a sphere, (r/d)² cos θ; and S = 1 − cos^{n+1} γ.
        let diffuse = line["diffuse"].as_f64().unwrap();
        let specular = line["specular"].as_f64().unwrap();
        let form_factor = (r / d).powi(2) * cos_theta;
        assert!(
            (diffuse - form_factor).abs() < 1e-12,
            "D {diffuse} vs {form_factor}"
        );
        let lobe = 1.0 - gamma.cos().powf(exponent + 1.0);
        assert!(
            (specular - lobe).abs() <= tolerance,
            "n {exponent}: S {specular} vs {lobe}"
        );
    }
}

#[test]
fn every_shape_type_answers() {
    let base = r#""point":[0,0,0],"normal":[0,0,1],"view":[0.2,0,1],"exponent":8"#;
    let lights = [
        r#"{"type":"sphere","center":[0,0,2],"radius":0.3}"#,
        r#"{"type":"disk","center":[0,0,2],"normal":[0,0,-1],"radius":0.3,"segments":64}"#,
        r#"{"type":"cylinder","p0":[-0.5,0,2],"p1":[0.5,0,2],"radius":0.05,"caps":false}"#,
        r#"{"type":"box","min":[-0.2,-0.2,1.8],"max":[0.2,0.2,2.2]}"#,
    ];
    let input: String = lights
        .iter()
        .map(|l| format!("{{{base},\"light\":{l}}}\n"))
        .collect();
    let (ok, lines) = run(&input);
    assert!(ok, "{lines:?}");
    for line in &lines {
        let d = line["diffuse"].as_f64().unwrap();
        assert!(d > 0.0 && d < 0.1, "{line}");
    }
}

#[test]
fn bad_shapes_name_the_field() {
    let base = r#""point":[0,0,0],"normal":[0,0,1],"view":[0,0,1],"exponent":8"#;
    let cases = [
        (
            r#"{"type":"sphere","center":[0,0,2],"radius":-1}"#,
            "radius",
        ),
        (r#"{"type":"sphere","center":[0,0,2]}"#, "missing `radius`"),
        (
            r#"{"type":"sphere","center":[0,0,2],"radius":1,"tolerance":1e-4,"segments":8}"#,
            "not both",
        ),
        (
            r#"{"type":"disk","center":[0,0,2],"normal":[0,0,0],"radius":1}"#,
            "normal",
        ),
        (
            r#"{"type":"cylinder","p0":[0,0,2],"p1":[0,0,2],"radius":1}"#,
            "p1",
        ),
        (r#"{"type":"box","min":[0,0,2],"max":[1,1,1]}"#, "max"),
        (
            r#"{"type":"sphere","center":[0,0,2],"radius":1,"normal":[0,0,1]}"#,
            "`normal` does not apply",
        ),
        (r#"{"type":"cone","center":[0,0,2]}"#, "unknown light type"),
    ];
    let input: String = cases
        .iter()
        .map(|(l, _)| format!("{{{base},\"light\":{l}}}\n"))
        .collect();
    let (ok, lines) = run(&input);
    assert!(!ok);
    for (line, (_, expected)) in lines.iter().zip(&cases) {
        let error = line["error"].as_str().unwrap_or_default();
        assert!(
            error.contains(expected),
            "{error:?} does not contain {expected:?}"
        );
    }
}

#[test]
fn occluders_shadow_a_shape_light_as_the_library_does() {
    // A one-sided disk (48-gon) at height 2 facing down over a parallel
    // square occluder at height 1.2 (two triangles, one reversed): the
    // visible region is the disk's polygon with the square's central
    // projection from P as a hole, and the kernel's closed forms over that
    // hand-built region must match the command line's answer.
    use arealight::{
        DVec3, DiskLight, Kernel, Method, Region, Resolution, ShadingPoint, ShapeLight,
    };
    let (h, k, a) = (2.0, 1.2, 0.15);
    let p = DVec3::new(0.2, -0.1, 0.0);
    let (n, e) = (DVec3::new(0.1, 0.2, 1.0), DVec3::new(0.1, 0.3, 1.0));
    let c = |x: f64, y: f64| format!("[{x},{y},{k}]");
    let occluders = format!(
        "[[{},{},{}],[{},{},{}]]",
        c(-a, -a),
        c(a, -a),
        c(a, a),
        c(-a, -a),
        c(-a, a),
        c(a, a)
    );
    let line = format!(
        r#"{{"point":[0.2,-0.1,0],"normal":[0.1,0.2,1],"view":[0.1,0.3,1],"light":{{"type":"disk","center":[0,0,{h}],"normal":[0,0,-1],"radius":0.7,"segments":48}},"exponent":16,"method":"exact","occluders":{occluders}}}"#
    );
    let (ok, lines) = run(&format!("{line}\n"));
    assert!(ok, "{lines:?}");
    let disk = ShapeLight::Disk(
        DiskLight::new(
            DVec3::new(0.0, 0.0, h),
            -DVec3::Z,
            0.7,
            Resolution::Segments(48),
        )
        .unwrap(),
    );
    let point = ShadingPoint::new(p, n, e).unwrap();
    let polygon = disk
        .region(&point, 16.0)
        .unwrap()
        .contours()
        .next()
        .unwrap()
        .to_vec();
    let hole: Vec<DVec3> = [(-a, -a), (a, -a), (a, a), (-a, a)]
        .iter()
        .map(|&(x, y)| {
            let q = DVec3::new(x, y, k);
            p + (q - p) * ((h - p.z) / (q.z - p.z))
        })
        .collect();
    let want = Kernel::new(16.0, Method::Exact)
        .unwrap()
        .shade(&Region::new(vec![polygon, hole]).unwrap(), &point);
    common::assert_matches(&lines[0], want);
    // And the shadow is real: less than the unshadowed disk.
    let free = run(&format!(
        "{}\n",
        line.replace(&format!(r#","occluders":{occluders}"#), "")
    ))
    .1;
    assert!(free[0]["diffuse"].as_f64().unwrap() > lines[0]["diffuse"].as_f64().unwrap() + 1e-3);
}

#[test]
fn bad_occluders_with_a_shape_light_are_errors_in_place() {
    let sphere = r#"{"point":[0,0,0],"normal":[0,0,1],"view":[0,0,1],"light":{"type":"sphere","center":[0,0,2],"radius":0.3},"exponent":10,"occluders":[[[-0.1,-0.1,1],[0.1,-0.1,1]]]}"#;
    let (ok, lines) = run(&format!("{sphere}\n"));
    assert!(!ok);
    let error = lines[0]["error"].as_str().expect("an error line");
    assert!(
        error.starts_with("line 1: invalid query") && error.contains("column"),
        "{error}"
    );
}
