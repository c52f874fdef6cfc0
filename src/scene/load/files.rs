//! What a scene file may reach and how much of it is read: the folders its URIs and `mtllib`
//! names resolve in, reads bounded by what the file declares, and the scene-wide budget of
//! bytes, elements and vertices of [`LoadOptions`].

use std::cell::Cell;
use std::fs::File;
use std::io::Read;
use std::path::{Component, Path, PathBuf};

use super::{LoadOptions, load_error};
use crate::error::Result;

/// One load: its scene file, the folders the files it names may lie in, and what it has read
/// and built so far against the options' budget.
pub(super) struct Files<'a> {
    /// The scene file, as given.
    path: &'a Path,
    /// The scene file's folder, absolute and lexically normal.
    folder: PathBuf,
    /// The folders named files may lie in (the scene file's, then the allowed roots), each
    /// absolute and lexically normal, and its canonical form if it exists.
    roots: Vec<(PathBuf, Option<PathBuf>)>,
    options: &'a LoadOptions,
    bytes: Cell<u64>,
    elements: Cell<usize>,
    vertices: Cell<usize>,
}

impl<'a> Files<'a> {
    pub fn new(path: &'a Path, options: &'a LoadOptions) -> Self {
        let parent = path.parent().filter(|p| !p.as_os_str().is_empty());
        let folder = absolute(parent.unwrap_or(Path::new(".")));
        let roots = std::iter::once(folder.clone())
            .chain(options.allowed_roots.iter().map(|r| absolute(r)))
            .map(|r| {
                let canonical = std::fs::canonicalize(&r).ok();
                (r, canonical)
            })
            .collect();
        Self {
            path,
            folder,
            roots,
            options,
            bytes: Cell::new(0),
            elements: Cell::new(0),
            vertices: Cell::new(0),
        }
    }

    /// The scene file's own bytes, within the byte budget.
    pub fn read_scene(&self) -> Result<Vec<u8>> {
        let file = File::open(self.path)
            .map_err(|e| load_error(self.path, format!("cannot be read: {e}")))?;
        self.read_within_budget(self.path, file, None)
    }

    /// The file a scene file names as `name` (`what`, e.g. `buffer 0's URI`, says where):
    /// resolved in the scene file's folder, and refused unless it lies inside that folder or
    /// an allowed root (after following symbolic links) and is a regular file. Errors name the
    /// scene file and `name`.
    pub fn resolve(&self, what: &str, name: &str) -> Result<PathBuf> {
        let refuse = |why: &str| {
            load_error(
                self.path,
                format!(
                    "{what} {name:?} {why}; a scene file reads only the files in its own folder \
                     and in the roots of LoadOptions::allow_root"
                ),
            )
        };
        if name.is_empty() {
            return Err(refuse("is empty"));
        }
        let candidate = lexical(&self.folder.join(name));
        if !self
            .roots
            .iter()
            .any(|(root, _)| candidate.starts_with(root))
        {
            return Err(refuse(if Path::new(name).has_root() {
                "is an absolute path outside the allowed folders"
            } else {
                "leads outside the scene file's folder"
            }));
        }
        let canonical = std::fs::canonicalize(&candidate)
            .map_err(|e| load_error(&candidate, format!("cannot be read: {e}")))?;
        if !self
            .roots
            .iter()
            .any(|(_, real)| real.as_ref().is_some_and(|r| canonical.starts_with(r)))
        {
            return Err(refuse(
                "leads, through a symbolic link, outside the allowed folders",
            ));
        }
        let metadata = std::fs::metadata(&canonical)
            .map_err(|e| load_error(&candidate, format!("cannot be read: {e}")))?;
        if !metadata.is_file() {
            return Err(refuse("is not a regular file"));
        }
        Ok(canonical)
    }

    /// The first `length` bytes (or, without one, all) of the file at `path`, which
    /// [`Files::resolve`] gave: an error if it is shorter, or if it would take the load past
    /// its byte budget.
    pub fn read_named(&self, path: &Path, length: Option<u64>) -> Result<Vec<u8>> {
        let file =
            File::open(path).map_err(|e| load_error(path, format!("cannot be read: {e}")))?;
        // Checked again on the file opened: it may have been replaced since it was resolved.
        let regular = file.metadata().is_ok_and(|m| m.is_file());
        if !regular {
            return Err(load_error(path, "is not a regular file"));
        }
        self.read_within_budget(path, file, length)
    }

