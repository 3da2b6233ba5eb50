//! Model selection: "model no more than a scene needs". From the scene's materials and lights
//! and the render mode, decide which kernel variants run, whether the coherence solve and
//! polarization are active, and how many wavelengths each path carries, with the reason for
//! each choice (printed by `glint info SCENE`).

use crate::gpu::Specialization;
use crate::layout::{self, SPEC_ALL, SPEC_FEATURE_COHERENCE, SPEC_FEATURE_CROSSED_GRATING};
use crate::render::RenderOptions;
use crate::scene::{
    MaterialKind, RenderMode, Scene, Traits, MATERIAL_KINDS, TRAIT_CROSSED, TRAIT_POLARIZING, TRAIT_RETARDER,
};

/// What one render computes.
#[derive(Clone, Debug, PartialEq)]
pub struct Models {
    pub mode: RenderMode,
    /// Every material is a Lambertian depolarizer: scalar S₀ kernels.
    pub lambertian_only: bool,
    /// Bit `1 << MATERIAL_*` per material kind whose code the sample and solve kernels carry.
    pub material_kinds: u32,
    /// The union of the materials' traits (`TRAIT_*`).
    pub material_traits: u32,
    /// The solve tracks the bundle diffusivity D (otherwise its bookkeeping is compiled out).
    pub coherence_solve: bool,
    /// Some vertex can polarize light, so Stokes vectors and frames are carried.
    pub polarization: bool,
    /// Some grating is crossed: the kernels carry the 2D order loops
    /// (SPEC_FEATURE_CROSSED_GRATING).
    pub crossed_gratings: bool,
    /// The manifold NEE stage runs: the scene has smooth dielectrics and distant lights, or
    /// mirror casters and lamps; `RenderOptions::manifold_nee` is on and paths are deep enough
    /// for a chain.
    pub manifold_nee: bool,
    /// The sample and solve kernels' specialization constants.
    pub specialization: Specialization,
    /// Per material: (name, model used in this mode).
    pub bsdfs: Vec<(String, String)>,
    /// Per light: (description, wavelengths per path and the rule).
    pub wavelengths: Vec<(String, String)>,
    /// One line per decision, saying why.
    pub reasons: Vec<String>,
}

impl Models {
    /// The sample and solve kernels' specialization (`general`: every material kind and trait,
    /// as the tests that compare against the general kernels ask).
    fn specialization_for(&self, general: bool) -> Specialization {
        // Required even in the general kernels: the crossed order loops double their compile time.
        let crossed = if self.crossed_gratings {
            SPEC_FEATURE_CROSSED_GRATING
        } else {
            0
        };
        if general {
            return Specialization::stage(SPEC_ALL, SPEC_FEATURE_COHERENCE | crossed, SPEC_ALL);
        }
        let coherence = if self.coherence_solve {
            SPEC_FEATURE_COHERENCE
        } else {
            0
        };
        Specialization::stage(
            self.material_kinds,
            crossed | coherence,
            (self.material_traits & layout::TRAITS_SPECIALIZED) | (layout::TRAITS_ALL & !layout::TRAITS_SPECIALIZED),
        )
    }
}

/// The material kinds whose code the kernels need for `scene` (`MaterialKind::kernel_kinds`).
pub fn material_kinds(scene: &Scene) -> u32 {
    scene.materials.iter().fold(0u32, |b, m| b | m.kind.kernel_kinds())
}

/// The names of the kinds in `bits` (registration order, src/scene/materials/mod.rs).
pub fn material_kind_names(bits: u32) -> Vec<&'static str> {
    MATERIAL_KINDS
        .iter()
        .filter(|(k, _)| bits & (1 << k) != 0)
        .map(|(_, n)| *n)
        .collect()
}

