//! Shape lights with occluders (Tanaka & Takahashi 1997, §3–4, for the
//! §4.5 shapes of Tanaka–Takahashi 1991): the exact visible part against
//! Monte Carlo over the light's own surface with a segment–triangle test
//! written here, the disk against a hand-built region, and the pieces
//! against the unshadowed outline.

use arealight::{
    ConvexPolyhedron, CylinderLight, DVec3, DiskLight, Kernel, MeshLight, Method, Occluder, Region,
    Resolution, Shading, ShadingPoint, ShapeLight, SphereLight,
};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use std::f64::consts::{PI, TAU};

/// Tolerance of the curved shapes' polygons in these tests.
const SHAPE_TOLERANCE: f64 = 1e-6;

/// A sample point on the light's emitting surface, its outward normal,
/// and the total emitting area (the uniform area pdf is 1/area).
struct SurfaceSample {
    x: DVec3,
    normal: DVec3,
}

/// Uniform area sampling of each shape's emitting surface, written from
/// the shapes' definitions (not from the library's outlines).
enum Surface {
    Sphere {
        c: DVec3,
        r: f64,
    },
    Disk {
        c: DVec3,
        n: DVec3,
        r: f64,
    },
    Tube {
        p0: DVec3,
        p1: DVec3,
        r: f64,
        caps: bool,
    },
    Cuboid {
        min: DVec3,
        max: DVec3,
    },
}

fn frame(n: DVec3) -> (DVec3, DVec3) {
    n.any_orthonormal_pair()
}

impl Surface {
    fn area(&self) -> f64 {
        match *self {
            Surface::Sphere { r, .. } => 4.0 * PI * r * r,
            Surface::Disk { r, .. } => PI * r * r,
            Surface::Tube { p0, p1, r, caps } => {
                TAU * r * (p1 - p0).length() + if caps { TAU * r * r } else { 0.0 }
            }
            Surface::Cuboid { min, max } => {
                let e = max - min;
                2.0 * (e.x * e.y + e.y * e.z + e.z * e.x)
            }
        }
    }

    fn sample(&self, rng: &mut Pcg64Mcg) -> SurfaceSample {
        let (u, v): (f64, f64) = (rng.gen(), rng.gen());
        match *self {
            Surface::Sphere { c, r } => {
                let z = 1.0 - 2.0 * u;
                let s = (1.0 - z * z).max(0.0).sqrt();
                let n = DVec3::new(s * (TAU * v).cos(), s * (TAU * v).sin(), z);
                SurfaceSample {
                    x: c + r * n,
                    normal: n,
                }
            }
            Surface::Disk { c, n, r } => {
                let (a, b) = frame(n);
                let rho = r * u.sqrt();
                let x = c + rho * ((TAU * v).cos() * a + (TAU * v).sin() * b);
                SurfaceSample { x, normal: n }
            }
            Surface::Tube { p0, p1, r, caps } => {
                let axis = (p1 - p0).normalize();
                let (a, b) = frame(axis);
                let lateral = TAU * r * (p1 - p0).length();
                let pick: f64 = rng.gen::<f64>() * self.area();
                if pick < lateral || !caps {
                    let radial = (TAU * v).cos() * a + (TAU * v).sin() * b;
                    SurfaceSample {
                        x: p0 + u * (p1 - p0) + r * radial,
                        normal: radial,
                    }
                } else {
                    let (end, n) = if pick < lateral + PI * r * r {
                        (p1, axis)
                    } else {
                        (p0, -axis)
                    };
                    let rho = r * u.sqrt();
                    let x = end + rho * ((TAU * v).cos() * a + (TAU * v).sin() * b);
                    SurfaceSample { x, normal: n }
                }
            }
            Surface::Cuboid { min, max } => {
                let e = max - min;
                let areas = [
                    e.y * e.z,
                    e.y * e.z,
                    e.x * e.z,
                    e.x * e.z,
                    e.x * e.y,
                    e.x * e.y,
                ];
                let mut pick = rng.gen::<f64>() * areas.iter().sum::<f64>();
                let mut face = 0;
                while pick > areas[face] && face < 5 {
                    pick -= areas[face];
                    face += 1;
                }
                let axis = face / 2;
                let high = face % 2 == 1;
                let mut x = min + DVec3::new(e.x, e.y, e.z) * DVec3::new(u, v, rng.gen());
                let mut normal = DVec3::ZERO;
                x[axis] = if high { max[axis] } else { min[axis] };
                normal[axis] = if high { 1.0 } else { -1.0 };
                SurfaceSample { x, normal }
            }
        }
    }
}

/// Whether the open segment from `p` to `x` crosses the triangle
/// (Möller–Trumbore), written here independently of the library.
fn segment_hits(p: DVec3, x: DVec3, [a, b, c]: [DVec3; 3]) -> bool {
    let d = x - p;
    let (e1, e2) = (b - a, c - a);
    let h = d.cross(e2);
    let det = e1.dot(h);
    if det.abs() < 1e-300 {
        return false;
    }
    let s = p - a;
    let u = s.dot(h) / det;
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let q = s.cross(e1);
    let v = d.dot(q) / det;
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    let t = e2.dot(q) / det;
    t > 0.0 && t < 1.0
}

/// Mean and standard error of D and S by Monte Carlo over the light's
/// surface: `∫ f(u) V cos θ_L / |X − P|² dA` with the integrands of
/// D (Tanaka–Takahashi 1991, eq. 12) and S (eq. 21, normalised Phong),
/// the emitting side only (front-facing points of a convex light see P
/// past the light itself).
fn monte_carlo(
    surface: &Surface,
    point: &ShadingPoint,
    exponent: f64,
    occluders: &[[DVec3; 3]],
    samples: u32,
    seed: u64,
) -> (Shading, Shading) {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let p = point.position();
    let area = surface.area();
    let mut tally = Tally::default();
    for _ in 0..samples {
        let s = surface.sample(&mut rng);
        let blocked = || occluders.iter().any(|&t| segment_hits(p, s.x, t));
        tally.add(integrands(point, exponent, area, s.x, s.normal, blocked));
    }
    tally.finish()
}

