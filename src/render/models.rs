//! Model selection: "model no more than a scene needs". From the scene's materials and lights
//! and the render mode, decide which kernel variants run, whether the coherence solve and
//! polarization are active, and how many wavelengths each path carries, with the reason for
//! each choice (printed by `glint info SCENE`).

use crate::gpu::Specialization;
use crate::layout::{self, SPEC_ALL, SPEC_FEATURE_COHERENCE, SPEC_FEATURE_CROSSED_GRATING};
use crate::scene::{MaterialKind, RenderMode, Scene};

/// What one render computes.
#[derive(Clone, Debug, PartialEq)]
pub struct Models {
    pub mode: RenderMode,
    /// Every material is a Lambertian depolarizer: scalar S₀ kernels.
    pub lambertian_only: bool,
    /// Bit `1 << MATERIAL_*` per material kind whose code the sample and solve kernels carry.
    pub material_kinds: u32,
    /// The solve tracks the bundle diffusivity D (otherwise its bookkeeping is compiled out).
    pub coherence_solve: bool,
    /// Some vertex can polarize light, so Stokes vectors and frames are carried.
    pub polarization: bool,
    /// Some grating is crossed: the kernels carry the 2D order loops
    /// (SPEC_FEATURE_CROSSED_GRATING).
    pub crossed_gratings: bool,
    /// The manifold NEE stage runs (smooth dielectrics and distant lights, and the scene's
    /// `[render] manifold_nee` is not false).
    pub manifold_nee: bool,
    /// Per material: (name, model used in this mode).
    pub bsdfs: Vec<(String, String)>,
    /// Per light: (description, wavelengths per path and the rule).
    pub wavelengths: Vec<(String, String)>,
    /// One line per decision, saying why.
    pub reasons: Vec<String>,
}

impl Models {
    /// The sample and solve kernels' specialization (`general`: every material kind, as the
    /// tests that compare against the general kernels ask).
    pub fn specialization(&self, general: bool) -> Specialization {
        // Required even in the general kernels: the crossed order loops double their compile time.
        let crossed = if self.crossed_gratings {
            SPEC_FEATURE_CROSSED_GRATING
        } else {
            0
        };
        if general {
            return Specialization {
                material_kinds: SPEC_ALL,
                features: SPEC_FEATURE_COHERENCE | crossed,
            };
        }
        Specialization {
            material_kinds: self.material_kinds,
            features: crossed
                | if self.coherence_solve {
                    SPEC_FEATURE_COHERENCE
                } else {
                    0
                },
        }
    }
}

/// The `type` name of each GPU material kind (`GpuMaterial::kind`, src/layout.rs MATERIAL_*).
pub const MATERIAL_KIND_NAMES: [(u32, &str); 9] = [
    (layout::MATERIAL_LAMBERTIAN, "lambertian"),
    (layout::MATERIAL_SMOOTH_DIELECTRIC, "dielectric"),
    (layout::MATERIAL_SMOOTH_CONDUCTOR, "conductor"),
    (layout::MATERIAL_ROUGH_CONDUCTOR, "rough_conductor"),
    (layout::MATERIAL_ROUGH_DIELECTRIC, "rough_dielectric"),
    (layout::MATERIAL_THIN_FILM, "thin_film"),
    (layout::MATERIAL_GRATING, "grating"),
    (layout::MATERIAL_BIREFRINGENT, "birefringent"),
    (layout::MATERIAL_COATED_ROUGH, "coated_rough"),
];

/// The material kinds whose code the kernels need for `scene`: each packed material's kind,
/// and the rough conductor with a coated rough base (a bare one takes the rough conductor's
/// branches, glsl/bsdf/bsdf.glsl `coated_or_bare`).
pub fn material_kinds(scene: &Scene) -> u32 {
    let mut bits = crate::render::gpu_scene::materials(scene)
        .iter()
        .fold(0u32, |b, m| b | 1 << m.kind);
    if bits & (1 << layout::MATERIAL_COATED_ROUGH) != 0 {
        bits |= 1 << layout::MATERIAL_ROUGH_CONDUCTOR;
    }
    bits
}

/// The names of the kinds in `bits` (MATERIAL_KIND_NAMES order).
pub fn material_kind_names(bits: u32) -> Vec<&'static str> {
    MATERIAL_KIND_NAMES
        .iter()
        .filter(|(k, _)| bits & (1 << k) != 0)
        .map(|(_, n)| *n)
        .collect()
}

/// Whether a material's lobe value depends on the bundle's coherence in `mode` (the
/// Harvey–Shack scatter lobe, also under a film, glsl/bsdf/bsdf.glsl `bsdf_coherence_sensitive`).
pub fn coherence_sensitive(kind: &MaterialKind, mode: RenderMode) -> bool {
    mode != RenderMode::RayOptics && has_harvey_shack_lobe(kind)
}

