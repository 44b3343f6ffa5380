//! The sampling baselines against independent references.
//!
//! * `Method::Points`: the point-light approximation of Tanaka–Takahashi
//!   1991, §4.4 (Fig. 10) — its error must fall as K grows.
//! * `Method::MonteCarlo`: stratified solid-angle sampling (Arvo 1995,
//!   "Stratified sampling of spherical triangles") — its mean over seeds
//!   must converge to the exact D and S.
//!
//! References: D from the kernel's Lambert form (Tanaka–Takahashi 1991,
//! eq. 12), and D and S both by nested double-exponential quadrature over
//! the light's area, written here independently of the kernel: the light's
//! triangles are clipped by the planes `N·(x − P) = 0` (and
//! `E_r·(x − P) = 0` for S), so the integrands are smooth on each piece.

use std::f64::consts::{PI, TAU};
use std::sync::OnceLock;

use arealight::internals::triangulate;
use arealight::Triangle;
use arealight::{DVec3, Error, Kernel, Method, PolygonLight, Shading, ShadingPoint};

/// One test configuration.
struct Scene {
    name: &'static str,
    light: PolygonLight,
    point: ShadingPoint,
    exponent: f64,
}

fn rectangle(corner: DVec3, u: DVec3, v: DVec3) -> PolygonLight {
    PolygonLight::new(vec![corner, corner + u, corner + u + v, corner + v]).unwrap()
}

fn star(centre: DVec3, outer: f64, inner: f64) -> PolygonLight {
    // Facing down (clockwise seen from above).
    let v: Vec<DVec3> = (0..10)
        .map(|i| {
            let r = if i % 2 == 0 { outer } else { inner };
            let phi = -TAU * i as f64 / 10.0;
            centre + DVec3::new(r * phi.cos(), r * phi.sin(), 0.0)
        })
        .collect();
    PolygonLight::new(v).unwrap()
}

fn point(p: DVec3, n: DVec3, e: DVec3) -> ShadingPoint {
    ShadingPoint::new(p, n, e).unwrap()
}

/// The view direction whose mirror about `n` at `p` points at `target`.
fn view_mirroring(p: DVec3, n: DVec3, target: DVec3) -> DVec3 {
    let (n, d) = (n.normalize(), (target - p).normalize());
    2.0 * n.dot(d) * n - d
}

fn scenes() -> Vec<Scene> {
    let ceiling = rectangle(
        DVec3::new(-0.5, -0.5, 2.0),
        DVec3::new(0.0, 1.0, 0.0),
        DVec3::new(1.0, 0.0, 0.0),
    );
    vec![
        Scene {
            name: "ceiling light, n = 8",
            light: ceiling.clone(),
            point: point(DVec3::ZERO, DVec3::Z, DVec3::new(0.3, 0.0, 1.0)),
            exponent: 8.0,
        },
        Scene {
            name: "ceiling light, n = 64",
            light: ceiling,
            point: point(
                DVec3::new(0.2, 0.1, 0.0),
                DVec3::Z,
                DVec3::new(0.5, 0.2, 1.0),
            ),
            exponent: 64.0,
        },
        Scene {
            // Tanaka–Takahashi 1991, Fig. 7–8: a star above a tilted floor,
            // seen so that E_r points at one of its tips.
            name: "star over tilted floor, n = 16",
            light: star(DVec3::new(0.0, 0.0, 1.5), 1.0, 0.4),
            point: point(
                DVec3::new(0.7, 0.2, 0.0),
                DVec3::new(0.3, 0.0, 1.0),
                view_mirroring(
                    DVec3::new(0.7, 0.2, 0.0),
                    DVec3::new(0.3, 0.0, 1.0),
                    DVec3::new(0.75, 0.1, 1.5),
                ),
            ),
            exponent: 16.0,
        },
        Scene {
            // A wall light cut by the horizon and by the lobe's hemisphere.
            name: "wall light across the horizon, n = 4.5",
            light: rectangle(
                DVec3::new(1.0, -1.0, -0.5),
                DVec3::new(0.0, 0.0, 1.5),
                DVec3::new(0.0, 2.0, 0.0),
            ),
            point: point(DVec3::ZERO, DVec3::Z, DVec3::new(-1.0, 0.3, 0.4)),
            exponent: 4.5,
        },
        Scene {
            // Solid angle near 2π: Arvo's map on near-hemispherical triangles.
            name: "light just above the point, n = 2",
            light: rectangle(
                DVec3::new(-1.0, -1.0, 0.05),
                DVec3::new(0.0, 2.0, 0.0),
                DVec3::new(2.0, 0.0, 0.0),
            ),
            point: point(
                DVec3::new(0.1, 0.0, 0.0),
                DVec3::Z,
                DVec3::new(0.2, 0.1, 1.0),
            ),
            exponent: 2.0,
        },
        Scene {
            // Ω ≈ 1e-11 sr: below MIN_SPHERICAL_SAMPLING_SOLID_ANGLE, so the
            // Monte Carlo estimator samples by area.
            name: "tiny far light, n = 1",
            light: rectangle(
                DVec3::new(10.0, 0.0, 30.0),
                DVec3::new(0.0, 1e-4, 0.0),
                DVec3::new(1e-4, 0.0, 0.0),
            ),
            point: point(
                DVec3::ZERO,
                DVec3::new(0.1, 0.0, 1.0),
                DVec3::new(-0.3, 0.0, 1.0),
            ),
            exponent: 1.0,
        },
    ]
}

