//! The scenes the bench measures: the paper's Fig. 9 and Fig. 8 (n = 64),
//! and Fig. 8 with a sharp lobe (n = 1000).

use anyhow::{bail, Context};
use arealight_render::paper;
use arealight_render::Scene;
use serde::Serialize;

/// Exponent of the sharp case: Fig. 8's floor with n = 1000, where the
/// reflection of the star is nearly a mirror image (the paper, §4.4: "the
/// sharper the reflection, the larger the advantage").
pub const SHARP_EXPONENT: f64 = 1000.0;

/// One benchmark scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Case {
    /// Fig. 9: teapot and wall under the tricolour flag (n = 60 and 8).
    Fig9,
    /// Fig. 8: the star over the tilted floor, n = 64.
    Fig8N64,
    /// Fig. 8 with the floor's exponent raised to [`SHARP_EXPONENT`].
    Fig8N1000,
}

impl Case {
    /// Every case, in the order they are run.
    pub const ALL: [Case; 3] = [Case::Fig9, Case::Fig8N64, Case::Fig8N1000];

    /// The name used on the command line and in the outputs.
    pub fn name(self) -> &'static str {
        match self {
            Case::Fig9 => "fig9",
            Case::Fig8N64 => "fig8-n64",
            Case::Fig8N1000 => "fig8-n1000",
        }
    }

    /// What the scene is.
    pub fn description(self) -> &'static str {
        match self {
            Case::Fig9 => {
                "Fig. 9: teapot (n = 60) and wall (n = 8) under a three-stripe flag light"
            }
            Case::Fig8N64 => "Fig. 8: star-shaped light over a tilted glossy floor, n = 64",
            Case::Fig8N1000 => "Fig. 8 with a sharp floor, n = 1000",
        }
    }

    /// The case called `name`.
    pub fn parse(name: &str) -> anyhow::Result<Case> {
        match Case::ALL.into_iter().find(|c| c.name() == name) {
            Some(case) => Ok(case),
            None => {
                let names: Vec<_> = Case::ALL.iter().map(|c| c.name()).collect();
                bail!("no bench case {name:?}; the cases are {}", names.join(", "))
            }
        }
    }

    /// The built-in paper scene, modified for the sharp case.
    pub fn load(self) -> anyhow::Result<Scene> {
        let (file, exponent) = match self {
            Case::Fig9 => ("fig9", None),
            Case::Fig8N64 => ("fig8-n64", None),
            Case::Fig8N1000 => ("fig8-n64", Some(SHARP_EXPONENT)),
        };
        let paper_scene =
            paper::find(file).with_context(|| format!("built-in scene {file} is missing"))?;
        let mut scene = paper_scene.load()?;
        if let Some(n) = exponent {
            for material in scene.materials.iter_mut().filter(|m| m.ks > 0.0) {
                material.exponent = n;
            }
        }
        Ok(scene)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_names_are_listed() {
        for case in Case::ALL {
            assert_eq!(Case::parse(case.name()).unwrap(), case);
        }
        let err = Case::parse("fig10").unwrap_err().to_string();
        assert!(err.contains("fig9, fig8-n64, fig8-n1000"), "{err}");
    }

    #[test]
    fn the_sharp_case_differs_from_fig8_only_in_the_exponent() {
        let base = Case::Fig8N64.load().unwrap();
        let sharp = Case::Fig8N1000.load().unwrap();
        assert_eq!(base.materials[0].exponent, 64.0);
        assert_eq!(sharp.materials[0].exponent, SHARP_EXPONENT);
        assert_eq!(base.lights, sharp.lights);
        assert_eq!(base.meshes, sharp.meshes);
        let mut restored = sharp.materials.clone();
        restored[0].exponent = 64.0;
        assert_eq!(restored, base.materials);
    }
}
