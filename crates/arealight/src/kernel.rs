//! The public entry point: D and S for one exponent and method, over any
//! region of a light's plane.
//!
//! D and S are sums of boundary terms (Tanaka–Takahashi 1991, eq. 12 and
//! 18; `docs/model.md`, §Regions): each contour is projected onto the unit
//! sphere around P and clipped (horizon, then lobe hemisphere) on its own,
//! the unclamped terms of all contours are added, and the total is clamped
//! to [0, 1]. Holes (clockwise contours) contribute negative terms; whether
//! E_r lies inside is decided by the signed winding number of all contours
//! together.

use std::fmt;

use crate::diffuse::lambert_sum;
use crate::error::Result;
use crate::exact;
use crate::frame::ShadingPoint;
use crate::lobe::{PhongTable, PhongTables, TableReport, EDGE_BUDGET};
use crate::method::{Method, EXACT_FASTER_UP_TO};
use crate::region::Region;
use crate::shading::Shading;
use crate::specular::{edges_in_cone, pole_triangle_sum};
use crate::spherical::{inside_hemisphere, SphericalPolygon};
use crate::{montecarlo, points};

/// Precomputed state for shading with one Phong exponent and one method.
///
/// Building it is the expensive step for [`Method::Chebyshev`] (the table
/// of K for this exponent, a few milliseconds); build one per material and
/// share it across threads. The sampling baselines precompute nothing.
#[derive(Debug, Clone)]
pub struct Kernel {
    exponent: f64,
    method: Method,
    evaluator: Evaluator,
}

/// What [`Kernel::shade`] runs: one closed set, matched once per call.
#[derive(Debug, Clone)]
enum Evaluator {
    /// Lambert's D and S by the pole-triangle sum over the tables.
    Chebyshev(Box<PhongTables>),
    /// Lambert's D and S by the exact boundary recurrence.
    Exact {
        /// The integer exponent.
        n: u32,
    },
    /// K point lights (Tanaka–Takahashi 1991, §4.4).
    Points {
        /// K.
        count: u32,
    },
    /// Stratified solid-angle sampling (Arvo 1995).
    MonteCarlo {
        /// N per point.
        samples: u32,
        /// Seed of the per-point generators.
        seed: u64,
    },
}

impl Kernel {
    /// Validates the exponent and method ([`Method::validate`],
    /// [`Method::check_exponent`]) and precomputes what the method needs.
    pub fn new(exponent: f64, method: Method) -> Result<Self> {
        method.validate()?;
        method.check_exponent(exponent)?;
        let evaluator = match method {
            Method::Chebyshev { tolerance } => {
                Evaluator::Chebyshev(Box::new(PhongTables::new(exponent, tolerance)?))
            }
            // The recurrence is exact, so within any tolerance; faster up
            // to the measured crossover.
            Method::Auto { .. } if exponent.fract() == 0.0 && exponent <= EXACT_FASTER_UP_TO => {
                Evaluator::Exact { n: exponent as u32 }
            }
            Method::Auto { tolerance } => {
                Evaluator::Chebyshev(Box::new(PhongTables::new(exponent, tolerance)?))
            }
            // Integer-valued and in range: checked above.
            Method::Exact => Evaluator::Exact { n: exponent as u32 },
            Method::Points { count } => Evaluator::Points { count },
            Method::MonteCarlo { samples, seed } => Evaluator::MonteCarlo { samples, seed },
        };
        Ok(Self {
            exponent,
            method,
            evaluator,
        })
    }

    /// The Phong exponent n.
    pub fn exponent(&self) -> f64 {
        self.exponent
    }

    /// The method for S.
    pub fn method(&self) -> Method {
        self.method
    }

    /// How the Chebyshev table was made and how accurate it measured;
    /// `None` when the kernel uses no table.
    pub fn table_report(&self) -> Option<&TableReport> {
        match &self.evaluator {
            Evaluator::Chebyshev(tables) => Some(tables.base().report()),
            Evaluator::Exact { .. } | Evaluator::Points { .. } | Evaluator::MonteCarlo { .. } => {
                None
            }
        }
    }

