//! Where a scene's referenced files come from: a directory on disk, or
//! files built into the binary.

use std::io;
use std::path::{Path, PathBuf};

/// Reads the files a scene refers to (meshes, patches, materials) by their
/// path relative to the scene file.
pub trait FileSource: Sync {
    /// The bytes of `relative`.
    fn read(&self, relative: &Path) -> io::Result<Vec<u8>>;
    /// How `relative` is named in messages.
    fn display_path(&self, relative: &Path) -> PathBuf;
}

/// Files relative to a directory (the scene file's own).
#[derive(Debug, Clone)]
pub struct Directory {
    /// The directory relative paths resolve against.
    pub base: PathBuf,
}

impl FileSource for Directory {
    fn read(&self, relative: &Path) -> io::Result<Vec<u8>> {
        std::fs::read(self.base.join(relative))
    }

    fn display_path(&self, relative: &Path) -> PathBuf {
        self.base.join(relative)
    }
}

/// Files built into the binary, by relative path.
#[derive(Debug, Clone, Copy)]
pub struct Embedded {
    /// Name of the collection, prefixed to paths in messages.
    pub label: &'static str,
    /// `(relative path, contents)` pairs.
    pub files: &'static [EmbeddedFile],
}

/// One built-in file.
#[derive(Debug, Clone, Copy)]
pub struct EmbeddedFile {
    /// Path relative to the scene, with `/` separators.
    pub path: &'static str,
    /// The file's contents.
    pub contents: &'static [u8],
}

impl FileSource for Embedded {
    fn read(&self, relative: &Path) -> io::Result<Vec<u8>> {
        let wanted = normalise(relative);
        self.files
            .iter()
            .find(|f| normalise(Path::new(f.path)) == wanted)
            .map(|f| f.contents.to_vec())
            .ok_or_else(|| io::Error::new(io::ErrorKind::NotFound, "no such built-in file"))
    }

    fn display_path(&self, relative: &Path) -> PathBuf {
        Path::new(self.label).join(relative)
    }
}

/// Drops `.` components so `./data/x` and `data/x` are the same file.
fn normalise(path: &Path) -> PathBuf {
    path.components()
        .filter(|c| !matches!(c, std::path::Component::CurDir))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_files_resolve_with_or_without_dot() {
        static FILES: [EmbeddedFile; 1] = [EmbeddedFile {
            path: "data/a.txt",
            contents: b"hello",
        }];
        let source = Embedded {
            label: "built-in",
            files: &FILES,
        };
        assert_eq!(source.read(Path::new("./data/a.txt")).unwrap(), b"hello");
        assert_eq!(
            source.read(Path::new("data/b.txt")).unwrap_err().kind(),
            io::ErrorKind::NotFound
        );
        assert_eq!(
            source.display_path(Path::new("data/a.txt")),
            Path::new("built-in/data/a.txt")
        );
    }
}
