//! The film as bands of consecutive pixels. One storage buffer may hold at most the device's
//! maxStorageBufferRange (128 MiB on lavapipe: 8.39 M pixels of 16 bytes), less than DCI 4K
//! needs, so the film is split into as many buffers as that takes. Every wave lies inside one
//! band and is dispatched with that band's descriptor set; the accumulate stage writes
//! `film[pixel - film_base]` (glsl/stages/accumulate.comp).

use crate::gpu::{Buffer, Context, GpuError};

/// Bytes per film texel: XYZ sum and sample count (and S0..S3 in the Stokes film).
pub const TEXEL_BYTES: u64 = 16;

/// Pixel ranges `[start, start + len)` of at most `max_band` pixels that tile `0..pixels`.
pub fn band_ranges(pixels: u32, max_band: u32) -> Vec<(u32, u32)> {
    let max_band = max_band.max(1);
    (0..pixels.div_ceil(max_band))
        .map(|i| {
            let start = i * max_band;
            (start, max_band.min(pixels - start))
        })
        .collect()
}

/// The most pixels one band may hold on `ctx`'s device.
pub fn max_band_pixels(ctx: &Context) -> u32 {
    (ctx.info.max_storage_buffer_range / TEXEL_BYTES).clamp(1, u32::MAX as u64) as u32
}

/// Host bytes per pixel while an image is read back and written: the film texels, the mean
/// and summed XYZ, the sample count and (with Stokes) the Stokes texels, means and sums, then
/// the output's linear RGB and its EXR layers.
pub fn host_bytes_per_pixel(stokes: bool) -> u64 {
    let read = 16 + 12 + 12 + 4 + if stokes { 48 } else { 0 };
    let write = 12 + 40 + if stokes { 32 } else { 0 };
    read + write
}

/// Bytes of memory the system can still give (Linux `MemAvailable`), if known.
pub fn host_memory_available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Refuses, before anything is allocated, an image whose film cannot fit the device's memory
/// heap or whose readback cannot fit the host's available memory. `what` names the setting.
pub fn check_memory(ctx: &Context, pixels: u32, stokes: bool, what: &str) -> Result<(), GpuError> {
    let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
    let film = pixels as u64 * TEXEL_BYTES * if stokes { 2 } else { 1 };
    if ctx.info.heap_bytes > 0 && film > ctx.info.heap_bytes {
        return Err(GpuError(format!(
            "{what}: the film needs {:.1} GiB of device memory, more than the {:.1} GiB heap of {}",
            gib(film),
            gib(ctx.info.heap_bytes),
            ctx.info.name
        )));
    }
    let host = pixels as u64 * host_bytes_per_pixel(stokes);
    if let Some(free) = host_memory_available() {
        if host > free {
            return Err(GpuError(format!(
                "{what}: reading the image back and writing it needs about {:.1} GiB of host memory, \
                 more than the {:.1} GiB available",
                gib(host),
                gib(free)
            )));
        }
    }
    Ok(())
}

/// One band: its first pixel, its length, and its film buffers.
pub struct FilmBand {
    pub start: u32,
    pub len: u32,
    pub film: Buffer,
    /// The Stokes film (16 bytes when Stokes is off: bound but never written).
    pub stokes: Buffer,
}

pub struct FilmBands {
    pub bands: Vec<FilmBand>,
    stokes: bool,
}

impl FilmBands {
    /// Zeroed film buffers for `pixels` pixels in bands of at most `max_band` pixels (default:
    /// the device limit). `what` names the setting that chose the size, for the error.
    pub fn new(ctx: &Context, pixels: u32, stokes: bool, max_band: Option<u32>, what: &str) -> Result<Self, GpuError> {
        let max_band = max_band
            .unwrap_or_else(|| max_band_pixels(ctx))
            .min(max_band_pixels(ctx));
        let mut bands = Vec::new();
        let total = pixels as u64 * TEXEL_BYTES * if stokes { 2 } else { 1 };
        for (start, len) in band_ranges(pixels, max_band) {
            let alloc = |name: &str, bytes: u64| {
                Buffer::storage(ctx, name, bytes).map_err(|e| {
                    GpuError(format!(
                        "{what}: the film needs {:.1} MiB of device memory in all, and {e}",
                        total as f64 / (1u64 << 20) as f64
                    ))
                })
            };
            let film = alloc("film", len as u64 * TEXEL_BYTES)?;
            let stokes_film = alloc("film_stokes", if stokes { len as u64 * TEXEL_BYTES } else { 16 })?;
            bands.push(FilmBand {
                start,
                len,
                film,
                stokes: stokes_film,
            });
        }
        ctx.run(|cb| {
            for b in &bands {
                b.film.cmd_fill(ctx, cb, 0);
                b.stokes.cmd_fill(ctx, cb, 0);
            }
        })?;
        Ok(FilmBands { bands, stokes })
    }

    /// The band holding `pixel`.
    pub fn index_of(&self, pixel: u32) -> usize {
        self.bands.partition_point(|b| b.start + b.len <= pixel)
    }

    /// The whole image's film texels, and the Stokes texels when Stokes is on.
    pub fn read(&self, ctx: &Context) -> Result<(Vec<[f32; 4]>, Option<Vec<[f32; 4]>>), GpuError> {
        let mut film = Vec::new();
        let mut stokes = self.stokes.then(Vec::new);
        for b in &self.bands {
            film.extend(b.film.read_as::<[f32; 4]>(ctx, b.len as usize)?);
            if let Some(s) = stokes.as_mut() {
                s.extend(b.stokes.read_as::<[f32; 4]>(ctx, b.len as usize)?);
            }
        }
        Ok((film, stokes))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_tile_the_image_without_gaps() {
        for (pixels, max) in [(1u32, 1u32), (10, 3), (9, 3), (4096 * 2200, 8 << 20), (7, 100)] {
            let r = band_ranges(pixels, max);
            assert_eq!(r[0].0, 0);
            for w in r.windows(2) {
                assert_eq!(w[0].0 + w[0].1, w[1].0, "{pixels} {max}");
            }
            let last = r.last().unwrap();
            assert_eq!(last.0 + last.1, pixels);
            assert!(r.iter().all(|&(_, len)| len >= 1 && len <= max));
        }
        // DCI 4K at 16 bytes a texel under lavapipe's 128 MiB: two bands.
        assert_eq!(band_ranges(4096 * 2200, (128 << 20) / 16).len(), 2);
    }
}
