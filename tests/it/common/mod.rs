//! Shared helpers of the integration tests: a validated lavapipe context.
#![allow(dead_code)]

pub mod chi_square;
pub mod cross_renderer;
pub mod hs_reference;
pub mod kernel;
pub mod oracle_values;

use glint::gpu::{Context, DeviceSelector};
use std::cell::OnceCell;
use std::sync::{Mutex, OnceLock};

/// The suite's shared contexts, with the validation layer on (tests always validate): one per
/// test thread (up to [`MAX_CONTEXTS`]), each test on the one with the fewest running tests.
/// A context's pipelines are created once for all the tests that use it, which on lavapipe
/// saves seconds per kernel and test; separate devices give separate queues, so that lavapipe,
/// which compiles a kernel's machine code on the queue's thread at its first dispatch, compiles
/// and runs one test's kernels while another's compile (one shared queue kept one core idle
/// for most of a cold run). The device is the automatic choice, or GLINT_TEST_DEVICE when set.
pub fn context() -> &'static Context {
    let i = ASSIGNED.with(|a| a.get_or_init(assign_context).0);
    POOL[i].get_or_init(|| {
        let sel = std::env::var("GLINT_TEST_DEVICE")
            .map(|s| DeviceSelector::parse(&s))
            .unwrap_or_default();
        let ctx = Context::with_validation(&sel, true).expect("Vulkan context with validation");
        // A context's tests share its queue, so on a loaded 2-core machine one submission can
        // wait behind another test's for minutes: a longer limit than a render's 300 s keeps a
        // slow machine from failing every later test (a fresh CI run once saw a 100 000-ray
        // traversal pass 300 s). The CLI tests exercise the watchdog itself.
        ctx.set_watchdog(std::time::Duration::from_secs(TEST_WATCHDOG_S));
        ctx
    })
}

/// The most contexts the suite opens (its test threads beyond that share them).
pub const MAX_CONTEXTS: usize = 4;

static POOL: [OnceLock<Context>; MAX_CONTEXTS] = [const { OnceLock::new() }; MAX_CONTEXTS];
static USERS: Mutex<[usize; MAX_CONTEXTS]> = Mutex::new([0; MAX_CONTEXTS]);

/// The context a test thread uses, released when the thread (the test) ends.
struct Assigned(usize);

impl Drop for Assigned {
    fn drop(&mut self) {
        if let Ok(mut u) = USERS.lock() {
            u[self.0] -= 1;
        }
    }
}

thread_local! {
    static ASSIGNED: OnceCell<Assigned> = const { OnceCell::new() };
}

/// The context with the fewest running tests among the first `test threads` ones (libtest's
/// RUST_TEST_THREADS, else the available parallelism).
fn assign_context() -> Assigned {
    let threads = std::env::var("RUST_TEST_THREADS")
        .ok()
        .and_then(|s| s.parse::<usize>().ok())
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let n = threads.clamp(1, MAX_CONTEXTS);
    let mut u = USERS.lock().unwrap_or_else(|e| e.into_inner());
    let i = (0..n).min_by_key(|&i| u[i]).unwrap_or(0);
    u[i] += 1;
    Assigned(i)
}

/// The shared test context's watchdog, seconds.
pub const TEST_WATCHDOG_S: u64 = 1200;

/// Fails the test if the validation layer reported any error in this process.
pub fn assert_no_validation_errors() {
    let n = Context::validation_errors();
    assert_eq!(n, 0, "validation errors: {:#?}", Context::validation_messages());
}

use glint::render::{render, Hooks, RenderOptions, RenderResult};
use glint::scene::Scene;
use std::path::Path;

