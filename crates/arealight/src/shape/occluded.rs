//! Shape lights with occluders: exact soft shadows (Tanaka & Takahashi
//! 1997, §3–4: the uncovered part of the source, integrated with the same
//! D and S; here for the §4.5 shapes of Tanaka–Takahashi 1991).
//!
//! [`crate::visible_region`] clips a planar region by occluders projected
//! centrally from P onto the region's plane, and drops what lies beyond
//! that plane. For a shape light that is exact only if, along every
//! direction of the region, "beyond the plane" means "behind the emitting
//! surface seen from P". So the shape is split into **pieces**, each a
//! region of directions on a plane with that property:
//!
//! * **Disk:** its own plane.
//! * **Sphere:** the plane of the silhouette circle, at `d − r²/d` from P
//!   along the axis. The visible cap lies between P and it, and every ray
//!   through the cap leaves the sphere through the back hemisphere, beyond
//!   the plane: between the surface and the plane lies only the inside.
//! * **Convex polyhedron:** each front face in its own plane (the
//!   silhouette is not planar). When no occluder meets the light's shadow
//!   volume, the silhouette loop alone is integrated, as unshadowed.
//! * **Cylinder:** the lateral surface's visible strip in the plane of its
//!   two tangent lines (the front half lies between P and that plane, the
//!   back half beyond it), and each end cap that P sees in the cap's own
//!   plane; the cap and the strip share one polyline for the near arc, so
//!   the pieces tile the outline [`ShapeLight::shade`] integrates. A ray
//!   through the strip can also leave the solid through an end while still
//!   in front of the tangent plane, so the strip's occluders are first
//!   clipped to the half-space of each end plane that P lies inside of
//!   ([`ShapePiece::bounds`]).
//!
//! The argument needs the space between the emitting surface and the
//! piece's plane to be inside the light: **occluders must not intersect a
//! light** (nor lie inside an open tube). The curved shapes keep their
//! polygonal approximation and its tolerance; the pieces introduce no
//! other error.

use std::borrow::Cow;
use std::f64::consts::TAU;

use glam::DVec3;

use super::bound::Demand;
use super::cylinder::{arc_segments_fixed, arc_tolerance, fan_radius, CylinderLight, Rim};
use super::mesh::MeshLight;
use super::polyhedron::ConvexPolyhedron;
use super::resolution::Resolution;
use super::sphere::SphereLight;
use super::Curved;
use super::{ring, Outline, ShapeLight};
use crate::error::Result;
use crate::frame::ShadingPoint;
use crate::geometry::{newell_normal, safe_sqrt};
use crate::kernel::{diffuse, Kernel};
use crate::region::Region;
use crate::shading::Shading;
use crate::visibility::check_occluders;
use crate::visibility::{
    clip_to_all, shadow_pyramid, CoplanarPyramid, HalfSpace, Occluder, Polygon3, Visibility,
};

/// One part of a shape light as a point sees it: a region on a plane
/// where what lies beyond the plane is behind the emitting surface.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapePiece {
    /// The directions of this part, as a region (front normal facing P).
    pub region: Region,
    /// Half-spaces outside which nothing can hide this piece (besides the
    /// region's plane): occluders are clipped to them first. Empty except
    /// for a cylinder's lateral strip (its end planes that P lies inside).
    pub bounds: Vec<HalfSpace>,
}

/// D and S of a shape light past occluders, and the work done.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OccludedShading {
    /// D and S over the visible part of the light.
    pub shading: Shading,
    /// Pieces integrated one by one (0: no occluder met the light's shadow
    /// volume and its whole outline was integrated at once).
    pub pieces: u32,
    /// Pieces partly hidden (the exact boolean ran).
    pub partial: u32,
    /// Pieces wholly hidden.
    pub covered: u32,
}

impl OccludedShading {
    /// Whether any occluder hid any part of the light.
    pub fn is_shadowed(&self) -> bool {
        self.partial > 0 || self.covered > 0
    }
}

