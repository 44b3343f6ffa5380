//! D + S per shading point for the light shapes (Tanaka–Takahashi 1991,
//! §4.5) against a quadrilateral light of similar size, in one run so the
//! ratios share the machine's state: a sphere at tolerance 1e-4 and 1e-6,
//! a box given as 12 triangles (its silhouette per point), a disk, a
//! cylinder.
//!
//! `cargo bench -p arealight --bench shapes` (single thread). Each
//! iteration shades one point; the points cycle through a fixed set of
//! 1024 on a floor and a wall under the lights, seen from a camera, so the
//! median is ns per evaluation. Chebyshev method, tolerance 1e-6, for the
//! exponents below.

use std::cell::Cell;

use arealight::{
    ConvexPolyhedron, CylinderLight, DVec3, DiskLight, Kernel, Method, PolygonLight, Resolution,
    ShadingPoint, ShapeLight, SphereLight,
};
use divan::{black_box, Bencher};

const EXPONENTS: &[f64] = &[16.0, 256.0];
const POINTS: usize = 1024;

fn main() {
    divan::main();
}

/// Points on the floor (z = 0) and a wall (y = 2) of a 4 × 4 room, seen
/// from a camera at the front, lights around (0, 0, 2).
fn points() -> Vec<ShadingPoint> {
    let eye = DVec3::new(0.0, -3.8, 1.4);
    (0..POINTS)
        .map(|i| {
            let (u, v) = halton(i);
            let (p, n) = if i % 4 == 3 {
                (DVec3::new(4.0 * u - 2.0, 2.0, 2.9 * v), -DVec3::Y)
            } else {
                (DVec3::new(4.0 * u - 2.0, 4.0 * v - 2.0, 0.0), DVec3::Z)
            };
            ShadingPoint::new(p, n, eye - p).expect("valid point")
        })
        .collect()
}

/// Halton points (bases 2, 3) in the unit square.
fn halton(i: usize) -> (f64, f64) {
    let radical = |mut k: usize, base: usize| {
        let (mut f, mut r) = (1.0, 0.0);
        while k > 0 {
            f /= base as f64;
            r += f * (k % base) as f64;
            k /= base;
        }
        r
    };
    (radical(i + 1, 2), radical(i + 1, 3))
}

/// The baseline: a 0.6 × 0.6 quad at height 2 facing down.
fn quad() -> PolygonLight {
    PolygonLight::new(vec![
        DVec3::new(-0.3, -0.3, 2.0),
        DVec3::new(-0.3, 0.3, 2.0),
        DVec3::new(0.3, 0.3, 2.0),
        DVec3::new(0.3, -0.3, 2.0),
    ])
    .expect("valid light")
}

fn sphere(tolerance: f64) -> ShapeLight {
    ShapeLight::Sphere(
        SphereLight::new(
            DVec3::new(0.0, 0.0, 2.0),
            0.3,
            Resolution::Tolerance(tolerance),
        )
        .expect("valid sphere"),
    )
}

/// A 0.6 × 0.6 × 0.3 box as 12 triangles (two per face).
fn box12() -> ShapeLight {
    let b = ConvexPolyhedron::cuboid(DVec3::new(-0.3, -0.3, 1.85), DVec3::new(0.3, 0.3, 2.15))
        .expect("valid box");
    let triangles: Vec<Vec<usize>> = b
        .face_lists()
        .iter()
        .flat_map(|f| [vec![f[0], f[1], f[2]], vec![f[0], f[2], f[3]]])
        .collect();
    ShapeLight::Polyhedron(
        ConvexPolyhedron::new(b.vertices().to_vec(), &triangles).expect("valid box"),
    )
}

/// A disk of radius 0.3 at height 2 facing down, tolerance 1e-4.
fn disk() -> ShapeLight {
    ShapeLight::Disk(
        DiskLight::new(
            DVec3::new(0.0, 0.0, 2.0),
            -DVec3::Z,
            0.3,
            Resolution::Tolerance(1e-4),
        )
        .expect("valid disk"),
    )
}

/// A 1.2-long tube of radius 0.05 with caps, tolerance 1e-4.
fn cylinder() -> ShapeLight {
    ShapeLight::Cylinder(
        CylinderLight::new(
            DVec3::new(-0.6, 0.0, 2.0),
            DVec3::new(0.6, 0.0, 2.0),
            0.05,
            true,
            Resolution::Tolerance(1e-4),
        )
        .expect("valid cylinder"),
    )
}

