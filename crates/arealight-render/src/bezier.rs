//! Bézier patches in Newell's `.bpt` format, tessellated with exact normals.
//!
//! The format: the number of patches on the first line; then for each
//! patch a line `du dv` (its degrees in u and v, `3 3` for bicubic) and
//! `(du+1)(dv+1)` lines of `x y z` control points, u varying fastest.
//!
//! Normals are `∂P/∂u × ∂P/∂v`. Where a row of control points collapses to
//! one point (the teapot's lid top and bottom centre) that cross product
//! vanishes; its limit direction there is taken from the mixed derivative
//! (L'Hôpital: near a collapsed row v = 0, `∂P/∂u ≈ v ∂²P/∂u∂v`).

use std::path::Path;

use glam::DVec3;

use crate::error::GeometryError;
use crate::mesh::is_degenerate;

/// Highest degree accepted in either direction (the format allows any;
/// beyond this the Bernstein sums lose accuracy and no known data needs it).
pub const MAX_DEGREE: usize = 8;

/// A tangent cross product shorter than this fraction of the control net's
/// size squared is rounding noise (tangents of a regular patch scale with
/// its size, so their cross product is of order size²): the tangent plane
/// is undefined there and the fallback applies.
const PARALLEL_TOLERANCE: f64 = 1e-9;

/// How far (in parameter units) the last-resort fallback moves toward the
/// patch centre when even the mixed-derivative limit is degenerate.
const NORMAL_NUDGE: f64 = 1e-4;

/// One tensor-product Bézier patch.
#[derive(Debug, Clone, PartialEq)]
pub struct Patch {
    /// Degree in u.
    pub degree_u: usize,
    /// Degree in v.
    pub degree_v: usize,
    /// `(degree_u + 1) (degree_v + 1)` control points, u fastest.
    pub points: Vec<DVec3>,
}

/// Position and derivatives of a patch at one parameter.
#[derive(Debug, Clone, Copy)]
struct Jet {
    p: DVec3,
    du: DVec3,
    dv: DVec3,
    duv: DVec3,
}

impl Patch {
    fn point(&self, i: usize, j: usize) -> DVec3 {
        self.points[j * (self.degree_u + 1) + i]
    }

    fn jet(&self, u: f64, v: f64) -> Jet {
        let bu = bernstein(self.degree_u, u);
        let bv = bernstein(self.degree_v, v);
        let mut jet = Jet {
            p: DVec3::ZERO,
            du: DVec3::ZERO,
            dv: DVec3::ZERO,
            duv: DVec3::ZERO,
        };
        for j in 0..=self.degree_v {
            for i in 0..=self.degree_u {
                let c = self.point(i, j);
                jet.p += bu.value[i] * bv.value[j] * c;
                jet.du += bu.derivative[i] * bv.value[j] * c;
                jet.dv += bu.value[i] * bv.derivative[j] * c;
                jet.duv += bu.derivative[i] * bv.derivative[j] * c;
            }
        }
        jet
    }

    /// The surface point at `(u, v)` in `[0, 1]²`.
    pub fn position(&self, u: f64, v: f64) -> DVec3 {
        self.jet(u, v).p
    }

    /// The unit normal `∂P/∂u × ∂P/∂v` at `(u, v)`, with the limit taken
    /// at collapsed rows and columns. `None` only if the patch is
    /// degenerate everywhere near the point.
    pub fn normal(&self, u: f64, v: f64) -> Option<DVec3> {
        let jet = self.jet(u, v);
        let size = self.size();
        // 1. The regular case.
        if let Some(n) = unit_cross(jet.du, jet.dv, size) {
            return Some(n);
        }
        // 2. A collapsed row (∂P/∂u = 0): ∂P/∂u ≈ δv ∂²P/∂u∂v, with δv
        //    pointing into the patch; or a collapsed column likewise.
        let into_u = if u < 0.5 { 1.0 } else { -1.0 };
        let into_v = if v < 0.5 { 1.0 } else { -1.0 };
        let limit = if jet.du.length() <= jet.dv.length() {
            unit_cross(jet.duv * into_v, jet.dv, size)
        } else {
            unit_cross(jet.du, jet.duv * into_u, size)
        };
        if limit.is_some() {
            return limit;
        }
        // 3. Last resort: the normal slightly inside the patch.
        let (u2, v2) = (u + NORMAL_NUDGE * into_u, v + NORMAL_NUDGE * into_v);
        let nudged = self.jet(u2, v2);
        unit_cross(nudged.du, nudged.dv, size)
    }

    /// Largest extent of the control net's bounding box.
    fn size(&self) -> f64 {
        let lo = self
            .points
            .iter()
            .copied()
            .fold(DVec3::INFINITY, DVec3::min);
        let hi = self
            .points
            .iter()
            .copied()
            .fold(DVec3::NEG_INFINITY, DVec3::max);
        (hi - lo).max_element()
    }
}

fn unit_cross(a: DVec3, b: DVec3, size: f64) -> Option<DVec3> {
    let c = a.cross(b);
    (c.length() > PARALLEL_TOLERANCE * size * size).then(|| c.normalize())
}

