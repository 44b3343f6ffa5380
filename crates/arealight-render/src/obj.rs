//! Wavefront OBJ meshes and their MTL materials, read with `tobj`.

use std::cell::RefCell;
use std::io::{self, Cursor};
use std::path::{Path, PathBuf};

use glam::DVec3;

use crate::error::{GeometryError, SceneErrorCause};
use crate::source::FileSource;

/// One OBJ model: triangles with optional normals and the MTL material
/// its faces use.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjModel {
    /// The OBJ object or group name.
    pub name: String,
    /// Vertex positions.
    pub positions: Vec<DVec3>,
    /// Vertex normals, one per position, when the file gives them.
    pub normals: Option<Vec<DVec3>>,
    /// Triangles (faces with more vertices are fanned by `tobj`).
    pub triangles: Vec<[u32; 3]>,
    /// The model's MTL material, when the file names one that was loaded.
    pub material: Option<MtlMaterial>,
}

/// The part of an MTL material the paper's model uses.
#[derive(Debug, Clone, PartialEq)]
pub struct MtlMaterial {
    /// `newmtl` name.
    pub name: String,
    /// `Kd` (default 0.8 grey, as in the MTL specification).
    pub kd: DVec3,
    /// `Ks` (default black).
    pub ks: DVec3,
    /// `Ns` (default 1).
    pub ns: f64,
}

/// Reads the OBJ at `relative` (and the MTL files it names, relative to
/// it) from `source`.
pub fn load_obj(
    source: &dyn FileSource,
    relative: &Path,
) -> Result<Vec<ObjModel>, SceneErrorCause> {
    let bytes = source
        .read(relative)
        .map_err(|e| io_error(source, relative, e))?;
    let obj_dir = relative.parent().map(Path::to_path_buf).unwrap_or_default();
    let mtl_failure: RefCell<Option<(PathBuf, io::Error)>> = RefCell::new(None);
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let loaded = tobj::load_obj_buf(&mut Cursor::new(bytes), &options, |mtl| {
        let mtl_relative = obj_dir.join(mtl);
        match source.read(&mtl_relative) {
            Ok(text) => tobj::load_mtl_buf(&mut Cursor::new(text)),
            Err(e) => {
                mtl_failure.borrow_mut().get_or_insert((mtl_relative, e));
                Err(tobj::LoadError::OpenFileFailed)
            }
        }
    });
    if let Some((path, e)) = mtl_failure.into_inner() {
        return Err(io_error(source, &path, e));
    }
    let parse_error = |message: String| {
        SceneErrorCause::Geometry(GeometryError::Parse {
            path: source.display_path(relative),
            line: None,
            message,
        })
    };
    let (models, materials) = loaded.map_err(|e| parse_error(format!("OBJ: {e}")))?;
    let materials = materials.map_err(|e| parse_error(format!("MTL: {e}")))?;
    models
        .into_iter()
        .map(|model| {
            let material = match model.mesh.material_id {
                Some(id) => Some(materials.get(id).map(mtl_material).ok_or_else(|| {
                    parse_error(format!(
                        "model {:?} uses a material that was not loaded",
                        model.name
                    ))
                })?),
                None => None,
            };
            Ok(convert(model, material))
        })
        .collect()
}

fn io_error(source: &dyn FileSource, relative: &Path, e: io::Error) -> SceneErrorCause {
    SceneErrorCause::Io {
        path: source.display_path(relative),
        error: e,
    }
}

fn to_vectors(flat: &[f32]) -> Vec<DVec3> {
    flat.chunks_exact(3)
        .map(|c| DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64))
        .collect()
}

fn convert(model: tobj::Model, material: Option<MtlMaterial>) -> ObjModel {
    let mesh = model.mesh;
    let positions = to_vectors(&mesh.positions);
    let normals =
        (!mesh.normals.is_empty() && mesh.normals.len() == mesh.positions.len()).then(|| {
            to_vectors(&mesh.normals)
                .into_iter()
                .map(|n| n.normalize_or_zero())
                .collect::<Vec<_>>()
        });
    let triangles = mesh
        .indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    ObjModel {
        name: model.name,
        positions,
        normals,
        triangles,
        material,
    }
}

fn mtl_material(m: &tobj::Material) -> MtlMaterial {
    let v = |c: Option<[f32; 3]>, default: f64| {
        c.map_or(DVec3::splat(default), |c| {
            DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64)
        })
    };
    MtlMaterial {
        name: m.name.clone(),
        kd: v(m.diffuse, 0.8),
        ks: v(m.specular, 0.0),
        ns: m.shininess.map_or(1.0, f64::from),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::source::{Embedded, EmbeddedFile};

    static FILES: [EmbeddedFile; 3] = [
        EmbeddedFile {
            path: "m/tri.obj",
            contents: b"mtllib tri.mtl\no tri\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nusemtl red\nf 1//1 2//1 3//1\n",
        },
        EmbeddedFile {
            path: "m/tri.mtl",
            contents: b"newmtl red\nKd 0.6 0.1 0.1\nKs 0.3 0.3 0.3\nNs 20\n",
        },
        EmbeddedFile {
            path: "m/lost.obj",
            contents: b"mtllib nowhere.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        },
    ];

    fn source() -> Embedded {
        Embedded {
            label: "test",
            files: &FILES,
        }
    }

    #[test]
    fn reads_triangles_normals_and_material() {
        let models = load_obj(&source(), Path::new("m/tri.obj")).unwrap();
        assert_eq!(models.len(), 1);
        let m = &models[0];
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
        assert_eq!(m.normals.as_ref().unwrap()[0], DVec3::Z);
        let mtl = m.material.as_ref().unwrap();
        assert_eq!(mtl.name, "red");
        assert!((mtl.kd.x - 0.6).abs() < 1e-6 && (mtl.ns - 20.0).abs() < 1e-6);
    }

    #[test]
    fn missing_files_are_named() {
        match load_obj(&source(), Path::new("m/none.obj")) {
            Err(SceneErrorCause::Io { path, .. }) => assert_eq!(path, Path::new("test/m/none.obj")),
            other => panic!("{other:?}"),
        }
        match load_obj(&source(), Path::new("m/lost.obj")) {
            Err(SceneErrorCause::Io { path, .. }) => {
                assert_eq!(path, Path::new("test/m/nowhere.mtl"))
            }
            other => panic!("{other:?}"),
        }
    }
}
