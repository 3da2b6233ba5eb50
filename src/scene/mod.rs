//! Scenes: the [`model`] the renderer consumes, and [`load`]ing it from TOML files.
//!
//! Files: `model.rs` (the contract), `load.rs` (format + validation), `raw.rs` (serde view
//! of the file), `error.rs` ([`SceneError`] and span → line/column/field), `shapes.rs`
//! (procedural geometry), `transform.rs`, `obj.rs` (OBJ meshes), `bvh.rs`,
//! `environment_map.rs` (luminance sampling tables of an environment map), `sky.rs` (the
//! Preetham daylight model baked into an environment map plus a sun), `texture.rs`
//! (grayscale material textures), `import/` (Mitsuba XML scenes).

pub mod bvh;
pub mod environment_map;
pub mod error;
#[cfg(test)]
mod fuzz;
pub mod import;
pub mod load;
pub mod materials;
pub mod model;
pub mod obj;
mod raw;
pub mod shapes;
pub mod sky;
pub mod texture;
pub mod transform;

pub use load::{load, load_str, SceneError};

/// Load the scene file at `path`: Mitsuba XML (`.xml`, through [`import::mitsuba`], with
/// `defines` overriding its `<default>`s), glTF 2.0 (`.gltf`, `.glb`, through
/// [`import::gltf`], where `-D camera=NAME` picks the camera) or glint TOML (anything else,
/// without defines).
pub fn load_with_defines(path: &std::path::Path, defines: &[(String, String)]) -> Result<Scene, SceneError> {
    if let Some(imported) = import::import_by_extension(path, defines) {
        return imported.map(|i| i.scene);
    }
    if let Some((n, _)) = defines.first() {
        return Err(SceneError {
            file: path.to_path_buf(),
            line: 1,
            column: 1,
            field: "scene".into(),
            message: format!("-D {n}=...: defines apply to Mitsuba XML and glTF scenes only"),
        });
    }
    load::load(path)
}

/// Whether `path` names a Mitsuba XML scene (extension `.xml`).
pub fn is_xml(path: &std::path::Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("xml"))
}
pub use materials::*;
pub use model::*;
