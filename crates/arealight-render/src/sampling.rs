//! The sub-pixel sample pattern: a deterministic, per-pixel scrambled
//! Sobol' (0,2)-sequence.
//!
//! Sample i of a pixel is the i-th point of the first two dimensions of
//! Sobol's sequence (Sobol' 1967: dimension 0 is van der Corput's radical
//! inverse, dimension 1 has the Pascal matrix mod 2 as its generator),
//! each dimension Owen-scrambled (Owen 1995) by the hash-based nested
//! uniform scramble of Burley 2020 (§3, the Laine–Karras permutation
//! applied to the reversed bits), seeded by a hash of the pixel's
//! coordinates and the dimension. Consequences:
//!
//! * for every power-of-two count 2^m the pixel's samples form a
//!   (0, m, 2)-net: every elementary box of area 2^−m of the pixel holds
//!   exactly one sample (scrambling keeps the net property), so the
//!   samples are stratified in x, in y and in every dyadic aspect ratio
//!   at once, and each sample is uniform in its box;
//! * the error of a pixel's mean on a straight edge falls with the count
//!   (as 1/N for an edge along a pixel axis, about N^−3/4 in RMS for a
//!   slanted one), where a fixed regular k × k grid aliases: it puts
//!   the same fraction of samples on each side of an edge for several k;
//! * neighbouring pixels get independent scrambles, so the residual error
//!   is noise rather than a repeated pattern;
//! * the offsets depend only on the pixel's coordinates, its sample index
//!   and the count: never on threads, scheduling or a run's seed.
//!
//! One sample per pixel is the pixel's centre (the deterministic point of
//! least expected error for one sample; images at 1 spp are not jittered).

/// A sub-pixel offset in `[0, 1)²`, `(0, 0)` the pixel's top-left corner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Offset {
    /// Horizontal offset.
    pub x: f64,
    /// Vertical offset (downward).
    pub y: f64,
}

/// The sample pattern of one pixel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelPattern {
    /// Owen-scrambling seeds of the two dimensions.
    seeds: [u32; 2],
    /// Number of samples.
    count: u32,
}

impl PixelPattern {
    /// The `count` samples (at least 1) of pixel `(x, y)`.
    pub fn new(x: u32, y: u32, count: u32) -> Self {
        let pixel = (u64::from(y) << 32) | u64::from(x);
        Self {
            seeds: [0, 1].map(|dimension| seed(pixel, dimension)),
            count: count.max(1),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> u32 {
        self.count
    }

    /// Whether there are no samples (never: a pattern has at least one).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Sample `index` (`index < len()`).
    #[inline]
    pub fn offset(&self, index: u32) -> Offset {
        debug_assert!(index < self.count);
        if self.count == 1 {
            return Offset { x: 0.5, y: 0.5 };
        }
        let [s0, s1] = self.seeds;
        Offset {
            x: unit(owen_scramble(index.reverse_bits(), s0)),
            y: unit(owen_scramble(sobol_second_dimension(index), s1)),
        }
    }

    /// All samples, in index order.
    pub fn offsets(&self) -> impl Iterator<Item = Offset> + '_ {
        (0..self.count).map(|i| self.offset(i))
    }
}

/// The second dimension of Sobol's sequence as a 32-bit fraction: the
/// XOR of the direction numbers v_k of the set bits k of `index`, with
/// v_0 = 1/2 and v_k = v_{k−1} ⊕ (v_{k−1} / 2) (primitive polynomial
/// x + 1; the columns of the Pascal matrix mod 2).
#[inline]
fn sobol_second_dimension(mut index: u32) -> u32 {
    let mut v = 1u32 << 31;
    let mut bits = 0;
    while index != 0 {
        if index & 1 != 0 {
            bits ^= v;
        }
        index >>= 1;
        v ^= v >> 1;
    }
    bits
}

/// Owen scrambling of a 32-bit fraction by hashing (Burley 2020, §3):
/// the Laine–Karras permutation on the reversed bits. Each of its steps
/// changes a bit only as a function of the bits below it, so in the
/// fraction's order each digit is flipped as a function of the digits
/// before it: a nested uniform scramble, which keeps every (t, m, s)-net
/// a net.
#[inline]
fn owen_scramble(fraction: u32, seed: u32) -> u32 {
    laine_karras(fraction.reverse_bits(), seed).reverse_bits()
}

/// The Laine–Karras-style permutation with the constants of Burley 2020,
/// listing 2.
#[inline]
fn laine_karras(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c);
    x ^= x.wrapping_mul(0xb82f_1e52);
    x ^= x.wrapping_mul(0xc7af_e638);
    x ^= x.wrapping_mul(0x8d22_f6e6);
    x
}