impl ShapeLight {
    /// D and S at `point` from the part of the light that `occluders`
    /// leave visible (exact up to the curved shapes' polygonisation; see
    /// the module notes: occluders must not intersect the light). Errors:
    /// a non-finite occluder corner or a neighbour index out of range, as
    /// for [`crate::visible_region`].
    ///
    /// ```
    /// use arealight::{DVec3, DiskLight, Kernel, Method, Occluder, Resolution, ShadingPoint, ShapeLight};
    ///
    /// let lamp = ShapeLight::Disk(DiskLight::new(DVec3::new(0.0, 0.0, 2.0), -DVec3::Z, 0.5, Resolution::default())?);
    /// let point = ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::Z)?;
    /// let kernel = Kernel::new(8.0, Method::Exact)?;
    /// // A small triangle halfway up hides part of the disk.
    /// let blocker = Occluder::triangle([
    ///     DVec3::new(-0.1, -0.1, 1.0),
    ///     DVec3::new(0.1, -0.1, 1.0),
    ///     DVec3::new(0.0, 0.1, 1.0),
    /// ]);
    /// let lit = lamp.shade(&kernel, &point).diffuse;
    /// let shadowed = lamp.shade_occluded(&kernel, &point, &[blocker])?;
    /// assert!(shadowed.shading.diffuse < lit && shadowed.partial == 1);
    /// # Ok::<(), arealight::Error>(())
    /// ```
    pub fn shade_occluded(
        &self,
        kernel: &Kernel,
        point: &ShadingPoint,
        occluders: &[Occluder],
    ) -> Result<OccludedShading> {
        let demand = occluded_demand(Some(kernel.exponent()));
        self.occluded(point, occluders, demand, &|region| {
            kernel.shade(region, point)
        })
    }

    /// D alone (Lambert's closed form, Tanaka–Takahashi 1991, eq. 12) past
    /// `occluders`, for materials without a specular term; `specular` is 0.
    pub fn diffuse_occluded(
        &self,
        point: &ShadingPoint,
        occluders: &[Occluder],
    ) -> Result<OccludedShading> {
        let demand = occluded_demand(None);
        self.occluded(point, occluders, demand, &|region| Shading {
            diffuse: diffuse(region, point),
            specular: 0.0,
        })
    }

    /// The pieces `point` sees the light as (see the module notes),
    /// polygonised as [`Self::shade_occluded`] does for Phong exponent
    /// `exponent`, or as [`Self::diffuse_occluded`] does for `None`; empty
    /// when P sees none of the emitting side. Their regions tile, as
    /// directions, the outline [`Self::region`] gives for the same
    /// polygons.
    pub fn pieces(&self, point: &ShadingPoint, exponent: Option<f64>) -> Vec<ShapePiece> {
        self.pieces_for(point, occluded_demand(exponent))
    }

    /// A convex volume (an intersection of half-spaces, as
    /// [`crate::shadow_pyramid`] gives) that every occluder able to hide
    /// part of the light from `point` meets: the pyramid from P over the
    /// outline, closed by a plane behind the whole light, for
    /// [`Self::shade_occluded`] with Phong exponent `exponent` or, for
    /// `None`, [`Self::diffuse_occluded`]. Empty when P sees none of the
    /// light. For acceleration structures: occluders outside it may be
    /// left out of those calls.
    pub fn shadow_volume(&self, point: &ShadingPoint, exponent: Option<f64>) -> Vec<HalfSpace> {
        self.volume_for(point, occluded_demand(exponent))
    }

    /// The distance from `origin` along the unit `direction` to the light's
    /// emitting surface (the first hit on its emitting side), or `None`
    /// when the ray misses it. For shadow rays: an occluder farther than
    /// this is behind the light.
    pub fn hit_distance(&self, origin: DVec3, direction: DVec3) -> Option<f64> {
        match self {
            ShapeLight::Polyhedron(solid) => polyhedron_hit(solid, origin, direction),
            ShapeLight::Sphere(sphere) => sphere_hit(sphere, origin, direction),
            ShapeLight::Disk(disk) => disk_hit(
                disk.center(),
                disk.normal(),
                disk.radius(),
                origin,
                direction,
            ),
            ShapeLight::Cylinder(tube) => cylinder_hit(tube, origin, direction),
            ShapeLight::Mesh(mesh) => match mesh.first_hit(origin, direction) {
                Some((distance, true)) => Some(distance),
                _ => None,
            },
        }
    }

    fn occluded(
        &self,
        point: &ShadingPoint,
        occluders: &[Occluder],
        demand: Demand,
        integrate: &dyn Fn(&Region) -> Shading,
    ) -> Result<OccludedShading> {
        let volume = self.volume_for(point, demand);
        let meets = |o: &Occluder| containment(&volume, &o.vertices) != Containment::Outside;
        // Fast path: no occluder near the light, integrate the outline.
        check_occluders(occluders)?;
        if let ShapeLight::Mesh(mesh) = self {
            return mesh_occluded(mesh, point, occluders, &volume, integrate);
        }
        if volume.is_empty() || !occluders.iter().any(meets) {
            // Unclipped: the outline polygonised as for unshadowed shading.
            let whole = Demand {
                whole: true,
                ..demand
            };
            let shading = self
                .outline(point, whole)
                .map_or_else(Shading::default, |o| integrate(&o.region()));
            return Ok(OccludedShading {
                shading,
                ..OccludedShading::default()
            });
        }
        let mut report = OccludedShading::default();
        for piece in self.pieces_for(point, demand) {
            report.pieces += 1;
            let bounded = clip_to_bounds(occluders, &piece.bounds);
            add_piece(&mut report, &piece.region, point, &bounded, integrate)?;
        }
        Ok(report)
    }

