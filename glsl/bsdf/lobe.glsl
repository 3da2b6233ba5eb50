// Recorded lobe ids (vertex flags, bits 0..7) and the delta flag (bit 8), shared by the BSDFs
// and by the stages that record vertices without evaluating a BSDF (manifold NEE).
#ifndef GLINT_LOBE_GLSL
#define GLINT_LOBE_GLSL
#define LOBE_REFLECTION 0u
#define LOBE_TRANSMISSION 1u
#define LOBE_DELTA_BIT 256u

// The non-delta lobe that connects wo and wi: reflection if they leave on the same side of the
// geometric normal, else transmission.
uint lobe_between(vec3 ng, vec3 wo, vec3 wi) {
    return dot(ng, wo) * dot(ng, wi) > 0.0 ? LOBE_REFLECTION : LOBE_TRANSMISSION;
}
#endif