    /// D and S at `point` over `light`: a [`crate::PolygonLight`], or any
    /// [`Region`] of a light's plane (a light's visible part, a region with
    /// holes). Zero when the point is behind or on the plane, or the region
    /// is wholly below the horizon.
    #[inline]
    pub fn shade(&self, light: &(impl AsRef<Region> + ?Sized), point: &ShadingPoint) -> Shading {
        self.shade_region(light.as_ref(), point)
    }

    /// [`Kernel::shade`] for a region: not generic, so it is compiled (and
    /// optimised) once, in this crate.
    fn shade_region(&self, region: &Region, point: &ShadingPoint) -> Shading {
        self.shade_contours(Contours::Region(region), point)
    }

    /// D and S over one contour the crate built itself (a shape light's
    /// outline for one point: simple, counter-clockwise about the unit
    /// `normal`), without making a [`Region`] of it: the closed-form
    /// evaluators read the vertices where they are, so a caller reusing
    /// its buffer shades with no allocation. The sampling baselines
    /// triangulate a region made of it.
    pub(crate) fn shade_contour(
        &self,
        normal: glam::DVec3,
        vertices: &[glam::DVec3],
        point: &ShadingPoint,
    ) -> Shading {
        self.shade_contours(Contours::Single { normal, vertices }, point)
    }

    /// Every evaluator over contours; the sampling baselines on their
    /// region (made for a single contour).
    fn shade_contours(&self, contours: Contours<'_>, point: &ShadingPoint) -> Shading {
        match &self.evaluator {
            Evaluator::Chebyshev(tables) => self.shade_chebyshev(tables, contours, point),
            Evaluator::Exact { n } => shade_analytic(contours, point, &mut 0, |lobe, w| {
                exact::specular_sum(lobe, w, *n)
            }),
            Evaluator::Points { count } => {
                points::shade(&contours.region(), point, self.exponent, *count)
            }
            Evaluator::MonteCarlo { samples, seed } => {
                montecarlo::shade(&contours.region(), point, self.exponent, *samples, *seed)
            }
        }
    }
}

/// What the closed-form evaluators integrate: a region's contours, or one
/// trusted contour with its front normal.
#[derive(Clone, Copy)]
enum Contours<'a> {
    Region(&'a Region),
    Single {
        normal: glam::DVec3,
        vertices: &'a [glam::DVec3],
    },
}

impl<'a> Contours<'a> {
    /// Signed distance of `point` from the contours' plane, positive in
    /// front.
    #[inline]
    fn signed_distance(self, point: glam::DVec3) -> f64 {
        match self {
            Contours::Region(region) => region.signed_distance(point),
            Contours::Single { normal, vertices } => (point - vertices[0]).dot(normal),
        }
    }

    /// The region itself, or one made of the single contour.
    fn region(self) -> std::borrow::Cow<'a, Region> {
        match self {
            Contours::Region(region) => std::borrow::Cow::Borrowed(region),
            Contours::Single { normal, vertices } => {
                std::borrow::Cow::Owned(Region::from_trusted(normal, vec![vertices.to_vec()]))
            }
        }
    }

    #[inline]
    fn iter(self) -> impl Iterator<Item = &'a [glam::DVec3]> {
        let (region, single) = match self {
            Contours::Region(region) => (Some(region), None),
            Contours::Single { vertices, .. } => (None, Some(vertices)),
        };
        region.into_iter().flat_map(Region::contours).chain(single)
    }
}

impl Kernel {
    /// The Chebyshev method with its tolerance held for any edge count
    /// (`docs/model.md`, §Error bound): the first table's bound holds for up
    /// to [`EDGE_BUDGET`] edges entering the lobe's cone. A region with more
    /// clipped edges than that is counted exactly, and if more of them enter
    /// the cone, evaluated again with the coarsest finer table whose bound
    /// holds for that count ([`PhongTables::for_edges`]). Past the finest
    /// table (over 131 072 edges in the cone, or 8192 at tolerances below
    /// 1e-8) integer exponents fall back to the exact recurrence; other
    /// exponents keep the finest table, whose bound is then
    /// [`TableReport::error_bound`] for that count.
    #[inline]
    fn shade_chebyshev(
        &self,
        tables: &PhongTables,
        region: Contours<'_>,
        point: &ShadingPoint,
    ) -> Shading {
        let base = tables.base();
        let mut clipped_edges = 0;
        let first = shade_analytic(region, point, &mut clipped_edges, |lobe, w| {
            pole_triangle_sum(base, lobe, w)
        });
        if clipped_edges <= EDGE_BUDGET {
            return first;
        }
        self.shade_chebyshev_refined(tables, region, point, first)
    }