    pub(crate) fn pieces_for(&self, point: &ShadingPoint, demand: Demand) -> Vec<ShapePiece> {
        let whole = |outline: Option<Outline>| {
            outline
                .map(|o| vec![ShapePiece::unbounded(o.region())])
                .unwrap_or_default()
        };
        match self {
            ShapeLight::Polyhedron(solid) => polyhedron_pieces(solid, point.position()),
            ShapeLight::Sphere(sphere) => whole(sphere_piece(sphere, point, demand)),
            ShapeLight::Disk(disk) => whole(disk.outline(point, demand)),
            ShapeLight::Cylinder(tube) => cylinder_pieces(tube, point, demand),
            ShapeLight::Mesh(mesh) => mesh
                .front_faces(point.position())
                .map(|(_, region)| ShapePiece::unbounded(region))
                .collect(),
        }
    }

    fn volume_for(&self, point: &ShadingPoint, demand: Demand) -> Vec<HalfSpace> {
        if let ShapeLight::Mesh(mesh) = self {
            return mesh_volume(mesh, point);
        }
        let outline = match self {
            // A coarse polygon around every polygon the cap may become:
            // the volume costs a plane per hull edge in the BVH query.
            ShapeLight::Sphere(sphere) => sphere_cover(sphere, point),
            _ => self.outline(point, demand),
        };
        let Some(outline) = outline else {
            return Vec::new();
        };
        let p = point.position();
        let n = outline.normal;
        // Depth along −n from P of the plane behind the whole light.
        let far = match self {
            ShapeLight::Polyhedron(solid) => solid
                .vertices()
                .iter()
                .map(|&v| (p - v).dot(n))
                .fold(f64::NEG_INFINITY, f64::max),
            ShapeLight::Sphere(s) => (p - s.center()).dot(n) + s.radius(),
            ShapeLight::Disk(d) => (p - d.center()).dot(n) + d.radius(),
            ShapeLight::Cylinder(c) => [c.p0(), c.p1()]
                .iter()
                .map(|&e| (p - e).dot(n) + c.radius())
                .fold(f64::NEG_INFINITY, f64::max),
            ShapeLight::Mesh(_) => unreachable!("mesh lights have no outline"),
        };
        let contours: Vec<Vec<DVec3>> = outline
            .contours
            .iter()
            .map(|c| {
                c.iter()
                    .map(|&x| {
                        let depth = (p - x).dot(n);
                        p + (x - p) * (far.max(depth) / depth)
                    })
                    .collect()
            })
            .collect();
        if contours.iter().flatten().any(|x| !x.is_finite()) {
            // Cannot happen for outlines in front of P; stay conservative.
            return Vec::new();
        }
        shadow_pyramid(&Region::from_trusted(n, contours), point)
    }
}

/// The polygons' demand when occluders may clip them: S for exponent n,
/// or D alone for `None`, with no symmetric cancellation.
fn occluded_demand(exponent: Option<f64>) -> Demand {
    Demand {
        exponent: exponent.unwrap_or(1.0),
        specular: exponent.is_some(),
        whole: false,
    }
}

impl ShapePiece {
    fn unbounded(region: Region) -> Self {
        Self {
            region,
            bounds: Vec::new(),
        }
    }
}

/// Adds to `report` what `point` sees of one piece's `region` past
/// `occluders` (less the slivers, [`hiding`]), integrated; its shadow
/// pyramid is built once for both steps.
fn add_piece(
    report: &mut OccludedShading,
    region: &Region,
    point: &ShadingPoint,
    occluders: &[Occluder],
    integrate: &dyn Fn(&Region) -> Shading,
) -> Result<()> {
    let regions = [region];
    let pyramid = CoplanarPyramid::new(&regions, point)?;
    let local = hiding(occluders, region, point, pyramid.planes());
    let visibility = pyramid
        .visible(&local)?
        .visibilities
        .pop()
        .unwrap_or(Visibility::Unoccluded);
    match visibility {
        Visibility::Unoccluded => add(&mut report.shading, integrate(region)),
        Visibility::Covered => report.covered += 1,
        Visibility::Partial(visible) => {
            report.partial += 1;
            add(&mut report.shading, integrate(&visible));
        }
    }
    Ok(())
}

