//! Textures on a planar projection (src/scene/texture.rs reads the image): the shared part of
//! `dn_texture` (birefringent, docs/PHYSICS.md §6.7) and `thickness_texture` (thin_film and
//! coated_rough, §6.5 [A]).
//!
//! ```toml
//! thickness_texture = { path = "textures/soap.png", origin = [x, y, z], u = [..], v = [..], min = 0.5, max = 1.5 }
//! #   grayscale PNG (8/16 bit) or EXR, relative to the scene file; the image spans
//! #   origin + s u + t v (s along its width, t down from its top row; u, v in m, non-zero and
//! #   not parallel), bilinear between texel centres, clamped at the edges (no wrap); every layer
//! #   thickness × (min + (max − min) × value), 0 <= min <= max, max > 0; with thickness_noise
//! #   the two factors multiply
//! thickness_texture = { path = "film.png", channel = "g", min = 0.5, max = 1.0 }
//! #   without origin, u, v: one channel ("r", "g", "b"; default "r") of an RGB image on the
//! #   mesh's texture coordinates (as albedo_texture: repeating, bilinear), PNG read as data
//! #   unless srgb = true, or EXR; or { embedded = NAME, .. } for an image an importer decoded
//! ```
use super::*;
use crate::scene::raw::RawCoverage;
use crate::scene::texture::{read_gray_texture, read_rgb_texture};
use crate::scene::{FilmCoverage, ThicknessMap, UvChannel};