/// The plan of one render: what `render` runs and `glint info` / `glint profile` print, from
/// the scene and the options alone.
pub fn plan(scene: &Scene, opts: &RenderOptions) -> Models {
    let mode = opts.mode;
    let mut reasons = Vec::new();
    let traits: Vec<Traits> = scene.materials.iter().map(|m| m.kind.model().traits(scene)).collect();
    let named = |keep: &dyn Fn(Traits) -> bool| -> Vec<&str> {
        scene
            .materials
            .iter()
            .zip(&traits)
            .filter(|(_, t)| keep(**t))
            .map(|(m, _)| m.name.as_str())
            .collect()
    };
    let lambertian_only = scene
        .materials
        .iter()
        .all(|m| matches!(m.kind, MaterialKind::Lambertian(_)));
    let polarization = traits.iter().any(|t| t.has(TRAIT_POLARIZING));
    if lambertian_only {
        reasons.push(
            "polarization off: every material is a Lambertian depolarizer, so S stays (S₀, 0, 0, 0) and the \
             kernels transport the scalar S₀"
                .into(),
        );
    } else {
        reasons.push("polarization on: Fresnel interfaces polarize light (Stokes vectors, Mueller matrices)".into());
    }
    let retarders = named(&|t| t.has(TRAIT_RETARDER));
    if !retarders.is_empty() {
        reasons.push(format!(
            "{} retard (birefringent slabs): polarization is carried in every mode, ray-optics included \
             (classical polarization optics), with four wavelengths (δ ∝ 1/λ; the plate does not deviate rays)",
            retarders.join(", ")
        ));
    }
    let sensitive = named(&|t| t.coherence_sensitive(mode));
    let films = named(&|t| t.needs_bundle_d(mode));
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
    let manifold_applies = crate::render::gpu_scene::manifold_applies(scene, mode);
    let refractors = named(&|t| t.refraction_caster(mode)).join(", ");
    let deep_enough = opts.max_depth.clamp(1, 64) > layout::MANIFOLD_CHAIN;
    let reflection_applies = crate::render::gpu_scene::reflection_applies(scene, mode);
    // A reflection chain is one vertex: it fits from depth 2.
    let reflection = reflection_applies && opts.manifold_nee && opts.max_depth.clamp(1, 64) > 1;
    let manifold_nee = (manifold_applies && opts.manifold_nee && deep_enough) || reflection;
    // The chains' light kinds that the scene has, by name ("the emissive triangles and the
    // point lights"), with or without the distant lights.
    let emissive = crate::render::gpu_scene::has_emissive_material(scene);
    let chain_light_names = |distant: bool| {
        [
            (distant && !scene.distant_lights.is_empty(), "the distant lights"),
            (emissive, "the emissive triangles"),
            (!scene.point_lights.is_empty(), "the point lights"),
        ]
        .into_iter()
        .filter_map(|(on, name)| on.then_some(name))
        .collect::<Vec<&str>>()
        .join(" and ")
    };
    if reflection_applies {
        let mirrors = named(&|t| t.mirror_caster(mode));
        reasons.push(if reflection {
            format!(
                "manifold NEE reflections on: {} reach non-delta surfaces through one specular reflection on {} \
                 (docs/manifold-nee.md)",
                chain_light_names(false),
                mirrors.join(", ")
            )
        } else if !opts.manifold_nee {
            "manifold NEE reflections off (manifold_nee = false): lamps seen in mirrors are left to BSDF sampling"
                .into()
        } else {
            format!(
                "manifold NEE reflections off: max depth {} leaves no room for a reflection",
                opts.max_depth
            )
        });
    }
    if manifold_applies {
        reasons.push(if manifold_nee {
            format!(
                "manifold NEE on: {} reach non-delta surfaces through {refractors} \
                 (the manifold_nee stage runs; docs/manifold-nee.md)",
                chain_light_names(true)
            )
        } else if !opts.manifold_nee {
            format!("manifold NEE off (manifold_nee = false): light through {refractors} is left to BSDF sampling")
        } else {
            format!(
                "manifold NEE off: max depth {} leaves no room for a chain through {} dielectric vertices",
                opts.max_depth,
                layout::MANIFOLD_CHAIN
            )
        });
    }
    if !manifold_applies
        && crate::render::gpu_scene::has_refraction_light(scene)
        && crate::render::gpu_scene::has_caster_material(scene, mode)
    {
        reasons.push(format!(
            "manifold NEE refraction off: {refractors} are curved (smoothly shaded); light through them is left \
             to BSDF sampling (docs/manifold-nee.md \"Flat pieces only\")"
        ));
    }
    let dispersive = named(&|t| t.dispersive(mode));
    let lambda_lobes = named(&|t| t.lambda_lobe(mode));
    let bsdfs = scene
        .materials
        .iter()
        .map(|m| (m.name.clone(), m.kind.model().describe(mode)))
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
    for (i, l) in scene.point_lights.iter().enumerate() {
        let kind = if l.spot.is_some() { "spot" } else { "point" };
        wavelengths.push((format!("{kind} light {i}"), rule(peaked(l.spectrum))));
    }
    if scene.environment.is_some() {
        wavelengths.push(("environment".into(), rule(false)));
    }
    let material_kinds = material_kinds(scene);
    reasons.push(format!(
        "kernels specialized to the material kinds {}: the sample and solve pipelines carry no other kind's code",
        material_kind_names(material_kinds).join(", ")
    ));
    let crossed_gratings = traits.iter().any(|t| t.has(TRAIT_CROSSED));
    if crossed_gratings {
        reasons.push("crossed grating: the kernels carry the 2D order loops".into());
    }
    let mut models = Models {
        mode,
        lambertian_only,
        material_kinds,
        crossed_gratings,
        manifold_nee,
        material_traits: traits.iter().fold(0, |a, t| a | t.0),
        specialization: Specialization::stage(0, 0, 0),
        coherence_solve,
        polarization,
        bsdfs,
        wavelengths,
        reasons,
    };
    models.specialization = models.specialization_for(opts.general_kernels || opts.track_all_coherence);
    models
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
    let spec = models.specialization;
    let mut features = Vec::new();
    if spec.features & SPEC_FEATURE_COHERENCE != 0 {
        features.push("coherence");
    }
    if spec.features & SPEC_FEATURE_CROSSED_GRATING != 0 {
        features.push("crossed gratings");
    }
    // The stages whose kernel depends on the scene: the specialized ones and manifold NEE (the
    // BVH layout, a render option, does not enter `glint info`).
    let choice = crate::wavefront::StageChoice {
        bvh: crate::scene::bvh::BvhLayout::Cwbvh,
        spec,
        manifold: models.manifold_nee,
    };
    let kernels: Vec<String> = crate::wavefront::STAGES
        .iter()
        .zip(choice.kernel_names())
        .filter(|(st, _)| st.specialized || st.manifold_only)
        .filter_map(|(_, name)| name)
        .collect();
    s.push_str(&format!(
        "kernels: {}\nspecialization: material kinds {} (constant {:#x}); \
         features {} (constant {:#x}); traits {} (constant {:#x})\nwhy:\n",
        kernels.join(", "),
        material_kind_names(spec.material_kinds).join(", "),
        spec.material_kinds,
        if features.is_empty() {
            "none".to_string()
        } else {
            features.join(", ")
        },
        spec.features,
        if spec.traits == SPEC_ALL {
            "all".to_string()
        } else if models.material_traits == 0 {
            "none".to_string()
        } else {
            crate::scene::trait_names(models.material_traits).join(", ")
        },
        spec.traits
    ));
    for r in &models.reasons {
        s.push_str(&format!("  - {r}\n"));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_trait_has_a_name_and_a_bit_in_traits_all() {
        let named = crate::scene::TRAIT_NAMES.iter().fold(0, |a, (b, _)| a | b);
        assert_eq!(named, layout::TRAITS_ALL);
        assert_eq!(crate::scene::TRAIT_NAMES.len() as u32, layout::TRAITS_ALL.count_ones());
    }

    /// Manifold NEE is decided once, by the plan: off below a chain's depth and when switched
    /// off, on otherwise; `glint info` prints the stage exactly when the render's light tables
    /// hold casters.
    #[test]
    fn manifold_nee_is_decided_by_the_plan() {
        let s = crate::scene::load_str(
            r#"
            [camera]
            position = [0, 1, 3]
            look_at = [0, 0, 0]
            fov = 40
            resolution = [8, 8]
            [[material]]
            name = "glass"
            type = "dielectric"
            ior = 1.5
            [[material]]
            name = "floor"
            type = "lambertian"
            albedo = 0.5
            [[shape]]
            type = "box"
            size = [1.0, 0.5, 1.0]
            material = "glass"
            [[shape]]
            type = "quad"
            size = [4.0, 4.0]
            material = "floor"
            transform = { rotate = [-90, 0, 0], translate = [0.0, -0.5, 0.0] }
            [[light]]
            type = "distant"
            direction = [0, -1, 0]
            irradiance = 1.0
            "#,
            std::path::Path::new("plan.toml"),
        )
        .unwrap();
        for (depth, switch, on) in [(2, true, false), (3, true, true), (8, false, false), (8, true, true)] {
            let mut o = RenderOptions::from_scene(&s);
            o.max_depth = depth;
            o.manifold_nee = switch;
            let m = plan(&s, &o);
            assert_eq!(m.manifold_nee, on, "depth {depth}, switch {switch}");
            assert_eq!(describe(&m).contains("stages_manifold_nee"), on);
            let lights = crate::render::gpu_scene::light_tables(&s, m.manifold_nee, o.mode);
            assert_eq!(lights.caster_count > 0, on);
        }
    }
}
