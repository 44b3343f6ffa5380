//! The room of the page: a fixed camera, a floor, a back wall and the
//! polygon light, with the ray casts that find what a pixel sees.
//!
//! Coordinates are metres, z up. The floor is z = 0 for |x| ≤
//! [`ROOM_HALF_WIDTH`] and [`FLOOR_FRONT`] ≤ y ≤ [`WALL_Y`]; the wall is
//! y = [`WALL_Y`] for |x| ≤ [`ROOM_HALF_WIDTH`] and 0 ≤ z ≤
//! [`WALL_HEIGHT`]. Nothing occludes the light: it is kept inside the
//! room (see [`clamp_centre`]), where the kernel's horizon clipping is the
//! whole visibility.

use arealight::{DVec3, PolygonLight};

use crate::error::SettingsError;
use crate::settings::{LightSettings, Shape, STAR_INNER_RADIUS};

/// Half the width of the floor and wall.
pub const ROOM_HALF_WIDTH: f64 = 2.5;
/// The front edge of the floor (toward the camera).
pub const FLOOR_FRONT: f64 = -2.5;
/// The plane of the back wall.
pub const WALL_Y: f64 = 1.5;
/// The top edge of the wall.
pub const WALL_HEIGHT: f64 = 2.5;

/// Closest the light's centre may come to the floor and the wall, so that
/// it stays in the room while it is dragged.
const CENTRE_MARGIN: f64 = 0.02;

/// A ray `origin + t · direction`, t > 0.
#[derive(Debug, Clone, Copy)]
pub struct Ray {
    /// Start.
    pub origin: DVec3,
    /// Unit direction.
    pub direction: DVec3,
}

impl Ray {
    /// Where the ray meets the plane through `point` with normal `normal`:
    /// its parameter t > 0, or `None` when parallel or behind.
    pub fn plane(&self, point: DVec3, normal: DVec3) -> Option<f64> {
        let along = self.direction.dot(normal);
        if along.abs() < 1e-12 {
            return None;
        }
        let t = (point - self.origin).dot(normal) / along;
        (t > 0.0 && t.is_finite()).then_some(t)
    }

    /// The point at parameter t.
    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + t * self.direction
    }
}

/// The pinhole camera the page looks through.
#[derive(Debug, Clone, Copy)]
pub struct Camera {
    /// Eye position.
    pub eye: DVec3,
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    /// tan of half the vertical field of view.
    tan_half_fov: f64,
}

impl Default for Camera {
    fn default() -> Self {
        Self::look_at(DVec3::new(0.0, -3.4, 1.6), DVec3::new(0.0, 0.6, 0.45), 48.0)
    }
}

impl Camera {
    /// A camera at `eye` looking at `target`, z up, with a vertical field
    /// of view of `fov_degrees`.
    pub fn look_at(eye: DVec3, target: DVec3, fov_degrees: f64) -> Self {
        let forward = (target - eye).normalize();
        let right = forward.cross(DVec3::Z).normalize();
        let up = right.cross(forward);
        Self {
            eye,
            forward,
            right,
            up,
            tan_half_fov: (0.5 * fov_degrees.to_radians()).tan(),
        }
    }

    /// The ray through pixel coordinates (x, y) (continuous: pixel i spans
    /// [i, i + 1)) of a `width` × `height` view, y down.
    pub fn ray(&self, x: f64, y: f64, width: f64, height: f64) -> Ray {
        let aspect = width / height;
        let sx = (2.0 * x / width - 1.0) * self.tan_half_fov * aspect;
        let sy = (1.0 - 2.0 * y / height) * self.tan_half_fov;
        let direction = (self.forward + sx * self.right + sy * self.up).normalize();
        Ray {
            origin: self.eye,
            direction,
        }
    }