fn add(sum: &mut Shading, s: Shading) {
    sum.diffuse += s.diffuse;
    sum.specular += s.specular;
}

/// Each front face of a convex polyhedron in its own plane.
fn polyhedron_pieces(solid: &ConvexPolyhedron, p: DVec3) -> Vec<ShapePiece> {
    (0..solid.face_count())
        .filter(|&f| solid.face_distance(f, p) > 0.0)
        .map(|f| {
            ShapePiece::unbounded(Region::from_trusted(
                solid.face_normal(f),
                vec![solid.face(f).collect()],
            ))
        })
        .collect()
}

/// The sphere's cap polygon moved, by central projection from P, from the
/// centre's plane onto the silhouette circle's plane: the same directions,
/// at `d − r²/d` from P instead of `d`.
fn sphere_piece(sphere: &SphereLight, point: &ShadingPoint, demand: Demand) -> Option<Outline> {
    let mut outline = sphere.outline(point, demand)?;
    let p = point.position();
    let d = (sphere.center() - p).length();
    let scale = (1.0 - sphere.radius() / d) * (1.0 + sphere.radius() / d);
    for contour in &mut outline.contours {
        for x in contour.iter_mut() {
            *x = p + (*x - p) * scale;
        }
    }
    Some(outline)
}

/// A cylinder's frame as seen from P: axial position z, radial distance
/// ρ and the radial unit vectors.
struct TubeView {
    axis: DVec3,
    length: f64,
    z: f64,
    rho: f64,
    e1: DVec3,
    e2: DVec3,
}

impl TubeView {
    fn new(tube: &CylinderLight, p: DVec3) -> Self {
        let along = tube.p1() - tube.p0();
        let length = along.length();
        let axis = along / length;
        let z = (p - tube.p0()).dot(axis);
        let radial = (p - tube.p0()) - z * axis;
        let rho = radial.length();
        let e1 = if rho > 0.0 { radial / rho } else { DVec3::ZERO };
        Self {
            axis,
            length,
            z,
            rho,
            e1,
            e2: axis.cross(e1),
        }
    }
}

/// The cylinder's strip and seen caps (see the module notes). With P
/// within the radius only a cap can be seen: its disk polygon, in its
/// plane.
fn cylinder_pieces(tube: &CylinderLight, point: &ShadingPoint, demand: Demand) -> Vec<ShapePiece> {
    let p = point.position();
    let view = TubeView::new(tube, p);
    let r = tube.radius();
    if view.rho <= r {
        return tube
            .outline(point, demand)
            .map(|o| vec![ShapePiece::unbounded(o.region())])
            .unwrap_or_default();
    }
    let (rho, z) = (view.rho, view.z);
    let phi_t = safe_sqrt((rho - r) * (rho + r)).atan2(r);
    let near_span = 2.0 * phi_t;
    let rims = [
        Rim {
            center: tube.p1(),
            height: z - view.length,
            far: tube.caps() && z > view.length,
        },
        Rim {
            center: tube.p0(),
            height: z,
            far: tube.caps() && z < 0.0,
        },
    ];
    let count = |rim: &Rim, span: f64| match tube.resolution() {
        Resolution::Segments(k) => arc_segments_fixed(k, span),
        Resolution::Tolerance(t) => {
            let share = arc_tolerance(t, demand, &rims);
            tube.arc_segments(point, rim, rho, span, demand, share)
        }
    };
    let arc = |rim: &Rim, start: f64, direction: f64, span: f64| {
        let m = count(rim, span);
        let mut big_r = fan_radius(r, span / m as f64, m);
        if big_r >= rho {
            // P within the polyline's outward bulge: keep it on the circle.
            big_r = r;
        }
        ring(start, direction * span / m as f64, m + 1)
            .enumerate()
            .map(|(i, (c, s))| {
                let radius = if i == 0 || i == m as usize { r } else { big_r };
                rim.center + radius * (c * view.e1 + s * view.e2)
            })
            .collect::<Vec<DVec3>>()
    };
    // Counter-clockwise seen from P: right line up, the top near arc from
    // +φ_t to −φ_t, left line down, the bottom near arc back.
    let top_near = arc(&rims[0], phi_t, -1.0, near_span);
    let bottom_near = arc(&rims[1], -phi_t, 1.0, near_span);
    let mut pieces = vec![strip_piece(tube, &view, p, &top_near, &bottom_near)];
    for (rim, near, normal, direction) in [
        (&rims[0], &top_near, view.axis, 1.0),
        (&rims[1], &bottom_near, -view.axis, -1.0),
    ] {
        if !rim.far {
            continue;
        }
        // The far arc from the near arc's first point round through φ = π
        // to its last, counter-clockwise about the cap's normal; then the
        // near arc backwards, sharing its end points bit for bit.
        let start = if direction > 0.0 { phi_t } else { -phi_t };
        let mut far = arc(rim, start, direction, TAU - near_span);
        let last = far.len() - 1;
        far[0] = near[0];
        far[last] = near[near.len() - 1];
        far.extend(near.iter().rev().skip(1).take(near.len() - 2));
        pieces.push(ShapePiece::unbounded(Region::from_trusted(
            normal,
            vec![far],
        )));
    }
    pieces
}