/// Whether a material's lobes need the incident bundle's D in `mode` without being
/// coherence-sensitive (glsl/bsdf/bsdf.glsl `bsdf_needs_d`): a single film's delta lobes take
/// the partially-coherent form (docs/PHYSICS.md §6.5 [D]); multilayer stacks stay coherent.
pub fn needs_bundle_d(kind: &MaterialKind, mode: RenderMode) -> bool {
    mode != RenderMode::RayOptics && matches!(kind, MaterialKind::ThinFilm { layers, .. } if layers.len() == 1)
}

/// A Harvey–Shack scatter lobe (λ-dependent shape, coherence-sensitive), bare or under a film.
fn has_harvey_shack_lobe(kind: &MaterialKind) -> bool {
    matches!(
        kind,
        MaterialKind::RoughConductor { .. } | MaterialKind::RoughDielectric { .. } | MaterialKind::CoatedRough { .. }
    )
}

fn bsdf_model(kind: &MaterialKind, mode: RenderMode) -> String {
    let rough = |what: &str| match mode {
        RenderMode::SampleSolve => {
            format!("Harvey–Shack rough {what} (V4), coherent sampling, partially-coherent solve")
        }
        RenderMode::Coherent => format!("Harvey–Shack rough {what} (V4), coherent"),
        RenderMode::PcSampling => {
            format!("Harvey–Shack rough {what} (V4), partially coherent under the global bound (sampled and evaluated)")
        }
        RenderMode::RayOptics => {
            format!("Beckmann microfacet {what} (classical counterpart of the Harvey–Shack surface)")
        }
    };
    match kind {
        MaterialKind::Lambertian { .. } => "Lambertian depolarizer".into(),
        MaterialKind::SmoothDielectric { ior } => format!(
            "smooth dielectric (Fresnel Mueller{})",
            if ior.dispersive { ", dispersive" } else { "" }
        ),
        MaterialKind::SmoothConductor { .. } => "smooth conductor (Fresnel Mueller)".into(),
        MaterialKind::RoughConductor { .. } => rough("conductor"),
        MaterialKind::RoughDielectric { .. } => rough("dielectric"),
        MaterialKind::CoatedRough {
            layers,
            thickness_noise,
            thickness_texture,
            ..
        } => {
            let noise = thickness_variation(thickness_noise.is_some(), thickness_texture.is_some());
            match mode {
                RenderMode::RayOptics => format!(
                    "film of {} layers (incoherent, delta top reflection) over a Beckmann microfacet conductor seen \
                     through the film{noise}",
                    layers.len()
                ),
                _ => format!(
                    "film of {} layers over a rough conductor: transfer-matrix specular (Debye–Waller base amplitude), \
                     {} seen through the film{noise}",
                    layers.len(),
                    rough("conductor")
                ),
            }
        }
        MaterialKind::Grating { grating, .. } => {
            let base = match (grating.transmissive, grating.coating.is_some()) {
                (true, false) => "smooth dielectric interface",
                (true, true) => "smooth dielectric interface under its coat",
                (false, true) => "mirror of the grating's base under its coat",
                (false, false) => "mirror of the grating's base",
            };
            if mode == RenderMode::RayOptics {
                return format!("flat {base} (classical: no diffraction orders)");
            }
            let kind = if grating.transmissive {
                "transmission"
            } else {
                "reflective"
            };
            let axes = if grating.crossed.is_some() { "crossed (2D) " } else { "" };
            let second = match &grating.crossed {
                Some(c) => format!(" × {} µm", c.period_um),
                None => String::new(),
            };
            let coat = if grating.coating.is_some() {
                " under a smooth dielectric coat (Fresnel in and out, orders in the medium, TIR-trapped orders \
                 dropped)"
            } else {
                ""
            };
            let orders = if mode == RenderMode::PcSampling {
                "Gaussian-widened (the global coherence bound)"
            } else {
                "delta"
            };
            format!(
                "{kind} {axes}{:?} grating, period {} µm{second}{coat}: {orders} diffraction orders (scalar thin \
                 phase screen), orders other than (0, 0) dispersive",
                grating.profile, grating.period_um
            )
        }
        MaterialKind::Birefringent { slab, .. } => format!(
            "birefringent slab, {} µm: Fresnel interfaces around a linear retarder (δ ∝ 1/λ, all internal \
             reflections summed incoherently), delta lobes; the same in every mode",
            slab.thickness_um
        ),
        MaterialKind::ThinFilm {
            layers,
            free_standing,
            thickness_noise,
            thickness_texture,
            ..
        } => {
            let noise = thickness_variation(thickness_noise.is_some(), thickness_texture.is_some());
            let what = if *free_standing {
                "free-standing film"
            } else {
                "film stack on a substrate"
            };
            match mode {
                RenderMode::RayOptics => {
                    format!("{what} of {} layers, incoherent (intensities add){noise}", layers.len())
                }
                RenderMode::SampleSolve if layers.len() == 1 => format!(
                    "{what} of 1 layer, coherent transfer matrix in the sample stage, partially-coherent single film \
                     in the solve (internal orders, μ₁ from the bundle's D){noise}"
                ),
                RenderMode::PcSampling if layers.len() == 1 => format!(
                    "{what} of 1 layer, partially-coherent single film under the global coherence bound in the \
                     solve{noise}"
                ),
                _ => format!(
                    "{what} of {} layers, coherent transfer matrix (Airy recursion, Mueller){noise}",
                    layers.len()
                ),
            }
        }
    }
}