    /// The pixel coordinates of `point` in a `width` × `height` view, or
    /// `None` when it is behind the camera.
    pub fn project(&self, point: DVec3, width: f64, height: f64) -> Option<[f64; 2]> {
        let d = point - self.eye;
        let depth = d.dot(self.forward);
        if depth <= 1e-9 {
            return None;
        }
        let aspect = width / height;
        let sx = d.dot(self.right) / (depth * self.tan_half_fov * aspect);
        let sy = d.dot(self.up) / (depth * self.tan_half_fov);
        Some([0.5 * (sx + 1.0) * width, 0.5 * (1.0 - sy) * height])
    }

    /// The unit forward direction.
    pub fn forward(&self) -> DVec3 {
        self.forward
    }
}

/// Which surface a ray hit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Surface {
    /// The floor, z = 0.
    Floor,
    /// The back wall, y = [`WALL_Y`].
    Wall,
}

/// A ray's first hit on the floor or the wall.
#[derive(Debug, Clone, Copy)]
pub struct SurfaceHit {
    /// Which surface.
    pub surface: Surface,
    /// Ray parameter.
    pub t: f64,
    /// The point P.
    pub point: DVec3,
    /// Its normal N, toward the room.
    pub normal: DVec3,
}

/// The first floor or wall point along `ray`, if any.
pub fn hit_room(ray: &Ray) -> Option<SurfaceHit> {
    let floor = ray.plane(DVec3::ZERO, DVec3::Z).and_then(|t| {
        let p = ray.at(t);
        (p.x.abs() <= ROOM_HALF_WIDTH && (FLOOR_FRONT..=WALL_Y).contains(&p.y)).then_some(
            SurfaceHit {
                surface: Surface::Floor,
                t,
                point: DVec3::new(p.x, p.y, 0.0),
                normal: DVec3::Z,
            },
        )
    });
    let wall = ray
        .plane(DVec3::new(0.0, WALL_Y, 0.0), DVec3::Y)
        .and_then(|t| {
            let p = ray.at(t);
            (p.x.abs() <= ROOM_HALF_WIDTH && (0.0..=WALL_HEIGHT).contains(&p.z)).then_some(
                SurfaceHit {
                    surface: Surface::Wall,
                    t,
                    point: DVec3::new(p.x, WALL_Y, p.z),
                    normal: DVec3::NEG_Y,
                },
            )
        });
    match (floor, wall) {
        (Some(f), Some(w)) => Some(if f.t <= w.t { f } else { w }),
        (f, w) => f.or(w),
    }
}

/// `centre` moved into the room: above the floor and in front of the
/// wall by [`CENTRE_MARGIN`], within its width.
pub fn clamp_centre(centre: DVec3) -> DVec3 {
    DVec3::new(
        centre.x.clamp(-ROOM_HALF_WIDTH, ROOM_HALF_WIDTH),
        centre.y.clamp(FLOOR_FRONT, WALL_Y - CENTRE_MARGIN),
        centre.z.clamp(CENTRE_MARGIN, WALL_HEIGHT),
    )
}

/// The light placed in the room: the kernel's polygon and its own frame
/// for ray casts.
#[derive(Debug, Clone)]
pub struct LightGeometry {
    /// The kernel's light, its front face toward `normal`.
    pub polygon: PolygonLight,
    /// Its centre.
    pub centre: DVec3,
    /// In-plane axes with u × v = normal.
    u: DVec3,
    v: DVec3,
    /// Front normal.
    pub normal: DVec3,
    /// The outline in (u, v) metres, counter-clockwise.
    outline: Vec<[f64; 2]>,
}

/// Which face of the light a ray sees.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Face {
    /// The emitting face.
    Front,
    /// The dark back.
    Back,
}