/// D's and S's integrands (Tanaka–Takahashi 1991, eq. 12 and 21) at a
/// sample X (surface `normal`) of a light of total area `area` drawn
/// uniformly by area: zero from X's back, below P's horizon, or when
/// `blocked()`.
fn integrands(
    point: &ShadingPoint,
    exponent: f64,
    area: f64,
    x: DVec3,
    normal: DVec3,
    blocked: impl FnOnce() -> bool,
) -> [f64; 2] {
    let w = x - point.position();
    let dist2 = w.length_squared();
    let u = w / dist2.sqrt();
    let (cos_l, cos_n) = (-normal.dot(u), point.normal().dot(u));
    let mut f = [0.0; 2];
    if cos_l > 0.0 && cos_n > 0.0 && !blocked() {
        let g = area * cos_l / dist2;
        f[0] = g * cos_n / PI;
        let cos_r = point.mirror().dot(u).max(0.0);
        f[1] = g * (exponent + 1.0) / TAU * cos_r.powf(exponent);
    }
    f
}

/// Running sums of the D and S estimates.
#[derive(Default)]
struct Tally {
    sum: [f64; 2],
    sq: [f64; 2],
    samples: u32,
}

impl Tally {
    fn add(&mut self, f: [f64; 2]) {
        for (k, f) in f.into_iter().enumerate() {
            self.sum[k] += f;
            self.sq[k] += f * f;
        }
        self.samples += 1;
    }

    /// The means and their standard errors.
    fn finish(&self) -> (Shading, Shading) {
        let n = f64::from(self.samples);
        let mean = self.sum.map(|s| s / n);
        let sigma = [0, 1].map(|k| ((self.sq[k] / n - mean[k] * mean[k]).max(0.0) / n).sqrt());
        let shading = |v: [f64; 2]| Shading {
            diffuse: v[0],
            specular: v[1],
        };
        (shading(mean), shading(sigma))
    }
}

fn quad(corners: [DVec3; 4]) -> Vec<[DVec3; 3]> {
    vec![
        [corners[0], corners[1], corners[2]],
        [corners[0], corners[2], corners[3]],
    ]
}

struct Case {
    name: &'static str,
    light: ShapeLight,
    surface: Surface,
    point: ShadingPoint,
    occluders: Vec<[DVec3; 3]>,
}

fn cases() -> Vec<Case> {
    cases_at(Resolution::Tolerance(SHAPE_TOLERANCE))
}

fn cases_at(resolution: Resolution) -> Vec<Case> {
    let resolution = || resolution;
    let point = |p: DVec3, n: DVec3, e: DVec3| ShadingPoint::new(p, n, e).unwrap();
    let floor = |x: f64, y: f64| point(DVec3::new(x, y, 0.0), DVec3::Z, DVec3::new(0.4, -0.2, 1.0));
    let sphere_c = DVec3::new(0.2, 0.1, 2.0);
    let disk_c = DVec3::new(0.0, 0.0, 1.5);
    let disk_n = DVec3::new(0.2, 0.1, -1.0).normalize();
    let (tube0, tube1) = (DVec3::new(-0.8, 0.0, 1.2), DVec3::new(0.8, 0.0, 1.2));
    let (box_min, box_max) = (DVec3::new(0.6, -0.3, 0.0), DVec3::new(1.2, 0.3, 0.5));
    vec![
        Case {
            name: "sphere, half hidden by a quad",
            light: ShapeLight::Sphere(SphereLight::new(sphere_c, 0.4, resolution()).unwrap()),
            surface: Surface::Sphere {
                c: sphere_c,
                r: 0.4,
            },
            point: floor(0.0, 0.0),
            occluders: quad([
                DVec3::new(0.1, -1.0, 1.0),
                DVec3::new(1.0, -1.0, 1.0),
                DVec3::new(1.0, 1.0, 1.0),
                DVec3::new(0.1, 1.0, 1.0),
            ]),
        },
        Case {
            name: "sphere, a triangle close to its surface",
            light: ShapeLight::Sphere(SphereLight::new(sphere_c, 0.4, resolution()).unwrap()),
            surface: Surface::Sphere {
                c: sphere_c,
                r: 0.4,
            },
            point: floor(0.5, 0.3),
            occluders: vec![[
                DVec3::new(0.0, -0.2, 1.5),
                DVec3::new(0.6, 0.0, 1.45),
                DVec3::new(0.1, 0.5, 1.55),
            ]],
        },
        Case {
            name: "tilted disk, a triangle",
            light: ShapeLight::Disk(DiskLight::new(disk_c, disk_n, 0.6, resolution()).unwrap()),
            surface: Surface::Disk {
                c: disk_c,
                n: disk_n,
                r: 0.6,
            },
            point: floor(0.3, -0.1),
            occluders: vec![[
                DVec3::new(-0.3, -0.4, 0.8),
                DVec3::new(0.5, -0.2, 0.7),
                DVec3::new(0.0, 0.4, 0.75),
            ]],
        },
        Case {
            name: "open tube, P between the end planes, a quad above one end",
            light: ShapeLight::Cylinder(
                CylinderLight::new(tube0, tube1, 0.15, false, resolution()).unwrap(),
            ),
            surface: Surface::Tube {
                p0: tube0,
                p1: tube1,
                r: 0.15,
                caps: false,
            },
            point: floor(0.4, -0.6),
            // Beyond the tube's end x = 0.8 but in front of the plane of
            // its tangent lines: it hides only what the end does not.
            occluders: quad([
                DVec3::new(0.85, -0.3, 1.05),
                DVec3::new(1.3, -0.3, 1.05),
                DVec3::new(1.3, 0.3, 1.4),
                DVec3::new(0.85, 0.3, 1.4),
            ])
            .into_iter()
            .chain([[
                DVec3::new(-0.2, -0.5, 0.7),
                DVec3::new(0.2, -0.5, 0.7),
                DVec3::new(0.0, 0.1, 0.8),
            ]])
            .collect(),
        },
        Case {
            name: "capped tube seen past its end, a triangle over cap and strip",
            light: ShapeLight::Cylinder(
                CylinderLight::new(tube0, tube1, 0.2, true, resolution()).unwrap(),
            ),
            surface: Surface::Tube {
                p0: tube0,
                p1: tube1,
                r: 0.2,
                caps: true,
            },
            point: point(
                DVec3::new(1.6, -0.3, 0.0),
                DVec3::new(-0.3, 0.0, 1.0),
                DVec3::new(0.0, 0.3, 1.0),
            ),
            occluders: vec![[
                DVec3::new(1.0, -0.4, 0.6),
                DVec3::new(1.2, 0.2, 0.6),
                DVec3::new(0.8, 0.1, 0.9),
            ]],
        },
        Case {
            name: "box on the floor, a quad in front of two faces",
            light: ShapeLight::Polyhedron(ConvexPolyhedron::cuboid(box_min, box_max).unwrap()),
            surface: Surface::Cuboid {
                min: box_min,
                max: box_max,
            },
            point: point(
                DVec3::new(-0.2, -0.9, 0.0),
                DVec3::new(0.3, 0.2, 1.0),
                DVec3::new(0.0, -1.0, 1.0),
            ),
            occluders: quad([
                DVec3::new(0.2, -0.7, 0.0),
                DVec3::new(0.5, -0.4, 0.0),
                DVec3::new(0.5, -0.4, 0.35),
                DVec3::new(0.2, -0.7, 0.35),
            ]),
        },
    ]
}

