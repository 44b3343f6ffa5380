//! Errors: scene files, referenced geometry files, rendering and output.

use std::fmt;
use std::io;
use std::path::PathBuf;

use thiserror::Error;

/// Where in a scene file something went wrong: 1-based line and column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Location {
    /// 1-based line number.
    pub line: usize,
    /// 1-based column (in characters).
    pub column: usize,
}

impl Location {
    /// The line and column of byte `offset` in `text`.
    pub fn of_offset(text: &str, offset: usize) -> Self {
        let offset = offset.min(text.len());
        let before = &text[..floor_char_boundary(text, offset)];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = before[line_start..].chars().count() + 1;
        Self { line, column }
    }
}

fn floor_char_boundary(text: &str, mut offset: usize) -> usize {
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
}

/// A scene that could not be read: the file, the place in it, the field,
/// and the cause.
#[derive(Debug, Error)]
pub struct SceneError {
    /// The scene file (or the name of a built-in scene).
    pub file: PathBuf,
    /// Line and column of the offending entry, when known.
    pub location: Option<Location>,
    /// Dotted path of the offending field, e.g. `objects[2].edge_u`.
    pub field: Option<String>,
    /// What is wrong (boxed: errors stay small on the happy path). Shown
    /// in the message, so not also reported as the error's source.
    pub cause: Box<SceneErrorCause>,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(Location { line, column }) = self.location {
            write!(f, ":{line}:{column}")?;
        }
        if let Some(field) = &self.field {
            write!(f, ": field `{field}`")?;
        }
        write!(f, ": {}", self.cause)
    }
}

/// The cause of a [`SceneError`].
#[derive(Debug, Error)]
pub enum SceneErrorCause {
    /// The scene file or a file it references could not be read.
    #[error("cannot read {}: {error}", path.display())]
    Io {
        /// The file that could not be read.
        path: PathBuf,
        /// The operating system's error.
        error: io::Error,
    },
    /// The TOML is malformed, has an unknown key or a value of the wrong type.
    #[error("{0}")]
    Syntax(String),
    /// A value is well-formed but not acceptable.
    #[error("{0}")]
    Invalid(String),
    /// The kernel rejected a light polygon.
    #[error("{0}")]
    Light(arealight::Error),
    /// A referenced geometry file (OBJ, MTL, BPT) is malformed.
    #[error("{0}")]
    Geometry(GeometryError),
}

/// A malformed or degenerate geometry file or mesh.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GeometryError {
    /// The OBJ or MTL parser rejected the file.
    #[error("{}: {message}", path.display())]
    Parse {
        /// The geometry file.
        path: PathBuf,
        /// 1-based line, where the parser reports one.
        line: Option<usize>,
        /// What the parser said.
        message: String,
    },
    /// A vertex coordinate or normal is NaN or infinite.
    #[error("{}: {what} {index} is not finite ({value:?})", path.display())]
    NonFinite {
        /// The geometry file (or object) the vertex belongs to.
        path: PathBuf,
        /// "vertex" or "normal".
        what: &'static str,
        /// 0-based index of the vertex or normal in its mesh.
        index: usize,
        /// The value as read.
        value: [f64; 3],
    },
    /// A triangle has (numerically) zero area.
    #[error("{}: triangle {index} is degenerate (zero area; vertices {vertices:?})", path.display())]
    Degenerate {
        /// The geometry file (or object) the triangle belongs to.
        path: PathBuf,
        /// 0-based index of the triangle in its mesh.
        index: usize,
        /// Its three vertices.
        vertices: [[f64; 3]; 3],
    },
    /// Welding coincident corners for shadows merges two corners of a
    /// triangle: it is too small for the mesh to be welded.
    #[error("{}: triangle {index} has two corners closer than the weld tolerance {tolerance:.3e}, so the mesh cannot be welded for shadows", path.display())]
    Unweldable {
        /// The geometry file (or object) the triangle belongs to.
        path: PathBuf,
        /// 0-based index of the triangle in its mesh.
        index: usize,
        /// The weld distance ([`crate::mesh::WELD_TOLERANCE`] × the mesh's diagonal).
        tolerance: f64,
    },
    /// The mesh has no triangles at all.
    #[error("{}: no triangles", path.display())]
    Empty {
        /// The geometry file (or object).
        path: PathBuf,
    },
}

/// Why a render could not start.
#[derive(Debug, Error)]
pub enum RenderError {
    /// The kernel rejected a material's exponent with the chosen method
    /// (e.g. the exact method needs integer exponents).
    #[error("material `{material}`: {error}")]
    Kernel {
        /// The material's name.
        material: String,
        /// The kernel's error.
        error: arealight::Error,
    },
    /// A setting is out of range (zero-size image, zero samples, ...).
    #[error("invalid setting `{setting}`: {reason}")]
    Setting {
        /// The setting's name.
        setting: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A mesh could not be welded for shadows (the error names the mesh).
    #[error("{error}")]
    Weld {
        /// The mesh's name.
        mesh: String,
        /// Why (boxed: errors stay small on the happy path).
        error: Box<GeometryError>,
    },
    /// The scene's triangles could not be prepared as shadow occluders
    /// (the scene loader's checks make this unexpected).
    #[error("shadow occluders: {0}")]
    Occluders(arealight::Error),
    /// The thread pool could not be created.
    #[error("cannot start {threads} render threads: {reason}")]
    Threads {
        /// The requested thread count.
        threads: usize,
        /// The pool builder's message.
        reason: String,
    },
}

/// An image that could not be written.
#[derive(Debug, Error)]
#[error("cannot write {}: {cause}", path.display())]
pub struct OutputError {
    /// The requested output path.
    pub path: PathBuf,
    /// What went wrong (shown in the message).
    pub cause: OutputErrorCause,
}

/// The cause of an [`OutputError`].
#[derive(Debug, Error)]
pub enum OutputErrorCause {
    /// The directory that should hold the file does not exist.
    #[error("directory {} does not exist", .0.display())]
    MissingDirectory(PathBuf),
    /// The file name's extension names no supported format.
    #[error("unknown image format {0:?} (expected .png or .exr)")]
    UnknownFormat(String),
    /// The operating system refused.
    #[error("{0}")]
    Io(io::Error),
    /// The PNG encoder failed.
    #[error("PNG encoding failed: {0}")]
    Png(String),
    /// The OpenEXR encoder failed.
    #[error("OpenEXR encoding failed: {0}")]
    Exr(String),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_become_lines_and_columns() {
        let text = "a = 1\nbé = 2\n\nc";
        assert_eq!(
            Location::of_offset(text, 0),
            Location { line: 1, column: 1 }
        );
        assert_eq!(
            Location::of_offset(text, 6),
            Location { line: 2, column: 1 }
        );
        // 'é' is two bytes: the column counts characters.
        assert_eq!(
            Location::of_offset(text, 9),
            Location { line: 2, column: 3 }
        );
        assert_eq!(
            Location::of_offset(text, text.len()),
            Location { line: 4, column: 2 }
        );
    }

    #[test]
    fn scene_error_names_file_line_and_field() {
        let error = SceneError {
            file: PathBuf::from("room.toml"),
            location: Some(Location {
                line: 12,
                column: 3,
            }),
            field: Some("materials.floor.kd".into()),
            cause: Box::new(SceneErrorCause::Invalid(
                "k_d + k_s = 1.2, expected 1".into(),
            )),
        };
        assert_eq!(
            error.to_string(),
            "room.toml:12:3: field `materials.floor.kd`: k_d + k_s = 1.2, expected 1"
        );
    }
}