/// The lateral strip between the two near arcs, projected from P onto
/// the plane of the tangent lines (normal e1, at `r²/ρ` from the axis),
/// bounded by the end planes that P lies inside.
fn strip_piece(
    tube: &CylinderLight,
    view: &TubeView,
    p: DVec3,
    top: &[DVec3],
    bottom: &[DVec3],
) -> ShapePiece {
    let r = tube.radius();
    let plane_depth = (view.rho - r) * (view.rho + r) / view.rho;
    let vertices = top
        .iter()
        .chain(bottom)
        .map(|&x| {
            let depth = (p - x).dot(view.e1);
            p + (x - p) * (plane_depth / depth)
        })
        .collect();
    let mut bounds = Vec::new();
    if view.z < view.length {
        bounds.push(HalfSpace {
            normal: -view.axis,
            offset: view.axis.dot(tube.p1()),
        });
    }
    if view.z > 0.0 {
        bounds.push(HalfSpace {
            normal: view.axis,
            offset: -view.axis.dot(tube.p0()),
        });
    }
    ShapePiece {
        region: Region::from_trusted(view.e1, vec![vertices]),
        bounds,
    }
}

/// The occluders clipped to every half-space of `bounds`: wholly inside
/// ones kept (adjacency among them kept), wholly outside ones dropped,
/// straddling ones clipped and fanned into triangles without neighbours.
fn clip_to_bounds<'a>(occluders: &'a [Occluder], bounds: &[HalfSpace]) -> Cow<'a, [Occluder]> {
    if bounds.is_empty() {
        return Cow::Borrowed(occluders);
    }
    let inside = |o: &Occluder| containment(bounds, &o.vertices) == Containment::Inside;
    let mut index = vec![None; occluders.len()];
    let mut kept = Vec::with_capacity(occluders.len());
    for (t, o) in occluders.iter().enumerate() {
        if inside(o) {
            index[t] = Some(kept.len() as u32);
            kept.push(*o);
        }
    }
    for o in &mut kept {
        o.neighbours = o.neighbours.map(|n| n.and_then(|n| index[n as usize]));
    }
    // Two buffers for the clipped polygons, reused for every occluder.
    let (mut polygon, mut scratch) = (Polygon3::new(), Polygon3::new());
    for (t, o) in occluders.iter().enumerate() {
        if index[t].is_some() {
            continue;
        }
        if !clip_to_all(bounds, &o.vertices, &mut polygon, &mut scratch) {
            continue;
        }
        for i in 1..polygon.len() - 1 {
            kept.push(Occluder::triangle([polygon[0], polygon[i], polygon[i + 1]]));
        }
    }
    Cow::Owned(kept)
}

/// Entry distance into a convex polyhedron (the intersection of its faces'
/// back half-spaces), from outside.
fn polyhedron_hit(solid: &ConvexPolyhedron, o: DVec3, u: DVec3) -> Option<f64> {
    let (mut enter, mut exit) = (0.0f64, f64::INFINITY);
    for f in 0..solid.face_count() {
        let n = solid.face_normal(f);
        let height = solid.face_distance(f, o);
        let rate = n.dot(u);
        if rate == 0.0 {
            if height > 0.0 {
                return None;
            }
            continue;
        }
        // Height along the ray: height + t·rate; the inside is ≤ 0.
        let t = -height / rate;
        if rate < 0.0 {
            enter = enter.max(t);
        } else {
            exit = exit.min(t);
        }
    }
    (enter > 0.0 && enter <= exit).then_some(enter)
}

