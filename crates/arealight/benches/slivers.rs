//! One visibility query (`visible_region`) behind slivers whose edges
//! cross at tiny angles: the inputs that made the exact boolean's rounds
//! of re-rounding crossings multiply (found by a randomised search; before
//! the edges were snap-rounded, the pencil took 9.4 s and the bundle
//! 0.53 s per query).
//!
//! A third case is a dense soup: hundreds of overlapping triangles whose
//! shadows give thousands of boundary edges and tens of thousands of
//! crossings, where finding each edge's hot pixels dominates the rounding.
//!
//! `cargo bench -p arealight --bench slivers` (single thread). The light
//! is the square (±1, ±1, 4) facing down, the point the origin with normal
//! +z; the slivers are in `benches/data`, the soup is drawn from a seeded
//! generator.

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
