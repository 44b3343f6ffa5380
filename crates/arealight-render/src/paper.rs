//! The paper's figures (Tanaka & Takahashi 1991, §4) as built-in scenes,
//! and two shadowed companions (the paper's model has no shadows, §4.6; its
//! figures keep `shadows = "none"`).
//!
//! The scene files live in `scenes/` (mapped to the figures in
//! `scenes/README.md`) and are compiled in, with the teapot data they
//! refer to, so the figures can be rendered from anywhere.

use std::path::PathBuf;

use crate::error::SceneError;
use crate::scene::Scene;
use crate::source::{Embedded, EmbeddedFile};

/// One of the paper's figures as a scene.
#[derive(Debug, Clone, Copy)]
pub struct PaperScene {
    /// File stem in `scenes/` and of the rendered image.
    pub name: &'static str,
    /// The figure it reproduces.
    pub figure: &'static str,
    /// What the figure shows.
    pub shows: &'static str,
    /// The scene file's text.
    pub toml: &'static str,
}

macro_rules! scene_file {
    ($name:literal) => {
        include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenes/",
            $name,
            ".toml"
        ))
    };
}

/// Files the built-in scenes refer to.
static DATA: [EmbeddedFile; 1] = [EmbeddedFile {
    path: "data/teapot.bpt",
    contents: include_bytes!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/data/teapot.bpt"
    )),
}];

/// Label of built-in files in messages.
pub const BUILT_IN: &str = "built-in scenes";

static SCENES: [PaperScene; 11] = [
    PaperScene {
        name: "fig5a",
        figure: "Fig. 5(a)",
        shows: "room under a rectangular ceiling light, diffuse + specular surfaces: highlights on floor and walls",
        toml: scene_file!("fig5a"),
    },
    PaperScene {
        name: "fig5b",
        figure: "Fig. 5(b)",
        shows: "the same room, diffuse reflection only: flat shading, no highlights",
        toml: scene_file!("fig5b"),
    },
    PaperScene {
        name: "fig6a",
        figure: "Fig. 6(a)",
        shows: "Fig. 5(a) from a viewpoint moved left: the highlights move",
        toml: scene_file!("fig6a"),
    },
    PaperScene {
        name: "fig6b",
        figure: "Fig. 6(b)",
        shows: "Fig. 5(b) from the moved viewpoint: the diffusely lit region stays",
        toml: scene_file!("fig6b"),
    },
    PaperScene {
        name: "fig8-n4",
        figure: "Fig. 8 (n = 4)",
        shows: "star-shaped light over a tilted glossy floor, exponent 4: a broad, blurred reflection",
        toml: scene_file!("fig8-n4"),
    },
    PaperScene {
        name: "fig8-n16",
        figure: "Fig. 8 (n = 16)",
        shows: "the same at exponent 16: the reflection sharpens",
        toml: scene_file!("fig8-n16"),
    },
    PaperScene {
        name: "fig8-n64",
        figure: "Fig. 8 (n = 64)",
        shows: "the same at exponent 64: a sharp star, its points nearer the floor sharper",
        toml: scene_file!("fig8-n64"),
    },
    PaperScene {
        name: "fig9",
        figure: "Fig. 9",
        shows: "teapot and wall under a blue-white-red flag light, different exponents on pot and wall",
        toml: scene_file!("fig9"),
    },
    PaperScene {
        name: "shapes",
        figure: "§4.5",
        shows: "the Fig. 5 room lit by a spherical lamp, a fluorescent tube and a glowing box, with exact soft shadows of a crate, a teapot and a stool",
        toml: scene_file!("shapes"),
    },
    PaperScene {
        name: "fig9-shadows",
        figure: "Fig. 9 + shadows",
        shows: "Fig. 9 with exact soft shadows: the teapot's tricolour penumbra on the wall and floor",
        toml: scene_file!("fig9-shadows"),
    },
    PaperScene {
        name: "room-shadows",
        figure: "Fig. 5 + shadows",
        shows: "the Fig. 5 room with a box and a teapot on the floor, exact soft shadows",
        toml: scene_file!("room-shadows"),
    },
];

/// All the paper's scenes, in figure order.
pub fn scenes() -> &'static [PaperScene] {
    &SCENES
}

/// The scene called `name` (e.g. `"fig5a"`).
pub fn find(name: &str) -> Option<&'static PaperScene> {
    SCENES.iter().find(|s| s.name == name)
}

impl PaperScene {
    /// Loads the built-in scene (with its built-in data files).
    pub fn load(&self) -> Result<Scene, SceneError> {
        let source = Embedded {
            label: BUILT_IN,
            files: &DATA,
        };
        let name = PathBuf::from(BUILT_IN).join(format!("{}.toml", self.name));
        Scene::from_toml_with_source(self.toml, &name, &source)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn scenes_dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes")
    }

    #[test]
    fn every_scene_file_is_built_in_and_loads_the_same_from_disk() {
        let mut on_disk: Vec<String> = std::fs::read_dir(scenes_dir())
            .unwrap()
            .filter_map(|e| {
                let path = e.unwrap().path();
                (path.extension()? == "toml")
                    .then(|| path.file_stem().unwrap().to_string_lossy().into_owned())
            })
            .collect();
        on_disk.sort();
        let mut built_in: Vec<String> = scenes().iter().map(|s| s.name.to_string()).collect();
        built_in.sort();
        assert_eq!(on_disk, built_in);
        for paper in scenes() {
            let embedded = paper.load().unwrap_or_else(|e| panic!("{e}"));
            let file = Scene::load(scenes_dir().join(format!("{}.toml", paper.name))).unwrap();
            assert_eq!(embedded.meshes, file.meshes, "{}", paper.name);
            assert_eq!(embedded.lights, file.lights, "{}", paper.name);
            assert_eq!(embedded.materials, file.materials, "{}", paper.name);
        }
    }

    #[test]
    fn scenes_readme_lists_every_scene() {
        let readme = std::fs::read_to_string(scenes_dir().join("README.md")).unwrap();
        for paper in scenes() {
            assert!(
                readme.contains(&format!("{}.toml", paper.name)),
                "{} missing from scenes/README.md",
                paper.name
            );
        }
    }

    #[test]
    fn the_paper_figures_have_no_shadows_and_the_companions_exact_ones() {
        // The §4.5 figure (shape lights) is one of the shadowed ones.
        for paper in scenes() {
            let scene = paper.load().unwrap();
            let want = if paper.name.ends_with("-shadows") || paper.name == "shapes" {
                crate::ShadowMode::Exact
            } else {
                crate::ShadowMode::None
            };
            assert_eq!(scene.defaults.shadows, Some(want), "{}", paper.name);
        }
    }

    #[test]
    fn figure_8_differs_only_in_the_exponent() {
        let exponents: Vec<f64> = ["fig8-n4", "fig8-n16", "fig8-n64"]
            .iter()
            .map(|n| find(n).unwrap().load().unwrap().materials[0].exponent)
            .collect();
        assert_eq!(exponents, vec![4.0, 16.0, 64.0]);
    }
}
