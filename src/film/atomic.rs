//! Atomic file replacement: write everything to a temporary file in the target's folder, then
//! rename it over the target. A crash or interrupt mid-write leaves the previous image (or none)
//! in place, never a truncated one. (No fsync: this protects against interrupted processes, not
//! against power loss.)

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The temporary path used while `path` is being written: `.<name>.tmp-<pid>` in the same
/// folder (same file system, so the final rename is atomic).
fn temporary_path(path: &Path) -> Result<PathBuf, String> {
    let name = path
        .file_name()
        .ok_or_else(|| format!("{}: not a file path", path.display()))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}", std::process::id()));
    Ok(path.with_file_name(tmp_name))
}

/// Create `path` atomically: `write` fills a buffered temporary file, which is then flushed and
/// renamed to `path`. On any error the temporary file is removed and the target is untouched.
/// Errors name the target path.
pub fn write_atomically<F>(path: &Path, write: F) -> Result<(), String>
where
    F: FnOnce(&mut BufWriter<File>) -> Result<(), String>,
{
    let tmp = temporary_path(path)?;
    let result = (|| {
        let file = File::create(&tmp).map_err(|e| {
            format!(
                "{}: cannot create temporary file {}: {e}",
                path.display(),
                tmp.display()
            )
        })?;
        let mut writer = BufWriter::new(file);
        write(&mut writer).map_err(|e| format!("{}: {e}", path.display()))?;
        writer
            .flush()
            .map_err(|e| format!("{}: write failed: {e}", path.display()))?;
        drop(writer);
        fs::rename(&tmp, path)
            .map_err(|e| format!("{}: cannot rename {} into place: {e}", path.display(), tmp.display()))
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}
