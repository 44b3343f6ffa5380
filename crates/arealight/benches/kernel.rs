//! D + S per evaluation, for a quadrilateral and a star light over shading
//! points like the paper's scenes, Chebyshev method against exact mode;
//! and D alone, as for diffuse-only materials.
//!
//! `cargo bench -p arealight --bench kernel` (single thread). Each
//! iteration is one `Kernel::shade` call; the points cycle through a fixed
//! set of 1024, so the median time is ns per evaluation.

use std::cell::Cell;
use std::f64::consts::TAU;

use arealight::{DVec3, Kernel, Method, PolygonLight, ShadingPoint};
use divan::{black_box, Bencher};

const EXPONENTS: &[f64] = &[1.0, 4.0, 16.0, 64.0, 256.0, 1024.0, 10000.0];
const POINTS: usize = 1024;

fn main() {
    divan::main();
}

/// Fig. 5-like: a 1 × 0.6 ceiling light at height 2.9 in a 4 × 4 room;
/// points on the floor and the walls seen from a camera at the front.
fn room() -> (PolygonLight, Vec<ShadingPoint>) {
    let light = PolygonLight::new(vec![
        DVec3::new(-0.5, -0.3, 2.9),
        DVec3::new(-0.5, 0.3, 2.9),
        DVec3::new(0.5, 0.3, 2.9),
        DVec3::new(0.5, -0.3, 2.9),
    ])
    .expect("valid light");
    let eye = DVec3::new(0.0, -3.8, 1.4);
    let points = (0..POINTS)
        .map(|i| {
            let (u, v) = halton(i);
            let (p, n) = match i % 4 {
                0 | 1 => (DVec3::new(4.0 * u - 2.0, 4.0 * v - 2.0, 0.0), DVec3::Z),
                2 => (DVec3::new(-2.0, 4.0 * u - 2.0, 3.0 * v), DVec3::X),
                _ => (DVec3::new(4.0 * u - 2.0, 2.0, 3.0 * v), -DVec3::Y),
            };
            ShadingPoint::new(p, n, eye - p).expect("valid point")
        })
        .collect();
    (light, points)
}

