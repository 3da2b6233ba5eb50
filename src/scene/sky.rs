//! Procedural daylight: the Preetham, Shirley & Smits (1999) analytic clear sky, baked into an
//! equirectangular environment map, and its sun as a distant light.
//!
//! * **Sky** (Preetham 1999, Eqs. 3–4 and Appendix A.2): luminance Y and chromaticity x, y
//!   each follow the Perez distribution F(θ, γ) = (1 + A e^{B/cos θ})(1 + C e^{Dγ} + E cos²γ),
//!   θ the view's zenith angle and γ its angle to the sun, scaled to the zenith values:
//!   Y(θ, γ) = Y_z F(θ, γ) / F(0, θ_s). The coefficients are linear in the turbidity T; the
//!   zenith luminance (kcd/m²) and chromaticity are the paper's fits in T and θ_s.
//! * **Sun** (Preetham 1999, Appendix A.3, reduced) [A]: the extraterrestrial sun as a 5778 K
//!   blackbody of illuminance 128 klux, attenuated by Rayleigh scattering
//!   τ_R = exp(−0.008735 λ^−4.08 m) and Ångström aerosol extinction τ_a = exp(−β λ^−α m)
//!   (λ in µm, α = 1.3, β = 0.04608 T − 0.04586) with the Kasten–Young air mass m. Ozone,
//!   water vapour and mixed-gas absorption are left out: the sun comes out a little bluer
//!   than measured daylight at low elevation.
//! * **Units:** sky radiance in kcd/m² and sun irradiance in klux, both times `scale`.
//!   The default scale 0.05 makes a white Lambertian surface under a 45° sun (T = 3) about
//!   Y = 1.
//! * **Below the horizon**, where the model is undefined, the map holds a uniform ground of
//!   radiance `ground_albedo` · E_h / π, E_h the horizontal illuminance from sky and sun.
//! * Preetham's fits are meant for 2 ≤ T ≤ 10 and a sun above the horizon; the loader
//!   enforces both.

use super::model::{DistantLight, EnvironmentMap, SampledSpectrum, SPECTRUM_SAMPLES};
use crate::spectral::{self, grid::wavelength_nm, xyz_to_linear_srgb};
use glam::Vec3;
use std::f64::consts::PI;
use std::path::PathBuf;

/// Angular diameter of the sun, degrees.
pub const SUN_ANGULAR_DIAMETER_DEG: f32 = 0.53;
/// Default radiance scale (module docs).
pub const DEFAULT_SCALE: f64 = 0.05;
/// Default ground albedo below the horizon.
pub const DEFAULT_GROUND_ALBEDO: f64 = 0.2;
/// Default map resolution.
pub const DEFAULT_RESOLUTION: [u32; 2] = [256, 128];
/// Turbidity range of Preetham's fits.
pub const TURBIDITY_RANGE: (f64, f64) = (2.0, 10.0);
/// Extraterrestrial solar illuminance, klux.
const SOLAR_ILLUMINANCE_KLUX: f64 = 128.0;
/// Photospheric colour temperature used for the extraterrestrial spectrum [A].
const SUN_KELVIN: f32 = 5778.0;

/// A Preetham sky as the scene describes it.
#[derive(Clone, Debug, PartialEq)]
pub struct SkyParams {
    /// Unit direction in which sunlight travels (toward the scene); must point down.
    pub sun_travel: Vec3,
    pub turbidity: f64,
    pub scale: f64,
    pub ground_albedo: f64,
    pub resolution: [u32; 2],
}

/// Perez coefficients A..E for one quantity.
#[derive(Clone, Copy, Debug)]
struct Perez([f64; 5]);

impl Perez {
    /// Preetham 1999, Appendix A.2: coefficients of Y, x and y, linear in T.
    fn luminance(t: f64) -> Self {
        Perez([
            0.1787 * t - 1.4630,
            -0.3554 * t + 0.4275,
            -0.0227 * t + 5.3251,
            0.1206 * t - 2.5771,
            -0.0670 * t + 0.3703,
        ])
    }
    fn x(t: f64) -> Self {
        Perez([
            -0.0193 * t - 0.2592,
            -0.0665 * t + 0.0008,
            -0.0004 * t + 0.2125,
            -0.0641 * t - 0.8989,
            -0.0033 * t + 0.0452,
        ])
    }
    fn y(t: f64) -> Self {
        Perez([
            -0.0167 * t - 0.2608,
            -0.0950 * t + 0.0092,
            -0.0079 * t + 0.2102,
            -0.0441 * t - 1.6537,
            -0.0109 * t + 0.0529,
        ])
    }
    /// F(θ, γ) (Preetham Eq. 3), from cos θ > 0 and γ.
    fn eval(&self, cos_theta: f64, gamma: f64) -> f64 {
        let [a, b, c, d, e] = self.0;
        (1.0 + a * (b / cos_theta).exp()) * (1.0 + c * (d * gamma).exp() + e * gamma.cos().powi(2))
    }
}