// Tanaka & Takahashi 1997, §3–4: D and S over the visible part of the
// light, here of each §4.5 shape, against the surface Monte Carlo.
#[test]
fn shape_shadows_match_monte_carlo_over_the_surface() {
    for exponent in [1.0, 20.0] {
        let kernel = Kernel::new(exponent, Method::Exact).unwrap();
        for (i, case) in cases().iter().enumerate() {
            let occluders: Vec<Occluder> = case
                .occluders
                .iter()
                .map(|&t| Occluder::triangle(t))
                .collect();
            let exact = case
                .light
                .shade_occluded(&kernel, &case.point, &occluders)
                .unwrap();
            let lit = case.light.shade(&kernel, &case.point);
            let (mc, sigma) = monte_carlo(
                &case.surface,
                &case.point,
                exponent,
                &case.occluders,
                400_000,
                17 + i as u64,
            );
            eprintln!(
                "{} (n = {exponent}): D {:.6} (MC {:.6} ± {:.1e}, unshadowed {:.6}), \
                 S {:.6} (MC {:.6} ± {:.1e}, unshadowed {:.6})",
                case.name,
                exact.shading.diffuse,
                mc.diffuse,
                sigma.diffuse,
                lit.diffuse,
                exact.shading.specular,
                mc.specular,
                sigma.specular,
                lit.specular
            );
            // The test must be about shadows: something is hidden.
            assert!(exact.is_shadowed(), "{}: not shadowed", case.name);
            assert!(
                exact.shading.diffuse < lit.diffuse - 1e-3,
                "{}: D {} not below the unshadowed {}",
                case.name,
                exact.shading.diffuse,
                lit.diffuse
            );
            for (what, e, m, s) in [
                ("D", exact.shading.diffuse, mc.diffuse, sigma.diffuse),
                ("S", exact.shading.specular, mc.specular, sigma.specular),
            ] {
                let limit = 5.0 * s + 2.0 * SHAPE_TOLERANCE;
                assert!(
                    (e - m).abs() <= limit,
                    "{} (n = {exponent}): {what} exact {e:.6} against Monte Carlo {m:.6} ± {s:.1e}",
                    case.name
                );
            }
        }
    }
}

// An occluder inside the shadow volume that hides nothing (behind the
// light) sends the query down the per-piece path: the pieces must tile the
// outline that the unshadowed shading integrates (the same polygons: a
// fixed segment count).
#[test]
fn pieces_tile_the_outline() {
    let kernel = Kernel::new(32.0, Method::Exact).unwrap();
    for case in cases_at(Resolution::Segments(200)) {
        let p = case.point.position();
        let pieces = case.light.pieces(&case.point, Some(32.0));
        assert!(!pieces.is_empty(), "{}", case.name);
        let sum = pieces.iter().fold(Shading::default(), |s, piece| {
            let t = kernel.shade(&piece.region, &case.point);
            Shading {
                diffuse: s.diffuse + t.diffuse,
                specular: s.specular + t.specular,
            }
        });
        let whole = case.light.shade(&kernel, &case.point);
        assert!(
            (sum.diffuse - whole.diffuse).abs() < 1e-12
                && (sum.specular - whole.specular).abs() < 1e-12,
            "{}: pieces {sum:?}, outline {whole:?}",
            case.name
        );
        // Every piece's region lies in front of P.
        for piece in &pieces {
            assert!(piece.region.signed_distance(p) > 0.0, "{}", case.name);
        }
        // A triangle just behind the light's far side, across the view.
        let centre = match &case.surface {
            Surface::Sphere { c, .. } | Surface::Disk { c, .. } => *c,
            Surface::Tube { p0, p1, .. } => 0.5 * (*p0 + *p1),
            Surface::Cuboid { min, max } => 0.5 * (*min + *max),
        };
        let axis = (centre - p).normalize();
        let (a, b) = axis.any_orthonormal_pair();
        let behind = centre + 0.05 * axis;
        let hidden = Occluder::triangle([behind + 0.02 * a, behind - 0.02 * a, behind + 0.02 * b]);
        let report = case
            .light
            .shade_occluded(&kernel, &case.point, &[hidden])
            .unwrap();
        assert!(
            report.pieces > 0 && !report.is_shadowed(),
            "{}: {report:?}",
            case.name
        );
        assert!(
            (report.shading.diffuse - whole.diffuse).abs() < 1e-12
                && (report.shading.specular - whole.specular).abs() < 1e-12,
            "{}: behind-the-light occluder changed {:?} to {:?}",
            case.name,
            whole,
            report.shading
        );
        // And no occluder at all: the outline's fast path, bit for bit.
        let free = case
            .light
            .shade_occluded(&kernel, &case.point, &[])
            .unwrap();
        assert_eq!(free.shading, whole, "{}", case.name);
        assert_eq!(free.pieces, 0);
    }
}