impl Builder<'_> {
    /// `albedo_texture = { path, srgb }`: an RGB image on the mesh's texture coordinates
    /// (model::UvTexture), PNG (sRGB-decoded unless `srgb = false`) or EXR (linear), relative to
    /// the scene file.
    pub(crate) fn uv_texture(&self, t: &S<RawUvTexture>, field: &str) -> R<UvTexture> {
        let r = t.get_ref();
        self.uv_image(
            &r.path,
            &r.embedded,
            r.srgb.as_ref().map(|v| *v.get_ref()),
            t.span(),
            field,
        )
    }

    /// An RGB image on texture coordinates from exactly one of `path` (relative to the scene
    /// file; PNG sRGB-decoded unless `srgb` is false, EXR linear) and `embedded` (an image an
    /// importer decoded).
    fn uv_image(
        &self,
        path: &Option<S<String>>,
        embedded: &Option<S<String>>,
        srgb: Option<bool>,
        span: std::ops::Range<usize>,
        field: &str,
    ) -> R<UvTexture> {
        let path = match (path, embedded) {
            (Some(p), None) => p,
            (None, Some(name)) => {
                return match self.images.iter().find(|(n, _)| n == name.get_ref()) {
                    Some((_, image)) => Ok(image.clone()),
                    None => self.err(
                        name.span(),
                        &format!("{field}.embedded"),
                        format!(
                            "no embedded image `{}` (embedded images come from imported glTF files; use `path`)",
                            name.get_ref()
                        ),
                    ),
                };
            }
            _ => {
                return self.err(
                    span,
                    field,
                    "a texture on texture coordinates needs exactly one of `path` (an image file) and `embedded`",
                )
            }
        };
        let file = self.source.parent().unwrap_or(Path::new(".")).join(path.get_ref());
        let (width, height, rgb) =
            read_rgb_texture(&file, srgb).map_err(|e| self.cx.at(path.span(), format!("{field}.path"), e))?;
        Ok(UvTexture {
            path: file,
            width,
            height,
            rgb,
        })
    }

    /// Reads the image at `path` (relative to the scene file) and checks its projection.
    pub(crate) fn planar_texture(
        &self,
        path: &S<String>,
        origin: &S<Exact<f64, 3>>,
        u: &S<Exact<f64, 3>>,
        v: &S<Exact<f64, 3>>,
        field: &str,
    ) -> R<PlanarTexture> {
        let sub = |n: &str| format!("{field}.{n}");
        let file = self.source.parent().unwrap_or(Path::new(".")).join(path.get_ref());
        let (width, height, texels) = read_gray_texture(&file).map_err(|e| self.cx.at(path.span(), sub("path"), e))?;
        let origin_w = self.vec3(origin, &sub("origin"))?;
        let (uw, vw) = (self.vec3(u, &sub("u"))?, self.vec3(v, &sub("v"))?);
        if !(uw.cross(vw).length() > 1e-12 * uw.length_squared().max(vw.length_squared())) || uw.length() == 0.0 {
            return self.err(v.span(), &sub("v"), "`u` and `v` must be non-zero and not parallel");
        }
        Ok(PlanarTexture {
            path: file,
            width,
            height,
            texels,
            origin: origin_w,
            u: uw,
            v: vw,
        })
    }

    /// A texture channel: "r", "g" or "b" (0, 1, 2), default "r".
    fn channel(&self, c: &Option<S<String>>, field: &str) -> R<u32> {
        match c {
            None => Ok(0),
            Some(c) => match c.get_ref().as_str() {
                "r" => Ok(0),
                "g" => Ok(1),
                "b" => Ok(2),
                other => self.err(
                    c.span(),
                    field,
                    format!("must be \"r\", \"g\" or \"b\", got \"{other}\""),
                ),
            },
        }
    }

    /// One channel of an RGB image on texture coordinates (`path` or `embedded`, read as data
    /// unless `srgb`), whose values must lie in [0, 1] (`what` names them in the error).
    fn uv_channel(
        &self,
        path: &Option<S<String>>,
        embedded: &Option<S<String>>,
        channel: &Option<S<String>>,
        srgb: &Option<S<bool>>,
        span: std::ops::Range<usize>,
        field: &str,
        what: &str,
    ) -> R<UvChannel> {
        let channel = self.channel(channel, &format!("{field}.channel"))?;
        let srgb = Some(srgb.as_ref().is_some_and(|v| *v.get_ref()));
        let texture = self.uv_image(path, embedded, srgb, span.clone(), field)?;
        if let Some(x) = texture
            .rgb
            .iter()
            .map(|p| p[channel as usize])
            .find(|x| !(0.0..=1.0).contains(x))
        {
            return self.err(
                span,
                field,
                format!("{}: {what} must lie in [0, 1], found {x}", texture.path.display()),
            );
        }
        Ok(UvChannel { texture, channel })
    }

    /// `coverage = { factor, path | embedded, channel, srgb }` (thin_film): the film's coverage
    /// F = factor × the texture's channel, each in [0, 1].
    pub(crate) fn film_coverage(&self, c: &S<RawCoverage>, field: &str) -> R<FilmCoverage> {
        let r = c.get_ref();
        let sub = |n: &str| format!("{field}.{n}");
        let factor = match &r.factor {
            Some(f) => {
                let x = self.num(f, &sub("factor"))?;
                if !(0.0..=1.0).contains(&x) {
                    return self.err(
                        f.span(),
                        &sub("factor"),
                        format!("must be in [0, 1], got {}", fmt_num(x as f64)),
                    );
                }
                x
            }
            None => 1.0,
        };
        let texture = if r.path.is_some() || r.embedded.is_some() {
            Some(self.uv_channel(
                &r.path,
                &r.embedded,
                &r.channel,
                &r.srgb,
                c.span(),
                field,
                "coverage values",
            )?)
        } else {
            for (name, given) in [
                ("channel", r.channel.as_ref().map(|v| v.span())),
                ("srgb", r.srgb.as_ref().map(|v| v.span())),
            ] {
                if let Some(at) = given {
                    return self.err(
                        at,
                        &sub(name),
                        format!("`{name}` needs a texture (`path` or `embedded`)"),
                    );
                }
            }
            None
        };
        Ok(FilmCoverage { factor, texture })
    }

    /// `thickness_texture = { path, origin, u, v, min, max }` (module docs).
    pub(crate) fn thickness_texture(&self, t: &S<RawThicknessTexture>, field: &str) -> R<ThicknessTexture> {
        let r = t.get_ref();
        let sub = |n: &str| format!("{field}.{n}");
        let min = self.non_negative(&r.min, &sub("min"))?;
        let max = self.positive(&r.max, &sub("max"))?;
        if max < min {
            return self.err(
                r.max.span(),
                &sub("max"),
                format!(
                    "must not be below `min` = {}, got {}",
                    fmt_num(min as f64),
                    fmt_num(max as f64)
                ),
            );
        }
        let map = match (&r.origin, &r.u, &r.v) {
            (Some(origin), Some(u), Some(v)) => {
                for (name, given) in [
                    ("channel", r.channel.as_ref().map(|c| c.span())),
                    ("srgb", r.srgb.as_ref().map(|c| c.span())),
                    ("embedded", r.embedded.as_ref().map(|c| c.span())),
                ] {
                    if let Some(at) = given {
                        return self.err(
                            at,
                            &sub(name),
                            format!("`{name}` is for a thickness texture on texture coordinates (without `origin`, `u`, `v`)"),
                        );
                    }
                }
                let Some(path) = &r.path else {
                    return self.err(
                        t.span(),
                        &sub("path"),
                        "a planar thickness texture needs `path` (a grayscale image)",
                    );
                };
                let map = self.planar_texture(path, origin, u, v, field)?;
                if let Some(x) = map.texels.iter().find(|x| !(0.0..=1.0).contains(*x)) {
                    return self.err(
                        path.span(),
                        &sub("path"),
                        format!(
                            "{}: thickness texture values must lie in [0, 1] (min at 0, max at 1), found {x}",
                            map.path.display()
                        ),
                    );
                }
                ThicknessMap::Planar(map)
            }
            (None, None, None) => ThicknessMap::Uv(self.uv_channel(
                &r.path,
                &r.embedded,
                &r.channel,
                &r.srgb,
                t.span(),
                field,
                "thickness texture values (min at 0, max at 1)",
            )?),
            _ => return self.err(
                t.span(),
                field,
                "give all of `origin`, `u`, `v` (a planar projection) or none of them (the mesh's texture coordinates)",
            ),
        };
        Ok(ThicknessTexture { map, min, max })
    }
}