/// Zenith luminance (kcd/m²) and chromaticity (Preetham Appendix A.2).
fn zenith(t: f64, theta_s: f64) -> (f64, f64, f64) {
    let chi = (4.0 / 9.0 - t / 120.0) * (PI - 2.0 * theta_s);
    let y_z = (4.0453 * t - 4.9710) * chi.tan() - 0.2155 * t + 2.4192;
    let th = [theta_s.powi(3), theta_s.powi(2), theta_s, 1.0];
    let tt = [t * t, t, 1.0];
    let mx = [
        [0.00166, -0.00375, 0.00209, 0.0],
        [-0.02903, 0.06377, -0.03202, 0.00394],
        [0.11693, -0.21196, 0.06052, 0.25886],
    ];
    let my = [
        [0.00275, -0.00610, 0.00317, 0.0],
        [-0.04214, 0.08970, -0.04153, 0.00516],
        [0.15346, -0.26756, 0.06670, 0.26688],
    ];
    let bilinear = |m: &[[f64; 4]; 3]| -> f64 {
        (0..3)
            .map(|i| tt[i] * (0..4).map(|j| m[i][j] * th[j]).sum::<f64>())
            .sum()
    };
    (y_z, bilinear(&mx), bilinear(&my))
}

/// The sky model for one sun position and turbidity.
pub struct PreethamSky {
    to_sun: [f64; 3],
    theta_s: f64,
    zenith: (f64, f64, f64),
    perez: [Perez; 3],
    norm: [f64; 3],
}

impl PreethamSky {
    pub fn new(sun_travel: Vec3, turbidity: f64) -> Self {
        let s = (-sun_travel.as_dvec3()).normalize();
        let theta_s = s.y.clamp(-1.0, 1.0).acos();
        let perez = [Perez::luminance(turbidity), Perez::x(turbidity), Perez::y(turbidity)];
        let norm = perez.map(|p| p.eval(1.0, theta_s));
        PreethamSky {
            to_sun: s.to_array(),
            theta_s,
            zenith: zenith(turbidity, theta_s),
            perez,
            norm,
        }
    }

    /// CIE xyY of the sky toward unit `dir` (y up); `None` at or below the horizon.
    pub fn xy_luminance(&self, dir: [f64; 3]) -> Option<(f64, f64, f64)> {
        if dir[1] <= 1e-4 {
            return None;
        }
        let cos_g = (dir[0] * self.to_sun[0] + dir[1] * self.to_sun[1] + dir[2] * self.to_sun[2]).clamp(-1.0, 1.0);
        let gamma = cos_g.acos();
        let f = |k: usize| self.perez[k].eval(dir[1], gamma) / self.norm[k];
        let (yz, xz, yzc) = self.zenith;
        Some((xz * f(1), yzc * f(2), (yz * f(0)).max(0.0)))
    }

    /// Linear sRGB (glint's env-map convention: rgb (1,1,1) has Y = 1) of the sky toward `dir`.
    pub fn rgb(&self, dir: [f64; 3]) -> Option<[f32; 3]> {
        self.xy_luminance(dir).map(xyy_to_rgb)
    }

    /// Zenith angle of the sun, radians.
    pub fn sun_zenith(&self) -> f64 {
        self.theta_s
    }
}

/// Linear sRGB (clamped at 0) of CIE xyY.
fn xyy_to_rgb((x, y, lum): (f64, f64, f64)) -> [f32; 3] {
    let y = y.max(1e-6);
    let xyz = [x * lum / y, lum, (1.0 - x - y) * lum / y].map(|v| v as f32);
    xyz_to_linear_srgb(xyz).map(|c| c.max(0.0))
}

