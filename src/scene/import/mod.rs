//! Importers of other renderers' scene formats. Each translates its input into glint's TOML
//! scene text and loads that with the validated loader (`load::load_str_with_meshes`), so
//! every check and material builder of the TOML format applies; meshes the TOML format cannot
//! name (binary formats) are handed to the loader as [`crate::scene::load::ExtraMesh`]es.
//!
//! Files: `mitsuba.rs` (Mitsuba 3 / 0.6 XML), `gltf.rs` (glTF 2.0), `serialized.rs`
//! (Mitsuba's binary mesh format), `ply.rs` (PLY meshes).

pub mod gltf;
pub mod mitsuba;
pub(crate) mod ply;
pub(crate) mod serialized;

use std::fmt;
use std::path::PathBuf;

/// A TOML number (−0 written as 0).
pub(crate) fn toml_number(x: f64) -> String {
    let x = if x == 0.0 { 0.0 } else { x };
    format!("{x:?}")
}

/// A TOML array of three numbers.
pub(crate) fn toml_vec(v: glam::DVec3) -> String {
    format!("[{}, {}, {}]", toml_number(v.x), toml_number(v.y), toml_number(v.z))
}

/// A TOML string, quoted and escaped.
pub(crate) fn toml_string(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

/// Imports `path` when its extension names a format of another renderer (`.xml`: Mitsuba,
/// `.gltf` / `.glb`: glTF 2.0), with the `-D` scene parameters `defines`; `None` for anything
/// else (glint TOML).
pub fn import_by_extension(
    path: &std::path::Path,
    defines: &[(String, String)],
) -> Option<Result<Imported, crate::scene::SceneError>> {
    if crate::scene::is_xml(path) {
        Some(mitsuba::import(path, defines))
    } else if gltf::is_gltf(path) {
        Some(gltf::import(path, defines))
    } else {
        None
    }
}

/// A glint scene imported from another format, the report, and the TOML text it was loaded from.
pub struct Imported {
    pub scene: crate::scene::Scene,
    pub report: ImportReport,
    pub toml: String,
    /// Number of shapes (Mitsuba) or triangle primitives (glTF) imported.
    pub shapes: usize,
}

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