// A disk with a parallel square occluder wholly inside its shadow: the
// visible region is the disk's polygon with the square's central
// projection as a hole, and the kernel's closed forms over that hand-built
// region (Tanaka–Takahashi 1991, eq. 12 and the exact recurrence) must
// match the shadowed result.
#[test]
fn disk_with_parallel_square_matches_the_hand_built_region() {
    let (h, k, a) = (2.0, 1.2, 0.15);
    let disk = ShapeLight::Disk(
        DiskLight::new(
            DVec3::new(0.0, 0.0, h),
            -DVec3::Z,
            0.7,
            Resolution::Segments(48),
        )
        .unwrap(),
    );
    let square = [
        DVec3::new(-a, -a, k),
        DVec3::new(a, -a, k),
        DVec3::new(a, a, k),
        DVec3::new(-a, a, k),
    ];
    let occluders: Vec<Occluder> = quad(square).into_iter().map(Occluder::triangle).collect();
    for (exponent, p, n) in [
        (1.0, DVec3::ZERO, DVec3::Z),
        (16.0, DVec3::new(0.2, -0.1, 0.0), DVec3::new(0.1, 0.2, 1.0)),
        (
            256.0,
            DVec3::new(-0.1, 0.05, 0.3),
            DVec3::new(-0.2, 0.0, 1.0),
        ),
    ] {
        let point = ShadingPoint::new(p, n, DVec3::new(0.1, 0.3, 1.0)).unwrap();
        let kernel = Kernel::new(exponent, Method::Exact).unwrap();
        let polygon: Vec<DVec3> = disk
            .region(&point, exponent)
            .unwrap()
            .contours()
            .next()
            .unwrap()
            .to_vec();
        // The square projected from P onto the disk's plane z = h, turned
        // clockwise about the disk's normal −z (a hole).
        let hole: Vec<DVec3> = square
            .iter()
            .map(|&q| p + (q - p) * ((h - p.z) / (q.z - p.z)))
            .collect();
        let region = Region::new(vec![polygon, hole]).unwrap();
        let expected = kernel.shade(&region, &point);
        let got = disk.shade_occluded(&kernel, &point, &occluders).unwrap();
        assert_eq!(got.partial, 1);
        assert!(
            (got.shading.diffuse - expected.diffuse).abs() < 1e-12
                && (got.shading.specular - expected.specular).abs() < 1e-12,
            "n = {exponent}: {:?} against {:?}",
            got.shading,
            expected
        );
        assert!(expected.diffuse < disk.shade(&kernel, &point).diffuse);
    }
}

#[test]
fn occluders_that_cover_the_light_leave_nothing() {
    let kernel = Kernel::new(8.0, Method::Exact).unwrap();
    let sphere = ShapeLight::Sphere(
        SphereLight::new(DVec3::new(0.0, 0.0, 3.0), 0.3, Resolution::default()).unwrap(),
    );
    let point = ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::Z).unwrap();
    let big = quad([
        DVec3::new(-2.0, -2.0, 1.0),
        DVec3::new(2.0, -2.0, 1.0),
        DVec3::new(2.0, 2.0, 1.0),
        DVec3::new(-2.0, 2.0, 1.0),
    ]);
    let occluders: Vec<Occluder> = big.into_iter().map(Occluder::triangle).collect();
    let got = sphere.shade_occluded(&kernel, &point, &occluders).unwrap();
    assert_eq!(got.shading, Shading::default());
    assert_eq!(got.covered, 1);
}

#[test]
fn bad_occluders_are_named() {
    let kernel = Kernel::new(8.0, Method::Exact).unwrap();
    let sphere = ShapeLight::Sphere(
        SphereLight::new(DVec3::new(0.0, 0.0, 3.0), 0.3, Resolution::default()).unwrap(),
    );
    let point = ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::Z).unwrap();
    // Far from the light (the fast path) and still refused.
    let bad = Occluder::triangle([
        DVec3::new(50.0, 0.0, 0.0),
        DVec3::new(f64::INFINITY, 1.0, 0.0),
        DVec3::new(50.0, 1.0, 1.0),
    ]);
    let err = sphere.shade_occluded(&kernel, &point, &[bad]).unwrap_err();
    assert!(err.to_string().contains("occluder corner"), "{err}");
}

// Shadow rays need the distance to the emitting surface: it must agree
// with the surface samples' own distances.
#[test]
fn hit_distance_reaches_the_emitting_surface() {
    let mut rng = Pcg64Mcg::seed_from_u64(5);
    for case in cases() {
        let p = case.point.position();
        let mut hits = 0;
        for _ in 0..2000 {
            let s = case.surface.sample(&mut rng);
            let w = s.x - p;
            if s.normal.dot(w) >= 0.0 {
                continue;
            }
            let u = w.normalize();
            let t = case
                .light
                .hit_distance(p, u)
                .unwrap_or_else(|| panic!("{}: ray to {:?} missed", case.name, s.x));
            assert!(
                (t - w.length()).abs() < 1e-9 * w.length(),
                "{}: {t} against {}",
                case.name,
                w.length()
            );
            hits += 1;
        }
        assert!(hits > 100, "{}", case.name);
        assert!(
            case.light.hit_distance(p, -DVec3::Z).is_none(),
            "{}",
            case.name
        );
    }
}

// A holder just past a tube's open end, inside the end's continuation
// and in front of the plane of the tangent lines: from a point between the
// end planes every ray through the tube's strip meets the strip before it
// (rays that would reach the holder leave the tube through its end), so it
// hides nothing. Projecting it onto the tangent plane without the end
// planes' bounds would cast a false shadow.
#[test]
fn holder_past_a_tube_end_hides_nothing() {
    let (p0, p1, r) = (DVec3::new(-0.8, 0.0, 1.2), DVec3::new(0.8, 0.0, 1.2), 0.15);
    let point = ShadingPoint::new(DVec3::new(0.4, -0.6, 0.0), DVec3::Z, DVec3::Z).unwrap();
    let holder = [
        DVec3::new(0.82, -0.12, 1.1),
        DVec3::new(0.82, 0.12, 1.1),
        DVec3::new(0.82, 0.0, 1.34),
    ];
    let kernel = Kernel::new(8.0, Method::Exact).unwrap();
    for caps in [false, true] {
        let tube = ShapeLight::Cylinder(
            CylinderLight::new(p0, p1, r, caps, Resolution::Segments(256)).unwrap(),
        );
        let got = tube
            .shade_occluded(&kernel, &point, &[Occluder::triangle(holder)])
            .unwrap();
        let lit = tube.shade(&kernel, &point);
        assert!(
            got.pieces > 0,
            "caps {caps}: the holder is in the shadow volume"
        );
        assert!(
            (got.shading.diffuse - lit.diffuse).abs() < 1e-12
                && (got.shading.specular - lit.specular).abs() < 1e-12,
            "caps {caps}: {:?} against unshadowed {lit:?}",
            got.shading
        );
        let surface = Surface::Tube { p0, p1, r, caps };
        let (mc, sigma) = monte_carlo(&surface, &point, 8.0, &[holder], 200_000, 3);
        let (free, _) = monte_carlo(&surface, &point, 8.0, &[], 200_000, 3);
        assert_eq!(mc, free, "caps {caps}: the holder hides surface samples");
        assert!((lit.diffuse - mc.diffuse).abs() < 5.0 * sigma.diffuse + 1e-6);
    }
}

