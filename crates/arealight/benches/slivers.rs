//! One visibility query (`visible_region`) behind slivers whose edges
//! cross at tiny angles: the inputs that made the exact boolean's rounds
//! of re-rounding crossings multiply (found by a randomised search; before
//! the edges were snap-rounded, the pencil took 9.4 s and the bundle
//! 0.53 s per query).
//!
//! `cargo bench -p arealight --bench slivers` (single thread). The light
//! is the square (±1, ±1, 4) facing down, the point the origin with normal
//! +z; the triangles are in `benches/data`.

use arealight::{visible_region, DVec3, Occluder, Region, ShadingPoint, Visibility};
use divan::{black_box, Bencher};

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
    let light = Region::new(vec![vec![
        DVec3::new(-1.0, -1.0, 4.0),
        DVec3::new(-1.0, 1.0, 4.0),
        DVec3::new(1.0, 1.0, 4.0),
        DVec3::new(1.0, -1.0, 4.0),
    ]])
    .expect("a square");
    let point = ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::Z).expect("a point");
    let occluders = triangles(text);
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