/// Loads a scene from TOML text (paths relative to the tests folder).
pub fn scene(text: &str) -> Scene {
    glint::scene::load_str(
        text,
        Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/inline.toml")),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

/// The suite's render options for `s`: the scene's own, with the general material kernels
/// unless every material is Lambertian (whose build-time kernel variant costs nothing to create).
/// The kind-specialized kernels are bit-identical to the general ones (tests/it/specialization.rs,
/// over every kind) and tests/it/scenes.rs renders every shipped scene with them; but lavapipe
/// takes 3–8 s per kernel to create each specialized pipeline (the suite's scenes would need
/// about 40 distinct ones), while the general pair is created once per test process. Long
/// renders set `general_kernels = false`: there the specialized kernels' speed (about 4× on
/// the Mitsuba comparison: 87 s against 352 s) outweighs creating them.
pub fn options(s: &Scene) -> RenderOptions {
    let mut o = RenderOptions::from_scene(s);
    o.general_kernels = !s
        .materials
        .iter()
        .all(|m| matches!(m.kind, glint::scene::MaterialKind::Lambertian(_)));
    o
}

/// Renders with the given spp, max depth and seed.
pub fn render_scene(ctx: &glint::gpu::Context, s: &Scene, spp: u32, max_depth: u32, seed: u64) -> RenderResult {
    let mut o = options(s);
    o.spp = spp;
    o.max_depth = max_depth;
    o.seed = seed;
    render(ctx, s, &o, Hooks::default()).expect("render")
}

/// Renders the scene `text` in `mode` with the given spp, max depth and seed, and checks that
/// no sample was dropped.
pub fn render_text(text: &str, mode: glint::scene::RenderMode, spp: u32, max_depth: u32, seed: u64) -> RenderResult {
    render_text_with(text, mode, spp, max_depth, seed, |_| {})
}

/// `render_text` with further options set by `adjust`.
pub fn render_text_with(
    text: &str,
    mode: glint::scene::RenderMode,
    spp: u32,
    max_depth: u32,
    seed: u64,
    adjust: impl FnOnce(&mut RenderOptions),
) -> RenderResult {
    let ctx = context();
    let s = scene(text);
    let mut o = options(&s);
    o.spp = spp;
    o.max_depth = max_depth;
    o.seed = seed;
    o.mode = mode;
    adjust(&mut o);
    let r = render(&ctx, &s, &o, Hooks::default()).expect("render");
    assert_eq!(r.dropped_samples, 0);
    r
}

/// f64 Fresnel power reflectances (R_s, R_p) of a dielectric interface at cos θ_i, relative
/// index η = η_t/η_i; (1, 1) under TIR.
pub fn fresnel_sp(ci: f64, eta: f64) -> (f64, f64) {
    let st2 = (1.0 - ci * ci) / (eta * eta);
    if st2 >= 1.0 {
        return (1.0, 1.0);
    }
    let ct = (1.0 - st2).sqrt();
    let rs = (ci - eta * ct) / (ci + eta * ct);
    let rp = (eta * ci - ct) / (eta * ci + ct);
    (rs * rs, rp * rp)
}

/// f64 unpolarized Fresnel reflectance ½(R_s + R_p) at cos θ_i, η = η_t/η_i; 1 under TIR.
pub fn fresnel_unpolarized(ci: f64, eta: f64) -> f64 {
    let (rs, rp) = fresnel_sp(ci, eta);
    0.5 * (rs + rp)
}

/// Mean and standard error of the mean of block means: the image is cut into `blocks`×`blocks`
/// regions; returns (mean, sem) per region, with the sem from the pixel spread in the region.
pub fn region_stats(r: &RenderResult, channel: usize, blocks: u32) -> Vec<(f64, f64)> {
    let (w, h) = (r.width, r.height);
    let mut out = Vec::new();
    for by in 0..blocks {
        for bx in 0..blocks {
            let mut v = Vec::new();
            for y in by * h / blocks..(by + 1) * h / blocks {
                for x in bx * w / blocks..(bx + 1) * w / blocks {
                    v.push(r.xyz[(y * w + x) as usize][channel] as f64);
                }
            }
            let n = v.len() as f64;
            let mean = v.iter().sum::<f64>() / n;
            let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0);
            out.push((mean, (var / n).sqrt()));
        }
    }
    out
}

/// TOML of a white-furnace scene: an albedo-1 Lambertian unit sphere ("white", icosphere
/// level `subdivisions`) seen from z = 3 with vertical field of view `fov` degrees, inside a
/// constant environment of radiance 1 with spectrum `spectrum`.
pub fn furnace_sphere_toml(resolution: u32, fov: f32, subdivisions: u32, spectrum: &str) -> String {
    format!(
        r#"
        [camera]
        position = [0, 0, 3]
        look_at = [0, 0, 0]
        fov = {fov}
        resolution = [{resolution}, {resolution}]
        [[material]]
        name = "white"
        type = "lambertian"
        albedo = 1.0
        [[shape]]
        type = "sphere"
        radius = 1.0
        subdivisions = {subdivisions}
        material = "white"
        [[light]]
        type = "environment"
        radiance = 1.0
        spectrum = "{spectrum}"
        "#
    )
}

/// A normally incident 0.5° sun of unit irradiance and an equal-energy spectrum (light from
/// +z toward −z), as a `[[light]]` block.
pub const SUN_E: &str = r#"
        [[light]]
        type = "distant"
        direction = [0.0, 0.0, -1.0]
        angular_diameter = 0.5
        irradiance = 1.0
        spectrum = "E"
"#;

/// The image's mean CIE XYZ, in f64.
pub fn mean_xyz(r: &RenderResult) -> [f64; 3] {
    let mut m = [0.0; 3];
    for p in &r.xyz {
        for k in 0..3 {
            m[k] += p[k] as f64 / r.xyz.len() as f64;
        }
    }
    m
}

/// Asserts that image means `a` and `b` (CIE XYZ) agree within `rel` of `b` per channel, each
/// of `b`'s channels above `floor` (so the comparison is not of near-zeros).
pub fn assert_means_agree(a: [f64; 3], b: [f64; 3], rel: f64, floor: f64, what: &str) {
    for k in 0..3 {
        assert!(
            b[k] > floor && (a[k] - b[k]).abs() <= rel * b[k],
            "{what}: XYZ[{k}] {} vs {}",
            a[k],
            b[k]
        );
    }
}

// The library's unit-test TempDir, compiled into this crate too (one source for both).
#[path = "../../../src/test_dir.rs"]
mod test_dir;
pub(crate) use test_dir::TempDir;

/// How a merged render compares with the single render of the same samples.
pub struct MergeComparison {
    pub identical: usize,
    pub values: usize,
    pub worst_abs: f32,
    pub worst_rel: f32,
}

/// Compares every layer of the EXRs `single` and `merged` value by value and asserts each is
/// within `rel` of its scale: its own magnitude, the pixel's largest |R|, |G|, |B| for the sRGB
/// layers (linear combinations of XYZ, one may cancel to ~0), its S₀ for Stokes layers.
pub fn compare_merged(single: &Path, merged: &Path, rel: f32) -> MergeComparison {
    let channels = |p: &Path| glint::film::read_exr_channels(p).unwrap().2;
    let (s, m) = (channels(single), channels(merged));
    let layer = |name: &str| s.iter().find(|(n, _)| n == name).map(|(_, v)| v);
    let rgb: Vec<&Vec<f32>> = ["R", "G", "B"].iter().filter_map(|n| layer(n)).collect();
    let s0 = layer("stokes.S0");
    let mut c = MergeComparison {
        identical: 0,
        values: 0,
        worst_abs: 0.0,
        worst_rel: 0.0,
    };
    for (name, sv) in &s {
        let mv = &m
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("{name} missing"))
            .1;
        for (i, (x, y)) in sv.iter().zip(mv).enumerate() {
            let scale = if ["R", "G", "B"].contains(&name.as_str()) {
                rgb.iter().map(|v| v[i].abs()).fold(0.0, f32::max)
            } else if let (true, Some(s0)) = (name.starts_with("stokes"), s0) {
                s0[i].abs().max(x.abs())
            } else {
                x.abs()
            };
            assert!(
                (x - y).abs() <= rel * scale + 1e-9,
                "{name}[{i}]: single {x}, merged {y}"
            );
            c.worst_abs = c.worst_abs.max((x - y).abs());
            if scale > 0.0 {
                c.worst_rel = c.worst_rel.max((x - y).abs() / scale);
            }
            c.identical += usize::from(x.to_bits() == y.to_bits());
            c.values += 1;
        }
    }
    c
}

