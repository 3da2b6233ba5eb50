//! The profiling harness's reports: per-stage GPU time per bounce (timestamp queries), queue
//! sizes per bounce, throughput and buffer memory, as a terminal table and as JSON.

use crate::render::RenderResult;
use crate::scene::Scene;
use crate::wavefront::{stage_index, STAGES, STAGE_COUNT};
use std::fmt::Write as _;
use std::path::Path;

pub struct Profile {
    pub scene: String,
    pub device: String,
    pub width: u32,
    pub height: u32,
    pub spp: u32,
    pub seconds: f64,
    pub samples_per_s: f64,
    pub rays_per_s: f64,
    pub wave_size: u32,
    /// [bounce][stage] milliseconds (wavefront::STAGES order).
    pub stage_ms: Vec<[f64; STAGE_COUNT]>,
    /// [bounce][rays in, hits, shadow, solve, rays out], summed over the run.
    pub queues: Vec<[u64; 5]>,
    pub memory: Vec<(String, u64)>,
    pub bvh_build_s: f64,
    /// Wall milliseconds of each complete pass (frame of one sample per pixel).
    pub pass_ms: Vec<f64>,
}

impl Profile {
    pub fn from_result(r: &RenderResult, scene: &Path) -> Self {
        let bounces = r.max_depth as usize + 1;
        let mut stage_ms = vec![[0.0; STAGE_COUNT]; bounces];
        for (label, ms) in &r.stage_ms {
            if let Some((stage, b)) = label.split_once('@') {
                if let (Some(si), Ok(b)) = (stage_index(stage), b.parse::<usize>()) {
                    if b < bounces {
                        stage_ms[b][si] += ms;
                    }
                }
            }
        }
        let s = r.elapsed.as_secs_f64().max(1e-9);
        let mut memory: Vec<(String, u64)> = r.memory_by_stage.iter().map(|(n, b)| (n.to_string(), *b)).collect();
        memory.push(("scene".into(), r.scene_memory));
        memory.push(("film".into(), r.width as u64 * r.height as u64 * 16));
        Profile {
            scene: scene.display().to_string(),
            device: r.device.clone(),
            width: r.width,
            height: r.height,
            spp: r.passes,
            seconds: s,
            samples_per_s: r.total_samples() as f64 / s,
            rays_per_s: r.total_rays() as f64 / s,
            wave_size: r.wave_size,
            stage_ms,
            queues: r.queue_stats.clone(),
            memory,
            bvh_build_s: r.bvh_build_time.as_secs_f64(),
            pass_ms: r.pass_seconds.iter().map(|s| s * 1e3).collect(),
        }
    }

    /// Total GPU milliseconds per stage over all bounces.
    pub fn stage_totals(&self) -> [f64; STAGE_COUNT] {
        let mut t = [0.0; STAGE_COUNT];
        for b in &self.stage_ms {
            for (ti, bi) in t.iter_mut().zip(b) {
                *ti += bi;
            }
        }
        t
    }

    /// Solve-stage GPU time per connection at bounce `b` (µs): the solve's cost against path
    /// depth (its walk is O(depth)).
    pub fn solve_us_per_connection(&self, b: usize) -> f64 {
        let n = self.queues.get(b).map_or(0, |q| q[3]);
        if n == 0 {
            return 0.0;
        }
        let solve = stage_index("solve").unwrap_or(0);
        self.stage_ms.get(b).map_or(0.0, |r| r[solve]) * 1e3 / n as f64
    }

