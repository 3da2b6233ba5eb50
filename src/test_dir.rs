//! A temporary folder for one test, removed with its contents when dropped (so a test run
//! leaves nothing behind in the system's temporary folder). Also compiled into the integration
//! tests (tests/it/common).
use std::path::{Path, PathBuf};

pub(crate) struct TempDir(PathBuf);

impl TempDir {
    /// A fresh, empty folder `glint-test-PID-NAME` (NAME unique per test).
    pub(crate) fn new(name: &str) -> TempDir {
        let d = std::env::temp_dir().join(format!("glint-test-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        TempDir(d)
    }
}

impl std::ops::Deref for TempDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for TempDir {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
