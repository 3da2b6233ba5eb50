// What the denoiser's kernels share (docs/denoising.md): the parameters and the luminance.
#define P denoise_params[0]

// Rec. 709 luminance of linear sRGB.
float luminance(vec3 c) { return dot(c, vec3(0.2126, 0.7152, 0.0722)); }