/// Kasten–Young (1989) relative optical air mass at zenith angle `theta` (radians).
pub fn air_mass(theta: f64) -> f64 {
    let deg = theta.to_degrees().min(90.0);
    1.0 / (theta.cos().max(0.0) + 0.50572 * (96.07995 - deg).powf(-1.6364))
}

/// Spectral transmittance of the atmosphere toward the sun (module docs), on the grid.
pub fn sun_transmittance(theta_s: f64, turbidity: f64) -> Vec<f64> {
    let m = air_mass(theta_s);
    let beta = 0.04608 * turbidity - 0.04586;
    (0..SPECTRUM_SAMPLES)
        .map(|i| {
            let l_um = wavelength_nm(i) as f64 * 1e-3;
            let rayleigh = (-0.008735 * l_um.powf(-4.08) * m).exp();
            let aerosol = (-beta * l_um.powf(-1.3) * m).exp();
            rayleigh * aerosol
        })
        .collect()
}

/// The sun as a distant light: its spectrum (Y = 1) and irradiance normal to the beam, in
/// klux × `scale`.
pub fn sun_light(params: &SkyParams) -> (SampledSpectrum, f32) {
    let sky = PreethamSky::new(params.sun_travel, params.turbidity);
    let top = spectral::blackbody(SUN_KELVIN);
    let tau = sun_transmittance(sky.sun_zenith(), params.turbidity);
    let ground = SampledSpectrum(top.0.iter().zip(&tau).map(|(&e, &t)| (e as f64 * t) as f32).collect());
    // `top` has Y = 1, so Y(ground) is the luminous transmittance.
    let luminous_t = spectral::luminance(&ground);
    let spectrum = spectral::normalised_to_unit_luminance(&ground);
    let irradiance = SOLAR_ILLUMINANCE_KLUX * luminous_t * params.scale;
    (spectrum, irradiance as f32)
}

/// Direction of texel centre (i, j) of a `w`×`h` equirectangular map (model::EnvironmentMap).
fn texel_direction(i: u32, j: u32, w: u32, h: u32) -> [f64; 3] {
    let phi = 2.0 * PI * (i as f64 + 0.5) / w as f64;
    let theta = PI * (j as f64 + 0.5) / h as f64;
    [theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin()]
}

/// Bake the sky (and the ground below the horizon) into an environment map. `sun_irradiance`
/// (klux × scale, normal to the beam) lights the ground.
pub fn bake(params: &SkyParams, sun_irradiance: f32) -> EnvironmentMap {
    let sky = PreethamSky::new(params.sun_travel, params.turbidity);
    let [w, h] = params.resolution;
    let scale = params.scale as f32;
    let mut rgb = vec![[0.0f32; 3]; (w * h) as usize];
    // Horizontal illuminance from the sky (Y only, the map's own quadrature), for the ground.
    let mut e_sky = 0.0f64;
    for j in 0..h {
        let theta = PI * (j as f64 + 0.5) / h as f64;
        let d_omega = (2.0 * PI / w as f64) * (PI / h as f64) * theta.sin();
        for i in 0..w {
            let dir = texel_direction(i, j, w, h);
            if let Some(xyy) = sky.xy_luminance(dir) {
                e_sky += xyy.2 * params.scale * dir[1] * d_omega;
                rgb[(j * w + i) as usize] = xyy_to_rgb(xyy).map(|v| v * scale);
            }
        }
    }
    let cos_sun = sky.sun_zenith().cos().max(0.0);
    let e_h = e_sky + sun_irradiance as f64 * cos_sun;
    let ground = (params.ground_albedo * e_h / PI) as f32;
    for j in 0..h {
        for i in 0..w {
            if texel_direction(i, j, w, h)[1] <= 1e-4 {
                rgb[(j * w + i) as usize] = [ground; 3];
            }
        }
    }
    EnvironmentMap {
        path: PathBuf::from(format!(
            "<preetham sky T={} sun zenith {:.1}°>",
            params.turbidity,
            sky.sun_zenith().to_degrees()
        )),
        width: w,
        height: h,
        rgb,
    }
}