/// Fig. 8-like: a five-pointed star (10 vertices) above a floor tilted by 20°.
fn star() -> (PolygonLight, Vec<ShadingPoint>) {
    let vertices = (0..10)
        .map(|k| {
            let angle = -TAU * k as f64 / 10.0;
            let r = if k % 2 == 0 { 1.0 } else { 0.4 };
            DVec3::new(r * angle.cos(), r * angle.sin(), 2.0)
        })
        .collect::<Vec<_>>();
    let light = PolygonLight::new(vertices).expect("valid light");
    let tilt = 20f64.to_radians();
    let normal = DVec3::new(0.0, -tilt.sin(), tilt.cos());
    let eye = DVec3::new(0.0, -4.0, 1.5);
    let points = (0..POINTS)
        .map(|i| {
            let (u, v) = halton(i);
            let y = 4.0 * v - 2.0;
            let p = DVec3::new(4.0 * u - 2.0, y, y * tilt.tan());
            ShadingPoint::new(p, normal, eye - p).expect("valid point")
        })
        .collect();
    (light, points)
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

fn run(bencher: Bencher, scene: (PolygonLight, Vec<ShadingPoint>), kernel: Kernel) {
    let (light, points) = scene;
    let next = Cell::new(0usize);
    bencher.bench_local(|| {
        let i = next.get();
        next.set((i + 1) % POINTS);
        black_box(kernel.shade(black_box(&light), black_box(&points[i])))
    });
}

fn chebyshev(n: f64) -> Kernel {
    Kernel::new(n, Method::Chebyshev { tolerance: 1e-6 }).expect("valid kernel")
}

fn exact(n: f64) -> Kernel {
    Kernel::new(n, Method::Exact).expect("valid kernel")
}

/// Quadrilateral light, Chebyshev method, tolerance 1e-6.
#[divan::bench(args = EXPONENTS, sample_size = 256, sample_count = 200)]
fn quad_chebyshev(bencher: Bencher, n: f64) {
    run(bencher, room(), chebyshev(n));
}

/// Quadrilateral light, exact recurrence.
#[divan::bench(args = EXPONENTS, sample_size = 256, sample_count = 200)]
fn quad_exact(bencher: Bencher, n: f64) {
    run(bencher, room(), exact(n));
}

/// Star light, Chebyshev method, tolerance 1e-6.
#[divan::bench(args = EXPONENTS, sample_size = 256, sample_count = 200)]
fn star_chebyshev(bencher: Bencher, n: f64) {
    run(bencher, star(), chebyshev(n));
}

/// Star light, exact recurrence.
#[divan::bench(args = EXPONENTS, sample_size = 256, sample_count = 200)]
fn star_exact(bencher: Bencher, n: f64) {
    run(bencher, star(), exact(n));
}

/// D alone (Lambert's closed form, no kernel): what a diffuse-only
/// material costs per light.
#[divan::bench(args = ["quad", "star"], sample_size = 256, sample_count = 200)]
fn diffuse_only(bencher: Bencher, light: &str) {
    let (light, points) = if light == "quad" { room() } else { star() };
    let next = Cell::new(0usize);
    bencher.bench_local(|| {
        let i = next.get();
        next.set((i + 1) % POINTS);
        black_box(arealight::diffuse(black_box(&light), black_box(&points[i])))
    });
}

/// Building the Chebyshev table for one exponent (done once per material).
#[divan::bench(args = [4.0, 64.0, 10000.0], sample_count = 10)]
fn table_build(n: f64) -> Kernel {
    chebyshev(black_box(n))
}

/// Where the exact recurrence stops being faster than the table: exponents
/// around the crossover.
const CROSSOVER: &[f64] = &[8.0, 12.0, 16.0, 20.0, 24.0, 32.0];

/// One scene's crossover group: the exact recurrence and the Chebyshev
/// table at tolerances 1e-3, 1e-6 and 1e-9, over [`CROSSOVER`], as one
/// bench function each (their names are the rows of the output).
macro_rules! crossover_group {
    ($what:literal, $scene:ident, $exact:ident, $t3:ident, $t6:ident, $t9:ident) => {
        #[doc = concat!($what, ", exact recurrence, around the crossover.")]
        #[divan::bench(args = CROSSOVER, sample_size = 256, sample_count = 100)]
        fn $exact(bencher: Bencher, n: f64) {
            run(bencher, $scene(), exact(n));
        }

        #[doc = concat!($what, ", Chebyshev tolerance 1e-3, around the crossover.")]
        #[divan::bench(args = CROSSOVER, sample_size = 256, sample_count = 100)]
        fn $t3(bencher: Bencher, n: f64) {
            run(bencher, $scene(), table(n, 1e-3));
        }

        #[doc = concat!($what, ", Chebyshev tolerance 1e-6, around the crossover.")]
        #[divan::bench(args = CROSSOVER, sample_size = 256, sample_count = 100)]
        fn $t6(bencher: Bencher, n: f64) {
            run(bencher, $scene(), table(n, 1e-6));
        }

        #[doc = concat!($what, ", Chebyshev tolerance 1e-9, around the crossover.")]
        #[divan::bench(args = CROSSOVER, sample_size = 256, sample_count = 100)]
        fn $t9(bencher: Bencher, n: f64) {
            run(bencher, $scene(), table(n, 1e-9));
        }
    };
}

crossover_group!(
    "Quadrilateral light",
    room,
    crossover_quad_exact,
    crossover_quad_chebyshev_1e3,
    crossover_quad_chebyshev_1e6,
    crossover_quad_chebyshev_1e9
);

crossover_group!(
    "Star light",
    star,
    crossover_star_exact,
    crossover_star_chebyshev_1e3,
    crossover_star_chebyshev_1e6,
    crossover_star_chebyshev_1e9
);

fn table(n: f64, tolerance: f64) -> Kernel {
    Kernel::new(n, Method::Chebyshev { tolerance }).expect("valid kernel")
}