pub fn choose(scene: &Scene, mode: RenderMode) -> Models {
    let mut reasons = Vec::new();
    let lambertian_only = scene
        .materials
        .iter()
        .all(|m| matches!(m.kind, MaterialKind::Lambertian { .. }));
    let polarization = !lambertian_only;
    if lambertian_only {
        reasons.push(
            "polarization off: every material is a Lambertian depolarizer, so S stays (S₀, 0, 0, 0) and the \
             kernels transport the scalar S₀"
                .into(),
        );
    } else {
        reasons.push("polarization on: Fresnel interfaces polarize light (Stokes vectors, Mueller matrices)".into());
    }
    let retarders: Vec<&str> = scene
        .materials
        .iter()
        .filter(|m| matches!(m.kind, MaterialKind::Birefringent { .. }))
        .map(|m| m.name.as_str())
        .collect();
    if !retarders.is_empty() {
        reasons.push(format!(
            "{} retard (birefringent slabs): polarization is carried in every mode, ray-optics included \
             (classical polarization optics), with four wavelengths (δ ∝ 1/λ; the plate does not deviate rays)",
            retarders.join(", ")
        ));
    }
    let sensitive: Vec<&str> = scene
        .materials
        .iter()
        .filter(|m| coherence_sensitive(&m.kind, mode))
        .map(|m| m.name.as_str())
        .collect();
    let films: Vec<&str> = scene
        .materials
        .iter()
        .filter(|m| needs_bundle_d(&m.kind, mode))
        .map(|m| m.name.as_str())
        .collect();
    let coherence_solve = mode == RenderMode::SampleSolve && !(sensitive.is_empty() && films.is_empty());
    match mode {
        RenderMode::SampleSolve if coherence_solve => {
            let mut all = sensitive.clone();
            all.extend(films.iter().filter(|f| !sensitive.contains(f)));
            reasons.push(format!(
                "coherence solve on: the lobes of {} depend on the bundle's coherence; D is tracked only on paths \
                 through them",
                all.join(", ")
            ))
        }
        RenderMode::SampleSolve => reasons.push(
            "coherence solve off: no material's lobe depends on coherence (Lambertian, smooth and specular lobes \
             do not), so the solve skips the D bookkeeping"
                .into(),
        ),
        RenderMode::Coherent => {
            reasons.push("coherence solve off: coherent mode transports perfectly coherent generalized rays".into())
        }
        RenderMode::PcSampling => reasons.push(
            "coherence solve off: pc-sampling evaluates every lobe under the global coherence bound instead".into(),
        ),
        RenderMode::RayOptics => reasons.push("coherence solve off: ray-optics uses classical BSDFs".into()),
    }
    let manifold_applies = crate::render::gpu_scene::manifold_applies(scene);
    let manifold_nee = manifold_applies && scene.render.manifold_nee.unwrap_or(true);
    if manifold_applies {
        reasons.push(if manifold_nee {
            "manifold NEE on: distant lights reach non-delta surfaces through the smooth dielectrics \
             (the manifold_nee stage runs; docs/manifold-nee.md)"
                .into()
        } else {
            "manifold NEE off ([render] manifold_nee = false): light through the smooth dielectrics is \
             left to BSDF sampling"
                .into()
        });
    }
    let dispersive: Vec<&str> = scene
        .materials
        .iter()
        .filter(|m| match &m.kind {
            MaterialKind::SmoothDielectric { ior } => ior.dispersive,
            MaterialKind::Grating { .. } => mode != RenderMode::RayOptics,
            MaterialKind::ThinFilm {
                substrate,
                free_standing,
                ..
            } => substrate.dispersive && !free_standing && !scene.absorbs(substrate),
            _ => false,
        })
        .map(|m| m.name.as_str())
        .collect();
    let lambda_lobes: Vec<&str> = scene
        .materials
        .iter()
        .filter(|m| mode != RenderMode::RayOptics && has_harvey_shack_lobe(&m.kind))
        .map(|m| m.name.as_str())
        .collect();
    let bsdfs = scene
        .materials
        .iter()
        .map(|m| (m.name.clone(), bsdf_model(&m.kind, mode)))
        .collect();
    let one = matches!(mode, RenderMode::Coherent | RenderMode::PcSampling);
    let rule = |emission_sampled: bool| -> String {
        if one {
            return "1 (λ₀: one generalized ray has one wavelength in this mode)".into();
        }
        let mut r = if emission_sampled {
            "4 (λ₀ + 3 drawn from the line emission spectrum, stratified, balance heuristic)".to_string()
        } else {
            "4 (λ₀ + 3 by the rotation rule)".to_string()
        };
        if !lambda_lobes.is_empty() {
            r.push_str(&format!(
                "; through {} (λ-dependent Harvey–Shack lobe): 4 by the rotation rule with hero-wavelength MIS",
                lambda_lobes.join(", ")
            ));
        }
        if !dispersive.is_empty() {
            r.push_str(&format!(
                "; λ₀ only through the dispersive deltas (refraction, diffraction orders m ≠ 0) of {}",
                dispersive.join(", ")
            ));
        }
        r
    };
    let mut wavelengths = Vec::new();
    let peaked = |spectrum: u32| crate::spectral::emission_cdf::worth_sampling(&scene.spectra[spectrum as usize].0);
    for m in &scene.materials {
        if let Some(e) = m.emission.as_ref().filter(|e| e.scale > 0.0) {
            wavelengths.push((format!("emissive material {}", m.name), rule(peaked(e.spectrum))));
        }
    }
    for (i, l) in scene.distant_lights.iter().enumerate() {
        wavelengths.push((format!("distant light {i}"), rule(peaked(l.spectrum))));
    }
    if scene.environment.is_some() {
        wavelengths.push(("environment".into(), rule(false)));
    }
    let material_kinds = material_kinds(scene);
    reasons.push(format!(
        "kernels specialized to the material kinds {}: the sample and solve pipelines carry no other kind's code",
        material_kind_names(material_kinds).join(", ")
    ));
    let crossed_gratings = scene
        .materials
        .iter()
        .any(|m| matches!(&m.kind, MaterialKind::Grating { grating, .. } if grating.crossed.is_some()));
    if crossed_gratings {
        reasons.push("crossed grating: the kernels carry the 2D order loops".into());
    }
    Models {
        mode,
        lambertian_only,
        material_kinds,
        crossed_gratings,
        manifold_nee,
        coherence_solve,
        polarization,
        bsdfs,
        wavelengths,
        reasons,
    }
}