fn sphere_hit(sphere: &SphereLight, o: DVec3, u: DVec3) -> Option<f64> {
    let v = o - sphere.center();
    let b = v.dot(u);
    let c = (v.length() - sphere.radius()) * (v.length() + sphere.radius());
    let discriminant = b * b - c;
    if c <= 0.0 || discriminant < 0.0 || b >= 0.0 {
        return None;
    }
    // The nearer root, without cancellation: t = c / (−b + √disc).
    Some(c / (-b + discriminant.sqrt()))
}

fn disk_hit(center: DVec3, normal: DVec3, radius: f64, o: DVec3, u: DVec3) -> Option<f64> {
    let height = (o - center).dot(normal);
    let rate = -normal.dot(u);
    if height <= 0.0 || rate <= 0.0 {
        return None;
    }
    let t = height / rate;
    ((o + t * u - center).length() <= radius).then_some(t)
}

/// The first hit on a cylinder's emitting side: the outer lateral surface
/// within the ends, or a cap (with `caps`).
fn cylinder_hit(tube: &CylinderLight, o: DVec3, u: DVec3) -> Option<f64> {
    let view = TubeView::new(tube, o);
    let r = tube.radius();
    let mut best: Option<f64> = None;
    let mut offer = |t: f64| {
        if t > 0.0 && best.is_none_or(|b| t < b) {
            best = Some(t);
        }
    };
    // Lateral: |w + t u⊥|² = r² with w the radial offset of the origin.
    let w = view.rho * view.e1;
    let u_perp = u - u.dot(view.axis) * view.axis;
    let a = u_perp.length_squared();
    let b = w.dot(u_perp);
    let c = (view.rho - r) * (view.rho + r);
    if a > 0.0 && c > 0.0 && b < 0.0 {
        let discriminant = b * b - a * c;
        if discriminant >= 0.0 {
            let t = c / (-b + discriminant.sqrt());
            let z = view.z + t * u.dot(view.axis);
            if (0.0..=view.length).contains(&z) {
                offer(t);
            }
        }
    }
    if tube.caps() {
        if let Some(t) = disk_hit(tube.p1(), view.axis, r, o, u) {
            offer(t);
        }
        if let Some(t) = disk_hit(tube.p0(), -view.axis, r, o, u) {
            offer(t);
        }
    }
    best
}

/// A clipped occluder hides nothing when its central projection onto the
/// piece's plane covers less than this fraction of the piece's area: it
/// only touches the shadow pyramid along its boundary (the floor a box
/// light stands on, seen from a wall). Such a sliver changes D and S by
/// ~1e-12 at most, as [`crate::COVER_TOLERANCE`] does, and would cost a
/// boolean for nothing.
const SLIVER: f64 = 1e-12;

/// Pieces with more edges than this skip the sliver test (see [`hiding`]).
const SLIVER_TEST_EDGES: usize = 16;

/// The occluders that can hide part of `region` from `point`: those
/// whose part inside the region's shadow pyramid projects onto the
/// region's plane with more than a [`SLIVER`] of area (adjacency among
/// them kept); `pyramid`: that pyramid's half-spaces
/// ([`crate::shadow_pyramid`]'s for `region` and `point`).
fn hiding<'a>(
    occluders: &'a [Occluder],
    region: &Region,
    point: &ShadingPoint,
    pyramid: &[HalfSpace],
) -> Cow<'a, [Occluder]> {
    // Faces (boxes, meshes) are what lights stand on surfaces with; a
    // curved shape's fine polygon would make this test cost a clip
    // against hundreds of planes per occluder.
    if occluders.is_empty() || region.edge_count() > SLIVER_TEST_EDGES {
        return Cow::Borrowed(occluders);
    }
    if pyramid.is_empty() {
        return Cow::Borrowed(occluders);
    }
    let p = point.position();
    let n = region.normal();
    let height = region.signed_distance(p);
    let limit = SLIVER * region.area();
    // Two buffers for the clipped polygons, reused for every occluder.
    let (mut polygon, mut scratch) = (Polygon3::new(), Polygon3::new());
    let project = |x: DVec3| p + (x - p) * (height / (p - x).dot(n));
    let keep: Vec<bool> = occluders
        .iter()
        .map(|o| {
            let area = match containment(pyramid, &o.vertices) {
                // Wholly outside one plane: it cannot reach the piece (the
                // clip would leave nothing).
                Containment::Outside => return false,
                // Inside every plane: project the corners as they are
                // (clipping would leave them so).
                Containment::Inside => 0.5 * newell_normal(&o.vertices.map(project)).dot(n).abs(),
                Containment::Straddling => {
                    if !clip_to_all(pyramid, &o.vertices, &mut polygon, &mut scratch) {
                        return false;
                    }
                    polygon.iter_mut().for_each(|x| *x = project(*x));
                    0.5 * newell_normal(&polygon).dot(n).abs()
                }
            };
            // NaN (a corner on P's parallel plane) keeps the occluder.
            area.is_nan() || area > limit
        })
        .collect();
    if keep.iter().all(|&k| k) {
        return Cow::Borrowed(occluders);
    }
    let mut index = vec![None; occluders.len()];
    let mut kept = Vec::new();
    for (t, o) in occluders.iter().enumerate() {
        if keep[t] {
            index[t] = Some(kept.len() as u32);
            kept.push(*o);
        }
    }
    for o in &mut kept {
        o.neighbours = o.neighbours.map(|n| n.and_then(|n| index[n as usize]));
    }
    Cow::Owned(kept)
}

