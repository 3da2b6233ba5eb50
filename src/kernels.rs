//! The SPIR-V of every kernel under `glsl/`, compiled by build.rs (one entry per kernel
//! and variant: `stages/intersect.comp` is `"stages_intersect"`).

include!(concat!(env!("OUT_DIR"), "/kernels.rs"));

/// The SPIR-V bytes of kernel `name`, if it exists.
pub fn spirv(name: &str) -> Option<&'static [u8]> {
    KERNELS.iter().find(|(n, _)| *n == name).map(|(_, b)| *b)
}