    /// The rare case of [`Kernel::shade_chebyshev`]: more than
    /// [`EDGE_BUDGET`] clipped edges. Kept out of line so that the common
    /// case stays small.
    #[cold]
    #[inline(never)]
    fn shade_chebyshev_refined(
        &self,
        tables: &PhongTables,
        region: Contours<'_>,
        point: &ShadingPoint,
        first: Shading,
    ) -> Shading {
        let base = tables.base();
        let in_cone = count_in_cone(base, region, point);
        if in_cone <= EDGE_BUDGET {
            return first;
        }
        let table = match tables.for_edges(in_cone) {
            Some(table) => table,
            None if self.exponent.fract() == 0.0 => {
                let n = self.exponent as u32;
                return shade_analytic(region, point, &mut 0, |lobe, w| {
                    exact::specular_sum(lobe, w, n)
                });
            }
            None => tables.finest(),
        };
        shade_analytic(region, point, &mut 0, |lobe, w| {
            pole_triangle_sum(table, lobe, w)
        })
    }
}

impl fmt::Display for Kernel {
    /// The exponent, the method and the evaluator it runs, e.g.
    /// `n = 4, auto (tolerance 1e-6): exact recurrence (faster than the
    /// table for integer n ≤ 16)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "n = {}, {}: ", self.exponent, self.method)?;
        match (&self.evaluator, self.method) {
            (Evaluator::Exact { .. }, Method::Auto { .. }) => write!(
                f,
                "exact recurrence (faster than the table for integer n ≤ {EXACT_FASTER_UP_TO})"
            ),
            (Evaluator::Exact { .. }, _) => write!(f, "exact recurrence"),
            (Evaluator::Chebyshev(tables), _) => {
                let r = tables.base().report();
                write!(
                    f,
                    "Chebyshev table, {} × {} patches of degree {}, measured error of K {:.1e}",
                    r.grid, r.grid, r.degree, r.measured_error
                )
            }
            (Evaluator::Points { count }, _) => write!(f, "{count} point lights"),
            (Evaluator::MonteCarlo { samples, .. }, _) => {
                write!(f, "{samples} stratified samples per point")
            }
        }
    }
}

/// Edges of the region, clipped to both hemispheres, that enter the
/// table's cone around E_r.
fn count_in_cone(table: &PhongTable, region: Contours<'_>, point: &ShadingPoint) -> usize {
    let mut count = 0;
    shade_analytic(region, point, &mut 0, |lobe, w| {
        count += edges_in_cone(table, lobe, w);
        0.0
    });
    count
}

/// Lambert's D (Tanaka–Takahashi 1991, eq. 12) and the analytic S, summed
/// unclamped over the contours and clamped once. `specular` gives one
/// contour's unclamped S term from its polygon clipped to both hemispheres;
/// `clipped_edges` is increased by the number of edges those polygons had.
fn shade_analytic(
    region: Contours<'_>,
    point: &ShadingPoint,
    clipped_edges: &mut usize,
    mut specular: impl FnMut(&SphericalPolygon, glam::DVec3) -> f64,
) -> Shading {
    let p = point.position();
    if region.signed_distance(p) <= 0.0 {
        return Shading::default();
    }
    let (normal, w) = (point.normal(), point.mirror());
    debug_assert!((normal.length() - 1.0).abs() < 1e-12, "unit normal");
    debug_assert!((w.length() - 1.0).abs() < 1e-12, "unit mirror direction");
    // Filled in place and reused across contours: the polygon is large and
    // on the hot path.
    let mut lit = SphericalPolygon::default();
    let (mut diffuse, mut s) = (0.0, 0.0);
    for contour in region.iter() {
        // Ω⁺: the contour seen from P (eq. 14), clipped to N's hemisphere.
        lit.set_projected_clipped(contour, p, normal);
        if lit.is_empty() {
            continue;
        }
        diffuse += lambert_sum(&lit, normal);
        // The lobe is zero for E_r·u < 0: clip again unless already inside.
        s += if inside_hemisphere(lit.vertices(), w) {
            *clipped_edges += lit.edges().len();
            specular(&lit, w)
        } else {
            let mut lobe = SphericalPolygon::default();
            lobe.set_clipped_after(lit.vertices(), w, normal);
            *clipped_edges += lobe.edges().len();
            specular(&lobe, w)
        };
    }
    // Clamp rounding only: the exact totals lie in [0, 1].
    Shading {
        diffuse: diffuse.clamp(0.0, 1.0),
        specular: s.clamp(0.0, 1.0),
    }
}