// The curved shapes' tolerance must hold for the clipped polygon too:
// errors that cancel by symmetry over the whole polygon do not cancel
// once an occluder cuts it. Reference: the same shapes with a fixed,
// much finer polygon (errors ~K⁻² far below the tolerance).
#[test]
fn shadowed_curved_shapes_meet_their_tolerance() {
    let tolerance = 1e-5;
    let coarse = cases_at(Resolution::Tolerance(tolerance));
    let fine = cases_at(Resolution::Segments(arealight::MAX_SEGMENTS));
    for exponent in [1.0, 64.0] {
        let kernel = Kernel::new(exponent, Method::Exact).unwrap();
        for (c, f) in coarse.iter().zip(&fine) {
            if matches!(c.light, ShapeLight::Polyhedron(_)) {
                continue;
            }
            let occluders: Vec<Occluder> =
                c.occluders.iter().map(|&t| Occluder::triangle(t)).collect();
            let got = c
                .light
                .shade_occluded(&kernel, &c.point, &occluders)
                .unwrap();
            let reference = f
                .light
                .shade_occluded(&kernel, &f.point, &occluders)
                .unwrap();
            assert!(got.is_shadowed());
            for (what, a, b) in [
                ("D", got.shading.diffuse, reference.shading.diffuse),
                ("S", got.shading.specular, reference.shading.specular),
            ] {
                assert!(
                    (a - b).abs() <= tolerance,
                    "{} (n = {exponent}): {what} {a} against {b}",
                    c.name
                );
            }
        }
    }
}

/// An L-shaped prism (the L = [0,2]² minus [1,2]², extruded over z ∈
/// [0, 1]), scaled by `s` and moved to `at`: vertices and faces
/// counter-clockwise seen from outside.
fn l_prism(s: f64, at: DVec3) -> (Vec<DVec3>, Vec<Vec<usize>>) {
    let outline = [
        (0.0, 0.0),
        (2.0, 0.0),
        (2.0, 1.0),
        (1.0, 1.0),
        (1.0, 2.0),
        (0.0, 2.0),
    ];
    let k = outline.len();
    let mut vertices = Vec::new();
    for z in [0.0, 1.0] {
        for &(x, y) in &outline {
            vertices.push(at + s * DVec3::new(x - 1.0, y - 1.0, z));
        }
    }
    // The bottom runs clockwise seen from above, starting at the corner
    // (0, 0), from which the L is star-shaped (the Monte Carlo fans it).
    let bottom = std::iter::once(0).chain((1..k).rev()).collect::<Vec<_>>();
    let mut faces = vec![bottom, (k..2 * k).collect()];
    for i in 0..k {
        let j = (i + 1) % k;
        faces.push(vec![i, j, k + j, k + i]);
    }
    (vertices, faces)
}

/// Monte Carlo over a mesh light's faces (fanned into triangles here),
/// each point counted when its face's front faces P and the segment to
/// it crosses no other face and no occluder: the definition of what a
/// mesh light shows P, independent of the library's per-face visibility.
fn mesh_monte_carlo(
    vertices: &[DVec3],
    faces: &[Vec<usize>],
    point: &ShadingPoint,
    exponent: f64,
    occluders: &[[DVec3; 3]],
    samples: u32,
) -> (Shading, Shading) {
    let mut triangles = Vec::new();
    for (f, face) in faces.iter().enumerate() {
        // The faces here are star-shaped from their first vertex.
        for k in 1..face.len() - 1 {
            let t = [vertices[face[0]], vertices[face[k]], vertices[face[k + 1]]];
            triangles.push((f, t));
        }
    }
    let areas: Vec<f64> = triangles
        .iter()
        .map(|(_, [a, b, c])| 0.5 * (*b - *a).cross(*c - *a).length())
        .collect();
    let total: f64 = areas.iter().sum();
    let p = point.position();
    let mut rng = Pcg64Mcg::seed_from_u64(99);
    let mut tally = Tally::default();
    for _ in 0..samples {
        let mut pick = rng.gen::<f64>() * total;
        let mut i = 0;
        while i + 1 < areas.len() && pick > areas[i] {
            pick -= areas[i];
            i += 1;
        }
        let (face, [a, b, c]) = triangles[i];
        let (mut u, mut v): (f64, f64) = (rng.gen(), rng.gen());
        if u + v > 1.0 {
            (u, v) = (1.0 - u, 1.0 - v);
        }
        let x = a + u * (b - a) + v * (c - a);
        let normal = (b - a).cross(c - a).normalize();
        let blocked = || {
            triangles
                .iter()
                .any(|&(g, t)| g != face && segment_hits(p, x, t))
                || occluders.iter().any(|&t| segment_hits(p, x, t))
        };
        tally.add(integrands(point, exponent, total, x, normal, blocked));
    }
    tally.finish()
}

// A non-convex closed mesh: its front faces overlap as seen from P, so
// their plain sum double counts; per face with self-occlusion it must
// match the surface Monte Carlo (Tanaka & Takahashi 1997, §3–4, applied to
// the faces of the §4.5 polyhedron), with and without a scene occluder.
#[test]
fn non_convex_mesh_light_matches_monte_carlo_over_its_faces() {
    let (vertices, faces) = l_prism(0.4, DVec3::new(0.0, 0.0, 1.2));
    let mesh = ShapeLight::Mesh(MeshLight::new(vertices.clone(), &faces, true).unwrap());
    let point = ShadingPoint::new(
        DVec3::new(0.75, -0.3, 0.6),
        DVec3::new(-0.6, 0.3, 1.0),
        DVec3::new(-0.3, 0.0, 1.0),
    )
    .unwrap();
    let blocker = [
        DVec3::new(0.35, -0.35, 0.9),
        DVec3::new(0.65, -0.15, 0.9),
        DVec3::new(0.4, 0.1, 0.95),
    ];
    for exponent in [1.0, 20.0] {
        let kernel = Kernel::new(exponent, Method::Exact).unwrap();
        let naive = mesh
            .pieces(&point, Some(exponent))
            .iter()
            .map(|piece| kernel.shade(&piece.region, &point).diffuse)
            .sum::<f64>();
        for occluders in [vec![], vec![blocker]] {
            let welded: Vec<Occluder> = occluders.iter().map(|&t| Occluder::triangle(t)).collect();
            let exact = mesh.shade_occluded(&kernel, &point, &welded).unwrap();
            let (mc, sigma) =
                mesh_monte_carlo(&vertices, &faces, &point, exponent, &occluders, 400_000);
            eprintln!(
                "L prism (n = {exponent}, {} occluders): D {:.6} (MC {:.6} ± {:.1e}; faces summed \
                 without self-occlusion {naive:.6}), S {:.6} (MC {:.6} ± {:.1e})",
                occluders.len(),
                exact.shading.diffuse,
                mc.diffuse,
                sigma.diffuse,
                exact.shading.specular,
                mc.specular,
                sigma.specular
            );
            assert!(exact.partial > 0, "self-occlusion is exercised");
            if !occluders.is_empty() {
                let free = mesh.shade(&kernel, &point).diffuse;
                assert!(exact.shading.diffuse < free - 1e-3, "the blocker shadows");
            }
            for (what, e, m, s) in [
                ("D", exact.shading.diffuse, mc.diffuse, sigma.diffuse),
                ("S", exact.shading.specular, mc.specular, sigma.specular),
            ] {
                assert!(
                    (e - m).abs() <= 5.0 * s,
                    "n = {exponent}, {} occluders: {what} exact {e} against {m} ± {s}",
                    occluders.len()
                );
            }
        }
        // The plain sum counts hidden parts of faces: it is larger.
        let alone = mesh.shade(&kernel, &point).diffuse;
        assert!(naive > alone + 1e-3, "naive {naive} against {alone}");
    }
}

