//! The Vulkan layer: instance and device choice, buffers, compute pipelines, command
//! submission and timestamp queries. Nothing here knows about rendering.

mod buffer;
mod context;
mod pipeline;
mod timestamps;

pub use buffer::Buffer;
pub use context::{list_devices, Commands, Context, DeviceInfo, DeviceSelector, GpuError};
pub use pipeline::{Kernel, KernelKey, KernelSet, Specialization};
pub use timestamps::TimestampPool;

pub use ash::vk;
