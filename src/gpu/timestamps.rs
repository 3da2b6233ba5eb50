//! GPU timestamp queries: a pool of labelled begin/end pairs.

use super::context::{Context, Context_, GpuError};
use ash::vk;

pub struct TimestampPool {
    pool: vk::QueryPool,
    capacity: u32,
    used: u32,
    labels: Vec<String>,
    period_ns: f64,
    device: ash::Device,
}

impl TimestampPool {
    /// A pool for `pairs` begin/end intervals.
    pub fn new(ctx: &Context, pairs: u32) -> Result<Self, GpuError> {
        let capacity = pairs * 2;
        let pool = unsafe {
            ctx.device.create_query_pool(
                &vk::QueryPoolCreateInfo::default()
                    .query_type(vk::QueryType::TIMESTAMP)
                    .query_count(capacity),
                None,
            )
        }
        .ctx("create timestamp query pool")?;
        Ok(TimestampPool {
            pool,
            capacity,
            used: 0,
            labels: Vec::new(),
            period_ns: ctx.info.timestamp_period_ns as f64,
            device: ctx.device.clone(),
        })
    }

    /// Records a reset of all queries (outside any interval).
    pub fn cmd_reset(&mut self, cb: vk::CommandBuffer) {
        unsafe { self.device.cmd_reset_query_pool(cb, self.pool, 0, self.capacity) };
        self.used = 0;
        self.labels.clear();
    }

    /// Records the start of an interval; returns its index, or None when the pool is full.
    pub fn cmd_begin(&mut self, cb: vk::CommandBuffer, label: &str) -> Option<u32> {
        if self.used + 2 > self.capacity {
            return None;
        }
        let i = self.used / 2;
        unsafe {
            self.device
                .cmd_write_timestamp(cb, vk::PipelineStageFlags::TOP_OF_PIPE, self.pool, self.used)
        };
        self.used += 2;
        self.labels.push(label.to_string());
        Some(i)
    }

    /// Records the end of interval `i`.
    pub fn cmd_end(&mut self, cb: vk::CommandBuffer, i: Option<u32>) {
        if let Some(i) = i {
            unsafe {
                self.device
                    .cmd_write_timestamp(cb, vk::PipelineStageFlags::BOTTOM_OF_PIPE, self.pool, 2 * i + 1)
            };
        }
    }

    /// After the commands completed: (label, milliseconds) per interval.
    pub fn results(&self) -> Result<Vec<(String, f64)>, GpuError> {
        if self.used == 0 {
            return Ok(Vec::new());
        }
        let mut data = vec![0u64; self.used as usize];
        unsafe {
            self.device.get_query_pool_results(
                self.pool,
                0,
                &mut data,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .ctx("read timestamps")?;
        Ok(self
            .labels
            .iter()
            .enumerate()
            .map(|(i, l)| {
                let dt = data[2 * i + 1].saturating_sub(data[2 * i]) as f64 * self.period_ns * 1e-6;
                (l.clone(), dt)
            })
            .collect())
    }
}

impl Drop for TimestampPool {
    fn drop(&mut self) {
        unsafe { self.device.destroy_query_pool(self.pool, None) };
    }
}