// A convex closed mesh given as a MeshLight (face by face, with
// self-occlusion that never applies) equals its silhouette as a
// ConvexPolyhedron (Tanaka–Takahashi 1991, §4.5), to rounding, at random
// points around it.
#[test]
fn convex_mesh_face_by_face_equals_the_silhouette() {
    let solid =
        ConvexPolyhedron::cuboid(DVec3::new(-0.3, -0.2, 0.8), DVec3::new(0.4, 0.3, 1.3)).unwrap();
    let mesh = MeshLight::new(solid.vertices().to_vec(), &solid.face_lists(), true).unwrap();
    let (silhouette, faces) = (ShapeLight::Polyhedron(solid), ShapeLight::Mesh(mesh));
    let kernel = Kernel::new(12.0, Method::Exact).unwrap();
    let mut rng = Pcg64Mcg::seed_from_u64(2);
    let mut lit = 0;
    for _ in 0..200 {
        let p = DVec3::new(
            rng.gen_range(-2.0..2.0),
            rng.gen_range(-2.0..2.0),
            rng.gen_range(-1.0..0.5),
        );
        let n = DVec3::new(rng.gen_range(-0.5..0.5), rng.gen_range(-0.5..0.5), 1.0);
        let point = ShadingPoint::new(p, n, DVec3::new(0.2, 0.1, 1.0)).unwrap();
        let (a, b) = (
            silhouette.shade(&kernel, &point),
            faces.shade(&kernel, &point),
        );
        assert!(
            (a.diffuse - b.diffuse).abs() < 1e-12 && (a.specular - b.specular).abs() < 1e-12,
            "P = {p:?}: {a:?} against {b:?}"
        );
        lit += usize::from(a.diffuse > 1e-3);
    }
    assert!(lit > 100);
}

// An open mesh of one non-convex face emits as the polygon light of that
// outline: the kernel's closed forms (Tanaka–Takahashi 1991, eq. 12 and
// the exact recurrence) to rounding.
#[test]
fn open_single_face_mesh_is_the_polygon_light() {
    let (vertices, faces) = l_prism(0.5, DVec3::new(0.1, 0.0, 1.0));
    let top: Vec<usize> = faces[0].clone(); // z = 1.0, facing down
    let mesh = ShapeLight::Mesh(
        MeshLight::new(vertices.clone(), std::slice::from_ref(&top), false).unwrap(),
    );
    let polygon =
        arealight::PolygonLight::new(top.iter().map(|&i| vertices[i]).collect::<Vec<_>>()).unwrap();
    let kernel = Kernel::new(30.0, Method::Exact).unwrap();
    let point = ShadingPoint::new(
        DVec3::new(0.3, -0.2, 0.0),
        DVec3::Z,
        DVec3::new(0.2, 0.4, 1.0),
    )
    .unwrap();
    let (a, b) = (mesh.shade(&kernel, &point), kernel.shade(&polygon, &point));
    assert!(a.diffuse > 0.01);
    assert!((a.diffuse - b.diffuse).abs() < 1e-13 && (a.specular - b.specular).abs() < 1e-13);
}

// An open box (no top) seen from above: the inner sides face away from
// their emitting side and block the floor of the box's outside faces; the
// result against the surface Monte Carlo with the same rule.
#[test]
fn open_mesh_matches_monte_carlo_over_its_faces() {
    let solid =
        ConvexPolyhedron::cuboid(DVec3::new(-0.3, -0.3, 0.0), DVec3::new(0.3, 0.3, 0.4)).unwrap();
    let mut faces = solid.face_lists();
    faces.remove(5); // z = max
    let vertices = solid.vertices().to_vec();
    let mesh = ShapeLight::Mesh(MeshLight::new(vertices.clone(), &faces, false).unwrap());
    // Beside and above it, looking down on a tilted receiver.
    let point = ShadingPoint::new(
        DVec3::new(0.7, 0.2, 0.9),
        DVec3::new(-1.0, 0.0, -0.4),
        DVec3::new(-1.0, 0.2, 0.3),
    )
    .unwrap();
    let kernel = Kernel::new(8.0, Method::Exact).unwrap();
    let exact = mesh.shade_occluded(&kernel, &point, &[]).unwrap();
    let (mc, sigma) = mesh_monte_carlo(&vertices, &faces, &point, 8.0, &[], 400_000);
    eprintln!(
        "open box: D {:.6} (MC {:.6} ± {:.1e}), S {:.6} (MC {:.6} ± {:.1e})",
        exact.shading.diffuse,
        mc.diffuse,
        sigma.diffuse,
        exact.shading.specular,
        mc.specular,
        sigma.specular
    );
    assert!(exact.shading.diffuse > 0.01);
    assert!((exact.shading.diffuse - mc.diffuse).abs() <= 5.0 * sigma.diffuse);
    assert!((exact.shading.specular - mc.specular).abs() <= 5.0 * sigma.specular);
}

