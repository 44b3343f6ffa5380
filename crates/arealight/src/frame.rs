//! The shading point: position, surface normal N, view direction E and the
//! mirror direction E_r (Tanaka–Takahashi 1991, §3.2: E_r = 2 (N·E) N − E).

use glam::DVec3;

use crate::error::{Error, Result};
use crate::geometry::normalize_scaled;

/// A validated shading point with unit normal, unit view and mirror vectors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShadingPoint {
    position: DVec3,
    normal: DVec3,
    view: DVec3,
    mirror: DVec3,
}

impl ShadingPoint {
    /// `normal` and `view` (from the point toward the viewer) need not be
    /// unit length, but must be finite and non-zero.
    pub fn new(position: DVec3, normal: DVec3, view: DVec3) -> Result<Self> {
        check_finite("point", position)?;
        let normal = unit("normal", normal)?;
        let view = unit("view", view)?;
        let mirror = (2.0 * normal.dot(view) * normal - view).normalize();
        Ok(Self {
            position,
            normal,
            view,
            mirror,
        })
    }

    /// The point P.
    pub fn position(&self) -> DVec3 {
        self.position
    }

    /// Unit surface normal N.
    pub fn normal(&self) -> DVec3 {
        self.normal
    }

    /// Unit direction from P toward the viewer, E.
    pub fn view(&self) -> DVec3 {
        self.view
    }

    /// Unit mirror direction E_r = 2 (N·E) N − E: the axis of the Phong lobe.
    pub fn mirror(&self) -> DVec3 {
        self.mirror
    }
}

fn check_finite(what: &'static str, v: DVec3) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::NonFinite {
            what,
            index: 0,
            value: v.to_array(),
        })
    }
}

/// Normalises a finite, non-zero vector without overflow or underflow
/// ([`normalize_scaled`]), naming `what` when it is neither.
pub(crate) fn unit(what: &'static str, v: DVec3) -> Result<DVec3> {
    check_finite(what, v)?;
    normalize_scaled(v).ok_or(Error::ZeroLength { what })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirror_reflects_view_about_normal() {
        let p = ShadingPoint::new(DVec3::ZERO, DVec3::Z * 3.0, DVec3::new(1.0, 0.0, 1.0)).unwrap();
        let expected = DVec3::new(-1.0, 0.0, 1.0).normalize();
        assert!((p.mirror() - expected).length() < 1e-15);
    }

    #[test]
    fn tiny_and_huge_vectors_normalise() {
        let p = ShadingPoint::new(DVec3::ZERO, DVec3::Z * 1e-300, DVec3::Z * 1e300).unwrap();
        assert!((p.normal() - DVec3::Z).length() < 1e-15);
        assert!((p.view() - DVec3::Z).length() < 1e-15);
    }

    #[test]
    fn zero_and_nan_are_rejected() {
        assert_eq!(
            ShadingPoint::new(DVec3::ZERO, DVec3::ZERO, DVec3::Z),
            Err(Error::ZeroLength { what: "normal" })
        );
        assert!(matches!(
            ShadingPoint::new(DVec3::ZERO, DVec3::Z, DVec3::new(f64::NAN, 0.0, 1.0)),
            Err(Error::NonFinite { what: "view", .. })
        ));
        assert!(matches!(
            ShadingPoint::new(DVec3::splat(f64::INFINITY), DVec3::Z, DVec3::Z),
            Err(Error::NonFinite { what: "point", .. })
        ));
    }
}
