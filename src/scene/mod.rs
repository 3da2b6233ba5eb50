//! Scenes: the [`model`] the renderer consumes, and [`load`]ing it from TOML files.
//!
//! Files: `model.rs` (the contract), `load.rs` (format + validation), `raw.rs` (serde view
//! of the file), `error.rs` ([`SceneError`] and span → line/column/field), `shapes.rs`
//! (procedural geometry), `transform.rs`, `obj.rs` (OBJ meshes), `bvh.rs`,
//! `environment_map.rs` (luminance sampling tables of an environment map), `sky.rs` (the
//! Preetham daylight model baked into an environment map plus a sun), `texture.rs`
//! (grayscale material textures).

pub mod bvh;
pub mod environment_map;
pub mod error;
pub mod load;
pub mod model;
pub mod obj;
mod raw;
pub mod shapes;
pub mod sky;
pub mod texture;
pub mod transform;

pub use load::{load, load_str, SceneError};
pub use model::*;