#[test]
fn meshes_declared_closed_must_be_polyhedra() {
    let solid = ConvexPolyhedron::cuboid(DVec3::ZERO, DVec3::ONE).unwrap();
    let vertices = solid.vertices().to_vec();
    let mut open = solid.face_lists();
    open.pop();
    let err = MeshLight::new(vertices.clone(), &open, true).unwrap_err();
    assert!(err.to_string().contains("not closed"), "{err}");
    assert!(MeshLight::new(vertices.clone(), &open, false).is_ok());
    let mut flipped = solid.face_lists();
    flipped[2].reverse();
    let err = MeshLight::new(vertices.clone(), &flipped, true).unwrap_err();
    assert!(err.to_string().contains("same direction"), "{err}");
    let inward: Vec<Vec<usize>> = solid
        .face_lists()
        .into_iter()
        .map(|mut f| {
            f.reverse();
            f
        })
        .collect();
    let err = MeshLight::new(vertices.clone(), &inward, true).unwrap_err();
    assert!(err.to_string().contains("counter-clockwise"), "{err}");
    let mut bad = solid.face_lists();
    bad[0][1] = 42;
    let err = MeshLight::new(vertices, &bad, false).unwrap_err();
    assert!(err.to_string().contains("face 0 uses vertex 42"), "{err}");
}

// A box light standing on the floor, seen from a wall: the floor touches
// the shadow pyramids of its side faces only along their bottom edges and
// hides nothing, so no boolean runs and the result is the unshadowed one
// (to rounding); a blocker beside it still shadows.
#[test]
fn the_floor_under_a_box_light_hides_nothing() {
    let light = ShapeLight::Polyhedron(
        ConvexPolyhedron::cuboid(DVec3::new(-0.3, -0.3, 0.0), DVec3::new(0.3, 0.3, 0.6)).unwrap(),
    );
    let floor: Vec<Occluder> = quad([
        DVec3::new(-3.0, -3.0, 0.0),
        DVec3::new(3.0, -3.0, 0.0),
        DVec3::new(3.0, 3.0, 0.0),
        DVec3::new(-3.0, 3.0, 0.0),
    ])
    .into_iter()
    .map(Occluder::triangle)
    .collect();
    let kernel = Kernel::new(10.0, Method::Exact).unwrap();
    for (p, n) in [
        (DVec3::new(2.0, 0.4, 0.9), -DVec3::X),
        (DVec3::new(1.2, -1.5, 0.3), DVec3::new(-1.0, 1.0, 0.2)),
    ] {
        let point = ShadingPoint::new(p, n, DVec3::new(-1.0, 0.0, 0.5)).unwrap();
        let got = light.shade_occluded(&kernel, &point, &floor).unwrap();
        let free = light.shade(&kernel, &point);
        assert_eq!(got.partial + got.covered, 0, "P = {p:?}: {got:?}");
        assert!(
            (got.shading.diffuse - free.diffuse).abs() < 1e-12
                && (got.shading.specular - free.specular).abs() < 1e-12,
            "P = {p:?}: {:?} against {free:?}",
            got.shading
        );
        let mut with_blocker = floor.clone();
        with_blocker.push(Occluder::triangle([
            0.5 * p + DVec3::new(0.0, -0.2, -0.2),
            0.5 * p + DVec3::new(0.0, 0.2, -0.2),
            0.5 * p + DVec3::new(0.0, 0.0, 0.2),
        ]));
        let shadowed = light
            .shade_occluded(&kernel, &point, &with_blocker)
            .unwrap();
        assert!(shadowed.partial > 0 && shadowed.shading.diffuse < free.diffuse - 1e-4);
    }
}

#[test]
fn a_moved_mesh_light_moves_its_light() {
    let (vertices, faces) = l_prism(0.4, DVec3::new(0.0, 0.0, 1.2));
    let mesh = MeshLight::new(vertices, &faces, true).unwrap();
    let offset = DVec3::new(0.3, -0.2, 0.1);
    let moved = mesh.transformed(|v| v + offset).unwrap();
    assert_eq!(moved.face_lists(), mesh.face_lists());
    let kernel = Kernel::new(4.0, Method::Exact).unwrap();
    let at = |p: DVec3| ShadingPoint::new(p, DVec3::Z, DVec3::Z).unwrap();
    let a = ShapeLight::Mesh(mesh).shade(&kernel, &at(DVec3::new(0.5, 0.1, 0.0)));
    let b = ShapeLight::Mesh(moved).shade(&kernel, &at(DVec3::new(0.5, 0.1, 0.0) + offset));
    assert!(a.diffuse > 0.01);
    assert!((a.diffuse - b.diffuse).abs() < 1e-12 && (a.specular - b.specular).abs() < 1e-12);
}

/// A comb over the rim of `polygon` (a regular K-gon around a curved
/// light's rim, as [`ShapeLight::region`] gives it): one thin quad (two
/// triangles) per side, hiding the azimuths within `ε/√3` of the side's
/// middle (ε = π/K) from well inside to well outside the rim, moved
/// halfway towards P. Where the side runs inside the true rim (its middle)
/// the gap is hidden both ways; near the vertices, where the polygon runs
/// outside, it is left to count, so the sides' offsets no longer cancel.
/// The comb's radial edges cross the rim 2K times.
fn comb_over(polygon: &Region, p: DVec3) -> Vec<Occluder> {
    let vertices: Vec<DVec3> = polygon.contours().next().unwrap().to_vec();
    let k = vertices.len();
    let centre = vertices.iter().copied().sum::<DVec3>() / k as f64;
    let circumradius = (vertices[0] - centre).length();
    let inradius = circumradius * (PI / k as f64).cos();
    let half = PI / k as f64 / 3f64.sqrt();
    let normal = polygon.normal();
    let mut comb = Vec::new();
    for i in 0..k {
        let middle = 0.5 * (vertices[i] + vertices[(i + 1) % k]) - centre;
        let m = middle.normalize();
        let t = normal.cross(m);
        let at = |rho: f64, x: f64| {
            let x = centre + rho * (x.cos() * m + x.sin() * t);
            p + 0.5 * (x - p)
        };
        let (lo, hi) = (0.8 * inradius, 1.2 * circumradius);
        let quad = [at(lo, -half), at(hi, -half), at(hi, half), at(lo, half)];
        comb.push(Occluder::triangle([quad[0], quad[1], quad[2]]));
        comb.push(Occluder::triangle([quad[0], quad[2], quad[3]]));
    }
    comb
}

