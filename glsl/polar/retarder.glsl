// Linear retarder and ideal linear polarizer (docs/PHYSICS.md §3.4).
//
// MATRIX LAYOUT: GLSL matrices are column-major. The mathematical element M(row r, col c) is
// m[c][r], and the constructor mat4(c0, c1, c2, c3) takes COLUMNS; `M * S` is the textbook
// product.
#ifndef GLINT_POLAR_RETARDER_GLSL
#define GLINT_POLAR_RETARDER_GLSL

// Fast axis at θ from x̂, retardance δ (slow component lags by δ), c = cos2θ, s = sin2θ:
//   [[1,0,0,0],
//    [0, c²+s²cosδ, cs(1−cosδ),  s sinδ],
//    [0, cs(1−cosδ), s²+c²cosδ, −c sinδ],
//    [0, −s sinδ,    c sinδ,      cosδ]]
// A quarter-wave plate at 45° turns x-linear (1,1,0,0) into (1,0,0,−1).
mat4 linear_retarder(float theta, float delta) {
    float c = cos(2.0 * theta), s = sin(2.0 * theta);
    float cd = cos(delta), sd = sin(delta);
    return mat4(vec4(1.0, 0.0, 0.0, 0.0),
                vec4(0.0, c * c + s * s * cd, c * s * (1.0 - cd), -s * sd),
                vec4(0.0, c * s * (1.0 - cd), s * s + c * c * cd, c * sd),
                vec4(0.0, s * sd, -c * sd, cd));
}

// Ideal linear polarizer, transmission axis at θ from x̂, c = cos2θ, s = sin2θ:
//   ½[[1,c,s,0],[c,c²,cs,0],[s,cs,s²,0],[0,0,0,0]]  (symmetric).
mat4 linear_polarizer(float theta) {
    float c = cos(2.0 * theta), s = sin(2.0 * theta);
    return 0.5 * mat4(vec4(1.0, c, s, 0.0),
                      vec4(c, c * c, c * s, 0.0),
                      vec4(s, c * s, s * s, 0.0),
                      vec4(0.0));
}
#endif
