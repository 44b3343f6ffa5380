//! The fixed, stratified sub-pixel pattern used for anti-aliasing.
//!
//! Every pixel uses the same offsets, so an image depends only on the scene
//! and the settings (never on thread scheduling or a random seed):
//! * `k²` samples: the centres of a `k × k` grid of equal cells;
//! * any other count `s`: the Hammersley set `((i + ½)/s, Φ₂(i))`, which is
//!   stratified in x and, for powers of two, in every dyadic cell.

/// A sub-pixel offset in `[0, 1)²`, `(0, 0)` the pixel's top-left corner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Offset {
    /// Horizontal offset.
    pub x: f64,
    /// Vertical offset (downward).
    pub y: f64,
}

/// The `count` offsets of the pattern (`count ≥ 1`).
pub fn pixel_offsets(count: u32) -> Vec<Offset> {
    let count = count.max(1);
    let k = integer_sqrt(count);
    if k * k == count {
        let cell = 1.0 / k as f64;
        (0..count)
            .map(|i| Offset {
                x: ((i % k) as f64 + 0.5) * cell,
                y: ((i / k) as f64 + 0.5) * cell,
            })
            .collect()
    } else {
        (0..count)
            .map(|i| Offset {
                x: (i as f64 + 0.5) / count as f64,
                y: radical_inverse_base2(i),
            })
            .collect()
    }
}

fn integer_sqrt(n: u32) -> u32 {
    let mut k = (n as f64).sqrt() as u32;
    while k * k > n {
        k -= 1;
    }
    while (k + 1) * (k + 1) <= n {
        k += 1;
    }
    k
}

/// Van der Corput's radical inverse Φ₂: the bits of `i` mirrored about
/// the binary point.
fn radical_inverse_base2(i: u32) -> f64 {
    i.reverse_bits() as f64 / 4_294_967_296.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_sample_is_the_pixel_centre() {
        assert_eq!(pixel_offsets(1), vec![Offset { x: 0.5, y: 0.5 }]);
    }

    #[test]
    fn square_counts_fill_every_cell_once() {
        for k in 1..6u32 {
            let offsets = pixel_offsets(k * k);
            let mut seen = vec![false; (k * k) as usize];
            for o in offsets {
                let cell = (o.y * k as f64) as u32 * k + (o.x * k as f64) as u32;
                assert!(!seen[cell as usize]);
                seen[cell as usize] = true;
            }
            assert!(seen.iter().all(|&s| s));
        }
    }

    #[test]
    fn other_counts_are_stratified_in_both_axes() {
        for s in [2u32, 3, 5, 8, 32] {
            let offsets = pixel_offsets(s);
            assert_eq!(offsets.len(), s as usize);
            assert!(offsets
                .iter()
                .all(|o| (0.0..1.0).contains(&o.x) && (0.0..1.0).contains(&o.y)));
            // One sample per column strip...
            let mut columns: Vec<u32> = offsets.iter().map(|o| (o.x * s as f64) as u32).collect();
            columns.sort();
            assert_eq!(columns, (0..s).collect::<Vec<_>>());
            // ...and, for powers of two, one per row strip.
            if s.is_power_of_two() {
                let mut rows: Vec<u32> = offsets.iter().map(|o| (o.y * s as f64) as u32).collect();
                rows.sort();
                assert_eq!(rows, (0..s).collect::<Vec<_>>());
            }
        }
    }
}