/// Where a triangle lies against a convex volume (an intersection of
/// half-spaces, on a plane counting as inside).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Containment {
    /// Every corner inside every half-space.
    Inside,
    /// Every corner outside one half-space: the triangle misses the volume.
    Outside,
    /// Neither: only a clip tells what is left.
    Straddling,
}

/// Where `triangle` lies against the intersection of `half_spaces`, from
/// each corner's signed distance to each plane, found once.
fn containment(half_spaces: &[HalfSpace], triangle: &[DVec3; 3]) -> Containment {
    let mut inside = true;
    for h in half_spaces {
        let d = triangle.map(|x| h.distance(x));
        if d.iter().all(|&d| d < 0.0) {
            return Containment::Outside;
        }
        inside &= d.iter().all(|&d| d >= 0.0);
    }
    match inside {
        true => Containment::Inside,
        false => Containment::Straddling,
    }
}

/// A regular octagon around the cone of half-angle `β₀(k)`, `tan β₀ =
/// tan γ / cos(π/k)` (the circumscribed k-gon's circumradius) with k the
/// fewest segments the sphere's resolution allows: every cap polygon the
/// sphere can show P (circumradius between γ and β₀(K), K ≥ k) lies
/// inside. On the plane through the centre perpendicular to the axis,
/// counter-clockwise seen from P; `None` as for the cap itself.
fn sphere_cover(sphere: &SphereLight, point: &ShadingPoint) -> Option<Outline> {
    let (c, r) = (sphere.center(), sphere.radius());
    let p = point.position();
    let v = c - p;
    let d = v.length();
    if d.is_nan() || d <= r {
        return None;
    }
    let axis = v / d;
    let seen = d.max(r * (1.0 + super::SPHERE_NEAR_SURFACE));
    let (sin, cos) = (r / seen, safe_sqrt((seen - r) * (seen + r)) / seen);
    if point.normal().dot(axis) <= -sin {
        return None;
    }
    let k = match sphere.resolution() {
        Resolution::Segments(k) => k,
        Resolution::Tolerance(_) => super::MIN_ADAPTIVE_SEGMENTS,
    };
    let tan_beta = sin / cos / (std::f64::consts::PI / k as f64).cos();
    // Inradius d·tan β₀ (a little more, for rounding) of the octagon.
    let circumradius = d * tan_beta * (1.0 + 1e-9) / (std::f64::consts::PI / 8.0).cos();
    let (e1, e2) = axis.any_orthonormal_pair();
    let (e1, e2) = if e1.cross(e2).dot(axis) > 0.0 {
        (e2, e1)
    } else {
        (e1, e2)
    };
    let centre = p + d * axis;
    let octagon = ring(0.0, TAU / 8.0, 8)
        .map(|(cs, sn)| centre + circumradius * (cs * e1 + sn * e2))
        .collect();
    Some(Outline::single(-axis, octagon))
}

/// A mesh light face by face: each front face's visible part past the
/// scene's occluders that meet the light's volume and the mesh's other
/// faces (see `mesh.rs`).
fn mesh_occluded(
    mesh: &MeshLight,
    point: &ShadingPoint,
    occluders: &[Occluder],
    volume: &[HalfSpace],
    integrate: &dyn Fn(&Region) -> Shading,
) -> Result<OccludedShading> {
    let meets = |o: &Occluder| containment(volume, &o.vertices) != Containment::Outside;
    let scene: Vec<Occluder> = if occluders.iter().any(|o| !meets(o)) {
        // Only those that meet the volume; their links are dropped.
        occluders
            .iter()
            .filter(|o| meets(o))
            .map(|o| Occluder::triangle(o.vertices))
            .collect()
    } else {
        occluders.to_vec()
    };
    let mut report = OccludedShading::default();
    let mut all = Vec::new();
    for (f, region) in mesh.front_faces(point.position()) {
        report.pieces += 1;
        mesh.occluders_for_face(f, &scene, &mut all);
        add_piece(&mut report, &region, point, &all, integrate)?;
    }
    Ok(report)
}