fn kernel(n: f64) -> Kernel {
    Kernel::new(n, Method::Chebyshev { tolerance: 1e-6 }).expect("valid kernel")
}

fn run_shape(bencher: Bencher, light: ShapeLight, n: f64) {
    let (kernel, points) = (kernel(n), points());
    let next = Cell::new(0usize);
    bencher.bench_local(|| {
        let i = next.get();
        next.set((i + 1) % POINTS);
        black_box(black_box(&light).shade(&kernel, black_box(&points[i])))
    });
}

/// The baseline quad.
#[divan::bench(args = EXPONENTS, sample_size = 256, sample_count = 100)]
fn quad_light(bencher: Bencher, n: f64) {
    let (kernel, points, light) = (kernel(n), points(), quad());
    let next = Cell::new(0usize);
    bencher.bench_local(|| {
        let i = next.get();
        next.set((i + 1) % POINTS);
        black_box(kernel.shade(black_box(&light), black_box(&points[i])))
    });
}

/// Sphere, shape tolerance 1e-4.
#[divan::bench(args = EXPONENTS, sample_size = 256, sample_count = 100)]
fn sphere_tol_1e4(bencher: Bencher, n: f64) {
    run_shape(bencher, sphere(1e-4), n);
}

/// Sphere, shape tolerance 1e-6.
#[divan::bench(args = EXPONENTS, sample_size = 256, sample_count = 100)]
fn sphere_tol_1e6(bencher: Bencher, n: f64) {
    run_shape(bencher, sphere(1e-6), n);
}

/// Box of 12 triangles, by its silhouette.
#[divan::bench(args = EXPONENTS, sample_size = 256, sample_count = 100)]
fn box_12_faces(bencher: Bencher, n: f64) {
    run_shape(bencher, box12(), n);
}

/// Disk, shape tolerance 1e-4.
#[divan::bench(args = EXPONENTS, sample_size = 256, sample_count = 100)]
fn disk_tol_1e4(bencher: Bencher, n: f64) {
    run_shape(bencher, disk(), n);
}

/// Cylinder with caps, shape tolerance 1e-4.
#[divan::bench(args = EXPONENTS, sample_size = 256, sample_count = 100)]
fn cylinder_tol_1e4(bencher: Bencher, n: f64) {
    run_shape(bencher, cylinder(), n);
}

/// The mean outline edge count per point for each shape at n = 16 and
/// 256: what the cost grows with (printed once, before the timings); and
/// the edges of the pieces an occluder clips (`ShapeLight::pieces`, whose
/// curved polygons meet the tolerance without cancellation), for the
/// same points.
#[divan::bench(sample_count = 1, sample_size = 1)]
fn edge_counts() {
    let points = points();
    for &n in EXPONENTS {
        for (name, light) in [
            ("sphere 1e-4", sphere(1e-4)),
            ("sphere 1e-6", sphere(1e-6)),
            ("box (12 faces)", box12()),
            ("disk 1e-4", disk()),
            ("cylinder 1e-4", cylinder()),
        ] {
            let total: usize = points.iter().map(|p| light.edge_count(p, n)).sum();
            let clipped: usize = points
                .iter()
                .flat_map(|p| light.pieces(p, Some(n)))
                .map(|piece| piece.region.edge_count())
                .sum();
            eprintln!(
                "n = {n}: {name}: {:.1} outline edges per point on average, \
                 {:.1} in the pieces occluders clip",
                total as f64 / points.len() as f64,
                clipped as f64 / points.len() as f64
            );
        }
    }
}

/// A regular octagon of circumradius 0.3 at height 2 facing down: the
/// polygon a curved light becomes at the fewest adaptive segments (8), so
/// the part of a shape's cost that is the kernel's.
#[divan::bench(args = EXPONENTS, sample_size = 256, sample_count = 100)]
fn octagon_light(bencher: Bencher, n: f64) {
    let octagon = (0..8)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / 8.0;
            DVec3::new(0.3 * a.cos(), -0.3 * a.sin(), 2.0)
        })
        .collect::<Vec<_>>();
    let light = PolygonLight::new(octagon).expect("valid light");
    let (kernel, points) = (kernel(n), points());
    let next = Cell::new(0usize);
    bencher.bench_local(|| {
        let i = next.get();
        next.set((i + 1) % POINTS);
        black_box(kernel.shade(black_box(&light), black_box(&points[i])))
    });
}
