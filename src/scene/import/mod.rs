//! Importers of other renderers' scene formats. Each translates its input into glint's TOML
//! scene text and loads that with the validated loader (`load::load_str_with_meshes`), so
//! every check and material builder of the TOML format applies; meshes the TOML format cannot
//! name (binary formats) are handed to the loader as [`crate::scene::load::ExtraMesh`]es.
//!
//! Files: `mitsuba.rs` (Mitsuba 3 / 0.6 XML), `serialized.rs` (Mitsuba's binary mesh
//! format), `ply.rs` (PLY meshes).

pub mod mitsuba;
pub(crate) mod ply;
pub(crate) mod serialized;

use std::fmt;
use std::path::PathBuf;

/// What an import did, element by element, and every approximation it made.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ImportReport {
    pub entries: Vec<ReportEntry>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReportKind {
    /// Translated as written.
    Mapped,
    /// Translated to the nearest glint model; the image may differ.
    Approximated,
    /// Read and dropped.
    Ignored,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ReportEntry {
    pub file: PathBuf,
    pub line: usize,
    pub column: usize,
    pub kind: ReportKind,
    /// The element, e.g. `shape(obj)` or `bsdf(roughconductor).alpha`.
    pub element: String,
    pub text: String,
}

impl ImportReport {
    pub fn count(&self, kind: ReportKind) -> usize {
        self.entries.iter().filter(|e| e.kind == kind).count()
    }
}

impl fmt::Display for ImportReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "import report: {} mapped, {} approximated, {} ignored",
            self.count(ReportKind::Mapped),
            self.count(ReportKind::Approximated),
            self.count(ReportKind::Ignored)
        )?;
        for e in &self.entries {
            let tag = match e.kind {
                ReportKind::Mapped => "mapped",
                ReportKind::Approximated => "APPROXIMATED",
                ReportKind::Ignored => "ignored",
            };
            writeln!(
                f,
                "  {}:{}:{}: {}: {tag}: {}",
                e.file.display(),
                e.line,
                e.column,
                e.element,
                e.text
            )?;
        }
        Ok(())
    }
}