/// The pyramid from P over the front faces projected onto a plane behind
/// the whole mesh, seen along the direction to the mesh's centre; P's
/// upper half-space alone when no such plane has every vertex in front of
/// P (P inside a concavity or beside an open mesh).
fn mesh_volume(mesh: &MeshLight, point: &ShadingPoint) -> Vec<HalfSpace> {
    let p = point.position();
    let fronts: Vec<Region> = mesh.front_faces(p).map(|(_, r)| r).collect();
    if fronts.is_empty() {
        return Vec::new();
    }
    let horizon = vec![HalfSpace {
        normal: point.normal(),
        offset: -point.normal().dot(p),
    }];
    let vertices = mesh.vertices();
    let centre = vertices.iter().copied().sum::<DVec3>() / vertices.len() as f64;
    let n = (p - centre).normalize_or_zero();
    let depths = vertices.iter().map(|&v| (p - v).dot(n));
    let (near, far) = depths.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| {
        (lo.min(d), hi.max(d))
    });
    if n == DVec3::ZERO || near.is_nan() || near <= 1e-9 * far {
        return horizon;
    }
    let contours: Vec<Vec<DVec3>> = fronts
        .iter()
        .flat_map(|r| r.contours().map(|c| c.to_vec()).collect::<Vec<_>>())
        .map(|c| {
            c.iter()
                .map(|&x| p + (x - p) * (far / (p - x).dot(n)))
                .collect::<Vec<DVec3>>()
        })
        .filter(|c| {
            // Faces seen edge-on along n project to slivers: keep those
            // with area, oriented about n.
            newell_normal(c).dot(n) > 0.0
        })
        .collect();
    if contours.is_empty() {
        return horizon;
    }
    let volume = shadow_pyramid(&Region::from_trusted(n, contours), point);
    if volume.is_empty() {
        horizon
    } else {
        volume
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_pcg::Pcg64Mcg;

    /// A random corner in the cube [−2, 2]³, on a lattice of 1/4 one time
    /// in three so that corners fall on the planes below.
    fn corner(rng: &mut Pcg64Mcg) -> DVec3 {
        let lattice = rng.gen_range(0..3) == 0;
        DVec3::from_array(std::array::from_fn(|_| match lattice {
            true => rng.gen_range(-8..=8) as f64 / 4.0,
            false => rng.gen_range(-2.0..2.0),
        }))
    }

    #[test]
    fn containment_agrees_with_the_clip() {
        // `hiding` skips the clip where `containment` decides: a triangle
        // outside must clip to nothing, one inside must clip to itself.
        let mut rng = Pcg64Mcg::seed_from_u64(11);
        let (mut polygon, mut scratch) = (Polygon3::new(), Polygon3::new());
        let mut seen = [0usize; 3];
        for _ in 0..20_000 {
            // Axis planes through lattice points (corners land on them)
            // and random planes.
            let planes: Vec<HalfSpace> = (0..rng.gen_range(1..7))
                .map(|_| match rng.gen_range(0..2) {
                    0 => {
                        let axis = [DVec3::X, DVec3::Y, DVec3::Z][rng.gen_range(0..3)];
                        let sign = [1.0, -1.0][rng.gen_range(0..2)];
                        HalfSpace {
                            normal: sign * axis,
                            offset: rng.gen_range(-4..=12) as f64 / 4.0,
                        }
                    }
                    _ => {
                        let normal = corner(&mut rng).normalize_or(DVec3::X);
                        HalfSpace {
                            normal,
                            offset: rng.gen_range(-1.0..4.0),
                        }
                    }
                })
                .collect();
            let triangle = [corner(&mut rng), corner(&mut rng), corner(&mut rng)];
            let kept = clip_to_all(&planes, &triangle, &mut polygon, &mut scratch);
            match containment(&planes, &triangle) {
                Containment::Outside => {
                    seen[0] += 1;
                    assert!(
                        !kept,
                        "{triangle:?} outside {planes:?} but clipped to {polygon:?}"
                    );
                }
                Containment::Inside => {
                    seen[1] += 1;
                    assert!(
                        kept && polygon[..] == triangle[..],
                        "{triangle:?} in {planes:?}"
                    );
                }
                Containment::Straddling => seen[2] += 1,
            }
        }
        // Every verdict was tested many times.
        assert!(seen.iter().all(|&n| n > 1000), "{seen:?}");
    }
}
