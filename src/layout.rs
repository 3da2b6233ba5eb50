// The one definition of every GPU-visible struct, buffer binding and constant.
//
// This file is compiled twice: as the `glint::layout` module, and by `build.rs` through
// `include!`, which calls `glsl_header()` to write `layout.glsl` (included by every kernel).
// So host and kernels cannot drift. It must therefore use nothing but `core`/`std`.
//
// Structs hold only 4-byte scalars and 16-byte vectors, ordered so that std430 and
// `#[repr(C)]` agree; `check_std430()` (run by build.rs and by a unit test) proves it.

/// Invocations per workgroup of every 1D stage kernel.
pub const WORKGROUP_SIZE: u32 = 64;
/// Workgroups per row of a 2D grid; stage kernels linearise (x + y * GRID_ROW).
pub const GRID_ROW: u32 = 32768;

/// Indices into the queue-counter buffer (`queue_counters`), one atomic uint each.
pub const QUEUE_RAY0: u32 = 0;
pub const QUEUE_RAY1: u32 = 1;
pub const QUEUE_HIT: u32 = 2;
pub const QUEUE_SHADOW: u32 = 3;
pub const QUEUE_SOLVE: u32 = 4;
/// Manifold NEE requests (glsl/stages/manifold_nee.comp): anchors in the second and third
/// sections of `hit_ray`.
pub const QUEUE_MANIFOLD: u32 = 5;
pub const QUEUE_COUNT: u32 = 6;
/// Counter of samples dropped by the accumulate stage for being non-finite.
pub const COUNTER_DROPPED: u32 = 6;
/// Entries in `queue_counters`.
pub const COUNTER_SLOTS: u32 = 8;
/// vec4 fields per path vertex in `path_vertices` (the sections of [`PATH_VERTICES`]).
pub const VERTEX_FIELDS: u32 = PATH_VERTICES.sections.len() as u32;
/// Statistics channels per bounce in `queue_stats`: rays in, hits, shadow rays, solve
/// connections, rays out.
pub const STATS_PER_BOUNCE: u32 = 5;

/// Solve-entry kinds (`solve_info.w`).
pub const CONNECT_NEE: u32 = 0;
pub const CONNECT_EMITTER_HIT: u32 = 1;
pub const CONNECT_ESCAPE: u32 = 2;
/// A manifold NEE connection: the anchor vertex, then MANIFOLD_CHAIN refractions recorded
/// after it, then a distant light (glsl/lights/specular_chain.glsl).
pub const CONNECT_MANIFOLD: u32 = 3;
/// Refractions in a manifold NEE chain: into and out of one smooth dielectric body.
pub const MANIFOLD_CHAIN: u32 = 2;
/// A manifold NEE reflection connection: the anchor vertex, then one delta reflection on a
/// mirror caster, then an emissive triangle or a point light (glsl/lights/mirror_chain.glsl).
pub const CONNECT_MANIFOLD_REFLECTION: u32 = 4;
/// Floats per mirror caster group in `emitter_cdf` (render::gpu_scene::mirror_tables): first
/// caster and caster count (uint bits), the group's selection CDF interval, bounding sphere.
pub const MIRROR_GROUP_FLOATS: u32 = 8;

/// Light references in NEE solve entries (`solve_info.z`): kind in the top 2 bits.
pub const LIGHT_KIND_TRIANGLE: u32 = 0;
pub const LIGHT_KIND_DISTANT: u32 = 1;
pub const LIGHT_KIND_ENVIRONMENT: u32 = 2;
/// A point or spot light; its index is into `lights`, after the distant lights.
pub const LIGHT_KIND_POINT: u32 = 3;
pub const LIGHT_KIND_SHIFT: u32 = 30;

/// `GpuLight::spot_falloff`: none (a point light, or a distant light), linear in angle
/// (Mitsuba's spot), t² with t linear in cos θ (glTF's spot); scene::Spot::factor.
pub const SPOT_NONE: u32 = 0;
pub const SPOT_FALLOFF_ANGLE: u32 = 1;
pub const SPOT_FALLOFF_COSINE: u32 = 2;

/// Material kinds (`GpuMaterial::kind`), docs/PHYSICS.md §6.1–§6.4.
pub const MATERIAL_LAMBERTIAN: u32 = 0;
pub const MATERIAL_SMOOTH_DIELECTRIC: u32 = 1;
pub const MATERIAL_SMOOTH_CONDUCTOR: u32 = 2;
pub const MATERIAL_ROUGH_CONDUCTOR: u32 = 3;
pub const MATERIAL_ROUGH_DIELECTRIC: u32 = 4;
/// Thin film / multilayer stack (§6.5); `table_offset` points at its packed stack.
pub const MATERIAL_THIN_FILM: u32 = 5;
/// Reflective diffraction grating (§6.6); `table_offset` points at its packed parameters
/// (glsl/bsdf/grating_bsdf.glsl).
pub const MATERIAL_GRATING: u32 = 6;
/// Birefringent dielectric slab (§6.7); `table_offset` points at its BIREF_PARAM_* parameters
/// (glsl/bsdf/birefringent.glsl).
pub const MATERIAL_BIREFRINGENT: u32 = 7;
/// Thin film over a Harvey–Shack rough conductor (§6.5 coated rough base, §6.4);
/// `table_offset` points at its Harvey–Shack tables, followed by its packed film
/// (glsl/bsdf/coated_rough.glsl).
pub const MATERIAL_COATED_ROUGH: u32 = 8;
/// Lambertian base under a smooth dielectric coat (§6.9, glsl/bsdf/plastic.glsl);
/// `classical.y` holds the coat's mean internal reflectance.
pub const MATERIAL_PLASTIC: u32 = 9;
/// Ideal thin polarizing sheet (§6.10, glsl/bsdf/polarizer.glsl); `table_offset` points at its
/// polarizer_record.
pub const MATERIAL_POLARIZER: u32 = 10;
/// Material flags (`GpuMaterial::flags`).
pub const MATERIAL_EMISSIVE: u32 = 1;
pub const MATERIAL_TWO_SIDED_EMISSION: u32 = 2;
/// The IOR depends on λ: refraction is a dispersive delta (docs/PHYSICS.md §2.2).
pub const MATERIAL_DISPERSIVE: u32 = 4;
/// Thin film without a substrate (the outside on both sides).
pub const MATERIAL_FILM_FREE_STANDING: u32 = 8;
/// Thin film on an absorbing substrate: reflection only.
pub const MATERIAL_FILM_OPAQUE: u32 = 16;
/// Grating under a smooth dielectric coat (glsl/bsdf/coated_grating.glsl); the coat's IOR
/// spectrum is its record's COAT_IOR word (grating_record).
pub const MATERIAL_GRATING_COATED: u32 = 32;
/// Crossed (2D) grating: its record carries the second axis (grating_record CROSSED_*). Scenes
/// with one run kernels specialized with SPEC_FEATURE_CROSSED_GRATING.
pub const MATERIAL_GRATING_CROSSED: u32 = 128;
/// Grating on a smooth dielectric interface that reflects and transmits orders
/// (glsl/bsdf/transmission_grating.glsl): a dielectric with two distinct faces (§6.8).
pub const MATERIAL_GRATING_TRANSMISSIVE: u32 = 64;
/// Birefringent slab: the optic axis is radial about the packed point (else a direction).
pub const MATERIAL_BIREF_RADIAL_AXIS: u32 = 1024;
/// Birefringent slab: the optic axis is a 3D crystal axis (else projected onto the surface).
pub const MATERIAL_BIREF_CRYSTAL_AXIS: u32 = 2048;
/// Offsets of a birefringent slab's parameters in the float table (from `table_offset`):
/// thickness (µm), Δn (constant, or the texture's scale), the axis vector (3), the Δn texture's
/// width and height (0: none), its origin (3), u′ = u/|u|² (3), v′ = v/|v|² (3), then the
/// width × height texels (row-major, top row first).
pub const BIREF_PARAM_THICKNESS: u32 = 0;
pub const BIREF_PARAM_DELTA_N: u32 = 1;
pub const BIREF_PARAM_AXIS: u32 = 2;
pub const BIREF_PARAM_TEX_WIDTH: u32 = 5;
pub const BIREF_PARAM_TEX_HEIGHT: u32 = 6;
pub const BIREF_PARAM_TEX_ORIGIN: u32 = 7;
pub const BIREF_PARAM_TEX_U: u32 = 10;
pub const BIREF_PARAM_TEX_V: u32 = 13;
pub const BIREF_PARAM_TEXELS: u32 = 16;
/// Film thicknesses modulated by procedural noise (thin films and coated rough bases): the
/// noise parameters follow the packed stack (glsl/bsdf/thickness_noise.glsl).
pub const MATERIAL_FILM_THICKNESS_NOISE: u32 = 256;
/// Film thicknesses scaled by a texture (thin films and coated rough bases, §6.5 [A]): after
/// the stack (and the noise, if any) come min, max, then a planar texture block (PLANAR_TEX_*);
/// the factor min + (max − min) × value multiplies the noise's (glsl/bsdf/thin_film_bsdf.glsl).
pub const MATERIAL_FILM_THICKNESS_TEXTURE: u32 = 512;
/// With MATERIAL_FILM_THICKNESS_TEXTURE: the map is one channel of an RGB texture on the mesh's
/// texture coordinates: after min and max come the channel (0 = R, 1 = G, 2 = B) and a UV_TEX_*
/// block (glsl/scene/texture.glsl) instead of the planar block.
pub const MATERIAL_FILM_THICKNESS_UV: u32 = 8192;
/// Thin film of partial coverage F (glTF's iridescence factor): the lobe is F M_film + (1 − F)
/// M_bare. After the stack and the noise come F's factor, the channel (0 = R, 1 = G, 2 = B) and
/// the length of a UV_TEX_* block that multiplies it (0: none), then that block.
pub const MATERIAL_FILM_COVERAGE: u32 = 16384;
/// The albedo (a Lambertian's, a plastic base's) is multiplied by an RGB texture on the mesh's
/// texture coordinates (glsl/scene/texture.glsl), the material's table (UV_TEX_*).
pub const MATERIAL_ALBEDO_TEXTURE: u32 = 4096;
/// An RGB texture on texture coordinates, offsets from its block's start: width, height, then
/// the width × height texels as linear sRGB triples (row-major, top row first).
pub const UV_TEX_WIDTH: u32 = 0;
pub const UV_TEX_HEIGHT: u32 = 1;
pub const UV_TEX_TEXELS: u32 = 2;
/// A grayscale texture on a planar projection (glsl/bsdf/planar_texture.glsl), offsets from its
/// block's start: width and height (0: none), origin (3), u′ = u/|u|² (3), v′ = v/|v|² (3),
/// then the width × height texels (row-major, top row first). A birefringent slab's Δn texture
/// is such a block at BIREF_PARAM_TEX_WIDTH.
pub const PLANAR_TEX_WIDTH: u32 = 0;
pub const PLANAR_TEX_HEIGHT: u32 = 1;
pub const PLANAR_TEX_ORIGIN: u32 = 2;
pub const PLANAR_TEX_U: u32 = 5;
pub const PLANAR_TEX_V: u32 = 8;
pub const PLANAR_TEX_TEXELS: u32 = 11;
/// The Harvey–Shack tables (src/bsdf_tables/harvey_shack.rs, glsl/bsdf/harvey_shack.glsl):
/// blocks of HS_LAMBDA_COUNT wavelength rows (380, 390, …, 780 nm) × HS_MU_COUNT μ = |cos θ|
/// nodes (1 … HS_MU_MIN, equally spaced); a conductor has the first block only.
pub const HS_LAMBDA_COUNT: u32 = 41;
pub const HS_MU_COUNT: u32 = 64;
pub const HS_MU_MIN: f64 = 0.004;
/// Floats per block.
pub const HS_SECTION_LEN: u32 = HS_LAMBDA_COUNT * HS_MU_COUNT;
/// The blocks: τ seen from the exterior and from the interior, N_T from each side.
pub const HS_SECTION_TAU_EXTERIOR: u32 = 0;
pub const HS_SECTION_TAU_INTERIOR: u32 = 1;
pub const HS_SECTION_NT_EXTERIOR: u32 = 2;
pub const HS_SECTION_NT_INTERIOR: u32 = 3;

