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

/// Removes the temporaries `.<name>.tmp-<pid>` of `path` that a killed process left behind (its
/// pid no longer runs; on systems without `/proc` none is removed). Returns how many.
pub fn remove_stale_temporaries(path: &Path) -> usize {
    let (Some(name), Some(dir)) = (path.file_name(), path.parent()) else {
        return 0;
    };
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    let prefix = format!(".{}.tmp-", name.to_string_lossy());
    // Without /proc no pid can be checked, so nothing is removed.
    if !Path::new("/proc/self").exists() {
        return 0;
    }
    let Ok(entries) = fs::read_dir(dir) else {
        return 0;
    };
    let mut removed = 0;
    for e in entries.flatten() {
        let file = e.file_name().to_string_lossy().into_owned();
        let Some(pid) = file.strip_prefix(&prefix).and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        let alive = pid == std::process::id() || Path::new(&format!("/proc/{pid}")).exists();
        if !alive && fs::remove_file(e.path()).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// Checks before a long render that `path`'s folder exists and takes a new file (a probe
/// temporary, removed at once), so that an unwritable output fails now and not after the work.
pub fn check_writable(path: &Path) -> Result<(), String> {
    let tmp = temporary_path(path)?;
    File::create(&tmp)
        .and_then(|mut f| f.write_all(b"glint"))
        .map_err(|e| format!("{}: cannot write the output here: {e}", path.display()))?;
    let _ = fs::remove_file(&tmp);
    Ok(())
}

/// Checks before a long render that `path`'s file system has `bytes` free for it (statvfs's
/// space available to unprivileged users), so a full disk fails now and not after the work.
/// Where the free space cannot be read, nothing is checked.
pub fn check_free_space(path: &Path, bytes: u64) -> Result<(), String> {
    let Some(free) = free_space(path) else {
        return Ok(());
    };
    if free < bytes {
        let mib = |b: u64| b as f64 / (1u64 << 20) as f64;
        return Err(format!(
            "{}: the output needs up to {:.1} MiB, but its file system has {:.1} MiB free",
            path.display(),
            mib(bytes),
            mib(free)
        ));
    }
    Ok(())
}

/// Bytes available to unprivileged users on the file system holding `path`'s folder.
fn free_space(path: &Path) -> Option<u64> {
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let c = std::ffi::CString::new(dir.as_os_str().as_bytes()).ok()?;
        let mut st = std::mem::MaybeUninit::<libc::statvfs>::uninit();
        // SAFETY: `c` is a valid NUL-terminated path and `st` a writable statvfs.
        if unsafe { libc::statvfs(c.as_ptr(), st.as_mut_ptr()) } != 0 {
            return None;
        }
        // SAFETY: statvfs returned 0, so it filled `st`.
        let st = unsafe { st.assume_init() };
        Some((st.f_bavail as u64).saturating_mul(st.f_frsize as u64))
    }
    #[cfg(not(unix))]
    {
        let _ = path;
        None
    }
}