/// Bernstein basis values and derivatives of degree `d` at `t`.
struct Basis {
    value: [f64; MAX_DEGREE + 1],
    derivative: [f64; MAX_DEGREE + 1],
}

fn bernstein(d: usize, t: f64) -> Basis {
    // Values of degree d−1 first (for the derivative), then degree d, by
    // the triangular recurrence B_{i,k} = (1−t) B_{i,k−1} + t B_{i−1,k−1}.
    let mut b = [0.0; MAX_DEGREE + 1];
    b[0] = 1.0;
    let mut lower = [0.0; MAX_DEGREE + 1];
    for k in 1..=d {
        if k == d {
            lower = b;
        }
        for i in (0..=k).rev() {
            let left = if i > 0 { b[i - 1] } else { 0.0 };
            b[i] = (1.0 - t) * b[i] + t * left;
        }
    }
    // B'_{i,d} = d (B_{i−1,d−1} − B_{i,d−1}).
    let mut derivative = [0.0; MAX_DEGREE + 1];
    if d > 0 {
        for (i, slot) in derivative.iter_mut().enumerate().take(d + 1) {
            let left = if i > 0 { lower[i - 1] } else { 0.0 };
            let right = if i < d { lower[i] } else { 0.0 };
            *slot = d as f64 * (left - right);
        }
    }
    Basis {
        value: b,
        derivative,
    }
}

/// Reads a `.bpt` file. `path` names the file in errors.
pub fn parse_bpt(text: &str, path: &Path) -> Result<Vec<Patch>, GeometryError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty());
    let error = |line: usize, message: String| GeometryError::Parse {
        path: path.to_path_buf(),
        line: Some(line),
        message: format!("line {line}: {message}"),
    };
    let end = |what: &str| GeometryError::Parse {
        path: path.to_path_buf(),
        line: None,
        message: format!("file ends before {what}"),
    };
    let (line, first) = lines.next().ok_or_else(|| end("the patch count"))?;
    let count: usize = first.parse().map_err(|_| {
        error(
            line,
            format!("expected the number of patches, found {first:?}"),
        )
    })?;
    let mut patches = Vec::with_capacity(count.min(1 << 16));
    for index in 0..count {
        let (line, header) = lines.next().ok_or_else(|| end(&format!("patch {index}")))?;
        let degrees = numbers::<usize>(header)
            .filter(|d| d.len() == 2 && d.iter().all(|&d| (1..=MAX_DEGREE).contains(&d)))
            .ok_or_else(|| {
                error(
                    line,
                    format!("expected two degrees in 1..={MAX_DEGREE} for patch {index}, found {header:?}"),
                )
            })?;
        let (degree_u, degree_v) = (degrees[0], degrees[1]);
        let mut points = Vec::with_capacity((degree_u + 1) * (degree_v + 1));
        for _ in 0..(degree_u + 1) * (degree_v + 1) {
            let (line, text) = lines
                .next()
                .ok_or_else(|| end(&format!("the control points of patch {index}")))?;
            let xyz = numbers::<f64>(text)
                .filter(|v| v.len() == 3 && v.iter().all(|c| c.is_finite()))
                .ok_or_else(|| {
                    error(
                        line,
                        format!("expected three finite coordinates, found {text:?}"),
                    )
                })?;
            points.push(DVec3::new(xyz[0], xyz[1], xyz[2]));
        }
        patches.push(Patch {
            degree_u,
            degree_v,
            points,
        });
    }
    if let Some((line, extra)) = lines.next() {
        return Err(error(
            line,
            format!("unexpected data after {count} patches: {extra:?}"),
        ));
    }
    Ok(patches)
}

fn numbers<T: std::str::FromStr>(line: &str) -> Option<Vec<T>> {
    line.split_whitespace().map(|t| t.parse().ok()).collect()
}

/// A tessellated surface with one unit normal per vertex.
#[derive(Debug, Clone, PartialEq)]
pub struct Tessellation {
    /// Vertex positions.
    pub positions: Vec<DVec3>,
    /// Unit normals, one per position.
    pub normals: Vec<DVec3>,
    /// Triangles, counter-clockwise about the normals.
    pub triangles: Vec<[u32; 3]>,
}