impl LightGeometry {
    /// Places the light of `settings`.
    pub fn new(settings: &LightSettings) -> Result<Self, SettingsError> {
        let outline = outline_ccw(&settings.shape)?;
        let (yaw, pitch) = (settings.yaw.to_radians(), settings.pitch.to_radians());
        // R = R_z(yaw) R_x(pitch) applied to the frame of a light facing
        // down, u₀ = x, v₀ = −y, n₀ = −z (u₀ × v₀ = n₀).
        let rotate = |d: DVec3| {
            let (s, c) = pitch.sin_cos();
            let d = DVec3::new(d.x, c * d.y - s * d.z, s * d.y + c * d.z);
            let (s, c) = yaw.sin_cos();
            DVec3::new(c * d.x - s * d.y, s * d.x + c * d.y, d.z)
        };
        let (u, v) = (rotate(DVec3::X), rotate(DVec3::NEG_Y));
        let normal = u.cross(v);
        let centre = DVec3::from(settings.centre);
        let outline: Vec<[f64; 2]> = outline
            .iter()
            .map(|&[a, b]| [a * settings.size, b * settings.size])
            .collect();
        let vertices: Vec<DVec3> = outline
            .iter()
            .map(|&[a, b]| centre + a * u + b * v)
            .collect();
        let polygon = PolygonLight::new(vertices).map_err(|source| SettingsError::Kernel {
            field: "light",
            source,
        })?;
        Ok(Self {
            polygon,
            centre,
            u,
            v,
            normal,
            outline,
        })
    }

    /// Where `ray` meets the light, with the face it sees, if it does.
    pub fn hit(&self, ray: &Ray) -> Option<(f64, Face)> {
        let t = ray.plane(self.centre, self.normal)?;
        let d = ray.at(t) - self.centre;
        if !inside(&self.outline, [d.dot(self.u), d.dot(self.v)]) {
            return None;
        }
        let face = if ray.direction.dot(self.normal) < 0.0 {
            Face::Front
        } else {
            Face::Back
        };
        Some((t, face))
    }
}

/// The outline of `shape` in units of the light's size, counter-clockwise
/// in (u, v); a drawn polygon must be simple.
fn outline_ccw(shape: &Shape) -> Result<Vec<[f64; 2]>, SettingsError> {
    match shape {
        Shape::Quad => Ok(vec![[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]),
        Shape::Star => Ok((0..10)
            .map(|i| {
                let r = if i % 2 == 0 { 1.0 } else { STAR_INNER_RADIUS };
                let a = std::f64::consts::FRAC_PI_2 + i as f64 * std::f64::consts::PI / 5.0;
                [r * a.cos(), r * a.sin()]
            })
            .collect()),
        Shape::Polygon { outline } => {
            if let Some((i, j)) = self_intersection(outline) {
                return Err(SettingsError::field(
                    "light.shape.outline",
                    format!("edges {i} and {j} cross: the polygon must be simple"),
                ));
            }
            let mut outline = outline.clone();
            if signed_area(&outline) < 0.0 {
                outline.reverse();
            }
            Ok(outline)
        }
    }
}

/// Twice the signed area (positive counter-clockwise), the shoelace sum.
fn signed_area(outline: &[[f64; 2]]) -> f64 {
    let m = outline.len();
    (0..m)
        .map(|i| {
            let ([x0, y0], [x1, y1]) = (outline[i], outline[(i + 1) % m]);
            x0 * y1 - x1 * y0
        })
        .sum()
}

/// Two non-adjacent edges (by index, edge i from vertex i to i + 1) that
/// cross or touch, if any.
fn self_intersection(outline: &[[f64; 2]]) -> Option<(usize, usize)> {
    let m = outline.len();
    if m < 4 {
        return None;
    }
    let edge = |i: usize| (outline[i], outline[(i + 1) % m]);
    for i in 0..m {
        for j in i + 2..m {
            if i == 0 && j == m - 1 {
                continue; // adjacent through vertex 0
            }
            let ((a, b), (c, d)) = (edge(i), edge(j));
            if segments_meet(a, b, c, d) {
                return Some((i, j));
            }
        }
    }
    None
}

/// Whether segments ab and cd share a point (orientation test).
fn segments_meet(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let orient = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    };
    let on = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
    };
    let (d1, d2) = (orient(c, d, a), orient(c, d, b));
    let (d3, d4) = (orient(a, b, c), orient(a, b, d));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return true;
    }
    (d1 == 0.0 && on(c, d, a))
        || (d2 == 0.0 && on(c, d, b))
        || (d3 == 0.0 && on(a, b, c))
        || (d4 == 0.0 && on(a, b, d))
}