/// A glTF document of one 2 m quad (±1 m in x and y, normal +z, TEXCOORD_0 u = (x + 1)/2 and
/// v = (1 − y)/2, glTF's v down the image; mesh 0, whose primitive uses material 0), its buffer
/// written to `dir/quad.bin`; the caller adds materials, cameras, nodes and scenes.
pub fn gltf_quad(dir: &Path) -> serde_json::Value {
    let mut bin = Vec::new();
    for p in [
        [-1.0f32, -1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
    ] {
        p.iter().for_each(|x| bin.extend(x.to_le_bytes()));
    }
    for uv in [[0.0f32, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]] {
        uv.iter().for_each(|x| bin.extend(x.to_le_bytes()));
    }
    for i in [0u16, 1, 2, 0, 2, 3] {
        bin.extend(i.to_le_bytes());
    }
    std::fs::write(dir.join("quad.bin"), &bin).unwrap();
    serde_json::json!({
        "asset": { "version": "2.0" },
        "buffers": [{ "byteLength": bin.len(), "uri": "quad.bin" }],
        "bufferViews": [
            { "buffer": 0, "byteLength": 48 },
            { "buffer": 0, "byteOffset": 48, "byteLength": 32 },
            { "buffer": 0, "byteOffset": 80, "byteLength": 12 }
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, -1, 0], "max": [1, 1, 0] },
            { "bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2" },
            { "bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR" }
        ],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0, "TEXCOORD_0": 1 }, "indices": 2, "material": 0 }] }]
    })
}

/// erfc(x) in f64: erf's positive series e^{−x²} Σ 2ⁿ x^{2n+1}/(2n+1)!! for |x| < 2, the
/// continued fraction beyond (both ≲ 1e-14 relative here).
pub fn erfc(x: f64) -> f64 {
    if x < 0.0 {
        return 2.0 - erfc(-x);
    }
    if x < 2.0 {
        let (mut term, mut sum, mut n) = (x, x, 0.0);
        while term > 1e-17 * sum {
            n += 1.0;
            term *= 2.0 * x * x / (2.0 * n + 1.0);
            sum += term;
        }
        return 1.0 - 2.0 / std::f64::consts::PI.sqrt() * (-x * x).exp() * sum;
    }
    // erfc = e^{−x²}/√π · 1/(x + (1/2)/(x + (2/2)/(x + (3/2)/(x + …))))
    let mut k = x;
    for n in (1..200).rev() {
        k = x + 0.5 * n as f64 / k;
    }
    (-x * x).exp() / std::f64::consts::PI.sqrt() / k
}
