//! The film as bands of consecutive pixels. One storage buffer may hold at most the device's
//! maxStorageBufferRange (128 MiB on lavapipe: 8.39 M pixels of 16 bytes), less than DCI 4K
//! needs, so the film is split into as many buffers as that takes. Every wave lies inside one
//! band and is dispatched with that band's descriptor set; the accumulate stage writes
//! the texel of `pixel - film_base` (glsl/stages/accumulate.comp), whose sections the film flags
//! choose (layout.rs FILM_SECTIONS).

use crate::film::aov::AovTexel;
use crate::gpu::{Buffer, Context, GpuError};
use crate::layout;

/// Bytes per film texel section (layout.rs FILM_SECTIONS): one vec4.
pub const SECTION_BYTES: u64 = 16;

/// Bytes per film texel under the film flags.
pub fn texel_bytes(flags: u32) -> u64 {
    layout::film_stride(flags) as u64 * SECTION_BYTES
}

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

/// The most pixels one band may hold on `ctx`'s device under the film flags.
pub fn max_band_pixels(ctx: &Context, flags: u32) -> u32 {
    (ctx.info.max_storage_buffer_range / texel_bytes(flags)).clamp(1, u32::MAX as u64) as u32
}

/// Host bytes per pixel while an image is read back and written: the film texels, the mean
/// and summed XYZ, the sample count and (with Stokes) the Stokes means and sums, (with AOVs)
/// the AOV sums and their layers, then the output's linear RGB and its EXR layers.
pub fn host_bytes_per_pixel(flags: u32) -> u64 {
    let stokes = flags & layout::FILM_STOKES != 0;
    let aov = flags & layout::FILM_AOV != 0;
    let read = texel_bytes(flags) + 12 + 12 + 4 + if stokes { 32 } else { 0 } + if aov { 48 } else { 0 };
    let write = 12
        + 40
        + if stokes { 32 } else { 0 }
        + if aov {
            2 * 4 * crate::film::aov::CHANNELS as u64
        } else {
            0
        };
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
pub fn check_memory(ctx: &Context, pixels: u32, flags: u32, what: &str) -> Result<(), GpuError> {
    let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
    let film = pixels as u64 * texel_bytes(flags);
    if ctx.info.heap_bytes > 0 && film > ctx.info.heap_bytes {
        return Err(GpuError(format!(
            "{what}: the film needs {:.1} GiB of device memory, more than the {:.1} GiB heap of {}",
            gib(film),
            gib(ctx.info.heap_bytes),
            ctx.info.name
        )));
    }
    let host = pixels as u64 * host_bytes_per_pixel(flags);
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

/// One band: its first pixel, its length, and its film buffer.
pub struct FilmBand {
    pub start: u32,
    pub len: u32,
    pub film: Buffer,
}

/// The film read back, one list per section kind (sums; `None` where the flags leave it out).
pub struct FilmSums {
    /// XYZ sums and the sample count.
    pub xyz: Vec<[f32; 4]>,
    pub stokes: Option<Vec<[f32; 4]>>,
    /// Second moments, albedo and geometry sums (film::aov).
    pub aov: Option<Vec<AovTexel>>,
}

pub struct FilmBands {
    pub bands: Vec<FilmBand>,
    flags: u32,
}

impl FilmBands {
    /// Zeroed film buffers for `pixels` pixels in bands of at most `max_band` pixels (default:
    /// the device limit), with the texel sections `flags` enable. `what` names the setting that
    /// chose the size, for the error.
    pub fn new(ctx: &Context, pixels: u32, flags: u32, max_band: Option<u32>, what: &str) -> Result<Self, GpuError> {
        let max_band = max_band
            .unwrap_or_else(|| max_band_pixels(ctx, flags))
            .min(max_band_pixels(ctx, flags));
        let mut bands = Vec::new();
        let total = pixels as u64 * texel_bytes(flags);
        for (start, len) in band_ranges(pixels, max_band) {
            let film = Buffer::storage(ctx, "film", len as u64 * texel_bytes(flags)).map_err(|e| {
                GpuError(format!(
                    "{what}: the film needs {:.1} MiB of device memory in all, and {e}",
                    total as f64 / (1u64 << 20) as f64
                ))
            })?;
            bands.push(FilmBand { start, len, film });
        }
        ctx.run(|cb| {
            for b in &bands {
                b.film.cmd_fill(ctx, cb, 0);
            }
        })?;
        Ok(FilmBands { bands, flags })
    }

    /// The band holding `pixel`.
    pub fn index_of(&self, pixel: u32) -> usize {
        self.bands.partition_point(|b| b.start + b.len <= pixel)
    }

    /// Offsets of the XYZ, Stokes and first AOV section in a texel.
    fn offsets(&self) -> (usize, Option<usize>, Option<usize>) {
        let at = |name| layout::film_section_offset(self.flags, name).map(|o| o as usize);
        (at("FILM_XYZ").unwrap_or(0), at("FILM_STOKES_SUM"), at("FILM_MOMENT2"))
    }

    /// The whole image's film sums.
    pub fn read(&self, ctx: &Context) -> Result<FilmSums, GpuError> {
        let stride = layout::film_stride(self.flags) as usize;
        let (xyz_at, stokes_at, aov_at) = self.offsets();
        let mut sums = FilmSums {
            xyz: Vec::new(),
            stokes: stokes_at.map(|_| Vec::new()),
            aov: aov_at.map(|_| Vec::new()),
        };
        for b in &self.bands {
            let texels: Vec<[f32; 4]> = b.film.read_as(ctx, b.len as usize * stride)?;
            for t in texels.chunks_exact(stride) {
                sums.xyz.push(t[xyz_at]);
                if let (Some(s), Some(o)) = (sums.stokes.as_mut(), stokes_at) {
                    s.push(t[o]);
                }
                if let (Some(a), Some(o)) = (sums.aov.as_mut(), aov_at) {
                    a.push([t[o], t[o + 1], t[o + 2]]);
                }
            }
        }
        Ok(sums)
    }

    /// Uploads a checkpoint's sums (each list one entry per pixel of the image).
    pub fn upload(&self, ctx: &Context, sums: &FilmSums) -> Result<(), GpuError> {
        let stride = layout::film_stride(self.flags) as usize;
        let (xyz_at, stokes_at, aov_at) = self.offsets();
        for b in &self.bands {
            let mut texels = vec![[0f32; 4]; b.len as usize * stride];
            for (i, t) in texels.chunks_exact_mut(stride).enumerate() {
                let p = b.start as usize + i;
                t[xyz_at] = sums.xyz[p];
                if let (Some(s), Some(o)) = (&sums.stokes, stokes_at) {
                    t[o] = s[p];
                }
                if let (Some(a), Some(o)) = (&sums.aov, aov_at) {
                    t[o..o + 3].copy_from_slice(&a[p]);
                }
            }
            b.film.upload(ctx, 0, bytemuck::cast_slice(&texels))?;
        }
        Ok(())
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
