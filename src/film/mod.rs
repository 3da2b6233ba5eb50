//! Image output: lossless EXR results (with metadata and extra layers), 8-bit PNG previews, and
//! a live preview in the tev viewer (`tev`).
//! Both writers replace their target atomically (temporary file + rename) and report I/O errors
//! as `Err(String)` naming the file; nothing here panics on bad input.

pub mod aov;
mod atomic;
pub mod exr;
pub mod png;
pub mod tev;

pub use self::atomic::{check_free_space, check_writable, remove_stale_temporaries, write_atomically};
pub use self::exr::{read_exr_channels, read_exr_metadata, read_exr_rgb, write_exr, ExrLayer};
pub use self::png::{preview_pixel, srgb_oetf, srgb_to_linear, write_png_preview};
