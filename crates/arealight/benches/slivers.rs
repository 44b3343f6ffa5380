//! One visibility query (`visible_region`) behind slivers whose edges
//! cross at tiny angles: the inputs that made the exact boolean's rounds
//! of re-rounding crossings multiply (found by a randomised search; before
//! the edges were snap-rounded, the pencil took 9.4 s and the bundle
//! 0.53 s per query).
//!
//! Two more are drawn from a seeded generator: a dense soup, hundreds of
//! overlapping triangles whose shadows give over a thousand boundary edges
//! and some 18,000 hot pixels, and a pencil of 200 slivers through nearly
//! one point, whose crossings crowd about it; on both, finding each long
//! edge's hot pixels dominated the rounding before the k-d tree.
//!
//! `cargo bench -p arealight --bench slivers` (single thread). The light
//! is the square (±1, ±1, 4) facing down, the point the origin with normal
//! +z; the first two cases are in `benches/data`, the soup and the
//! 200-sliver pencil are drawn from seeded generators below.

use arealight::{visible_region, DVec3, Occluder, Region, ShadingPoint, Visibility};
use divan::{black_box, Bencher};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

fn main() {
    divan::main();
}

/// The triangles of a data file: one per line, nine numbers.
fn triangles(text: &str) -> Vec<Occluder> {
    text.lines()
        .filter(|line| !line.starts_with('#') && !line.trim().is_empty())
        .map(|line| {
            let v: Vec<f64> = line
                .split_whitespace()
                .map(|x| x.parse().expect("a number"))
                .collect();
            let corner = |k: usize| DVec3::new(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
            Occluder::triangle([corner(0), corner(1), corner(2)])
        })
        .collect()
}

fn query(bencher: Bencher, text: &str) {
    query_among(bencher, triangles(text));
}

fn query_among(bencher: Bencher, occluders: Vec<Occluder>) {
    let light = Region::new(vec![vec![
        DVec3::new(-1.0, -1.0, 4.0),
        DVec3::new(-1.0, 1.0, 4.0),
        DVec3::new(1.0, 1.0, 4.0),
        DVec3::new(1.0, -1.0, 4.0),
    ]])
    .expect("a square");
    let point = ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::Z).expect("a point");
    bencher.bench(|| {
        let visibility = visible_region(&light, &point, black_box(&occluders)).expect("valid");
        assert!(matches!(visibility, Visibility::Partial(_)));
        visibility
    });
}

/// 45 thin triangles through nearly one point.
#[divan::bench(sample_count = 20)]
fn pencil_45(bencher: Bencher) {
    query(bencher, include_str!("data/pencil-45.txt"));
}

/// 7 long slivers whose directions agree to 2.2e-7 rad.
#[divan::bench(sample_count = 20)]
fn bundle_7(bencher: Bencher) {
    query(bencher, include_str!("data/bundle-7.txt"));
}

/// `count` triangles with corners within 0.3 of a centre drawn over
/// |x|, |y| < 0.6 at heights 1.5 to 2.5 (seeded): their shadows cover the
/// light's middle many times over, and its rim partly.
fn soup(count: usize) -> Vec<Occluder> {
    let mut rng = Pcg64Mcg::seed_from_u64(0x5eed);
    (0..count)
        .map(|_| {
            let centre = DVec3::new(
                rng.gen_range(-0.6..0.6),
                rng.gen_range(-0.6..0.6),
                rng.gen_range(1.5..2.5),
            );
            let mut corner = || {
                centre
                    + DVec3::new(
                        rng.gen_range(-0.3..0.3),
                        rng.gen_range(-0.3..0.3),
                        rng.gen_range(-0.1..0.1),
                    )
            };
            Occluder::triangle([corner(), corner(), corner()])
        })
        .collect()
}

/// 400 overlapping triangles in a soup (no shared edges).
#[divan::bench(sample_count = 10)]
fn soup_400(bencher: Bencher) {
    query_among(bencher, soup(400));
}

/// `count` slivers 2 to 3 long and 1e-7 to 1e-5 wide at height 3, each
/// through a point within 1e-4 of one centre, in directions within 0.3 rad
/// (seeded).
fn pencil(count: usize) -> Vec<Occluder> {
    let mut rng = Pcg64Mcg::seed_from_u64(2);
    let centre = DVec3::new(0.3, -0.2, 3.0);
    (0..count)
        .map(|_| {
            let angle: f64 = rng.gen_range(0.0..0.3);
            let d = DVec3::new(angle.cos(), angle.sin(), 0.0);
            let n = DVec3::new(-d.y, d.x, 0.0);
            let jitter = DVec3::new(rng.gen_range(-1e-4..1e-4), rng.gen_range(-1e-4..1e-4), 0.0);
            let length = rng.gen_range(2.0..3.0);
            let width = rng.gen_range(1e-7..1e-5);
            let start = centre + jitter - d * rng.gen_range(0.0..1.0);
            Occluder::triangle([start, start + d * length, start + d * length + n * width])
        })
        .collect()
}

/// 200 slivers through nearly one point (generated).
#[divan::bench(sample_count = 5)]
fn pencil_200(bencher: Bencher) {
    query_among(bencher, pencil(200));
}
