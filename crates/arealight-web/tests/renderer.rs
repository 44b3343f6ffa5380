//! The page's renderer, natively: the views, the comparison, the drags.

use arealight_web::{DragMode, Renderer, Settings, Shape};

fn small(method: &str, compare: Option<&str>) -> Settings {
    Settings {
        width: 48,
        height: 40,
        method: method.into(),
        compare: compare.map(Into::into),
        ..Settings::default()
    }
}

/// View `v` of the frame as RGBA rows.
fn view(r: &Renderer, v: u32) -> Vec<u8> {
    let (w, h, stride) = (r.settings().width, r.height(), r.width());
    let mut out = Vec::new();
    for y in 0..h {
        let start = ((y * stride + v * w) * 4) as usize;
        out.extend_from_slice(&r.rgba()[start..start + (w * 4) as usize]);
    }
    out
}

#[test]
fn comparing_a_method_with_itself_gives_equal_views_and_a_black_difference() {
    let mut r = Renderer::new(small("chebyshev", Some("chebyshev"))).unwrap();
    let p = r.render_frame();
    assert_eq!(
        (p.max_diffuse_difference, p.max_specular_difference),
        (0.0, 0.0)
    );
    assert_eq!(view(&r, 0), view(&r, 1));
    assert!(view(&r, 2).chunks(4).all(|px| px == [0, 0, 0, 255]));
    // And the single view is the same image.
    let mut single = Renderer::new(small("chebyshev", None)).unwrap();
    single.render_frame();
    assert_eq!(single.rgba(), &view(&r, 0)[..]);
}

#[test]
fn chebyshev_is_within_its_tolerance_of_the_exact_recurrence_over_the_frame() {
    // README: |S − S_exact| ≤ TOL; D is Lambert's closed form in both.
    for shape in [Shape::Quad, Shape::Star] {
        let mut settings = small("chebyshev:1e-6", Some("exact"));
        settings.light.shape = shape;
        let mut r = Renderer::new(settings).unwrap();
        let p = r.render_frame();
        assert_eq!(p.max_diffuse_difference, 0.0);
        assert!(p.max_specular_difference <= 1e-6, "{p:?}");
        assert!(
            p.max_specular_difference > 0.0,
            "the two methods are not the same code"
        );
    }
}

#[test]
fn a_few_point_lights_differ_visibly_from_the_exact_shading() {
    let mut r = Renderer::new(small("exact", Some("points:1"))).unwrap();
    let p = r.render_frame();
    assert!(
        p.max_diffuse_difference > 1e-3 && p.max_specular_difference > 1e-2,
        "{p:?}"
    );
    assert!(view(&r, 2).chunks(4).any(|px| px[0] > 0 || px[2] > 0));
}

#[test]
fn moving_follows_the_cursor_and_the_frame_changes() {
    let mut r = Renderer::new(small("chebyshev", None)).unwrap();
    r.render_frame();
    let before = r.rgba().to_vec();
    let start = r.light_on_screen().unwrap();
    let to = [start[0] + 7.0, start[1] - 3.0];
    assert!(r.drag(DragMode::Move, start, to));
    let end = r.light_on_screen().unwrap();
    assert!(
        (end[0] - to[0]).abs() < 1e-6 && (end[1] - to[1]).abs() < 1e-6,
        "{end:?} vs {to:?}"
    );
    assert!(!r.progress().done, "a drag restarts the frame");
    r.render_frame();
    assert_ne!(r.rgba(), &before[..]);
}

#[test]
fn turning_pushing_and_resizing_change_the_pose() {
    let mut r = Renderer::new(small("chebyshev", None)).unwrap();
    let light = r.settings().light.clone();
    assert!(r.drag(DragMode::Turn, [10.0, 10.0], [30.0, 14.0]));
    assert_eq!(r.settings().light.yaw, light.yaw + 10.0);
    assert_eq!(r.settings().light.pitch, light.pitch + 2.0);
    assert!(r.drag(DragMode::Push, [10.0, 20.0], [10.0, 10.0]));
    assert!(
        r.settings().light.centre[1] > light.centre[1],
        "pushed toward the wall"
    );
    let c = r.light_on_screen().unwrap();
    assert!(r.drag(DragMode::Resize, [c[0] + 5.0, c[1]], [c[0] + 10.0, c[1]]));
    assert!((r.settings().light.size - 2.0 * light.size).abs() < 1e-12);
}

#[test]
fn bad_settings_are_rejected_and_change_nothing() {
    let mut r = Renderer::new(small("chebyshev", None)).unwrap();
    let settings = r.settings().clone();
    for (bad, needle) in [
        (
            Settings {
                method: "simpson".into(),
                ..settings.clone()
            },
            "method",
        ),
        (
            Settings {
                exponent: 2.5,
                method: "exact".into(),
                ..settings.clone()
            },
            "integer",
        ),
        (
            Settings {
                compare: Some("points:0".into()),
                ..settings.clone()
            },
            "compare",
        ),
    ] {
        let err = r.configure(bad).unwrap_err().to_string();
        assert!(err.contains(needle), "{err}");
        assert_eq!(r.settings(), &settings);
    }
    // The first method's kernel is the one in use, the second cannot be
    // built: still nothing changes, and the frame renders as before.
    r.render_frame();
    let before = r.rgba().to_vec();
    let half = Settings {
        compare: Some("chebyshev:1e-30".into()),
        ..settings.clone()
    };
    let err = r.configure(half).unwrap_err().to_string();
    assert!(
        err.contains("compare") && err.contains("tolerance"),
        "{err}"
    );
    assert_eq!(r.settings(), &settings);
    r.render_frame();
    assert_eq!(r.rgba(), &before[..]);
    let mut crossing = settings.clone();
    crossing.light.shape = Shape::Polygon {
        outline: vec![[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]],
    };
    assert!(r
        .configure(crossing)
        .unwrap_err()
        .to_string()
        .contains("cross"));
}