    pub fn table(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "profile of {} on {} ({}x{}, {} spp, wave {})",
            self.scene, self.device, self.width, self.height, self.spp, self.wave_size
        );
        let _ = writeln!(s, "\nGPU time per stage and bounce (ms, summed over waves):");
        let _ = write!(s, "{:>6}", "bounce");
        for l in STAGES.map(|st| st.label) {
            let _ = write!(s, " {l:>11}");
        }
        let _ = writeln!(
            s,
            " | {:>10} {:>10} {:>10} {:>10} {:>10} | {:>13}",
            "rays in", "hits", "shadow", "solve", "rays out", "solve µs/conn"
        );
        for (b, row) in self.stage_ms.iter().enumerate() {
            let _ = write!(s, "{b:>6}");
            for v in row {
                let _ = write!(s, " {v:>11.3}");
            }
            let q = self.queues.get(b).copied().unwrap_or_default();
            let _ = writeln!(
                s,
                " | {:>10} {:>10} {:>10} {:>10} {:>10} | {:>13.3}",
                q[0],
                q[1],
                q[2],
                q[3],
                q[4],
                self.solve_us_per_connection(b)
            );
        }
        let _ = writeln!(
            s,
            "(the solve at bounce b walks b vertices for emitter hits and escapes, b + 1 for NEE connections)"
        );
        let totals = self.stage_totals();
        let all: f64 = totals.iter().sum::<f64>().max(1e-12);
        let _ = write!(s, "{:>6}", "total");
        for v in totals {
            let _ = write!(s, " {v:>11.3}");
        }
        let _ = writeln!(s);
        let _ = write!(s, "{:>6}", "share");
        for v in totals {
            let _ = write!(s, " {:>10.1}%", 100.0 * v / all);
        }
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "\nthroughput: {:.3} Msamples/s, {:.3} Mrays/s ({:.2} s wall)",
            self.samples_per_s * 1e-6,
            self.rays_per_s * 1e-6,
            self.seconds
        );
        let _ = writeln!(s, "BVH build: {:.3} s", self.bvh_build_s);
        let _ = writeln!(s, "buffer memory:");
        for (n, b) in &self.memory {
            let _ = writeln!(s, "  {n:<14} {:>10.2} MiB", *b as f64 / (1u64 << 20) as f64);
        }
        s
    }

    pub fn json(&self) -> String {
        let stages: Vec<serde_json::Value> = self
            .stage_ms
            .iter()
            .enumerate()
            .map(|(b, row)| {
                let mut m = serde_json::Map::new();
                m.insert("bounce".into(), b.into());
                for (st, ms) in STAGES.iter().zip(row) {
                    m.insert(format!("{}_ms", st.label), (*ms).into());
                }
                let q = self.queues.get(b).copied().unwrap_or_default();
                m.insert("rays_in".into(), q[0].into());
                m.insert("hits".into(), q[1].into());
                m.insert("shadow_rays".into(), q[2].into());
                m.insert("solve_connections".into(), q[3].into());
                m.insert("rays_out".into(), q[4].into());
                m.insert("solve_us_per_connection".into(), self.solve_us_per_connection(b).into());
                serde_json::Value::Object(m)
            })
            .collect();
        let v = serde_json::json!({
            "scene": self.scene,
            "device": self.device,
            "width": self.width,
            "height": self.height,
            "spp": self.spp,
            "wave_size": self.wave_size,
            "seconds": self.seconds,
            "samples_per_s": self.samples_per_s,
            "rays_per_s": self.rays_per_s,
            "bvh_build_s": self.bvh_build_s,
            "pass_ms": self.pass_ms,
            "bounces": stages,
            "memory_bytes": self.memory.iter().map(|(n, b)| (n.clone(), serde_json::Value::from(*b))).collect::<serde_json::Map<_, _>>(),
        });
        serde_json::to_string_pretty(&v).unwrap_or_default()
    }
}

/// What `glint info SCENE` prints: the scene's contents and the models it needs.
pub fn describe_scene(s: &Scene, opts: &crate::render::RenderOptions) -> String {
    let mut o = String::new();
    let emissive = s.materials.iter().filter(|m| m.emission.is_some()).count();
    let _ = writeln!(o, "scene {}", s.source.display());
    let _ = writeln!(
        o,
        "  camera: {}x{}, fov {:.1}°",
        s.camera.width,
        s.camera.height,
        s.camera.fov_y.to_degrees()
    );
    let _ = writeln!(
        o,
        "  geometry: {} triangles, {} vertices",
        s.mesh.indices.len(),
        s.mesh.positions.len()
    );
    let _ = writeln!(o, "  materials: {} ({} emissive)", s.materials.len(), emissive);
    for m in &s.materials {
        let kind = m.kind.model().summary();
        let emission = if m.emission.is_some() { " + emission" } else { "" };
        let _ = writeln!(o, "    {}: {kind}{emission}", m.name);
    }
    let _ = writeln!(
        o,
        "  lights: {} distant, {} point/spot, environment: {}",
        s.distant_lights.len(),
        s.point_lights.len(),
        if s.environment.is_some() { "constant" } else { "none" }
    );
    let models = crate::render::models::plan(s, opts);
    for line in crate::render::models::describe(&models).lines() {
        let _ = writeln!(o, "  {line}");
    }
    o
}