    /// Reads `file` (at `path`) to its end, or its first `length` bytes, never past the byte
    /// budget.
    fn read_within_budget(&self, path: &Path, file: File, length: Option<u64>) -> Result<Vec<u8>> {
        let max = self.options.max_bytes;
        let left = max.saturating_sub(self.bytes.get());
        // One byte past what is left tells a file over the budget from one that ends on it.
        let limit = length.map_or(left.saturating_add(1), |l| l.min(left.saturating_add(1)));
        let mut bytes = Vec::new();
        file.take(limit)
            .read_to_end(&mut bytes)
            .map_err(|e| load_error(path, format!("cannot be read: {e}")))?;
        let read = bytes.len() as u64;
        if read > left {
            return Err(load_error(
                path,
                format!(
                    "the scene's files come to more than {max} bytes, the budget of \
                     LoadOptions::max_bytes"
                ),
            ));
        }
        if let Some(length) = length
            && read < length
        {
            return Err(load_error(
                path,
                format!("has {read} bytes; the scene file says {length}"),
            ));
        }
        self.bytes.set(self.bytes.get() + read);
        Ok(bytes)
    }

    /// Counts bytes the scene file holds itself (a `data:` URI's, decoded) against the budget.
    #[cfg(feature = "gltf")]
    pub fn charge_bytes(&self, count: usize) -> Result<()> {
        let max = self.options.max_bytes;
        let total = self.bytes.get().saturating_add(count as u64);
        if total > max {
            return Err(load_error(
                self.path,
                format!(
                    "the scene's data come to more than {max} bytes, the budget of \
                     LoadOptions::max_bytes"
                ),
            ));
        }
        self.bytes.set(total);
        Ok(())
    }

    /// Checks that `elements` and `vertices` more fit the scene-wide budget, without counting
    /// them; `what` says whose they are.
    pub fn check_budget(&self, what: &str, elements: usize, vertices: usize) -> Result<()> {
        // The budget of one kind: `total` of them against `max`, the option `option`.
        let within = |total: usize, max: usize, kind: &str, option: &str| {
            if total > max {
                return Err(load_error(
                    self.path,
                    format!(
                        "{what}: the scene comes to {total} {kind} or more, past the budget of \
                         {max} (LoadOptions::{option})"
                    ),
                ));
            }
            Ok(())
        };
        let elements_total = self.elements.get().saturating_add(elements);
        within(
            elements_total,
            self.options.max_elements,
            "elements",
            "max_elements",
        )?;
        let vertices_total = self.vertices.get().saturating_add(vertices);
        within(
            vertices_total,
            self.options.max_vertices,
            "vertices",
            "max_vertices",
        )
    }

    /// Counts a mesh's `elements` and `vertices` against the scene-wide budget, or says which
    /// ran over (naming the mesh).
    pub fn charge_mesh(&self, name: &str, elements: usize, vertices: usize) -> Result<()> {
        self.check_budget(&format!("mesh \"{name}\""), elements, vertices)?;
        self.elements.set(self.elements.get() + elements);
        self.vertices.set(self.vertices.get() + vertices);
        Ok(())
    }

    /// The scene file, as given.
    pub fn path(&self) -> &Path {
        self.path
    }
}

/// `path` made absolute (against the working directory) and lexically normal.
fn absolute(path: &Path) -> PathBuf {
    lexical(&std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf()))
}

/// `path` without `.` and with each `..` taking off the component before it (never past the
/// root), without asking the file system.
fn lexical(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for component in path.components() {
        match component {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() && !out.has_root() {
                    out.push(component);
                }
            }
            other => out.push(other),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lexical_paths_climb_no_higher_than_the_root() {
        assert_eq!(lexical(Path::new("/a/b/../c/./d")), Path::new("/a/c/d"));
        assert_eq!(lexical(Path::new("/a/../../etc")), Path::new("/etc"));
        assert_eq!(lexical(Path::new("/a/b/..")), Path::new("/a"));
    }
}