/// Sutherland–Hodgman: the part of a convex polygon with `m·(x − p) ≥ 0`.
fn clip(polygon: &[DVec3], p: DVec3, m: DVec3) -> Vec<DVec3> {
    let mut out = Vec::new();
    for i in 0..polygon.len() {
        let (a, b) = (polygon[i], polygon[(i + 1) % polygon.len()]);
        let (da, db) = (m.dot(a - p), m.dot(b - p));
        if da >= 0.0 {
            out.push(a);
        }
        if (da > 0.0 && db < 0.0) || (da < 0.0 && db > 0.0) {
            out.push(a + (b - a) * (da / (da - db)));
        }
    }
    out
}

/// `∫_T f dA` by nested double-exponential quadrature on the Duffy map.
fn integrate_over(t: &Triangle, f: &dyn Fn(DVec3) -> f64) -> f64 {
    let twice_area = 2.0 * t.area();
    let outer = |v: f64| {
        quadrature::integrate(
            |s| f(t.a + s * (1.0 - v) * (t.b - t.a) + v * (t.c - t.a)),
            0.0,
            1.0,
            1e-14,
        )
        .integral
            * (1.0 - v)
            * twice_area
    };
    // Panels graded toward the apex c (v = 1), where a peak may sit:
    // [0, 1/2], [1/2, 3/4], … down to 2⁻¹⁰ (peaks here are ≥ 1e-2 wide).
    let mut sum = 0.0;
    let (mut lo, mut width) = (0.0, 0.5);
    for _ in 0..10 {
        sum += quadrature::integrate(outer, lo, lo + width, 1e-14).integral;
        lo += width;
        width *= 0.5;
    }
    sum + quadrature::integrate(outer, lo, 1.0, 1e-14).integral
}