/// Even–odd point-in-polygon test.
fn inside(outline: &[[f64; 2]], [x, y]: [f64; 2]) -> bool {
    let m = outline.len();
    let mut inside = false;
    for i in 0..m {
        let ([xi, yi], [xj, yj]) = (outline[i], outline[(i + m - 1) % m]);
        if (yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi {
            inside = !inside;
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    fn light(shape: Shape) -> LightSettings {
        LightSettings {
            shape,
            centre: [0.0, 0.0, 1.0],
            yaw: 30.0,
            pitch: 20.0,
            size: 0.5,
        }
    }

    #[test]
    fn light_faces_its_normal_and_the_kernel_agrees() {
        for shape in [
            Shape::Quad,
            Shape::Star,
            Shape::Polygon {
                // Clockwise: made counter-clockwise.
                outline: vec![[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]],
            },
        ] {
            let g = LightGeometry::new(&light(shape)).unwrap();
            assert!((g.polygon.normal() - g.normal).length() < 1e-12);
            assert!(g.normal.z < 0.0, "a light pitched by 20° still faces down");
        }
    }

    #[test]
    fn rays_hit_the_light_inside_its_outline_only() {
        let g = LightGeometry::new(&light(Shape::Star)).unwrap();
        // From in front of the light, looking at its face.
        let below = |offset: DVec3| Ray {
            origin: g.centre + 2.0 * g.normal + offset,
            direction: -g.normal,
        };
        assert!(matches!(g.hit(&below(DVec3::ZERO)), Some((_, Face::Front))));
        // Toward an inner vertex of the star (radius 0.38 of 0.5 m), at
        // 0.8 of the outer radius: between two points, outside.
        let a = std::f64::consts::FRAC_PI_2 + std::f64::consts::PI / 5.0;
        let gap = 0.8 * 0.5 * (a.cos() * g.u + a.sin() * g.v);
        assert!(g.hit(&below(gap)).is_none());
        // Toward an outer vertex at the same distance: inside.
        let point = 0.8 * 0.5 * g.v;
        assert!(g.hit(&below(point)).is_some());
        let from_above = Ray {
            origin: g.centre - g.normal,
            direction: g.normal,
        };
        assert!(matches!(g.hit(&from_above), Some((_, Face::Back))));
    }

    #[test]
    fn crossing_outlines_are_rejected() {
        let bow_tie = Shape::Polygon {
            outline: vec![[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]],
        };
        let err = LightGeometry::new(&light(bow_tie)).unwrap_err().to_string();
        assert!(err.contains("cross"), "{err}");
    }

    #[test]
    fn camera_projects_its_own_rays_back() {
        let camera = Camera::default();
        let ray = camera.ray(70.5, 200.25, 256.0, 256.0);
        let [x, y] = camera.project(ray.at(3.0), 256.0, 256.0).unwrap();
        assert!((x - 70.5).abs() < 1e-9 && (y - 200.25).abs() < 1e-9);
    }

    #[test]
    fn centre_pixel_sees_the_wall_and_bottom_the_floor() {
        let camera = Camera::default();
        let wall = hit_room(&camera.ray(128.0, 100.0, 256.0, 256.0)).unwrap();
        assert_eq!(wall.surface, Surface::Wall);
        let floor = hit_room(&camera.ray(128.0, 250.0, 256.0, 256.0)).unwrap();
        assert_eq!(floor.surface, Surface::Floor);
    }
}