/// The sun and the baked sky for `params`.
pub fn daylight(params: &SkyParams) -> (DistantLight, SampledSpectrum, EnvironmentMap) {
    let (spectrum, irradiance) = sun_light(params);
    let map = bake(params, irradiance);
    let sun = DistantLight {
        direction: params.sun_travel,
        angular_diameter: SUN_ANGULAR_DIAMETER_DEG.to_radians(),
        spectrum: 0, // the loader sets the index of `spectrum`
        irradiance,
    };
    (sun, spectrum, map)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(elev_deg: f64, t: f64) -> SkyParams {
        let e = elev_deg.to_radians();
        SkyParams {
            sun_travel: -Vec3::new(e.cos() as f32, e.sin() as f32, 0.0),
            turbidity: t,
            scale: 1.0,
            ground_albedo: 0.2,
            resolution: [128, 64],
        }
    }

    #[test]
    fn zenith_luminance_matches_preetham_fit() {
        // Hand-evaluated Appendix A.2 at T = 3, θ_s = 45°: χ = (4/9 − 1/40)·π/2.
        let chi: f64 = (4.0 / 9.0 - 3.0 / 120.0) * (PI / 2.0);
        let expect = (4.0453 * 3.0 - 4.9710) * chi.tan() - 0.2155 * 3.0 + 2.4192;
        let (y, x, yc) = zenith(3.0, PI / 4.0);
        assert!((y - expect).abs() < 1e-12 && (y - 7.33).abs() < 0.05, "Y_z = {y}");
        // A clear sky's zenith is bluish white: x, y near (0.26..0.30).
        assert!((0.24..0.31).contains(&x) && (0.25..0.32).contains(&yc), "x {x} y {yc}");
    }

    #[test]
    fn sky_is_brightest_near_the_sun_and_bluer_away_from_it() {
        let p = params(30.0, 3.0);
        let sky = PreethamSky::new(p.sun_travel, p.turbidity);
        let s = -p.sun_travel.as_dvec3();
        let near = [s.x * 0.99, (s.y + 0.1).min(0.99), 0.0];
        let n = (near[0] * near[0] + near[1] * near[1]).sqrt();
        let near = [near[0] / n, near[1] / n, 0.0];
        let away = [-s.x, s.y, 0.0];
        let (_, _, y_near) = sky.xy_luminance(near).unwrap();
        let (_, _, y_away) = sky.xy_luminance(away).unwrap();
        assert!(y_near > 2.0 * y_away, "{y_near} vs {y_away}");
        let zen = sky.rgb([0.0, 1.0, 0.0]).unwrap();
        assert!(zen[2] > zen[0], "zenith should be blue: {zen:?}");
        assert!(sky.xy_luminance([1.0, 0.0, 0.0]).is_none());
    }

    #[test]
    fn sun_reddens_toward_the_horizon_and_dims_with_turbidity() {
        let (high, e_high) = sun_light(&params(60.0, 3.0));
        let (low, e_low) = sun_light(&params(5.0, 3.0));
        let (_, e_hazy) = sun_light(&params(60.0, 8.0));
        let ratio = |s: &SampledSpectrum| spectral::grid::eval(s, 650.0) / spectral::grid::eval(s, 450.0);
        assert!(ratio(&low) > 1.3 * ratio(&high));
        assert!(e_low < e_high && e_hazy < e_high);
        // Clear-sky direct normal illuminance at 60° elevation is about 80–110 klux.
        assert!((75.0..115.0).contains(&e_high), "{e_high}");
        assert!((spectral::luminance(&high) - 1.0).abs() < 1e-4);
    }

    #[test]
    fn baked_map_is_finite_and_default_scale_gives_unit_white() {
        let mut p = params(45.0, 3.0);
        p.scale = DEFAULT_SCALE;
        let (sun, _, map) = daylight(&p);
        assert!(map.rgb.iter().all(|c| c.iter().all(|v| v.is_finite() && *v >= 0.0)));
        // Horizontal illuminance / π = radiance of a white Lambertian floor.
        let (w, h) = (map.width, map.height);
        let mut e = 0.0f64;
        for j in 0..h / 2 {
            let theta = PI * (j as f64 + 0.5) / h as f64;
            let dw = (2.0 * PI / w as f64) * (PI / h as f64) * theta.sin();
            for i in 0..w {
                let c = map.rgb[(j * w + i) as usize];
                let y = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
                e += y as f64 * theta.cos() * dw;
            }
        }
        e += sun.irradiance as f64 * (PI / 4.0).cos();
        let white = e / PI;
        assert!((0.6..1.6).contains(&white), "white floor Y = {white}");
    }
}