/// Tessellates each patch into a `resolution × resolution` grid of quads
/// (two triangles each). Triangles that collapse to a line or point (at
/// collapsed rows) are left out.
pub fn tessellate(
    patches: &[Patch],
    resolution: u32,
    path: &Path,
) -> Result<Tessellation, GeometryError> {
    let r = resolution.max(1) as usize;
    let mut out = Tessellation {
        positions: Vec::new(),
        normals: Vec::new(),
        triangles: Vec::new(),
    };
    for (patch_index, patch) in patches.iter().enumerate() {
        let base = out.positions.len() as u32;
        for j in 0..=r {
            for i in 0..=r {
                let (u, v) = (i as f64 / r as f64, j as f64 / r as f64);
                let normal = patch.normal(u, v).ok_or_else(|| GeometryError::Parse {
                    path: path.to_path_buf(),
                    line: None,
                    message: format!(
                        "patch {patch_index} has no tangent plane near (u, v) = ({u}, {v})"
                    ),
                })?;
                out.positions.push(patch.position(u, v));
                out.normals.push(normal);
            }
        }
        let index = |i: usize, j: usize| base + (j * (r + 1) + i) as u32;
        for j in 0..r {
            for i in 0..r {
                let quad = [
                    index(i, j),
                    index(i + 1, j),
                    index(i + 1, j + 1),
                    index(i, j + 1),
                ];
                for t in [[quad[0], quad[1], quad[2]], [quad[0], quad[2], quad[3]]] {
                    let [a, b, c] = t.map(|k| out.positions[k as usize]);
                    if !is_degenerate(a, b, c) {
                        out.triangles.push(t);
                    }
                }
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn teapot() -> Vec<Patch> {
        let text = include_str!("../../../scenes/data/teapot.bpt");
        parse_bpt(text, Path::new("teapot.bpt")).unwrap()
    }

    #[test]
    fn bernstein_basis_sums_to_one_and_derivatives_to_zero() {
        for d in 1..=MAX_DEGREE {
            for t in [0.0, 0.3, 1.0] {
                let b = bernstein(d, t);
                assert!((b.value.iter().sum::<f64>() - 1.0).abs() < 1e-14);
                assert!(b.derivative.iter().sum::<f64>().abs() < 1e-12);
            }
        }
        // Cubic at t = 0.5: 1/8, 3/8, 3/8, 1/8.
        let b = bernstein(3, 0.5);
        assert_eq!(&b.value[..4], &[0.125, 0.375, 0.375, 0.125]);
        // B'_{0,3}(t) = −3 (1−t)², at t = 0.5: −0.75.
        assert!((b.derivative[0] + 0.75).abs() < 1e-15);
    }

    #[test]
    fn teapot_parses_into_32_bicubic_patches() {
        let patches = teapot();
        assert_eq!(patches.len(), 32);
        assert!(patches.iter().all(|p| p.degree_u == 3 && p.degree_v == 3));
    }

    #[test]
    fn normals_match_finite_differences_inside_patches() {
        let h = 1e-6;
        for patch in teapot() {
            for (u, v) in [(0.3, 0.4), (0.7, 0.2), (0.5, 0.9)] {
                let pu = (patch.position(u + h, v) - patch.position(u - h, v)) / (2.0 * h);
                let pv = (patch.position(u, v + h) - patch.position(u, v - h)) / (2.0 * h);
                let expected = pu.cross(pv).normalize();
                let n = patch.normal(u, v).unwrap();
                assert!((n - expected).length() < 1e-5, "{n} vs {expected}");
            }
        }
    }

    #[test]
    fn teapot_tessellation_has_finite_normals_agreeing_with_faces() {
        // Includes the lid's and bottom's collapsed rows.
        let mesh = tessellate(&teapot(), 12, Path::new("teapot.bpt")).unwrap();
        assert!(mesh
            .normals
            .iter()
            .all(|n| n.is_finite() && (n.length() - 1.0).abs() < 1e-12));
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|k| mesh.positions[k as usize]);
            let face = (b - a).cross(c - a).normalize();
            for &k in t {
                let n = mesh.normals[k as usize];
                assert!(
                    n.dot(face) > 0.5,
                    "vertex normal {n} vs face {face} at {}",
                    mesh.positions[k as usize]
                );
            }
        }
    }

    #[test]
    fn collapsed_row_normal_is_the_limit() {
        // A cone-like patch: row v = 0 collapsed to the apex (0, 0, 1),
        // row v = 1 on a quarter circle in z = 0. The limit normal at the
        // apex along u = 0.5 tilts toward the surface's outward side.
        let apex = DVec3::new(0.0, 0.0, 1.0);
        let k = 0.552_284_749_8;
        let rim = [
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, k, 0.0),
            DVec3::new(k, 1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        let mut points = Vec::new();
        for j in 0..4 {
            for r in rim {
                let t = j as f64 / 3.0;
                points.push(apex.lerp(r, t));
            }
        }
        let patch = Patch {
            degree_u: 3,
            degree_v: 3,
            points,
        };
        let at_apex = patch.normal(0.5, 0.0).unwrap();
        let nearby = patch.normal(0.5, 1e-4).unwrap();
        assert!((at_apex - nearby).length() < 1e-3, "{at_apex} vs {nearby}");
    }

    #[test]
    fn malformed_files_name_the_line() {
        let bad = "1\n3 3\n0 0 0\n1 2\n";
        match parse_bpt(bad, Path::new("x.bpt")) {
            Err(GeometryError::Parse { line: Some(4), .. }) => {}
            other => panic!("{other:?}"),
        }
        assert!(parse_bpt("2\n3 3\n", Path::new("x.bpt")).is_err());
        assert!(parse_bpt("1\n3 3\n0 0 nan\n", Path::new("x.bpt")).is_err());
    }
}
