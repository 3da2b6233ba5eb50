//! glint against a reference renderer's EXR, per image region: the reference carries each
//! layer's mean and the per-pixel variance of that mean (`var.NAME`, tools/mitsuba_reference.py
//! and tools/mitsuba_xml_reference.py); glint's own spread comes from independent passes. Each
//! region and layer is a two-sample z-test.
use std::collections::HashMap;
use std::path::Path;

/// A pixel rectangle: rows y0..y1, columns x0..x1.
#[derive(Clone, Copy, Debug)]
pub struct Rect {
    pub y0: u32,
    pub y1: u32,
    pub x0: u32,
    pub x1: u32,
}

pub const fn rect(y0: u32, y1: u32, x0: u32, x1: u32) -> Rect {
    Rect { y0, y1, x0, x1 }
}

impl Rect {
    fn pixels(&self) -> f64 {
        ((self.y1 - self.y0) * (self.x1 - self.x0)) as f64
    }
    /// The mean of `img` (row-major, `width` wide) over the rectangle.
    pub fn mean(&self, img: &[f64], width: u32) -> f64 {
        let mut s = 0.0;
        for y in self.y0..self.y1 {
            for x in self.x0..self.x1 {
                s += img[(y * width + x) as usize];
            }
        }
        s / self.pixels()
    }
}

/// The reference image's layers.
pub struct Reference {
    pub width: u32,
    pub height: u32,
    layers: HashMap<String, Vec<f64>>,
}

impl Reference {
    pub fn load(path: &Path) -> Reference {
        let (w, h, channels) =
            glint::film::read_exr_channels(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        Reference {
            width: w as u32,
            height: h as u32,
            layers: channels
                .into_iter()
                .map(|(n, v)| (n, v.into_iter().map(f64::from).collect()))
                .collect(),
        }
    }

    pub fn layer(&self, name: &str) -> &[f64] {
        self.layers.get(name).unwrap_or_else(|| {
            let mut names: Vec<_> = self.layers.keys().collect();
            names.sort();
            panic!("the reference has no layer {name}: {names:?}")
        })
    }
}

/// One glint pass: layer name → per-pixel values.
pub type Pass = HashMap<&'static str, Vec<f64>>;

/// A glint render's linear sRGB (R, G, B) and, when it has them, its Stokes layers (S0..S3).
pub fn pass_layers(r: &glint::render::RenderResult) -> Pass {
    let mut p = Pass::new();
    let rgb = r.linear_srgb();
    for (c, name) in ["R", "G", "B"].into_iter().enumerate() {
        p.insert(name, rgb.iter().map(|v| v[c] as f64).collect());
    }
    if let Some(st) = &r.stokes {
        for (k, name) in ["S0", "S1", "S2", "S3"].into_iter().enumerate() {
            p.insert(name, st.iter().map(|v| v[k] as f64).collect());
        }
    }
    p
}

/// One region and layer's comparison.
pub struct Cell {
    pub region: &'static str,
    pub layer: &'static str,
    pub glint: f64,
    pub glint_sem: f64,
    pub reference: f64,
    pub reference_sem: f64,
    /// (glint − reference) / the combined standard error (0 where both are exact and equal).
    pub z: f64,
}

impl Cell {
    pub fn rel(&self) -> f64 {
        self.glint / self.reference - 1.0
    }
}

/// Every region × layer cell, glint's mean and standard error from the passes' spread.
pub fn compare(
    reference: &Reference,
    passes: &[Pass],
    regions: &[(&'static str, Rect)],
    layers: &[&'static str],
) -> Vec<Cell> {
    let n = passes.len() as f64;
    let w = reference.width;
    let mut cells = Vec::new();
    for &(region, r) in regions {
        for &layer in layers {
            let vals: Vec<f64> = passes.iter().map(|p| r.mean(&p[layer], w)).collect();
            let g = vals.iter().sum::<f64>() / n;
            let gvar = vals.iter().map(|v| (v - g).powi(2)).sum::<f64>() / ((n - 1.0) * n);
            let m = r.mean(reference.layer(layer), w);
            let mvar = r.mean(reference.layer(&format!("var.{layer}")), w) / r.pixels();
            let se = (gvar + mvar).sqrt();
            let z = if se > 0.0 {
                (g - m) / se
            } else if (g - m).abs() < 1e-9 {
                0.0
            } else {
                f64::INFINITY
            };
            cells.push(Cell {
                region,
                layer,
                glint: g,
                glint_sem: gvar.sqrt(),
                reference: m,
                reference_sem: mvar.sqrt(),
                z,
            });
        }
    }
    cells
}

/// The two-sided |z| bound of one of `tests` tests at a family-wise `significance`
/// (Šidák), by bisection on erfc.
pub fn z_bound(significance: f64, tests: usize) -> f64 {
    let alpha = super::chi_square::sidak(significance, tests);
    let (mut lo, mut hi) = (0.0f64, 10.0f64);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        // P(|Z| > z) = erfc(z/√2).
        if super::erfc(mid / std::f64::consts::SQRT_2) > alpha {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The cells as a table.
pub fn report(cells: &[Cell]) -> String {
    cells
        .iter()
        .map(|c| {
            format!(
                "{:>14} {:>2}: glint {:.5} ± {:.5}  reference {:.5} ± {:.5}  z {:+.2}  rel {:+.2}%\n",
                c.region,
                c.layer,
                c.glint,
                c.glint_sem,
                c.reference,
                c.reference_sem,
                c.z,
                100.0 * c.rel()
            )
        })
        .collect()
}