/// A scrambling seed for one pixel and dimension: the SplitMix64
/// finaliser (Steele, Lea & Flood 2014) of the pixel's packed
/// coordinates, offset per dimension by the golden-ratio increment.
fn seed(pixel: u64, dimension: u64) -> u32 {
    let mut z = pixel.wrapping_add((dimension + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15));
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    (z ^ (z >> 31)) as u32
}

/// A 32-bit fraction as a number in `[0, 1)`.
#[inline]
fn unit(bits: u32) -> f64 {
    f64::from(bits) * (1.0 / 4_294_967_296.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_sample_is_the_pixel_centre() {
        let pattern = PixelPattern::new(3, 7, 1);
        assert_eq!(
            pattern.offsets().collect::<Vec<_>>(),
            [Offset { x: 0.5, y: 0.5 }]
        );
    }

    /// Whether `points` (2^m of them) put exactly one point in every
    /// elementary box [a/2^p, (a+1)/2^p) × [b/2^q, (b+1)/2^q), p + q = m:
    /// the definition of a (0, m, 2)-net in base 2.
    fn is_zero_m_two_net(points: &[Offset]) -> bool {
        let m = points.len().trailing_zeros();
        assert!(points.len().is_power_of_two());
        (0..=m).all(|p| {
            let q = m - p;
            let mut seen = vec![false; points.len()];
            points.iter().all(|o| {
                let a = (o.x * f64::from(1u32 << p)) as usize;
                let b = (o.y * f64::from(1u32 << q)) as usize;
                let cell = (a << q) | b;
                !std::mem::replace(&mut seen[cell], true)
            })
        })
    }

    #[test]
    fn power_of_two_counts_are_nets_in_every_pixel() {
        for (x, y) in [(0, 0), (1, 0), (0, 1), (17, 4093), (u32::MAX, 5)] {
            for m in 1..=10 {
                let pattern = PixelPattern::new(x, y, 1 << m);
                let points: Vec<Offset> = pattern.offsets().collect();
                assert!(
                    points
                        .iter()
                        .all(|o| (0.0..1.0).contains(&o.x) && (0.0..1.0).contains(&o.y)),
                    "pixel ({x}, {y})"
                );
                assert!(is_zero_m_two_net(&points), "pixel ({x}, {y}), 2^{m}");
            }
        }
    }

    #[test]
    fn unscrambled_points_are_sobols() {
        // With seed 0 the first four points are Sobol's (0, 0), (½, ½),
        // (¼, ¾), (¾, ¼) (Sobol' 1967; Joe & Kuo's direction numbers for
        // dimension 2 start with m₁ = 1).
        let bits: Vec<(u32, u32)> = (0..4)
            .map(|i: u32| (i.reverse_bits(), sobol_second_dimension(i)))
            .collect();
        let half = 1u32 << 31;
        assert_eq!(
            bits,
            [
                (0, 0),
                (half, half),
                (half >> 1, half | (half >> 1)),
                (half | (half >> 1), half >> 1)
            ]
        );
    }

    #[test]
    fn prefixes_are_stratified_and_patterns_differ_between_pixels() {
        // Any count: its first 2^⌊log₂ N⌋ samples are a net.
        let pattern = PixelPattern::new(4, 9, 12);
        let prefix: Vec<Offset> = (0..8).map(|i| pattern.offset(i)).collect();
        assert!(is_zero_m_two_net(&prefix));
        // The same pixel gives the same bits; neighbours differ.
        assert_eq!(pattern, PixelPattern::new(4, 9, 12));
        let a: Vec<Offset> = PixelPattern::new(4, 9, 16).offsets().collect();
        for (x, y) in [(5, 9), (4, 10), (9, 4)] {
            let b: Vec<Offset> = PixelPattern::new(x, y, 16).offsets().collect();
            assert_ne!(a, b, "pixel ({x}, {y})");
        }
    }
}
