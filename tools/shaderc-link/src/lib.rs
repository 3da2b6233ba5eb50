//! Empty on purpose: this crate exists for its build script, which tells rustc where Debian's
//! static glslang and SPIRV-Tools archives are (see build.rs and docs/PLATFORM.md).