#[cfg(test)]
mod tests {
    use crate::layout::*;
    use crate::scene::{
        load_str, CoatedRough, MaterialKind, Scene, ThicknessMap, ThicknessNoise, ThicknessTexture, ThinFilm,
    };
    use glam::{Vec2, Vec3};
    use std::path::Path;

    /// A folder with an 8-bit grayscale `w` × `h` PNG `name` holding `texels`.
    fn texture_dir(tag: &str, name: &str, w: u32, h: u32, texels: &[u8]) -> crate::test_dir::TempDir {
        let dir = crate::test_dir::TempDir::new(&format!("thickness-tex-{tag}"));
        let file = std::fs::File::create(dir.join(name)).unwrap();
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        enc.write_header().unwrap().write_image_data(texels).unwrap();
        dir
    }

    fn scene(material: &str) -> String {
        format!(
            "[camera]\nposition = [0, 0, 3]\nlook_at = [0, 0, 0]\nfov = 40\nresolution = [8, 8]\n\
             [[material]]\nname = \"film\"\n{material}\n\
             [[shape]]\ntype = \"quad\"\nsize = [1, 1]\nmaterial = \"film\"\n\
             [[light]]\ntype = \"environment\"\nradiance = 1.0\n"
        )
    }

    fn load(material: &str, file: &Path) -> Result<Scene, String> {
        load_str(&scene(material), file).map_err(|e| e.to_string())
    }

    const THIN: &str = "type = \"thin_film\"\nlayers = [{ thickness = 250.0, ior = 2.0 }]\nsubstrate = \"au\"";
    const COATED: &str = "type = \"coated_rough\"\nior = \"cu\"\nlayers = [{ thickness = 110.0, ior = \"cu2o\" }]\n\
                          sigma_h = 0.03\npsd = { type = \"abc\", b = 4.0 }";
    const TEX: &str = "thickness_texture = { path = \"d.png\", origin = [-1, 1, 0], u = [4, 0, 0], v = [0, -2, 0], \
                       min = 0.5, max = 1.5 }";