/// Word offsets of a packed parameter record in the float table, in packing order: a module
/// of `u32` constants (each field's offset; `WORDS`, the record's length) and `FIELDS`, from
/// which the GLSL header gets `#define <PREFIX>_<FIELD> <offset>u`.
macro_rules! table_record {
    ($(#[$m:meta])* $module:ident = $prefix:literal { $($(#[$fm:meta])* $field:ident : $words:expr,)* }) => {
        $(#[$m])*
        #[allow(non_upper_case_globals)]
        pub mod $module {
            table_record!(@offsets 0; $($(#[$fm])* $field : $words,)*);
            /// The GLSL name prefix of the fields.
            pub const PREFIX: &str = $prefix;
            /// (field, offset) of every field.
            pub const FIELDS: &[(&str, u32)] = &[$((stringify!($field), $field),)*];
        }
    };
    (@offsets $off:expr; $(#[$fm:meta])* $field:ident : $words:expr, $($rest:tt)*) => {
        $(#[$fm])*
        pub const $field: u32 = $off;
        table_record!(@offsets $off + $words; $($rest)*);
    };
    (@offsets $off:expr;) => {
        /// Words of the whole record.
        pub const WORDS: u32 = $off;
    };
}

table_record! {
    /// A grating's packed parameters at `table_offset` (src/scene/materials/grating.rs,
    /// glsl/bsdf/grating_bsdf.glsl `grating_at`); u32 fields are stored as float bits.
    grating_record = "GRATING" {
        /// GratingProfile id (u32).
        PROFILE: 1,
        /// Period Λ (µm).
        PERIOD: 1,
        /// Profile height (µm).
        HEIGHT: 1,
        /// Duty cycle of a binary profile.
        DUTY: 1,
        /// 0: along a world direction, 1: radial about a world point (u32).
        DIRECTION_MODE: 1,
        /// The direction or the point (3 floats).
        VECTOR: 3,
        /// The coat's IOR spectrum index (u32; read only with MATERIAL_GRATING_COATED).
        COAT_IOR: 1,
        /// The second axis of a crossed grating (MATERIAL_GRATING_CROSSED only; the record of
        /// a 1D grating ends here): period, height, profile (u32), duty, and the cosine and sine
        /// of its angle to the first axis.
        CROSSED_PERIOD: 1,
        CROSSED_HEIGHT: 1,
        CROSSED_PROFILE: 1,
        CROSSED_DUTY: 1,
        CROSSED_COS: 1,
        CROSSED_SIN: 1,
    }
}

table_record! {
    /// A polarizing sheet's parameters at `table_offset` (src/scene/materials/polarizer.rs,
    /// glsl/bsdf/polarizer.glsl).
    polarizer_record = "POLARIZER" {
        /// The transmission (fast) axis, a world direction (3 floats).
        AXIS: 3,
        /// Intensity transmittance along the axis.
        TRANSMITTANCE: 1,
        /// Intensity transmittance across the axis.
        CROSS_TRANSMITTANCE: 1,
        /// Phase lag of the across component (radians).
        RETARDANCE: 1,
    }
}

/// Every packed table record, for the GLSL header.
pub const TABLE_RECORDS: &[(&str, &[(&str, u32)])] = &[
    (grating_record::PREFIX, grating_record::FIELDS),
    (polarizer_record::PREFIX, polarizer_record::FIELDS),
];

/// PSD families (`GpuMaterial::surface.y`).
pub const PSD_ABC: u32 = 0;
pub const PSD_GAUSSIAN: u32 = 1;

/// Spectra are sampled at 1 nm over [380, 780] nm (docs/PHYSICS.md §2.1): 401 floats each.
pub const SPECTRUM_SAMPLES: u32 = 401;
pub const LAMBDA_MIN: f32 = 380.0;
pub const LAMBDA_MAX: f32 = 780.0;

/// Film flags (`Globals::film_flags`).
pub const FILM_POLARIZER: u32 = 1;
pub const FILM_STOKES: u32 = 2;
/// Feature AOVs and second moments (docs/denoising.md).
pub const FILM_AOV: u32 = 4;

/// The film texel's sections (vec4s, in memory order) and the film flag that enables each (0:
/// always there). A render's texel holds the sections its flags enable, `Globals::film_stride`
/// of them; GLSL finds one with `film_index` (generated below), Rust with [`film_section_offset`].
pub const FILM_SECTIONS: &[(&str, u32, &str)] = &[
    ("FILM_XYZ", 0, "XYZ sum (xyz), sample count (w)"),
    (
        "FILM_STOKES_SUM",
        FILM_STOKES,
        "Stokes S0..S3 sum (luminance-weighted, Y)",
    ),
    ("FILM_MOMENT2", FILM_AOV, "sums of X², Y², Z² of the samples"),
    (
        "FILM_ALBEDO",
        FILM_AOV,
        "albedo XYZ sum (xyz), samples that hit something (w)",
    ),
    ("FILM_GEOMETRY", FILM_AOV, "shading normal sum (xyz), depth sum (w)"),
];

/// Whether `flags` enable film section `i` of [`FILM_SECTIONS`].
pub const fn film_section_enabled(flags: u32, i: usize) -> bool {
    let need = FILM_SECTIONS[i].1;
    need == 0 || flags & need != 0
}

/// The vec4s per film texel under `flags`.
pub fn film_stride(flags: u32) -> u32 {
    (0..FILM_SECTIONS.len())
        .filter(|&i| film_section_enabled(flags, i))
        .count() as u32
}

/// The offset (in vec4s) of section `name` in a texel under `flags`, if enabled.
pub fn film_section_offset(flags: u32, name: &str) -> Option<u32> {
    let i = FILM_SECTIONS.iter().position(|s| s.0 == name)?;
    film_section_enabled(flags, i).then(|| (0..i).filter(|&k| film_section_enabled(flags, k)).count() as u32)
}

/// Render modes (`Globals::mode`, `glint render --mode`), docs/render-modes.md.
/// The paper's method: coherent sampling at λ₀, partially-coherent PLT solve (docs/PHYSICS.md §4–§5).
pub const MODE_SAMPLE_SOLVE: u32 = 0;
/// Perfectly coherent generalized rays only: coherent BSDFs, λ₀ only, no bundle solve.
pub const MODE_COHERENT: u32 = 1;
/// Partially-coherent BSDFs sampled and evaluated under one global coherence bound (PLT22).
pub const MODE_PC_SAMPLING: u32 = 2;
/// Classical BSDFs (no interference): the conventional spectral renderer's baseline.
pub const MODE_RAY_OPTICS: u32 = 3;

/// Coherence flags (`Globals::coherence_flags`).
/// The solve tracks the bundle diffusivity D and evaluates partially-coherent lobes.
pub const COHERENCE_SOLVE: u32 = 1;
/// Track D on every path, even those without a coherence-sensitive vertex (tests only: the
/// skipped bookkeeping must change no pixel).
pub const COHERENCE_TRACK_ALL: u32 = 2;
/// The solve walks the Lambertian prefix too instead of using its product (tests only:
/// glsl/stages/solve.comp `connection_prefix`).
pub const SOLVE_WHOLE_PATH: u32 = 4;

/// Specialization constants (Vulkan `constant_id`) of the sample and solve kernels: each
/// pipeline carries only the code of the material kinds and features its render uses, and the
/// driver folds the rest away when it creates the pipeline (glsl/bsdf/bsdf.glsl
/// `scene_has_kind`). An unspecialized pipeline has SPEC_ALL kinds and SPEC_DEFAULT_FEATURES.
/// Bit `1 << MATERIAL_*` for each material kind whose code the kernels carry.
pub const SPEC_ID_MATERIAL_KINDS: u32 = 0;
/// `SPEC_FEATURE_*` bits.
pub const SPEC_ID_FEATURES: u32 = 1;
/// The solve may track the bundle diffusivity D (otherwise its bookkeeping is compiled out).
pub const SPEC_FEATURE_COHERENCE: u32 = 1;
/// Some grating is crossed: the 2D order loops (glsl/bsdf/grating.glsl `grating_crossed`).
pub const SPEC_FEATURE_CROSSED_GRATING: u32 = 2;
/// The union of the scene's material traits (`TRAIT_*`): what only a trait needs is folded
/// away where no material has it (glsl/bsdf/bsdf.glsl `material_has`).
pub const SPEC_ID_TRAITS: u32 = 2;
/// Every kind (every trait).
pub const SPEC_ALL: u32 = u32::MAX;
/// A test kernel's operation (glsl/tests: `test_operation`): with one set, the driver drops
/// every other operation's code before it compiles the kernel, so a test compiles only what it
/// runs; SPEC_OPERATION_ANY (the default) reads it from each case.
pub const SPEC_ID_OPERATION: u32 = 3;
/// Each case names its operation.
pub const SPEC_OPERATION_ANY: u32 = u32::MAX;

/// Material traits (`GpuMaterial::traits`, src/scene/materials): what the renderer needs to
/// know of a material without naming its kind.
/// Its lobes change the polarization state (every Fresnel interface): Stokes vectors are carried.
pub const TRAIT_POLARIZING: u32 = 1 << 0;
/// A retarder (birefringent plate): polarization and four wavelengths in every mode.
pub const TRAIT_RETARDER: u32 = 1 << 1;
/// A Harvey–Shack scatter lobe: λ-dependent shape, its value depends on the bundle's coherence
/// (outside ray-optics).
pub const TRAIT_COHERENCE_SENSITIVE: u32 = 1 << 2;
/// Its delta lobes take the incident bundle's D (a single film's partially-coherent form,
/// docs/PHYSICS.md §6.5 [D]; outside ray-optics).
pub const TRAIT_NEEDS_D: u32 = 1 << 3;
/// A dispersive delta: refraction whose direction depends on λ (λ₀ only through it).
pub const TRAIT_DISPERSIVE: u32 = 1 << 4;
/// Diffraction orders: dispersive deltas outside ray-optics (flat in ray-optics).
pub const TRAIT_DIFFRACTIVE: u32 = 1 << 5;
/// Every lobe is a delta (no NEE toward it).
pub const TRAIT_DELTA_ONLY: u32 = 1 << 6;
/// A smooth refracting caster that manifold NEE solves through (glsl/lights/specular_chain.glsl).
pub const TRAIT_MANIFOLD_CASTER: u32 = 1 << 7;
/// Needs the crossed-grating 2D order loops (SPEC_FEATURE_CROSSED_GRATING).
pub const TRAIT_CROSSED: u32 = 1 << 8;
/// A delta reflection (a mirror, a Harvey–Shack specular part, a plastic's coat, a reflective
/// grating's orders) that manifold NEE reflects lamps in (glsl/lights/mirror_chain.glsl).
pub const TRAIT_MIRROR_CASTER: u32 = 1 << 9;
/// An interface between two media that tells its faces apart (the exterior is the front): the
/// dielectrics, a transmissive grating, a film on a transparent substrate. Every other material
/// is two-sided (docs/PHYSICS.md §6.8 [A]).
pub const TRAIT_ONE_SIDED: u32 = 1 << 10;
/// A thin sheet with the same medium on both sides: what crosses it keeps its wavelength in the
/// medium (a free-standing film, a birefringent plate, a polarizing sheet).
pub const TRAIT_THIN_SHEET: u32 = 1 << 11;
/// Its non-delta lobe is a Lambertian depolarizer, which resets the bundle's coherence to an area
/// source at the next receiver (docs/PHYSICS.md §5.5).
pub const TRAIT_DEPOLARIZING: u32 = 1 << 12;
/// The traits of a Lambertian, the one kind of the `lambertian` kernel variant.
pub const LAMBERTIAN_TRAITS: u32 = TRAIT_DEPOLARIZING;
/// Every trait bit.
pub const TRAITS_ALL: u32 = (1 << 13) - 1;
/// The traits the kernels are specialized on: the code only they reach (the coherence-dependent
/// lobes and their D bookkeeping) folds away where no material has them. Every other trait is a
/// test of a few instructions, always carried (its bit is set in the constant), so that scenes
/// that differ only in those share their compiled kernels.
pub const TRAITS_SPECIALIZED: u32 = TRAIT_COHERENCE_SENSITIVE | TRAIT_NEEDS_D;
/// An unspecialized pipeline's features: the coherence bookkeeping, no crossed order loops
/// (glsl/tests/grating.comp keeps them by defining GLINT_GRATING_CROSSED).
pub const SPEC_DEFAULT_FEATURES: u32 = SPEC_FEATURE_COHERENCE;

/// One value of a kernel variant axis: the suffix it adds to the kernel's name ("" for the
/// default value) and the preprocessor symbols (`NAME` or `NAME=VALUE`) it compiles with.
#[derive(Clone, Copy, Debug)]
pub struct AxisValue {
    pub suffix: &'static str,
    pub defines: &'static [&'static str],
}

/// A build-time axis along which a kernel is compiled once per value: build.rs compiles every
/// combination of a kernel's axes, and the host names the one it needs with [`variant_name`].
#[derive(Clone, Copy, Debug)]
pub struct VariantAxis {
    pub name: &'static str,
    pub values: &'static [AxisValue],
}

const DEFAULT_VALUE: AxisValue = AxisValue {
    suffix: "",
    defines: &[],
};

/// The BVH layout the traversal reads: compressed wide BVH (default) or binary BVH.
pub const AXIS_BVH: VariantAxis = VariantAxis {
    name: "bvh",
    values: &[
        DEFAULT_VALUE,
        AxisValue {
            suffix: "bvh2",
            defines: &["BVH_LAYOUT_BVH2"],
        },
    ],
};
/// The material code the kernel carries: every kind (specialized at pipeline creation), or
/// Lambertian only, fixed when glslang compiles it (glsl_header `GLINT_LAMBERTIAN_ONLY`).
pub const AXIS_MATERIALS: VariantAxis = VariantAxis {
    name: "materials",
    values: &[
        DEFAULT_VALUE,
        AxisValue {
            suffix: "lambertian",
            defines: &["GLINT_LAMBERTIAN_ONLY"],
        },
    ],
};
/// Test kernels: Fresnel factors replaced by the identity (white-furnace checks).
pub const AXIS_MICROFACET_FURNACE: VariantAxis = VariantAxis {
    name: "furnace",
    values: &[
        DEFAULT_VALUE,
        AxisValue {
            suffix: "furnace",
            defines: &["MF_WHITE_FURNACE"],
        },
    ],
};
pub const AXIS_HS_FURNACE: VariantAxis = VariantAxis {
    name: "furnace",
    values: &[
        DEFAULT_VALUE,
        AxisValue {
            suffix: "furnace",
            defines: &["HS_WHITE_FURNACE"],
        },
    ],
};

/// The variant axes of every kernel that has some, by kernel name (`glsl/stages/nee.comp` is
/// `stages_nee`); every other kernel is compiled once.
pub const KERNEL_AXES: &[(&str, &[VariantAxis])] = &[
    ("stages_intersect", &[AXIS_BVH]),
    ("stages_nee", &[AXIS_BVH]),
    ("stages_manifold_nee", &[AXIS_BVH]),
    ("stages_sample_bsdf", &[AXIS_MATERIALS]),
    ("stages_solve", &[AXIS_MATERIALS]),
    ("tests_bvh_trace", &[AXIS_BVH]),
    ("tests_microfacet", &[AXIS_MICROFACET_FURNACE]),
    ("tests_hs_eval", &[AXIS_HS_FURNACE]),
    ("tests_hs_sample", &[AXIS_HS_FURNACE]),
];

/// The axes of `kernel` (none if it is not in [`KERNEL_AXES`]).
pub fn kernel_axes(kernel: &str) -> &'static [VariantAxis] {
    KERNEL_AXES.iter().find(|(k, _)| *k == kernel).map_or(&[], |(_, a)| a)
}

/// The name of `kernel`'s variant that has, on each of its axes, the value whose suffix
/// `choose(axis)` returns ("" or an unknown suffix: the default value): the kernel's name,
/// then each non-empty suffix, joined with '_'.
pub fn variant_name(kernel: &str, choose: impl Fn(&VariantAxis) -> &'static str) -> String {
    let mut name = kernel.to_string();
    for axis in kernel_axes(kernel) {
        let want = choose(axis);
        if let Some(v) = axis.values.iter().find(|v| v.suffix == want && !v.suffix.is_empty()) {
            name.push('_');
            name.push_str(v.suffix);
        }
    }
    name
}

/// Every variant of `kernel`: its name and the defines it compiles with (the product of its
/// axes' values; one variant, without defines, for a kernel without axes).
pub fn kernel_variants(kernel: &str) -> Vec<(String, Vec<&'static str>)> {
    let mut out = vec![(kernel.to_string(), Vec::new())];
    for axis in kernel_axes(kernel) {
        out = out
            .iter()
            .flat_map(|(name, defs)| {
                axis.values.iter().map(move |v| {
                    let mut d = defs.clone();
                    d.extend_from_slice(v.defines);
                    if v.suffix.is_empty() {
                        (name.clone(), d)
                    } else {
                        (format!("{name}_{}", v.suffix), d)
                    }
                })
            })
            .collect();
    }
    out
}

/// A wave-sized buffer in structure-of-arrays form: `copies` × `sections` (× the path depth)
/// blocks of `capacity` × wave_size elements, the binding's element type each. Element j of
/// section s (copy c, depth d) is at ((c × sections + s) × depths + d) × capacity × wave + j.
/// build.rs writes one `#define` per section (its index) and `count` (the number of sections);
/// glsl/common/queues.glsl indexes with them and `WaveBuffers::new` sizes the buffers from them.
#[derive(Clone, Copy, Debug)]
pub struct SoaBuffer {
    /// The binding ([`BINDINGS`]) that holds it.
    pub binding: &'static str,
    /// Copies of the section list (the ray queue's two halves), outermost.
    pub copies: u32,
    /// Elements per section, in wave sizes (the solve queue takes 3 entries per slot).
    pub capacity: u32,
    /// One block per path depth inside each section (the path-vertex record).
    pub per_depth: bool,
    /// The GLSL macro of each section's index, in memory order.
    pub sections: &'static [&'static str],
    /// The GLSL macro of the section count ("" for none).
    pub count: &'static str,
}

impl SoaBuffer {
    /// Bytes per path slot (and per depth, for a per-depth buffer), given the element stride.
    pub const fn slot_bytes(&self, stride: u64) -> u64 {
        self.copies as u64 * self.sections.len() as u64 * self.capacity as u64 * stride
    }
}

/// The ray queue: two halves (read by this bounce, written for the next), each origin + tmin,
/// direction + tmax.
pub const RAY_DATA: SoaBuffer = SoaBuffer {
    binding: "ray_data",
    copies: 2,
    capacity: 1,
    per_depth: false,
    sections: &["RAY_ORIGIN", "RAY_DIRECTION"],
    count: "RAY_SECTIONS",
};
/// The ray queue's path slots, per half.
pub const RAY_SLOT: SoaBuffer = SoaBuffer {
    binding: "ray_slot",
    copies: 2,
    capacity: 1,
    per_depth: false,
    sections: &["RAY_SLOT"],
    count: "",
};
/// The hit queue: t, barycentrics, triangle id bits.
pub const HIT_DATA: SoaBuffer = SoaBuffer {
    binding: "hit_data",
    copies: 1,
    capacity: 1,
    per_depth: false,
    sections: &["HIT_DATA"],
    count: "",
};
/// The hit queue's ray indices, then the manifold NEE queue's anchor slots and path factors.
pub const HIT_RAY: SoaBuffer = SoaBuffer {
    binding: "hit_ray",
    copies: 1,
    capacity: 1,
    per_depth: false,
    sections: &["HIT_RAY", "MANIFOLD_SLOT", "MANIFOLD_FACTOR"],
    count: "",
};
/// The shadow queue: origin + tmax, direction + path factor, the solve weights, the solve info.
pub const SHADOW_DATA: SoaBuffer = SoaBuffer {
    binding: "shadow_data",
    copies: 1,
    capacity: 1,
    per_depth: false,
    sections: &[
        "SHADOW_ORIGIN",
        "SHADOW_DIRECTION_FACTOR",
        "SHADOW_WEIGHTS",
        "SHADOW_INFO",
    ],
    count: "",
};
/// The solve queue: per bounce a slot makes at most one NEE, one manifold NEE and one
/// hit-or-escape entry.
pub const SOLVE_DATA: SoaBuffer = SoaBuffer {
    binding: "solve_data",
    copies: 1,
    capacity: 3,
    per_depth: false,
    sections: &["SOLVE_DIRECTION_FACTOR", "SOLVE_WEIGHTS", "SOLVE_INFO"],
    count: "",
};
/// Path state (rng, pixel, depth, chain state) and scalars (λ₀, path factor, pdf, RR throughput).
pub const PATH_STATE: SoaBuffer = SoaBuffer {
    binding: "path_state",
    copies: 1,
    capacity: 1,
    per_depth: false,
    sections: &["PATH_STATE"],
    count: "",
};
pub const PATH_SCALARS: SoaBuffer = SoaBuffer {
    binding: "path_scalars",
    copies: 1,
    capacity: 1,
    per_depth: false,
    sections: &["PATH_SCALARS"],
    count: "",
};
/// Per-slot contributions: XYZ of emitter hits and escapes, XYZ of NEE, the luminance-weighted
/// Stokes vectors of the same two (written only with FILM_STOKES), then XYZ and Stokes of
/// manifold NEE, then (written only with FILM_AOV) the path's albedo estimate in XYZ (w = 1 once
/// set) and its first hit's shading normal and distance (docs/denoising.md). Each solve entry kind of one bounce has its own section, so no two threads of
/// a solve dispatch add to the same element.
pub const PATH_CONTRIBUTION: SoaBuffer = SoaBuffer {
    binding: "path_contribution",
    copies: 1,
    capacity: 1,
    per_depth: false,
    sections: &[
        "CONTRIBUTION_HIT",
        "CONTRIBUTION_NEE",
        "CONTRIBUTION_STOKES_HIT",
        "CONTRIBUTION_STOKES_NEE",
        "CONTRIBUTION_MANIFOLD",
        "CONTRIBUTION_STOKES_MANIFOLD",
        "CONTRIBUTION_AOV_ALBEDO",
        "CONTRIBUTION_AOV_GEOMETRY",
    ],
    count: "CONTRIBUTION_SECTIONS",
};
/// The path-vertex record [field][depth][slot] (docs/PHYSICS.md §4): position + material,
/// shading normal + lobe, geometric normal + Lambertian prefix length, ω_o + texture coordinates
/// (the wrapped uv in 15 + 15 bits, glsl/scene/texture.glsl uv_pack), ω_i + pdf, and the Lambertian
/// prefix product Q_m at the four rotated wavelengths of λ₀ (§5.4).
pub const PATH_VERTICES: SoaBuffer = SoaBuffer {
    binding: "path_vertices",
    copies: 1,
    capacity: 1,
    per_depth: true,
    sections: &[
        "VERTEX_POSITION",
        "VERTEX_SHADING_NORMAL",
        "VERTEX_GEOMETRIC_NORMAL",
        "VERTEX_OUTGOING",
        "VERTEX_INCIDENT",
        "VERTEX_PREFIX",
    ],
    count: "VERTEX_FIELDS",
};
/// Every wave-sized SoA buffer.
pub const SOA_BUFFERS: [SoaBuffer; 10] = [
    RAY_DATA,
    RAY_SLOT,
    HIT_DATA,
    HIT_RAY,
    SHADOW_DATA,
    SOLVE_DATA,
    PATH_STATE,
    PATH_SCALARS,
    PATH_CONTRIBUTION,
    PATH_VERTICES,
];

/// A GLSL type name for a field type.
pub trait GlslType {
    const GLSL: &'static str;
    const ALIGN: usize;
}
impl GlslType for f32 {
    const GLSL: &'static str = "float";
    const ALIGN: usize = 4;
}
impl GlslType for u32 {
    const GLSL: &'static str = "uint";
    const ALIGN: usize = 4;
}
impl GlslType for i32 {
    const GLSL: &'static str = "int";
    const ALIGN: usize = 4;
}
impl GlslType for [f32; 4] {
    const GLSL: &'static str = "vec4";
    const ALIGN: usize = 16;
}
impl GlslType for [u32; 4] {
    const GLSL: &'static str = "uvec4";
    const ALIGN: usize = 16;
}

/// A struct shared with GLSL: `#[repr(C)]`, plain old data, std430-compatible.
pub trait GpuStruct: Copy + 'static {
    const NAME: &'static str;
    /// GLSL declaration `struct NAME { ... };`.
    fn glsl() -> String;
    /// (field name, Rust offset, std430 offset).
    fn offsets() -> Vec<(&'static str, usize, usize)>;
}

macro_rules! gpu_struct {
    ($(#[$meta:meta])* struct $name:ident { $($(#[$fmeta:meta])* $field:ident : $ty:ty,)* }) => {
        $(#[$meta])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        pub struct $name { $($(#[$fmeta])* pub $field: $ty,)* }

        impl GpuStruct for $name {
            const NAME: &'static str = stringify!($name);
            fn glsl() -> String {
                let mut s = format!("struct {} {{\n", stringify!($name));
                $(s.push_str(&format!("    {} {};\n", <$ty as GlslType>::GLSL, stringify!($field)));)*
                s.push_str("};\n");
                s
            }
            fn offsets() -> Vec<(&'static str, usize, usize)> {
                let mut std430 = 0usize;
                let mut out = Vec::new();
                $(
                    let a = <$ty as GlslType>::ALIGN;
                    std430 = (std430 + a - 1) / a * a;
                    out.push((stringify!($field), core::mem::offset_of!($name, $field), std430));
                    std430 += core::mem::size_of::<$ty>();
                )*
                let _ = std430;
                out
            }
        }
    };
}

gpu_struct! {
    /// Per-render constants (one element in the `globals` buffer).
    struct Globals {
        /// Camera origin (xyz), vertical tan(fov/2) (w).
        camera_origin: [f32; 4],
        /// Camera right (xyz), aspect width/height (w).
        camera_right: [f32; 4],
        /// Camera up (xyz), lens radius in m (w).
        camera_up: [f32; 4],
        /// Camera forward (xyz), focus distance in m (w).
        camera_forward: [f32; 4],
        width: u32,
        height: u32,
        max_depth: u32,
        seed: u32,
        wave_size: u32,
        mode: u32,
        triangle_count: u32,
        emitter_count: u32,
        distant_count: u32,
        /// Point and spot lights, in `lights` after the distant ones.
        point_count: u32,
        /// Environment spectrum index, or 0xffffffff for none.
        environment_spectrum: u32,
        environment_scale: f32,
        /// Light-category selection probabilities for NEE (docs/PHYSICS.md §4):
        /// emissive triangles, each distant light, each point light, environment.
        select_emitters: f32,
        select_distant: f32,
        select_point: f32,
        select_environment: f32,
        /// Russian roulette starts at this depth.
        rr_start_depth: u32,
        /// Ray epsilon (m) for spawning secondary rays.
        ray_epsilon: f32,
        /// FILM_* flags.
        film_flags: u32,
        /// Camera polarizer transmission axis, radians from the camera's right axis toward up.
        polarizer_angle: f32,
        /// Environment map size in texels (0 × 0: no map).
        env_width: u32,
        env_height: u32,
        /// Index in `spectra` of the first of the 7 Smits uplift basis spectra (white, cyan,
        /// magenta, yellow, red, green, blue; spectral::uplift::smits_basis_spectra).
        uplift_basis: u32,
        /// C_src of docs/PHYSICS.md §5.3 (every source's diffusivity is scaled by it).
        c_src: f32,
        /// Ω_max (sr): cap on a sourced bundle's solid angle (§5.3).
        omega_max: f32,
        /// Sourcing area a of emissive geometry (m²; paper: 10 mm²) (§5.3).
        source_area: f32,
        /// pc-sampling's global coherence bound, as the solid angle (sr) every light is assumed to
        /// subtend: Θ_g = λ² / (C_src Ω_g).
        pc_solid_angle: f32,
        /// COHERENCE_* flags.
        coherence_flags: u32,
        /// Manifold NEE casters (smooth-dielectric triangles), listed in `emitter_triangles`
        /// after the emitters, with one CDF per distant light in `emitter_cdf` after the
        /// emitters' (render::gpu_scene::light_tables); 0: manifold NEE off.
        caster_count: u32,
        /// Manifold NEE mirror casters (render::gpu_scene::mirror_tables), listed in
        /// `emitter_triangles` after the refraction casters, grouped; their group table and
        /// per-group CDFs follow the refraction casters' CDFs in `emitter_cdf`; 0: none.
        mirror_count: u32,
        mirror_group_count: u32,
        /// vec4s per film texel (`film_stride(film_flags)`, FILM_SECTIONS).
        film_stride: u32,
    }
}

gpu_struct! {
    /// One material (the `materials` buffer). Spectrum indices point into `spectra`.
    struct GpuMaterial {
        kind: u32,
        flags: u32,
        albedo_spectrum: u32,
        emission_spectrum: u32,
        emission_scale: f32,
        /// Real and imaginary parts of the IOR relative to the exterior (air).
        ior_n_spectrum: u32,
        ior_k_spectrum: u32,
        /// Offset into `spectra` of per-material tables (Harvey–Shack τ table), or 0.
        table_offset: u32,
        /// Harvey–Shack surface: σ_h (µm), PSD family (PSD_*), T (µm², ABC) or ℓ (µm, Gaussian), C (ABC).
        surface: [f32; 4],
        /// Classical (ray-optics mode) counterpart: x = Beckmann roughness α of the surface's
        /// slope statistics (Harvey–Shack materials); yzw reserved.
        classical: [f32; 4],
        /// Offset in `spectra` of the emission spectrum's sampling table (CDF, 401 values), or
        /// 0xffffffff; yzw reserved.
        emission_cdf: u32,
        /// The material's traits (TRAIT_*, src/scene/materials).
        traits: u32,
        /// Harvey–Shack surfaces: the largest distant-light disk (angular radius, as the sine of
        /// its half angle) that the solve integrates analytically at this material (Gaussian
        /// stand-in within DISK_STAND_IN_ERROR, docs/PHYSICS.md §5.3); 0 for other materials.
        disk_radius_max: f32,
        pad2: u32,
    }
}

gpu_struct! {
    /// One light of the `lights` buffer: the distant lights, then the point and spot lights.
    struct GpuLight {
        /// Distant: unit direction toward the light (xyz), cos of the half angle (w; 1 = delta
        /// light). Point and spot: the position (xyz), w = 1.
        to_light: [f32; 4],
        /// Spot: the cone's unit axis, the direction it shines (xyz), cos of the cutoff (w).
        spot_axis: [f32; 4],
        spectrum: u32,
        /// Distant: irradiance on a facing surface; point and spot: radiant intensity on the
        /// axis (the scale of the spectrum).
        irradiance: f32,
        /// Radiance inside the disc = irradiance / (π sin²θ_h); 0 for a delta light.
        radiance: f32,
        /// Solid angle of the disc, sr (0 for a delta light).
        solid_angle: f32,
        /// Offset in `spectra` of the spectrum's sampling table (CDF), or 0xffffffff.
        emission_cdf: u32,
        /// SPOT_NONE, SPOT_FALLOFF_ANGLE or SPOT_FALLOFF_COSINE.
        spot_falloff: u32,
        /// Spot: the cutoff and core half angles (radians) and the core's cosine.
        spot_cutoff: f32,
        spot_beam: f32,
        spot_cos_beam: f32,
        pad0: u32,
        pad1: u32,
        pad2: u32,
    }
}

gpu_struct! {
    /// Push constants of every stage kernel.
    struct StagePush {
        /// First pixel of this wave (linear index).
        wave_offset: u32,
        /// Slots in this wave.
        wave_count: u32,
        /// Sample index of this pass (RNG stream).
        sample_index: u32,
        /// Current bounce (vertex index being created).
        bounce: u32,
        /// Which ray queue half is read (0/1); the other is written.
        parity: u32,
        /// Number of samples accumulated in the film after this pass (accumulate stage).
        pass_count: u32,
        /// queue_args: 1 = add this bounce's queue sizes to `queue_stats`.
        record_stats: u32,
        /// First pixel of the bound film band: pixel p accumulates into `film[p - film_base]`.
        film_base: u32,
    }
}

/// Denoiser methods (`DenoiseParams::method`, docs/denoising.md): variance-guided à-trous
/// (SVGF's spatial filter) and edge-avoiding à-trous with fixed colour widths (Dammertz 2010).
pub const DENOISE_SVGF: u32 = 0;
pub const DENOISE_EAW: u32 = 1;

gpu_struct! {
    /// The denoiser's parameters (glsl/post/denoise.comp), one element of `denoise_params`.
    struct DenoiseParams {
        width: u32,
        height: u32,
        /// DENOISE_* method.
        method: u32,
        /// Luminance edge-stopping width: in standard deviations of the pixel mean (SVGF) or
        /// in demodulated luminance at the first iteration, halved at each (EAW).
        sigma_luminance: f32,
        /// Normal edge-stopping exponent on max(0, n_p · n_q).
        sigma_normal: f32,
        /// Depth edge-stopping width, in units of the depth's local change per pixel step.
        sigma_depth: f32,
        /// Firefly pass (glsl/post/firefly.comp): a pixel brighter than this × its brightest
        /// neighbour is a firefly candidate.
        firefly_ratio: f32,
        /// Firefly pass: a candidate is scaled down when the variance of its mean is at least
        /// this × its squared mean (one sample dominates it).
        firefly_dominance: f32,
    }
}

/// One storage-buffer binding of the single descriptor set every kernel uses.
#[derive(Clone, Copy, Debug)]
pub struct Binding {
    pub name: &'static str,
    pub glsl_element: &'static str,
    /// Element size in bytes (std430 array stride).
    pub stride: usize,
    pub doc: &'static str,
}

macro_rules! bindings {
    ($($id:ident = $name:literal : $elem:literal, $stride:expr, $doc:literal;)*) => {
        /// Binding indices.
        #[allow(non_camel_case_types)]
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        #[repr(u32)]
        pub enum B { $($id,)* }
        pub const BINDINGS: &[Binding] = &[
            $(Binding { name: $name, glsl_element: $elem, stride: $stride, doc: $doc },)*
        ];
    };
}

bindings! {
    // --- scene (read-only) ---
    Globals = "globals" : "Globals", core::mem::size_of::<Globals>(), "per-render constants";
    BvhNodes = "bvh_nodes" : "uvec4", 16, "BVH nodes (scene::bvh packing)";
    BvhTriangles = "bvh_triangles" : "vec4", 16, "BVH-order triangles: v0|id, e1, e2";
    VertexPositions = "vertex_positions" : "vec4", 16, "world-space vertex positions (xyz), texture coordinate u (w)";
    VertexNormals = "vertex_normals" : "vec4", 16, "per-vertex shading normals (xyz; 0: none), texture coordinate v (w)";
    TriangleVertices = "triangle_vertices" : "uvec4", 16, "vertex indices (xyz), material (w)";
    TriangleLightPdf = "triangle_light_pdf" : "float", 4, "emitter selection pmf / area; −(1 + group) for a manifold NEE mirror caster; 0 otherwise";
    EmitterTriangles = "emitter_triangles" : "uint", 4, "triangle id of each emitter, then of each manifold NEE refraction caster, then of each mirror caster (by group)";
    EmitterCdf = "emitter_cdf" : "float", 4, "CDF over emitters by power (emitter_count + 1 entries), then per refraction-chain light a CDF over casters (caster_count + 1 each) and the casters' plane-group probabilities (caster_count each), then each caster's plane group (caster_count, u32 bits), then the mirror groups (MIRROR_GROUP_FLOATS each) and each group's CDF over its casters (count + 1 each)";
    Materials = "materials" : "GpuMaterial", core::mem::size_of::<GpuMaterial>(), "materials";
    Lights = "lights" : "GpuLight", core::mem::size_of::<GpuLight>(), "distant lights, then point and spot lights";
    Spectra = "spectra" : "float", 4, "spectra (SPECTRUM_SAMPLES each), then per-material tables";
    Cmf = "cmf" : "vec4", 16, "CIE 1931 x̄ȳz̄ / ∫ȳ per nm (xyz)";
    // --- queues: SoA, one section of `wave_size` elements per field (see glsl/common/queues.glsl) ---
    QueueCounters = "queue_counters" : "uint", 4, "atomic queue sizes (QUEUE_*)";
    DispatchArgs = "dispatch_args" : "uvec4", 16, "indirect dispatch args per queue (xyz)";
    QueueStats = "queue_stats" : "uint", 4, "queue sizes per bounce, summed over waves";
    RayData = "ray_data" : "vec4", 16, "ray queue [half 0/1][origin+tmin | direction+tmax][wave]";
    RaySlot = "ray_slot" : "uint", 4, "ray queue [half 0/1][wave]: path slot";
    HitData = "hit_data" : "vec4", 16, "hit queue [wave]: t, bary u, bary v, triangle id bits";
    HitRay = "hit_ray" : "uint", 4, "hit queue [wave]: index of the ray in the ray queue half read; manifold queue [slot | path factor bits][wave]";
    ShadowData = "shadow_data" : "vec4", 16, "shadow queue [origin+tmax | direction+factor | solve weights | solve info bits][wave]";
    SolveData = "solve_data" : "vec4", 16, "solve queue [ω_i + path factor | weights | info bits: slot, vertex count, light ref, kind][3 wave]";
    // --- path state, per slot ---
    PathState = "path_state" : "uvec4", 16, "rng state, pixel, depth, manifold chain state (PATH_CHAIN_*)";
    PathScalars = "path_scalars" : "vec4", 16, "λ₀ (nm), path factor Π 1/(pdf rr), last bsdf pdf, RR throughput";
    PathContribution = "path_contribution" : "vec4", 16, "[XYZ hits+escapes | XYZ NEE | Stokes hits | Stokes NEE | XYZ manifold NEE | Stokes manifold NEE][wave]";
    // --- path-vertex buffer (docs/PHYSICS.md §4) ---
    PathVertices = "path_vertices" : "vec4", 16, "[field][depth][slot]: position+material, shading normal, geometric normal+Lambertian prefix length, ω_o+uv bits, ω_i+pdf, Lambertian prefix product";
    // --- film ---
    Film = "film" : "vec4", 16, "[texel][section]: the FILM_SECTIONS the film flags enable (film_index)";
    // --- environment map ---
    EnvTexels = "env_texels" : "vec4", 16, "environment map texels, linear sRGB (xyz)";
    EnvCdf = "env_cdf" : "float", 4, "environment map sampling CDFs (marginal rows, then conditional)";
    // --- auxiliary kernels: unit-test kernels and the denoiser ---
    AuxInput = "aux_input" : "vec4", 16, "auxiliary kernels: inputs";
    AuxOutput = "aux_output" : "vec4", 16, "auxiliary kernels: outputs";
    DenoiseParams = "denoise_params" : "DenoiseParams", core::mem::size_of::<DenoiseParams>(), "the denoiser's image size and edge-stopping parameters";
}

/// Bindings no kernel writes (declared `readonly`, which lets the compiler cache loads).
pub const READ_ONLY: &[&str] = &[
    "globals",
    "bvh_nodes",
    "bvh_triangles",
    "vertex_positions",
    "vertex_normals",
    "triangle_vertices",
    "triangle_light_pdf",
    "emitter_triangles",
    "emitter_cdf",
    "materials",
    "lights",
    "spectra",
    "cmf",
    "env_texels",
    "env_cdf",
    "aux_input",
    "denoise_params",
];

/// Every struct shared with GLSL.
pub fn struct_decls() -> Vec<(&'static str, String, Vec<(&'static str, usize, usize)>)> {
    fn one<T: GpuStruct>() -> (&'static str, String, Vec<(&'static str, usize, usize)>) {
        (T::NAME, T::glsl(), T::offsets())
    }
    vec![
        one::<Globals>(),
        one::<GpuMaterial>(),
        one::<GpuLight>(),
        one::<StagePush>(),
        one::<DenoiseParams>(),
    ]
}

/// Most storage buffers one kernel may bind: lavapipe's maxPerStageDescriptorStorageBuffers.
pub const MAX_BINDINGS: usize = 32;

/// Checks that each struct's `#[repr(C)]` offsets equal std430 offsets, and that the
/// binding table fits the device limit.
pub fn check_std430() -> Result<(), String> {
    if BINDINGS.len() > MAX_BINDINGS {
        return Err(format!(
            "{} storage-buffer bindings exceed the limit of {MAX_BINDINGS}",
            BINDINGS.len()
        ));
    }
    for b in SOA_BUFFERS {
        if !BINDINGS.iter().any(|x| x.name == b.binding) {
            return Err(format!("SoA buffer {}: no binding of that name", b.binding));
        }
    }
    for (name, _, offsets) in struct_decls() {
        for (field, rust, std430) in offsets {
            if rust != std430 {
                return Err(format!("{name}.{field}: Rust offset {rust} != std430 offset {std430}"));
            }
        }
    }
    Ok(())
}

/// The GLSL header every kernel includes as "layout.glsl".
pub fn glsl_header() -> String {
    let mut s = String::from("// Generated by build.rs from src/layout.rs. Do not edit.\n");
    s.push_str("#ifndef GLINT_LAYOUT_GLSL\n#define GLINT_LAYOUT_GLSL\n");
    let consts: &[(&str, u32)] = &[
        ("WORKGROUP_SIZE", WORKGROUP_SIZE),
        ("GRID_ROW", GRID_ROW),
        ("QUEUE_RAY0", QUEUE_RAY0),
        ("QUEUE_RAY1", QUEUE_RAY1),
        ("QUEUE_HIT", QUEUE_HIT),
        ("QUEUE_SHADOW", QUEUE_SHADOW),
        ("QUEUE_SOLVE", QUEUE_SOLVE),
        ("QUEUE_MANIFOLD", QUEUE_MANIFOLD),
        ("QUEUE_COUNT", QUEUE_COUNT),
        ("COUNTER_DROPPED", COUNTER_DROPPED),
        ("STATS_PER_BOUNCE", STATS_PER_BOUNCE),
        ("CONNECT_NEE", CONNECT_NEE),
        ("CONNECT_EMITTER_HIT", CONNECT_EMITTER_HIT),
        ("CONNECT_ESCAPE", CONNECT_ESCAPE),
        ("CONNECT_MANIFOLD", CONNECT_MANIFOLD),
        ("MANIFOLD_CHAIN", MANIFOLD_CHAIN),
        ("CONNECT_MANIFOLD_REFLECTION", CONNECT_MANIFOLD_REFLECTION),
        ("MIRROR_GROUP_FLOATS", MIRROR_GROUP_FLOATS),
        ("LIGHT_KIND_TRIANGLE", LIGHT_KIND_TRIANGLE),
        ("LIGHT_KIND_DISTANT", LIGHT_KIND_DISTANT),
        ("LIGHT_KIND_ENVIRONMENT", LIGHT_KIND_ENVIRONMENT),
        ("LIGHT_KIND_POINT", LIGHT_KIND_POINT),
        ("LIGHT_KIND_SHIFT", LIGHT_KIND_SHIFT),
        ("SPOT_NONE", SPOT_NONE),
        ("SPOT_FALLOFF_ANGLE", SPOT_FALLOFF_ANGLE),
        ("SPOT_FALLOFF_COSINE", SPOT_FALLOFF_COSINE),
        ("MATERIAL_LAMBERTIAN", MATERIAL_LAMBERTIAN),
        ("MATERIAL_SMOOTH_DIELECTRIC", MATERIAL_SMOOTH_DIELECTRIC),
        ("MATERIAL_SMOOTH_CONDUCTOR", MATERIAL_SMOOTH_CONDUCTOR),
        ("MATERIAL_ROUGH_CONDUCTOR", MATERIAL_ROUGH_CONDUCTOR),
        ("MATERIAL_ROUGH_DIELECTRIC", MATERIAL_ROUGH_DIELECTRIC),
        ("MATERIAL_THIN_FILM", MATERIAL_THIN_FILM),
        ("MATERIAL_GRATING", MATERIAL_GRATING),
        ("MATERIAL_BIREFRINGENT", MATERIAL_BIREFRINGENT),
        ("MATERIAL_BIREF_RADIAL_AXIS", MATERIAL_BIREF_RADIAL_AXIS),
        ("MATERIAL_BIREF_CRYSTAL_AXIS", MATERIAL_BIREF_CRYSTAL_AXIS),
        ("BIREF_PARAM_THICKNESS", BIREF_PARAM_THICKNESS),
        ("BIREF_PARAM_DELTA_N", BIREF_PARAM_DELTA_N),
        ("BIREF_PARAM_AXIS", BIREF_PARAM_AXIS),
        ("BIREF_PARAM_TEX_WIDTH", BIREF_PARAM_TEX_WIDTH),
        ("BIREF_PARAM_TEX_HEIGHT", BIREF_PARAM_TEX_HEIGHT),
        ("BIREF_PARAM_TEX_ORIGIN", BIREF_PARAM_TEX_ORIGIN),
        ("BIREF_PARAM_TEX_U", BIREF_PARAM_TEX_U),
        ("BIREF_PARAM_TEX_V", BIREF_PARAM_TEX_V),
        ("BIREF_PARAM_TEXELS", BIREF_PARAM_TEXELS),
        ("MATERIAL_COATED_ROUGH", MATERIAL_COATED_ROUGH),
        ("MATERIAL_PLASTIC", MATERIAL_PLASTIC),
        ("MATERIAL_FILM_THICKNESS_UV", MATERIAL_FILM_THICKNESS_UV),
        ("MATERIAL_FILM_COVERAGE", MATERIAL_FILM_COVERAGE),
        ("MATERIAL_POLARIZER", MATERIAL_POLARIZER),
        ("MATERIAL_FILM_THICKNESS_NOISE", MATERIAL_FILM_THICKNESS_NOISE),
        ("MATERIAL_FILM_THICKNESS_TEXTURE", MATERIAL_FILM_THICKNESS_TEXTURE),
        ("PLANAR_TEX_WIDTH", PLANAR_TEX_WIDTH),
        ("PLANAR_TEX_HEIGHT", PLANAR_TEX_HEIGHT),
        ("PLANAR_TEX_ORIGIN", PLANAR_TEX_ORIGIN),
        ("PLANAR_TEX_U", PLANAR_TEX_U),
        ("PLANAR_TEX_V", PLANAR_TEX_V),
        ("PLANAR_TEX_TEXELS", PLANAR_TEX_TEXELS),
        ("MATERIAL_ALBEDO_TEXTURE", MATERIAL_ALBEDO_TEXTURE),
        ("UV_TEX_WIDTH", UV_TEX_WIDTH),
        ("UV_TEX_HEIGHT", UV_TEX_HEIGHT),
        ("UV_TEX_TEXELS", UV_TEX_TEXELS),
        ("MATERIAL_FILM_FREE_STANDING", MATERIAL_FILM_FREE_STANDING),
        ("MATERIAL_FILM_OPAQUE", MATERIAL_FILM_OPAQUE),
        ("MATERIAL_GRATING_COATED", MATERIAL_GRATING_COATED),
        ("MATERIAL_GRATING_CROSSED", MATERIAL_GRATING_CROSSED),
        ("MATERIAL_GRATING_TRANSMISSIVE", MATERIAL_GRATING_TRANSMISSIVE),
        ("MATERIAL_EMISSIVE", MATERIAL_EMISSIVE),
        ("MATERIAL_TWO_SIDED_EMISSION", MATERIAL_TWO_SIDED_EMISSION),
        ("MATERIAL_DISPERSIVE", MATERIAL_DISPERSIVE),
        ("HS_LAMBDA_COUNT", HS_LAMBDA_COUNT),
        ("HS_MU_COUNT", HS_MU_COUNT),
        ("HS_SECTION_LEN", HS_SECTION_LEN),
        ("HS_SECTION_TAU_EXTERIOR", HS_SECTION_TAU_EXTERIOR),
        ("HS_SECTION_TAU_INTERIOR", HS_SECTION_TAU_INTERIOR),
        ("HS_SECTION_NT_EXTERIOR", HS_SECTION_NT_EXTERIOR),
        ("HS_SECTION_NT_INTERIOR", HS_SECTION_NT_INTERIOR),
        ("PSD_ABC", PSD_ABC),
        ("PSD_GAUSSIAN", PSD_GAUSSIAN),
        ("SPECTRUM_SAMPLES", SPECTRUM_SAMPLES),
        ("MODE_SAMPLE_SOLVE", MODE_SAMPLE_SOLVE),
        ("MODE_COHERENT", MODE_COHERENT),
        ("MODE_PC_SAMPLING", MODE_PC_SAMPLING),
        ("MODE_RAY_OPTICS", MODE_RAY_OPTICS),
        ("COHERENCE_SOLVE", COHERENCE_SOLVE),
        ("COHERENCE_TRACK_ALL", COHERENCE_TRACK_ALL),
        ("SOLVE_WHOLE_PATH", SOLVE_WHOLE_PATH),
        ("SPEC_FEATURE_COHERENCE", SPEC_FEATURE_COHERENCE),
        ("SPEC_OPERATION_ANY", SPEC_OPERATION_ANY),
        ("SPEC_FEATURE_CROSSED_GRATING", SPEC_FEATURE_CROSSED_GRATING),
        ("TRAIT_POLARIZING", TRAIT_POLARIZING),
        ("TRAIT_RETARDER", TRAIT_RETARDER),
        ("TRAIT_COHERENCE_SENSITIVE", TRAIT_COHERENCE_SENSITIVE),
        ("TRAIT_NEEDS_D", TRAIT_NEEDS_D),
        ("TRAIT_DISPERSIVE", TRAIT_DISPERSIVE),
        ("TRAIT_DIFFRACTIVE", TRAIT_DIFFRACTIVE),
        ("TRAIT_DELTA_ONLY", TRAIT_DELTA_ONLY),
        ("TRAIT_MANIFOLD_CASTER", TRAIT_MANIFOLD_CASTER),
        ("TRAIT_CROSSED", TRAIT_CROSSED),
        ("TRAIT_MIRROR_CASTER", TRAIT_MIRROR_CASTER),
        ("TRAIT_ONE_SIDED", TRAIT_ONE_SIDED),
        ("TRAIT_THIN_SHEET", TRAIT_THIN_SHEET),
        ("TRAIT_DEPOLARIZING", TRAIT_DEPOLARIZING),
        ("FILM_POLARIZER", FILM_POLARIZER),
        ("FILM_STOKES", FILM_STOKES),
        ("FILM_AOV", FILM_AOV),
        ("DENOISE_SVGF", DENOISE_SVGF),
        ("DENOISE_EAW", DENOISE_EAW),
    ];
    for (n, v) in consts {
        s.push_str(&format!("#define {n} {v}u\n"));
    }
    s.push_str(&format!("#define HS_MU_MIN {HS_MU_MIN:?}\n"));
    for (prefix, fields) in TABLE_RECORDS {
        for (field, offset) in *fields {
            s.push_str(&format!("#define {prefix}_{field} {offset}u\n"));
        }
    }
    // The sections of every SoA buffer (SoaBuffer).
    for b in SOA_BUFFERS {
        for (i, name) in b.sections.iter().enumerate() {
            s.push_str(&format!("#define {name} {i}u\n"));
        }
        if !b.count.is_empty() {
            s.push_str(&format!("#define {} {}u\n", b.count, b.sections.len()));
        }
        s.push_str(&format!(
            "#define {}_CAPACITY {}u\n",
            b.binding.to_uppercase(),
            b.capacity
        ));
    }
    s.push_str(&format!(
        "#define LAMBDA_MIN {LAMBDA_MIN:.1}\n#define LAMBDA_MAX {LAMBDA_MAX:.1}\n"
    ));
    // GLINT_LAMBERTIAN_ONLY (a build-time kernel variant) fixes the kinds when glslang compiles
    // it, so the SPIR-V itself is small: the driver parses and optimizes all of a module's code
    // before it can drop the branches a specialization constant turns off.
    s.push_str(&format!(
        "#ifdef GLINT_LAMBERTIAN_ONLY\nconst uint SPEC_MATERIAL_KINDS = 1u << MATERIAL_LAMBERTIAN;\n\
         const uint SPEC_TRAITS = {LAMBERTIAN_TRAITS}u;\n#else\n\
         layout(constant_id = {SPEC_ID_MATERIAL_KINDS}) const uint SPEC_MATERIAL_KINDS = {SPEC_ALL}u;\n\
         layout(constant_id = {SPEC_ID_TRAITS}) const uint SPEC_TRAITS = {SPEC_ALL}u;\n#endif\n\
         layout(constant_id = {SPEC_ID_FEATURES}) const uint SPEC_FEATURES = {SPEC_DEFAULT_FEATURES}u;\n\
         layout(constant_id = {SPEC_ID_OPERATION}) const uint SPEC_OPERATION = {SPEC_OPERATION_ANY}u;\n"
    ));
    for (_, decl, _) in struct_decls() {
        if !decl.starts_with("struct StagePush") {
            s.push_str(&decl);
        }
    }
    // Push constants: the StagePush fields as a push_constant block.
    let push = StagePush::glsl()
        .replace("struct StagePush {", "layout(push_constant) uniform StagePushBlock {")
        .replace("};\n", "} push;\n");
    s.push_str(&push);
    // Every binding is its own buffer (restrict); kernels only read the scene (readonly).
    for (i, b) in BINDINGS.iter().enumerate() {
        let access = if READ_ONLY.contains(&b.name) {
            "restrict readonly "
        } else {
            "restrict "
        };
        s.push_str(&format!(
            "layout(std430, set = 0, binding = {i}) {access}buffer Binding_{name} {{ {elem} {name}[]; }};\n",
            name = b.name,
            elem = b.glsl_element
        ));
    }
    // The film texel's sections (FILM_SECTIONS): ids, and the index of one in the film.
    for (i, (name, _, _)) in FILM_SECTIONS.iter().enumerate() {
        s.push_str(&format!("#define {name} {i}u\n"));
    }
    s.push_str("uint film_index(uint texel, uint section) {\n    uint flags = globals[0].film_flags, o = 0u;\n");
    for (i, (_, flag, _)) in FILM_SECTIONS.iter().enumerate() {
        let on = if *flag == 0 {
            "true".to_string()
        } else {
            format!("(flags & {flag}u) != 0u")
        };
        s.push_str(&format!("    if (section > {i}u && {on}) ++o;\n"));
    }
    s.push_str("    return texel * globals[0].film_stride + o;\n}\n");
    s.push_str("#endif\n");
    s
}

#[cfg(test)]
mod tests {
    #[test]
    fn structs_match_std430() {
        super::check_std430().unwrap();
    }
    #[test]
    fn biref_texture_is_a_planar_texture_block() {
        use super::*;
        let b = BIREF_PARAM_TEX_WIDTH;
        assert_eq!(BIREF_PARAM_TEX_HEIGHT, b + PLANAR_TEX_HEIGHT);
        assert_eq!(BIREF_PARAM_TEX_ORIGIN, b + PLANAR_TEX_ORIGIN);
        assert_eq!(BIREF_PARAM_TEX_U, b + PLANAR_TEX_U);
        assert_eq!(BIREF_PARAM_TEX_V, b + PLANAR_TEX_V);
        assert_eq!(BIREF_PARAM_TEXELS, b + PLANAR_TEX_TEXELS);
    }
    #[test]
    fn variants_are_the_product_of_the_axes() {
        use super::*;
        let names: Vec<String> = kernel_variants("stages_nee").into_iter().map(|(n, _)| n).collect();
        assert_eq!(names, ["stages_nee", "stages_nee_bvh2"]);
        assert_eq!(kernel_variants("stages_generate").len(), 1);
        assert_eq!(
            variant_name("stages_nee", |a| if a.name == "bvh" { "bvh2" } else { "" }),
            "stages_nee_bvh2"
        );
        assert_eq!(variant_name("stages_generate", |_| "bvh2"), "stages_generate");
        assert_eq!(
            variant_name("stages_solve", |a| if a.name == "materials" {
                "lambertian"
            } else {
                "bvh2"
            }),
            "stages_solve_lambertian"
        );
    }
    #[test]
    fn soa_sections_are_defined_once() {
        let h = super::glsl_header();
        for b in super::SOA_BUFFERS {
            for name in b.sections {
                assert_eq!(h.matches(&format!("#define {name} ")).count(), 1, "{name}");
            }
        }
    }
    #[test]
    fn table_records_are_packed_in_field_order() {
        use super::grating_record as g;
        assert_eq!(
            (
                g::PROFILE,
                g::VECTOR,
                g::COAT_IOR,
                g::CROSSED_PERIOD,
                g::CROSSED_SIN,
                g::WORDS
            ),
            (0, 5, 8, 9, 14, 15)
        );
        let h = super::glsl_header();
        assert!(h.contains("#define GRATING_CROSSED_COS 13u\n"));
        assert!(h.contains("#define HS_MU_MIN 0.004\n"));
    }
    #[test]
    fn header_declares_every_binding() {
        let h = super::glsl_header();
        for b in super::BINDINGS {
            assert!(h.contains(&format!(" {}[]", b.name)), "{}", b.name);
        }
    }
}
