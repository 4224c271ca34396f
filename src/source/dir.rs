//! A directory with the web server's layout (for example `../shared/webserver`),
//! and the capped reading of local files that every command shares.

use std::io::Read;
use std::path::{Path, PathBuf};

use super::layout::{DataSource, MAX_FILE_BYTES};
use crate::error::Error;

/// Reads files from a directory laid out like the web server.
#[derive(Clone, Debug)]
pub struct DirSource {
    root: PathBuf,
}

impl DirSource {
    /// A source rooted at `root`; fails if it is not a directory.
    pub fn new(root: &Path) -> Result<DirSource, Error> {
        if !root.is_dir() {
            return Err(Error::Fetch {
                location: root.display().to_string(),
                reason: "not a directory".into(),
            });
        }
        Ok(DirSource { root: root.to_path_buf() })
    }

    fn resolve(&self, path: &str) -> PathBuf {
        let mut full = self.root.clone();
        full.extend(path.split('/').filter(|s| !s.is_empty() && *s != "." && *s != ".."));
        full
    }
}

impl DataSource for DirSource {
    fn locate(&self, path: &str) -> String {
        self.resolve(path).display().to_string()
    }

    fn fetch(&self, path: &str) -> Result<Vec<u8>, Error> {
        let full = self.resolve(path);
        read_capped(&full)
    }
}

/// Reads at most [`MAX_FILE_BYTES`] of a file; a larger one is refused
/// before it fills memory.
fn read_capped(path: &Path) -> Result<Vec<u8>, Error> {
    read_capped_to(path, MAX_FILE_BYTES)
}

/// Reads at most `cap` bytes of a file; a larger one is refused.
pub(crate) fn read_capped_to(path: &Path, cap: u64) -> Result<Vec<u8>, Error> {
    let fail = |reason: String| Error::Fetch { location: path.display().to_string(), reason };
    let file = std::fs::File::open(path).map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            fail("no such file".into())
        } else {
            fail(e.to_string())
        }
    })?;
    let mut bytes = Vec::new();
    file.take(cap + 1).read_to_end(&mut bytes).map_err(|e| fail(e.to_string()))?;
    if bytes.len() as u64 > cap {
        return Err(fail(format!("larger than the {cap}-byte limit")));
    }
    Ok(bytes)
}

/// A file read from a directory: its name, and its bytes or why they could
/// not be read.
pub type DirFile = (String, Result<Vec<u8>, String>);

/// The files of `dir` whose names `wanted` accepts, sorted by name, each
/// with its bytes (read with the same cap as any input) or the reason it
/// could not be read (not a regular file, too large, ...). Symbolic links
/// are followed. A directory that is missing or cannot be listed is a
/// usage error (exit 2).
pub fn read_dir_files(dir: &Path, wanted: impl Fn(&str) -> bool) -> Result<Vec<DirFile>, Error> {
    let unusable = |reason: String| Error::Usage(format!("{}: {reason}", dir.display()));
    if !dir.is_dir() {
        return Err(unusable("not a directory".into()));
    }
    let entries = std::fs::read_dir(dir).map_err(|e| unusable(format!("cannot list it: {e}")))?;
    let mut files = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| unusable(format!("cannot list it: {e}")))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if !wanted(&name) {
            continue;
        }
        let path = entry.path();
        let contents = match std::fs::metadata(&path) {
            Ok(m) if m.is_file() => read_capped(&path).map_err(|e| match e {
                Error::Fetch { reason, .. } => reason,
                other => other.to_string(),
            }),
            Ok(_) => Err("not a regular file".to_string()),
            Err(e) => Err(e.to_string()),
        };
        files.push((name, contents));
    }
    files.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(files)
}

/// Reads a text file named on the command line (a flightpath, a readings
/// file, a starts list) with the same cap as the day's data: a flight of
/// 150 moves is a few kilobytes.
pub fn read_text_file(path: &Path) -> Result<String, Error> {
    String::from_utf8(read_capped(path)?).map_err(|_| Error::Fetch {
        location: path.display().to_string(),
        reason: "not UTF-8 text".into(),
    })
}