// Once occluders clip a curved light's polygon, the visibility along the
// rim jumps wherever an occluder's edge crosses it, so the cancellation
// of the polygon's offset over each side, which the whole outline's bound
// rests on (`bound.rs`), is lost. A comb aligned with the polygon the
// whole outline's bound asks for keeps only the parts outside the rim:
// that polygon, clipped, misses the tolerance (asserted, so the comb does
// defeat the cancellation), and the clipped polygons' own bound meets it.
// Reference: the same light and comb with a 16384-gon.
#[test]
fn combs_across_a_curved_rim_keep_the_tolerance() {
    let tolerance = 1e-6;
    let point = ShadingPoint::new(
        DVec3::new(0.25, -0.15, 0.0),
        DVec3::new(0.1, 0.05, 1.0),
        DVec3::new(-0.05, 0.1, 1.0),
    )
    .unwrap();
    type Make = fn(Resolution) -> ShapeLight;
    let shapes: [(&str, Make); 2] = [
        ("disk", |res| {
            ShapeLight::Disk(
                DiskLight::new(DVec3::new(0.0, 0.0, 2.0), -DVec3::Z, 0.6, res).unwrap(),
            )
        }),
        ("sphere", |res| {
            ShapeLight::Sphere(SphereLight::new(DVec3::new(0.1, 0.0, 2.5), 0.7, res).unwrap())
        }),
    ];
    for (name, make) in shapes {
        for exponent in [1.0, 64.0] {
            let kernel = Kernel::new(exponent, Method::Exact).unwrap();
            let adaptive = make(Resolution::Tolerance(tolerance));
            let fine = make(Resolution::Segments(arealight::MAX_SEGMENTS));
            let whole = adaptive.region(&point, exponent).unwrap();
            let k_whole = whole.edge_count() as u32;
            let comb = comb_over(&whole, point.position());
            let got = adaptive.shade_occluded(&kernel, &point, &comb).unwrap();
            let reference = fine.shade_occluded(&kernel, &point, &comb).unwrap();
            let cancelling = make(Resolution::Segments(k_whole))
                .shade_occluded(&kernel, &point, &comb)
                .unwrap();
            assert!(
                got.partial > 0 && reference.partial > 0,
                "{name}: comb missed"
            );
            let k_clipped: usize = adaptive
                .pieces(&point, Some(exponent))
                .iter()
                .map(|piece| piece.region.edge_count())
                .sum();
            let error = |s: Shading| {
                (s.diffuse - reference.shading.diffuse)
                    .abs()
                    .max((s.specular - reference.shading.specular).abs())
            };
            println!(
                "{name}, n = {exponent}: whole K {k_whole}, clipped by the comb {:.2e}; \
                 clipped bound K {k_clipped}, {:.2e} (D {:.6}, S {:.6})",
                error(cancelling.shading),
                error(got.shading),
                reference.shading.diffuse,
                reference.shading.specular
            );
            assert!(
                error(cancelling.shading) > tolerance,
                "{name}, n = {exponent}: the comb does not defeat the cancellation \
                 ({:.2e} at K {k_whole})",
                error(cancelling.shading)
            );
            // The comb aligned with the clipped polygon itself: the case
            // the strip bound is made for.
            let pieces = adaptive.pieces(&point, Some(exponent));
            let own = comb_over(&pieces[0].region, point.position());
            let got_own = adaptive.shade_occluded(&kernel, &point, &own).unwrap();
            let reference_own = fine.shade_occluded(&kernel, &point, &own).unwrap();
            assert!(got_own.partial > 0, "{name}: own comb missed");
            let own_error = (got_own.shading.diffuse - reference_own.shading.diffuse)
                .abs()
                .max((got_own.shading.specular - reference_own.shading.specular).abs());
            println!("  comb on the clipped polygon: {own_error:.2e}");
            for (what, a, b) in [
                ("D", got.shading.diffuse, reference.shading.diffuse),
                ("S", got.shading.specular, reference.shading.specular),
                ("D", got_own.shading.diffuse, reference_own.shading.diffuse),
                (
                    "S",
                    got_own.shading.specular,
                    reference_own.shading.specular,
                ),
            ] {
                assert!(
                    (a - b).abs() <= tolerance,
                    "{name} (n = {exponent}): {what} {a} against {b}"
                );
            }
        }
    }
}

// The shadow volume must hold every piece an occluder may clip, or an
// occluder over a piece's edge would be left out (the fast path, the
// renderer's BVH query): with a tolerance, the curved pieces' polygons
// are made for clipping, and the volume must be built on those same
// polygons, also for a cylinder whose end cap P sees (three arcs).
#[test]
fn shadow_volume_holds_every_piece() {
    let lights = [
        ShapeLight::Disk(
            DiskLight::new(
                DVec3::new(0.1, 0.0, 2.0),
                DVec3::new(0.0, 0.2, -1.0),
                0.5,
                Resolution::Tolerance(1e-6),
            )
            .unwrap(),
        ),
        ShapeLight::Sphere(
            SphereLight::new(DVec3::new(0.0, 0.3, 2.0), 0.4, Resolution::Tolerance(1e-6)).unwrap(),
        ),
        ShapeLight::Cylinder(
            CylinderLight::new(
                DVec3::new(-0.3, 0.0, 1.5),
                DVec3::new(0.3, 0.1, 2.4),
                0.2,
                true,
                Resolution::Tolerance(1e-6),
            )
            .unwrap(),
        ),
    ];
    let mut checked = 0;
    for light in &lights {
        for (x, y) in [(0.0, 0.0), (0.7, -0.4), (-1.2, 0.5), (1.5, 1.5)] {
            let point = ShadingPoint::new(DVec3::new(x, y, 0.0), DVec3::Z, DVec3::Z).unwrap();
            for exponent in [None, Some(16.0), Some(500.0)] {
                let volume = light.shadow_volume(&point, exponent);
                let pieces = light.pieces(&point, exponent);
                assert!(!volume.is_empty() && !pieces.is_empty());
                for piece in &pieces {
                    for contour in piece.region.contours() {
                        for &v in contour {
                            // The piece's vertex, seen from P, is inside.
                            let u = point.position() + 0.5 * (v - point.position());
                            let worst = volume
                                .iter()
                                .map(|h| h.distance(u))
                                .fold(f64::INFINITY, f64::min);
                            assert!(
                                worst >= -1e-12,
                                "{light:?} from {x}, {y}, n {exponent:?}: \
                                 a piece's vertex is {worst:e} outside the volume"
                            );
                            checked += 1;
                        }
                    }
                }
            }
        }
    }
    assert!(checked > 1000, "{checked}");
}