/// Triangles of the convex `polygon`, fanned around its point nearest to
/// `peak` (the peak itself when inside, else a point of its boundary), so
/// that a peak of the integrand sits at a vertex, where the Duffy map and
/// the double-exponential rule resolve it. That point is each triangle's
/// third vertex, the apex of the Duffy map.
fn fan(polygon: &[DVec3], peak: DVec3) -> Vec<Triangle> {
    let m = polygon.len();
    if m < 3 {
        return Vec::new();
    }
    let normal = (polygon[1] - polygon[0]).cross(polygon[2] - polygon[0]);
    let edges = || (0..m).map(|i| (polygon[i], polygon[(i + 1) % m]));
    let inside = edges().all(|(a, b)| (b - a).cross(peak - a).dot(normal) > 0.0);
    let centre = if inside {
        peak
    } else {
        edges()
            .map(|(a, b)| {
                let t = ((peak - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
                a + t * (b - a)
            })
            .min_by(|x, y| (*x - peak).length().total_cmp(&(*y - peak).length()))
            .unwrap()
    };
    // Each base is split where it passes closest to the centre, so that
    // the inner integral along it meets the peak's shadow at an end point.
    let scale = normal.length();
    edges()
        .flat_map(|(a, b)| {
            let t = ((centre - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
            let m = a + t * (b - a);
            [Triangle::new(a, m, centre), Triangle::new(m, b, centre)]
        })
        .filter(|t| t.twice_area_vector().length() > 1e-14 * scale)
        .collect()
}

/// `∫_light f dA` over the part on the positive side of every plane
/// `m·(x − P) ≥ 0` in `cuts`, split at each of `peaks` (points on the
/// light's plane where f is sharpest).
fn integrate_light(
    light: &PolygonLight,
    p: DVec3,
    cuts: &[DVec3],
    peaks: &[DVec3],
    f: &dyn Fn(DVec3) -> f64,
) -> f64 {
    let mut sum = 0.0;
    for t in triangulate(light.vertices(), light.normal()) {
        let mut piece = vec![t.a, t.b, t.c];
        for &m in cuts {
            piece = clip(&piece, p, m);
        }
        let mut parts = vec![piece];
        for &peak in peaks {
            parts = parts
                .iter()
                .flat_map(|poly| fan(poly, peak))
                .map(|t| vec![t.a, t.b, t.c])
                .collect();
        }
        for part in parts {
            // A triangle keeps its vertex order (its apex at a peak).
            let triangles = match part[..] {
                [a, b, c] => vec![Triangle::new(a, b, c)],
                _ => fan(&part, part[0] + 1e-3 * (part[1] - part[0])),
            };
            for t in triangles {
                sum += integrate_over(&t, f);
            }
        }
    }
    sum
}

/// Where the ray from `p` along `dir` meets the light's plane (if ahead).
fn on_plane(light: &PolygonLight, p: DVec3, dir: DVec3) -> Option<DVec3> {
    let h = light.signed_distance(p);
    let toward = -light.normal().dot(dir);
    (toward > 0.0).then(|| p + dir * (h / toward))
}

/// D and S by quadrature over the light (`docs/model.md`, the model):
/// `dω = cos ψ dA / r²`, `cos ψ / r² = h / r³`.
fn quadrature_reference(scene: &Scene) -> Shading {
    let (p, n, w) = (
        scene.point.position(),
        scene.point.normal(),
        scene.point.mirror(),
    );
    let h = scene.light.signed_distance(p);
    let exponent = scene.exponent;
    let solid = |x: DVec3| h / (x - p).length().powi(3);
    let d = |x: DVec3| n.dot((x - p).normalize()) / PI * solid(x);
    let s = |x: DVec3| {
        (exponent + 1.0) / TAU * w.dot((x - p).normalize()).max(0.0).powf(exponent) * solid(x)
    };
    // Peaks: the foot of P on the light's plane (where h / r³ is largest)
    // and the point hit along E_r (the lobe's axis).
    let foot = on_plane(&scene.light, p, -scene.light.normal()).into_iter();
    let peaks: Vec<DVec3> = foot.chain(on_plane(&scene.light, p, w)).collect();
    Shading {
        diffuse: integrate_light(&scene.light, p, &[n], &peaks[..1], &d),
        specular: integrate_light(&scene.light, p, &[n, w], &peaks, &s),
    }
}

/// [`quadrature_reference`] of every scene, computed once per test run.
fn references() -> &'static [Shading] {
    static REFERENCES: OnceLock<Vec<Shading>> = OnceLock::new();
    REFERENCES.get_or_init(|| scenes().iter().map(quadrature_reference).collect())
}

/// The kernel's exact D (Lambert, Tanaka–Takahashi 1991, eq. 12).
fn lambert(scene: &Scene) -> f64 {
    Kernel::new(
        scene.exponent,
        Method::Chebyshev {
            tolerance: arealight::DEFAULT_TOLERANCE,
        },
    )
    .unwrap()
    .shade(&scene.light, &scene.point)
    .diffuse
}

fn shade(scene: &Scene, method: Method) -> Shading {
    Kernel::new(scene.exponent, method)
        .unwrap()
        .shade(&scene.light, &scene.point)
}

#[test]
fn quadrature_reference_agrees_with_the_kernel() {
    // The independent reference reproduces the kernel's exact D
    // (Tanaka–Takahashi 1991, eq. 12) and S.
    for (scene, q) in scenes().iter().zip(references()) {
        let d = lambert(scene);
        assert!(d > 0.0, "{}", scene.name);
        assert!(
            (q.diffuse - d).abs() < 1e-9 * d.max(1e-3),
            "{}: quadrature {} vs Lambert {}",
            scene.name,
            q.diffuse,
            d
        );
        assert!(q.specular > 0.0, "{}", scene.name);
        // And the kernel's exact S (Arvo's recurrence, integer n) or its
        // Chebyshev S (paper eq. 13–25) at a tight tolerance.
        let method = if scene.exponent.fract() == 0.0 {
            Method::Exact
        } else {
            Method::Chebyshev { tolerance: 1e-9 }
        };
        let s = shade(scene, method).specular;
        assert!(
            (q.specular - s).abs() < 1e-8 * s.max(1e-3),
            "{}: quadrature S {} vs {method} {}",
            scene.name,
            q.specular,
            s
        );
    }
}

/// Mean and standard error of D and S over `runs` seeds.
struct Estimate {
    mean: Shading,
    standard_error: Shading,
}

fn monte_carlo(scene: &Scene, samples: u32, runs: u64) -> Estimate {
    let (mut sum, mut sum2) = (Shading::default(), Shading::default());
    for seed in 0..runs {
        let s = shade(scene, Method::MonteCarlo { samples, seed });
        sum.diffuse += s.diffuse;
        sum.specular += s.specular;
        sum2.diffuse += s.diffuse * s.diffuse;
        sum2.specular += s.specular * s.specular;
    }
    let m = runs as f64;
    let mean = Shading {
        diffuse: sum.diffuse / m,
        specular: sum.specular / m,
    };
    let se = |s2: f64, mu: f64| ((s2 / m - mu * mu).max(0.0) / (m - 1.0)).sqrt();
    Estimate {
        standard_error: Shading {
            diffuse: se(sum2.diffuse, mean.diffuse),
            specular: se(sum2.specular, mean.specular),
        },
        mean,
    }
}

#[test]
fn monte_carlo_mean_converges_to_the_exact_values() {
    // Arvo 1995: the estimator is unbiased, so over many seeds its mean
    // lies within a few standard errors of the exact D and S — for
    // stratified (N = 16), uneven-row (N = 7) and single-sample layouts.
    for (scene, exact) in scenes().iter().zip(references()) {
        for (samples, runs) in [(16, 400), (7, 600), (1, 20_000)] {
            let e = monte_carlo(scene, samples, runs);
            for (what, mean, se, reference) in [
                ("D", e.mean.diffuse, e.standard_error.diffuse, exact.diffuse),
                (
                    "S",
                    e.mean.specular,
                    e.standard_error.specular,
                    exact.specular,
                ),
            ] {
                assert!(
                    (mean - reference).abs() <= 5.0 * se + 1e-12 * reference,
                    "{}, N = {samples}: {what} = {mean} ± {se}, exact {reference}",
                    scene.name
                );
                // The check has power: the standard error is small.
                assert!(
                    se < 0.05 * reference,
                    "{}, N = {samples}: {what} se {se} vs {reference}",
                    scene.name
                );
            }
        }
    }
}

#[test]
fn stratification_beats_independent_sampling() {
    // With a 2-D stratified layout the RMS error falls faster than
    // N^(-1/2): 16× the samples cut it by more than √16 = 4.
    for (scene, exact) in scenes().iter().zip(references()) {
        if !scene.name.starts_with("star") {
            continue;
        }
        let rms = |samples: u32| {
            let runs = 200;
            let sq: f64 = (0..runs)
                .map(|seed| {
                    let s = shade(scene, Method::MonteCarlo { samples, seed });
                    (s.diffuse - exact.diffuse).powi(2)
                })
                .sum();
            (sq / runs as f64).sqrt()
        };
        let (coarse, fine) = (rms(16), rms(256));
        assert!(fine < coarse / 4.0, "{}: {coarse:e} → {fine:e}", scene.name);
    }
}

/// Least-squares slope of `ln y` against `ln x`.
fn log_log_slope(x: &[f64], y: &[f64]) -> f64 {
    let (lx, ly): (Vec<f64>, Vec<f64>) = x.iter().zip(y).map(|(a, b)| (a.ln(), b.ln())).unzip();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

#[test]
fn point_light_error_falls_as_k_grows() {
    // Tanaka–Takahashi 1991, §4.4: more point lights, closer to the exact
    // shading. With each point at its cell's centroid this is a midpoint
    // rule: where the integrand is smooth over the light its error falls
    // like 1/K (slope −1 in K), where the horizon or the lobe's edge cuts
    // the light (a kink inside some cells) like K^(-1/2).
    let counts: Vec<u32> = (2..=8).map(|j| 4u32.pow(j)).collect();
    let ks: Vec<f64> = counts.iter().map(|&k| k as f64).collect();
    for (scene, exact) in scenes().iter().zip(references()) {
        let error = |count: u32| {
            let s = shade(scene, Method::Points { count });
            ((s.diffuse - exact.diffuse) / exact.diffuse)
                .abs()
                .max(((s.specular - exact.specular) / exact.specular).abs())
        };
        let errors: Vec<f64> = counts.iter().map(|&k| error(k)).collect();
        if scene.name.starts_with("tiny") {
            // Already the point-source limit: exact to rounding for any K.
            assert!(
                errors.iter().all(|&e| e < 1e-9),
                "{}: {errors:?}",
                scene.name
            );
            continue;
        }
        let (p, n, w) = (
            scene.point.position(),
            scene.point.normal(),
            scene.point.mirror(),
        );
        let cut = scene
            .light
            .vertices()
            .iter()
            .any(|&v| n.dot(v - p) < 0.0 || w.dot(v - p) < 0.0);
        let slope = log_log_slope(&ks, &errors);
        let expected = if cut { -0.4 } else { -0.75 };
        assert!(
            slope < expected,
            "{}: slope {slope:.2} (cut: {cut}), errors {errors:?} for K = {counts:?}",
            scene.name
        );
        assert!(errors[6] < errors[0] / 50.0, "{}: {errors:?}", scene.name);
    }
}

#[test]
fn results_are_deterministic_and_seeded() {
    let scene = &scenes()[2];
    let method = Method::MonteCarlo {
        samples: 32,
        seed: 42,
    };
    let kernel = Kernel::new(scene.exponent, method).unwrap();
    let once = kernel.shade(&scene.light, &scene.point);
    // Same seed: the same bits, from another kernel and another thread.
    let again = Kernel::new(scene.exponent, method)
        .unwrap()
        .shade(&scene.light, &scene.point);
    let threaded = std::thread::scope(|s| {
        s.spawn(|| kernel.shade(&scene.light, &scene.point))
            .join()
            .unwrap()
    });
    for other in [again, threaded] {
        assert_eq!(once.diffuse.to_bits(), other.diffuse.to_bits());
        assert_eq!(once.specular.to_bits(), other.specular.to_bits());
    }
    // Shading other points first changes nothing (no shared state).
    for scene in scenes() {
        let _ = kernel.shade(&scene.light, &scene.point);
    }
    assert_eq!(kernel.shade(&scene.light, &scene.point), once);
    // Another seed draws other numbers.
    let reseeded = shade(
        scene,
        Method::MonteCarlo {
            samples: 32,
            seed: 43,
        },
    );
    assert_ne!(once.diffuse, reseeded.diffuse);
    assert_ne!(once.specular, reseeded.specular);
    // Points are deterministic too.
    let k = Method::Points { count: 84 };
    assert_eq!(shade(scene, k), shade(scene, k));
}

#[test]
fn zero_counts_are_rejected_at_kernel_construction() {
    for method in [
        Method::Points { count: 0 },
        Method::MonteCarlo {
            samples: 0,
            seed: 1,
        },
    ] {
        match Kernel::new(8.0, method) {
            Err(Error::InvalidParameter { what, reason }) => {
                assert!(reason.contains("at least 1"), "{what}: {reason}");
            }
            other => panic!("{method:?} gave {other:?}"),
        }
    }
    assert!(Kernel::new(8.0, Method::Points { count: 1 }).is_ok());
    assert!(Kernel::new(-1.0, Method::Points { count: 4 }).is_err());
}

#[test]
fn nothing_is_lit_from_behind_or_below_the_horizon() {
    let light = rectangle(
        DVec3::new(-0.5, -0.5, 2.0),
        DVec3::new(0.0, 1.0, 0.0),
        DVec3::new(1.0, 0.0, 0.0),
    );
    let behind = point(DVec3::new(0.0, 0.0, 3.0), -DVec3::Z, DVec3::Z);
    let below = point(DVec3::ZERO, -DVec3::Z, -DVec3::Z);
    for method in [
        Method::Points { count: 64 },
        Method::MonteCarlo {
            samples: 64,
            seed: 0,
        },
    ] {
        let kernel = Kernel::new(8.0, method).unwrap();
        assert_eq!(kernel.shade(&light, &behind), Shading::default());
        assert_eq!(kernel.shade(&light, &below), Shading::default());
        assert!(kernel.table_report().is_none());
    }
}

#[test]
fn parsed_methods_build_kernels() {
    for (text, display) in [
        ("points:84", "points (84 point lights)"),
        ("mc:16", "monte carlo (16 samples per point, seed 0)"),
        ("mc:16:7", "monte carlo (16 samples per point, seed 7)"),
    ] {
        let method: Method = text.parse().unwrap();
        let kernel = Kernel::new(8.0, method).unwrap();
        assert_eq!(kernel.method().to_string(), display);
    }
}