    fn texture_of(s: &Scene) -> (&ThicknessTexture, Option<ThicknessNoise>) {
        match &s.materials[0].kind {
            MaterialKind::ThinFilm(ThinFilm {
                thickness_texture: Some(t),
                thickness_noise,
                ..
            })
            | MaterialKind::CoatedRough(CoatedRough {
                thickness_texture: Some(t),
                thickness_noise,
                ..
            }) => (t, *thickness_noise),
            k => panic!("{k:?}"),
        }
    }

    #[test]
    fn accepts_thin_film_and_coated_rough_alone_and_with_noise() {
        // 4 × 2: values 0, 0.2, 0.4, 0.6 / 0.8, 1, 1, 1.
        let dir = texture_dir("ok", "d.png", 4, 2, &[0, 51, 102, 153, 204, 255, 255, 255]);
        let file = dir.join("s.toml");
        for base in [THIN, COATED] {
            for noise in ["", "\nthickness_noise = { amplitude = 0.2, scale_mm = 10.0 }"] {
                let s = load(&format!("{base}\n{TEX}{noise}"), &file).unwrap_or_else(|e| panic!("{e}"));
                let (t, n) = texture_of(&s);
                assert_eq!(n.is_some(), !noise.is_empty());
                let ThicknessMap::Planar(map) = &t.map else {
                    panic!("{:?}", t.map)
                };
                assert_eq!((t.min, t.max, map.width, map.height), (0.5, 1.5, 4, 2));
                assert_eq!(map.texels, [0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.0, 1.0]);
                assert_eq!(map.path, dir.join("d.png"));
                assert_eq!(
                    (map.origin, map.u),
                    (Vec3::new(-1.0, 1.0, 0.0), Vec3::new(4.0, 0.0, 0.0))
                );
                // Texel (0, 0)'s centre is 1/8 of u and 1/4 of v from the origin; beyond the
                // image's edges the edge texels hold (clamped, no wrap).
                let centre = |i: f32, j: f32| Vec3::new(-1.0 + 4.0 * (i + 0.5) / 4.0, 1.0 - 2.0 * (j + 0.5) / 2.0, 0.0);
                assert_eq!(t.scale_at(centre(0.0, 0.0), Vec2::ZERO), 0.5);
                assert!((t.scale_at(centre(1.0, 0.0), Vec2::ZERO) - 0.7).abs() < 1e-6);
                assert!(
                    (t.scale_at(centre(0.5, 0.0), Vec2::ZERO) - 0.6).abs() < 1e-6,
                    "bilinear"
                );
                assert_eq!(
                    t.scale_at(Vec3::new(-5.0, 5.0, 0.0), Vec2::ZERO),
                    0.5,
                    "clamped, not wrapped"
                );
                assert_eq!(t.scale_at(Vec3::new(9.0, -9.0, 0.0), Vec2::ZERO), 1.5);
                assert!((t.scale_at(Vec3::new(9.0, 5.0, 3.0), Vec2::ZERO) - 1.1).abs() < 1e-6);

                // Packing: the flag, and min, max and a planar texture block after the stack
                // (and after the noise's 3 floats).
                let mut tables = Vec::new();
                let g = crate::render::gpu_scene::materials_with_tables(&s, 0, &mut tables);
                let m = &g[0];
                assert_ne!(m.flags & MATERIAL_FILM_THICKNESS_TEXTURE, 0);
                assert_eq!(m.flags & MATERIAL_FILM_THICKNESS_NOISE != 0, !noise.is_empty());
                let o = tables.len() - 8 - PLANAR_TEX_TEXELS as usize - 2;
                assert_eq!(&tables[o..o + 2], &[0.5, 1.5]);
                if !noise.is_empty() {
                    assert_eq!(tables[o - 3], 0.2, "the noise's amplitude precedes the texture");
                }
                let b = o + 2;
                assert_eq!(tables[b + PLANAR_TEX_WIDTH as usize], 4.0);
                assert_eq!(tables[b + PLANAR_TEX_U as usize], 0.25); // u / |u|²
                assert_eq!(tables[b + PLANAR_TEX_V as usize + 1], -0.5);
                assert_eq!(tables[b + PLANAR_TEX_TEXELS as usize + 5], 1.0);
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// One channel of an RGB image on texture coordinates: read as data (no sRGB curve), the
    /// channel packed before a UV texture block.
    #[test]
    fn reads_a_channel_on_texture_coordinates() {
        let dir = crate::test_dir::TempDir::new("thickness-tex-uv");
        let file = std::fs::File::create(dir.join("t.png")).unwrap();
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), 2, 1);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.write_header()
            .unwrap()
            .write_image_data(&[255, 51, 0, 0, 204, 255])
            .unwrap();
        let body = format!("{THIN}\nthickness_texture = {{ path = \"t.png\", channel = \"g\", min = 0.5, max = 1.0 }}");
        let s = load(&body, &dir.join("s.toml")).unwrap_or_else(|e| panic!("{e}"));
        let (t, _) = texture_of(&s);
        let ThicknessMap::Uv(c) = &t.map else {
            panic!("{:?}", t.map)
        };
        assert_eq!((c.channel, c.texture.width, c.texture.height), (1, 2, 1));
        // Texel centres at u = 1/4 and 3/4: G = 0.2 and 0.8 as stored.
        assert!((t.scale_at(Vec3::ZERO, Vec2::new(0.25, 0.5)) - 0.6).abs() < 1e-6);
        assert!((t.scale_at(Vec3::ZERO, Vec2::new(0.75, 0.5)) - 0.9).abs() < 1e-6);
        let mut tables = Vec::new();
        let g = crate::render::gpu_scene::materials_with_tables(&s, 0, &mut tables);
        assert_ne!(g[0].flags & MATERIAL_FILM_THICKNESS_UV, 0);
        let o = tables.len() - 6 - 2 - 3;
        assert_eq!(&tables[o..o + 5], &[0.5, 1.0, 1.0, 2.0, 1.0]);
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// `coverage`: a factor alone or × a texture channel, packed after the stack (and noise),
    /// before the thickness texture; out-of-range values and stray fields are errors.
    #[test]
    fn film_coverage_reads_and_packs() {
        let dir = texture_dir("coverage", "d.png", 4, 2, &[0, 51, 102, 153, 204, 255, 255, 255]);
        let file = dir.join("s.toml");
        let s = load(&format!("{THIN}\ncoverage = {{ factor = 0.25 }}"), &file).unwrap_or_else(|e| panic!("{e}"));
        let MaterialKind::ThinFilm(ThinFilm { coverage: Some(c), .. }) = &s.materials[0].kind else {
            panic!()
        };
        assert_eq!((c.factor, c.texture.is_none(), c.at(Vec2::ZERO)), (0.25, true, 0.25));
        let mut tables = Vec::new();
        let g = crate::render::gpu_scene::materials_with_tables(&s, 0, &mut tables);
        assert_ne!(g[0].flags & MATERIAL_FILM_COVERAGE, 0);
        assert_eq!(&tables[tables.len() - 3..], &[0.25, 0.0, 0.0]);
        // With a texture (grayscale PNG: R = G = B) and a thickness texture after it.
        let s = load(
            &format!("{THIN}\ncoverage = {{ factor = 1.0, path = \"d.png\" }}\n{TEX}"),
            &file,
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let MaterialKind::ThinFilm(ThinFilm {
            coverage: Some(c),
            thickness_texture: Some(_),
            ..
        }) = &s.materials[0].kind
        else {
            panic!()
        };
        assert!(
            (c.at(Vec2::new(0.375, 0.75)) - 0.2).abs() < 1e-6,
            "{}",
            c.at(Vec2::new(0.375, 0.75))
        );
        for (body, field, what) in [
            ("coverage = { factor = 1.5 }", "material[0].coverage.factor", "[0, 1]"),
            (
                "coverage = { channel = \"g\" }",
                "material[0].coverage.channel",
                "needs a texture",
            ),
            (
                "coverage = { factor = 0.5, path = \"d.png\", channel = \"x\" }",
                "material[0].coverage.channel",
                "\"r\", \"g\" or \"b\"",
            ),
            ("coverage = { size = 1 }", "material[0].coverage", "size"),
        ] {
            let e = load(&format!("{THIN}\n{body}"), &file)
                .err()
                .unwrap_or_else(|| panic!("accepted {body}"));
            assert!(e.contains(field) && e.contains(what), "{body}: {e}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn errors_name_file_line_and_field() {
        let dir = texture_dir("err", "d.png", 2, 1, &[0, 255]);
        let file = dir.join("s.toml");
        let tex = |fields: &str| format!("{THIN}\nthickness_texture = {{ {fields} }}");
        let ok_proj = "origin = [0, 0, 0], u = [1, 0, 0], v = [0, 1, 0]";
        for (body, field, what) in [
            (
                tex(&format!("path = \"missing.png\", {ok_proj}, min = 0.5, max = 1.5")),
                "material[0].thickness_texture.path",
                "missing.png",
            ),
            (
                tex(&format!("path = \"d.tga\", {ok_proj}, min = 0.5, max = 1.5")),
                "material[0].thickness_texture.path",
                ".png or .exr",
            ),
            (
                tex(&format!("path = \"d.png\", {ok_proj}, min = -0.5, max = 1.5")),
                "material[0].thickness_texture.min",
                "negative",
            ),
            (
                tex(&format!("path = \"d.png\", {ok_proj}, min = 0.0, max = 0.0")),
                "material[0].thickness_texture.max",
                "positive",
            ),
            (
                tex(&format!("path = \"d.png\", {ok_proj}, min = 1.5, max = 0.5")),
                "material[0].thickness_texture.max",
                "below `min`",
            ),
            (
                tex("path = \"d.png\", origin = [0, 0, 0], u = [1, 0, 0], v = [2, 0, 0], min = 0.5, max = 1.5"),
                "material[0].thickness_texture.v",
                "not parallel",
            ),
            (
                tex(&format!("path = \"d.png\", {ok_proj}, min = \"thin\", max = 1.5")),
                "material[0].thickness_texture.min",
                "",
            ),
            (
                tex("path = \"d.png\", origin = [0, 0], u = [1, 0, 0], v = [0, 1, 0], min = 0.5, max = 1.5"),
                "material[0].thickness_texture.origin",
                "",
            ),
            (
                tex(&format!("path = \"d.png\", {ok_proj}, max = 1.5")),
                "material[0].thickness_texture",
                "min",
            ),
            (
                tex(&format!("path = \"d.png\", {ok_proj}, min = 0.5, max = 1.5, scale = 1.0")),
                "material[0].thickness_texture",
                "scale",
            ),
            (
                tex("path = \"d.png\", origin = [0, 0, 0], min = 0.5, max = 1.5"),
                "material[0].thickness_texture",
                "all of `origin`, `u`, `v`",
            ),
            (
                tex(&format!("path = \"d.png\", {ok_proj}, channel = \"g\", min = 0.5, max = 1.5")),
                "material[0].thickness_texture.channel",
                "texture coordinates",
            ),
            (
                tex("path = \"d.png\", channel = \"a\", min = 0.5, max = 1.5"),
                "material[0].thickness_texture.channel",
                "\"r\", \"g\" or \"b\"",
            ),
            (
                tex("min = 0.5, max = 1.5"),
                "material[0].thickness_texture",
                "exactly one of `path`",
            ),
            (
                format!("{THIN}\nthickness_texture = \"d.png\""),
                "material[0].thickness_texture",
                "",
            ),
            (
                format!(
                    "type = \"dielectric\"\nior = 1.5\nthickness_texture = {{ path = \"d.png\", {ok_proj}, min = 0.5, max = 1.5 }}"
                ),
                "material[0].thickness_texture",
                "",
            ),
        ] {
            let e = load(&body, &file).err().unwrap_or_else(|| panic!("accepted {body}"));
            let prefix = format!("{}:", file.display());
            let line_ok = e
                .strip_prefix(&prefix)
                .and_then(|r| r.split(':').next())
                .is_some_and(|l| l.parse::<u32>().is_ok_and(|l| l > 1));
            assert!(line_ok && e.contains(field) && e.contains(what), "{body}: {e}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