/// The report of `glint info SCENE`.
pub fn describe(models: &Models) -> String {
    let mut s = format!("mode: {}\n", models.mode.name());
    s.push_str("materials:\n");
    for (n, m) in &models.bsdfs {
        s.push_str(&format!("  {n}: {m}\n"));
    }
    s.push_str(&format!(
        "polarization: {}\ncoherence solve: {}\n",
        if models.polarization { "on" } else { "off" },
        if models.coherence_solve { "on" } else { "off" }
    ));
    s.push_str("wavelengths per path:\n");
    for (l, w) in &models.wavelengths {
        s.push_str(&format!("  {l}: {w}\n"));
    }
    let spec = models.specialization(false);
    let manifold = if models.manifold_nee {
        ", stages_manifold_nee"
    } else {
        ""
    };
    let mut features = Vec::new();
    if spec.features & SPEC_FEATURE_COHERENCE != 0 {
        features.push("coherence");
    }
    if spec.features & SPEC_FEATURE_CROSSED_GRATING != 0 {
        features.push("crossed gratings");
    }
    let (sample, solve) = crate::wavefront::material_kernels(spec);
    s.push_str(&format!(
        "kernels: {sample}{manifold}, {solve}\nspecialization: material kinds {} (constant {:#x}); \
         features {} (constant {:#x})\nwhy:\n",
        material_kind_names(spec.material_kinds).join(", "),
        spec.material_kinds,
        if features.is_empty() {
            "none".to_string()
        } else {
            features.join(", ")
        },
        spec.features
    ));
    for r in &models.reasons {
        s.push_str(&format!("  - {r}\n"));
    }
    s
}

/// The description's note on a film's spatially varying thickness.
fn thickness_variation(noise: bool, texture: bool) -> &'static str {
    match (noise, texture) {
        (false, false) => "",
        (true, false) => ", thickness varied by procedural noise",
        (false, true) => ", thickness varied by a texture",
        (true, true) => ", thickness varied by procedural noise and a texture",
    }
}
