//! Writing outputs so that no reader ever sees half a file: every file
//! goes to a temporary beside its target and is renamed into place
//! ([`write_atomically`], [`write_file`]); a plan directory is written
//! whole into a fresh directory and renamed ([`write_plan_dir`]);
//! [`remove_stale_temporaries`] clears what a killed writer left behind.
//!
//! This is the only place that creates output files. It knows nothing of
//! what the bytes are.

use std::io::Write;
use std::path::Path;

use crate::error::Error;

/// Writes `bytes` to `dir/name` atomically: a temporary file in the same
/// directory, flushed, then renamed over the target. On error the target is
/// untouched and the temporary file removed.
pub fn write_atomically(dir: &Path, name: &str, bytes: &[u8]) -> Result<(), Error> {
    let target = dir.join(name);
    let fail = |source: std::io::Error| Error::Write { path: target.display().to_string(), source };
    let mut tmp = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(fail)?;
    tmp.write_all(bytes).map_err(fail)?;
    // Temporary files are private (0600); reports are ordinary files.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file().set_permissions(std::fs::Permissions::from_mode(0o644)).map_err(fail)?;
    }
    tmp.as_file().sync_all().map_err(fail)?;
    tmp.persist(&target).map_err(|e| fail(e.error))?;
    Ok(())
}

/// Removes what killed writers left in `dir` for the outputs `names`:
/// the temporary files (or plan directories) `.NAME.RANDOM.tmp` of
/// [`write_atomically`] and [`write_plan_dir`], which never look
/// like a finished output. Only for outputs no running process writes (a
/// resumed shard's own). Errors are ignored: a leftover is only clutter.
pub fn remove_stale_temporaries(dir: &Path, names: &std::collections::HashSet<String>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        let name = file
            .strip_prefix('.')
            .and_then(|f| f.strip_suffix(".tmp"))
            .and_then(|f| f.rsplit_once('.'))
            .map(|(name, _random)| name);
        if name.is_some_and(|n| names.contains(n)) {
            let path = entry.path();
            let _ = if path.is_dir() {
                std::fs::remove_dir_all(&path)
            } else {
                std::fs::remove_file(&path)
            };
        }
    }
}

/// Writes `bytes` to `path` atomically (in its directory, or the current
/// one when it has none), as [`write_atomically`] does.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let name = path
        .file_name()
        .ok_or_else(|| Error::Usage(format!("{} is not a file name", path.display())))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    write_atomically(dir, &name.to_string_lossy(), bytes)
}

/// Writes `files` as the directory `out`, as one unit: into a fresh
/// directory beside it, then renamed into place. An existing `out` must be
/// empty or an earlier plan directory (it has a `plan.json`); it is
/// replaced whole. On error `out` is left as it was.
pub fn write_plan_dir(out: &Path, files: &[(String, Vec<u8>)]) -> Result<(), Error> {
    let fail = |path: &Path, source: std::io::Error| Error::Write {
        path: path.display().to_string(),
        source,
    };
    if out.exists() {
        if !out.is_dir() {
            return Err(Error::Usage(format!("{} exists and is not a directory", out.display())));
        }
        let empty = std::fs::read_dir(out).map_err(|e| fail(out, e))?.next().is_none();
        if !empty && !out.join("plan.json").is_file() {
            return Err(Error::Usage(format!(
                "{} is not empty and is not a plan directory (no plan.json); choose another --out",
                out.display()
            )));
        }
    }
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let name = out
        .file_name()
        .ok_or_else(|| Error::Usage(format!("{} is not a directory name", out.display())))?
        .to_string_lossy()
        .to_string();
    let tmp = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        .tempdir_in(parent)
        .map_err(|e| fail(parent, e))?;
    for (file, bytes) in files {
        let path = tmp.path().join(file);
        let mut f = std::fs::File::create(&path).map_err(|e| fail(&path, e))?;
        f.write_all(bytes).map_err(|e| fail(&path, e))?;
        f.sync_all().map_err(|e| fail(&path, e))?;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(tmp.path(), std::fs::Permissions::from_mode(0o755))
            .map_err(|e| fail(tmp.path(), e))?;
    }
    let fresh = tmp.keep();
    let old = if out.exists() {
        let old = parent.join(format!(".{name}.old.{}", std::process::id()));
        std::fs::rename(out, &old).map_err(|e| fail(out, e))?;
        Some(old)
    } else {
        None
    };
    if let Err(e) = std::fs::rename(&fresh, out) {
        // Put the old plan back.
        if let Some(old) = &old {
            let _ = std::fs::rename(old, out);
        }
        let _ = std::fs::remove_dir_all(&fresh);
        return Err(fail(out, e));
    }
    if let Some(old) = old {
        let _ = std::fs::remove_dir_all(old);
    }
    Ok(())
}
