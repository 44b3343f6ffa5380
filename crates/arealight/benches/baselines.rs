//! Speed of the sampling baselines per shading point.
//!
//! Point lights (Tanaka–Takahashi 1991, §4.4: 84, 108 and 243 points on the
//! flag of Fig. 10) and Monte Carlo with stratified solid-angle sampling
//! (Arvo 1995), on a rectangular light and on the star of Fig. 7–8, next
//! to the analytic methods. Phong exponent 16, 64 floor points per
//! iteration.
//! Run with `cargo bench -p arealight --bench baselines`.

use std::f64::consts::TAU;

use arealight::{DVec3, Kernel, Method, PolygonLight, ShadingPoint};

fn main() {
    divan::main();
}

/// The lights: a 3 × 2 flag and a five-pointed star, facing down at z = 2.
fn light(name: &str) -> PolygonLight {
    let vertices: Vec<DVec3> = match name {
        "flag" => vec![
            DVec3::new(-1.5, -1.0, 2.0),
            DVec3::new(-1.5, 1.0, 2.0),
            DVec3::new(1.5, 1.0, 2.0),
            DVec3::new(1.5, -1.0, 2.0),
        ],
        _ => (0..10)
            .map(|i| {
                let r = if i % 2 == 0 { 1.0 } else { 0.4 };
                let phi = -TAU * i as f64 / 10.0;
                DVec3::new(r * phi.cos(), r * phi.sin(), 2.0)
            })
            .collect(),
    };
    PolygonLight::new(vertices).expect("valid light")
}

/// A row of shading points on the floor, each seen from a fixed eye.
fn points() -> Vec<ShadingPoint> {
    let eye = DVec3::new(0.0, -4.0, 1.5);
    (0..64)
        .map(|i| {
            let p = DVec3::new(-1.6 + 0.05 * i as f64, 0.3, 0.0);
            ShadingPoint::new(p, DVec3::Z, eye - p).expect("valid point")
        })
        .collect()
}

fn run(bencher: divan::Bencher, light_name: &str, method: Method) {
    let light = light(light_name);
    let points = points();
    let kernel = Kernel::new(16.0, method).expect("valid method");
    bencher
        .counter(divan::counter::ItemsCount::new(points.len()))
        .bench(|| {
            points
                .iter()
                .map(|p| kernel.shade(divan::black_box(&light), p).specular)
                .sum::<f64>()
        });
}

/// The analytic methods on the same points, for comparison.
#[divan::bench(args = ["flag", "star"])]
fn analytic_chebyshev(bencher: divan::Bencher, light: &str) {
    run(bencher, light, Method::default());
}

/// The exact recurrence (integer n).
#[divan::bench(args = ["flag", "star"])]
fn analytic_exact(bencher: divan::Bencher, light: &str) {
    run(bencher, light, Method::Exact);
}

/// K point lights.
#[divan::bench(args = ["flag", "star"], consts = [84, 108, 243])]
fn points_k<const K: u32>(bencher: divan::Bencher, light: &str) {
    run(bencher, light, Method::Points { count: K });
}

/// N stratified solid-angle samples.
#[divan::bench(args = ["flag", "star"], consts = [1, 16, 64])]
fn monte_carlo_n<const N: u32>(bencher: divan::Bencher, light: &str) {
    run(
        bencher,
        light,
        Method::MonteCarlo {
            samples: N,
            seed: 0,
        },
    );
}