/// D alone, by Lambert's closed form (Tanaka–Takahashi 1991, eq. 12), for
/// materials without a specular term: no kernel needed. `light` is a
/// [`crate::PolygonLight`] or any [`Region`].
#[inline]
pub fn diffuse(light: &(impl AsRef<Region> + ?Sized), point: &ShadingPoint) -> f64 {
    diffuse_region(light.as_ref(), point)
}

/// [`diffuse`] for a region, compiled once in this crate.
fn diffuse_region(region: &Region, point: &ShadingPoint) -> f64 {
    diffuse_contours(Contours::Region(region), point)
}

/// [`diffuse`] over one trusted contour with its front normal (see
/// [`Kernel::shade_contour`]).
pub(crate) fn diffuse_contour(
    normal: glam::DVec3,
    vertices: &[glam::DVec3],
    point: &ShadingPoint,
) -> f64 {
    diffuse_contours(Contours::Single { normal, vertices }, point)
}

fn diffuse_contours(region: Contours<'_>, point: &ShadingPoint) -> f64 {
    let p = point.position();
    if region.signed_distance(p) <= 0.0 {
        return 0.0;
    }
    let mut lit = SphericalPolygon::default();
    let mut sum = 0.0;
    for contour in region.iter() {
        lit.set_projected_clipped(contour, p, point.normal());
        sum += lambert_sum(&lit, point.normal());
    }
    sum.clamp(0.0, 1.0)
}

/// One-off convenience: builds a [`Kernel`] and shades a single point.
/// Engines shading many points should build the kernel once.
pub fn shade(
    light: &(impl AsRef<Region> + ?Sized),
    point: &ShadingPoint,
    exponent: f64,
    method: Method,
) -> Result<Shading> {
    Ok(Kernel::new(exponent, method)?.shade(light, point))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{PolygonLight, DEFAULT_TOLERANCE};
    use glam::DVec3;

    #[test]
    fn auto_picks_the_exact_recurrence_at_small_integer_exponents_and_says_so() {
        let light = PolygonLight::new(vec![
            DVec3::new(-0.5, -0.5, 2.0),
            DVec3::new(-0.5, 0.5, 2.0),
            DVec3::new(0.5, 0.5, 2.0),
            DVec3::new(0.5, -0.5, 2.0),
        ])
        .unwrap();
        let point = ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::new(0.3, 0.1, 1.0)).unwrap();
        let auto = Method::default();
        assert_eq!(
            auto,
            Method::Auto {
                tolerance: DEFAULT_TOLERANCE
            }
        );
        for n in [0.0, 1.0, 4.0, EXACT_FASTER_UP_TO] {
            let kernel = Kernel::new(n, auto).unwrap();
            assert!(kernel.table_report().is_none(), "n = {n}");
            assert!(
                kernel.to_string().contains("exact recurrence (faster"),
                "{kernel}"
            );
            let exact = Kernel::new(n, Method::Exact).unwrap();
            assert_eq!(kernel.shade(&light, &point), exact.shade(&light, &point));
        }
        for n in [2.5, EXACT_FASTER_UP_TO + 1.0, 1000.0] {
            let kernel = Kernel::new(n, auto).unwrap();
            assert!(kernel.table_report().is_some(), "n = {n}");
            assert!(kernel.to_string().contains("Chebyshev table"), "{kernel}");
        }
        // The tolerance is validated for auto as for chebyshev.
        assert!(Kernel::new(4.0, Method::Auto { tolerance: 0.5 }).is_err());
    }
}
