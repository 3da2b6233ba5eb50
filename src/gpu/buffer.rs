//! Storage buffers through gpu-allocator, with staged uploads and readbacks.

use super::context::{Context, Context_, GpuError};
use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;
use std::sync::{Arc, Mutex};

/// A device-local buffer usable as storage, indirect-argument and transfer source/target.
pub struct Buffer {
    pub handle: vk::Buffer,
    pub size: u64,
    pub name: String,
    allocation: Option<Allocation>,
    device: ash::Device,
    allocator: Arc<Mutex<Option<gpu_allocator::vulkan::Allocator>>>,
    /// The context's hung flag: a hung GPU may still use the buffer, so it is leaked.
    hung: Arc<std::sync::atomic::AtomicBool>,
}

impl Buffer {
    fn create(
        ctx: &Context,
        name: &str,
        size: u64,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> Result<Self, GpuError> {
        let size = size.max(16);
        let info = vk::BufferCreateInfo::default()
            .size(size)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        let handle = unsafe { ctx.device.create_buffer(&info, None) }.ctx(&format!("create buffer {name}"))?;
        let requirements = unsafe { ctx.device.get_buffer_memory_requirements(handle) };
        let allocation = {
            let mut guard = ctx
                .allocator
                .lock()
                .map_err(|_| GpuError("allocator lock poisoned".into()))?;
            let alloc = guard.as_mut().ok_or_else(|| GpuError("allocator gone".into()))?;
            alloc
                .allocate(&AllocationCreateDesc {
                    name,
                    requirements,
                    location,
                    linear: true,
                    allocation_scheme: AllocationScheme::GpuAllocatorManaged,
                })
                .map_err(|e| {
                    unsafe { ctx.device.destroy_buffer(handle, None) };
                    GpuError(format!(
                        "cannot allocate {:.1} MiB of device memory for {name}: {e}",
                        size as f64 / (1u64 << 20) as f64
                    ))
                })?
        };
        unsafe {
            ctx.device
                .bind_buffer_memory(handle, allocation.memory(), allocation.offset())
        }
        .ctx(&format!("bind memory of {name}"))?;
        Ok(Buffer {
            handle,
            size,
            name: name.to_string(),
            allocation: Some(allocation),
            device: ctx.device.clone(),
            allocator: ctx.allocator.clone(),
            hung: ctx.hung.clone(),
        })
    }

    /// A device-local storage buffer of `size` bytes (contents undefined: clear it).
    pub fn storage(ctx: &Context, name: &str, size: u64) -> Result<Self, GpuError> {
        Self::create(
            ctx,
            name,
            size,
            vk::BufferUsageFlags::STORAGE_BUFFER
                | vk::BufferUsageFlags::INDIRECT_BUFFER
                | vk::BufferUsageFlags::TRANSFER_SRC
                | vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuOnly,
        )
    }

    /// A storage buffer holding `data`, uploaded through a staging buffer.
    pub fn with_data(ctx: &Context, name: &str, data: &[u8]) -> Result<Self, GpuError> {
        let b = Self::storage(ctx, name, data.len() as u64)?;
        b.upload(ctx, 0, data)?;
        Ok(b)
    }

    /// Copies `data` to `offset` through a host-visible staging buffer.
    pub fn upload(&self, ctx: &Context, offset: u64, data: &[u8]) -> Result<(), GpuError> {
        if data.is_empty() {
            return Ok(());
        }
        if offset + data.len() as u64 > self.size {
            return Err(GpuError(format!(
                "upload to {}: {} bytes at {offset} exceed {}",
                self.name,
                data.len(),
                self.size
            )));
        }
        let mut staging = Self::create(
            ctx,
            "staging upload",
            data.len() as u64,
            vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::CpuToGpu,
        )?;
        let slice = staging
            .allocation
            .as_mut()
            .and_then(|a| a.mapped_slice_mut())
            .ok_or_else(|| GpuError("staging buffer not mapped".into()))?;
        slice[..data.len()].copy_from_slice(data);
        let region = [vk::BufferCopy {
            src_offset: 0,
            dst_offset: offset,
            size: data.len() as u64,
        }];
        ctx.run(|cb| unsafe { ctx.device.cmd_copy_buffer(cb, staging.handle, self.handle, &region) })
    }

    /// Reads `len` bytes from `offset` back to the host through a staging buffer.
    pub fn read(&self, ctx: &Context, offset: u64, len: u64) -> Result<Vec<u8>, GpuError> {
        if len == 0 {
            return Ok(Vec::new());
        }
        let staging = Self::create(
            ctx,
            "staging readback",
            len,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?;
        let region = [vk::BufferCopy {
            src_offset: offset,
            dst_offset: 0,
            size: len,
        }];
        ctx.run(|cb| unsafe { ctx.device.cmd_copy_buffer(cb, self.handle, staging.handle, &region) })?;
        let slice = staging
            .allocation
            .as_ref()
            .and_then(|a| a.mapped_slice())
            .ok_or_else(|| GpuError("readback buffer not mapped".into()))?;
        Ok(slice[..len as usize].to_vec())
    }

    /// Reads the whole buffer as `T`s.
    pub fn read_as<T: bytemuck::Pod>(&self, ctx: &Context, count: usize) -> Result<Vec<T>, GpuError> {
        let bytes = self.read(ctx, 0, (count * std::mem::size_of::<T>()) as u64)?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }

    /// Records a fill of the whole buffer with `value` (u32 pattern).
    pub fn cmd_fill(&self, ctx: &Context, cb: vk::CommandBuffer, value: u32) {
        unsafe { ctx.device.cmd_fill_buffer(cb, self.handle, 0, vk::WHOLE_SIZE, value) };
    }

    /// Records a fill of `[offset, offset+size)` with `value`.
    pub fn cmd_fill_range(&self, ctx: &Context, cb: vk::CommandBuffer, offset: u64, size: u64, value: u32) {
        unsafe { ctx.device.cmd_fill_buffer(cb, self.handle, offset, size, value) };
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        if self.hung.load(std::sync::atomic::Ordering::SeqCst) {
            return;
        }
        unsafe { self.device.destroy_buffer(self.handle, None) };
        if let Some(a) = self.allocation.take() {
            if let Ok(mut guard) = self.allocator.lock() {
                if let Some(alloc) = guard.as_mut() {
                    let _ = alloc.free(a);
                }
            }
        }
    }
}
