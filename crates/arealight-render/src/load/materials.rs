//! `[materials.NAME]` tables, and materials read from MTL files.

use arealight::MAX_EXPONENT;
use glam::DVec3;
use toml::Spanned;

use super::loader::{Loader, Result};
use crate::format::{MaterialDef, Vec3};
use crate::material::Material;
use crate::obj::MtlMaterial;

/// Tolerance on `k_d + k_s = 1`: the values are typed by hand, so only
/// rounding of decimal fractions (≈1e-16) is forgiven.
pub const ENERGY_SUM_TOLERANCE: f64 = 1e-9;

impl Loader<'_> {
    /// Tanaka–Takahashi 1991, eq. 9–11: `k_d + k_s = 1` keeps the
    /// normalised model energy-conserving.
    pub(super) fn material(&self, name: &str, def: &Spanned<MaterialDef>) -> Result<Material> {
        let field = |f: &str| format!("materials.{name}.{f}");
        let m = def.get_ref();
        let reflectance = |f: &str, v: &Spanned<Vec3>| -> Result<DVec3> {
            let d = self.finite(&field(f), v)?;
            if d.min_element() < 0.0 || d.max_element() > 1.0 {
                return Err(self.invalid(
                    v.span(),
                    field(f),
                    format!("reflectance {:?} must lie in [0, 1]", v.get_ref()),
                ));
            }
            Ok(d)
        };
        let diffuse = reflectance("diffuse", &m.diffuse)?;
        let specular = match &m.specular {
            Some(s) => reflectance("specular", s)?,
            None => DVec3::ONE,
        };
        let fraction = |f: &str, v: &Spanned<f64>| -> Result<f64> {
            let x = *v.get_ref();
            if (0.0..=1.0).contains(&x) {
                Ok(x)
            } else {
                Err(self.invalid(v.span(), field(f), format!("{f} = {x} must lie in [0, 1]")))
            }
        };
        let (kd, ks) = match (&m.kd, &m.ks) {
            (Some(kd), Some(ks)) => {
                let (d, s) = (fraction("kd", kd)?, fraction("ks", ks)?);
                if (d + s - 1.0).abs() > ENERGY_SUM_TOLERANCE {
                    return Err(self.invalid(
                        kd.span().start..ks.span().end,
                        field("kd"),
                        format!("kd + ks = {} but the paper's model needs kd + ks = 1 (give one and the other follows)", d + s),
                    ));
                }
                (d, s)
            }
            (Some(kd), None) => fraction("kd", kd).map(|d| (d, 1.0 - d))?,
            (None, Some(ks)) => fraction("ks", ks).map(|s| (1.0 - s, s))?,
            (None, None) => (1.0, 0.0),
        };
        let exponent = match &m.exponent {
            Some(n) => {
                let x = *n.get_ref();
                if !(0.0..=MAX_EXPONENT).contains(&x) {
                    return Err(self.invalid(
                        n.span(),
                        field("exponent"),
                        format!("exponent {x} must lie in [0, {MAX_EXPONENT}]"),
                    ));
                }
                x
            }
            None => 1.0,
        };
        Ok(Material {
            name: name.to_string(),
            diffuse,
            specular,
            kd,
            ks,
            exponent,
        })
    }
}

/// The paper's model from an MTL material: `k_d R_d = Kd` and
/// `k_s R_s = Ks`, split by their largest components; `n = Ns`.
pub(super) fn mtl_to_material(file: &str, m: &MtlMaterial) -> Material {
    let (sd, ss) = (m.kd.max_element().max(0.0), m.ks.max_element().max(0.0));
    let total = sd + ss;
    if total > 1.0 {
        log::warn!(
            "{file}: MTL material {:?} reflects more than it receives (max Kd + max Ks = {total})",
            m.name
        );
    }
    let (kd, ks) = if total > 0.0 {
        (sd / total, ss / total)
    } else {
        (1.0, 0.0)
    };
    Material {
        name: format!("{file}:{}", m.name),
        diffuse: if kd > 0.0 { m.kd / kd } else { DVec3::ZERO },
        specular: if ks > 0.0 { m.ks / ks } else { DVec3::ONE },
        kd,
        ks,
        exponent: m.ns.clamp(0.0, MAX_EXPONENT),
    }
}
