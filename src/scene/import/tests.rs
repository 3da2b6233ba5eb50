//! Tests of the Mitsuba XML importer: every element from inline XML, bad input, and the
//! Mitsuba project's own scenes in tests/data/mitsuba.

use super::*;
use crate::scene::{Lambertian, RoughDielectric, SmoothConductor, SmoothDielectric};
use crate::scene::{MaterialKind, Psd, Scene};

fn data(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/mitsuba").join(p)
}

/// A fresh empty temporary folder for one test.
fn temp_dir(name: &str) -> crate::test_dir::TempDir {
    crate::test_dir::TempDir::new(&format!("mitsuba-test-{name}"))
}

const SENSOR: &str = r#"
    <sensor type="perspective">
        <float name="fov" value="45"/>
        <transform name="to_world">
            <lookat origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/>
        </transform>
        <film type="hdrfilm">
            <integer name="width" value="64"/>
            <integer name="height" value="32"/>
        </film>
    </sensor>"#;

const LIGHT: &str = r#"<emitter type="constant"><rgb name="radiance" value="1"/></emitter>"#;

/// `body` inside a scene with a sensor.
fn xml(body: &str) -> String {
    format!("<scene version=\"3.0.0\">{SENSOR}\n{body}\n</scene>")
}

fn imp_at(text: &str, file: &Path, defines: &[(&str, &str)]) -> Result<Imported, SceneError> {
    let d: Vec<(String, String)> = defines.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
    import_str(text, file, &d)
}

fn ok(body: &str) -> Imported {
    match imp_at(&xml(body), Path::new("t.xml"), &[]) {
        Ok(i) => i,
        Err(e) => panic!("unexpected error: {e}"),
    }
}

fn err_text(text: &str) -> String {
    match imp_at(text, Path::new("t.xml"), &[]) {
        Ok(i) => panic!("expected an error, got:\n{}", i.toml),
        Err(e) => e.to_string(),
    }
}

fn assert_err(text: &str, prefix: &str, contains: &str) {
    let e = err_text(text);
    assert!(e.starts_with(prefix), "error `{e}` does not start with `{prefix}`");
    assert!(e.contains(contains), "error `{e}` does not contain `{contains}`");
}

fn has(i: &Imported, kind: ReportKind, element: &str, text: &str) -> bool {
    i.report
        .entries
        .iter()
        .any(|e| e.kind == kind && e.element.contains(element) && e.text.contains(text))
}

fn bounds(s: &Scene) -> (Vec3, Vec3) {
    let lo = s.mesh.positions.iter().fold(Vec3::splat(f32::MAX), |a, p| a.min(*p));
    let hi = s.mesh.positions.iter().fold(Vec3::splat(f32::MIN), |a, p| a.max(*p));
    (lo, hi)
}

// ---- sensor, film, sampler, integrator ---------------------------------------------------

#[test]
fn camera_from_lookat_and_fov_axes() {
    let i = ok(&format!("{LIGHT}<shape type=\"rectangle\"/>"));
    let c = &i.scene.camera;
    assert!(c.position.abs_diff_eq(Vec3::new(0.0, 0.0, 5.0), 1e-6));
    assert!((c.look_at - c.position).normalize().abs_diff_eq(-Vec3::Z, 1e-6));
    assert!(c.up.abs_diff_eq(Vec3::Y, 1e-6));
    assert_eq!((c.width, c.height), (64, 32));
    // fov_axis x (default): tan(fy/2) = tan(fx/2) / aspect.
    let expect = 2.0 * ((22.5f64.to_radians()).tan() / 2.0).atan();
    assert!((c.fov_y as f64 - expect).abs() < 1e-6, "{} vs {expect}", c.fov_y);
    let with_axis = |axis: &str| {
        let t = xml(LIGHT).replace(
            "<float name=\"fov\" value=\"45\"/>",
            &format!("<float name=\"fov\" value=\"45\"/><string name=\"fov_axis\" value=\"{axis}\"/>"),
        );
        let t = t.replace("</scene>", "<shape type=\"rectangle\"/></scene>");
        imp_at(&t, Path::new("t.xml"), &[]).unwrap().scene.camera.fov_y as f64
    };
    let t = 22.5f64.to_radians().tan();
    assert!((with_axis("y") - 45f64.to_radians()).abs() < 1e-6);
    assert!((with_axis("smaller") - 45f64.to_radians()).abs() < 1e-6);
    assert!((with_axis("larger") - expect).abs() < 1e-6);
    assert!((with_axis("diagonal") - 2.0 * (t / 5f64.sqrt()).atan()).abs() < 1e-6);
    // No fov: Mitsuba's default focal length, 50 mm on a 36 × 24 mm frame's diagonal.
    let t = xml(&format!("{LIGHT}<shape type=\"rectangle\"/>")).replace("<float name=\"fov\" value=\"45\"/>", "");
    let fy = imp_at(&t, Path::new("t.xml"), &[]).unwrap().scene.camera.fov_y as f64;
    assert!(
        (fy - 2.0 * (36f64.hypot(24.0) / 100.0 / 5f64.sqrt()).atan()).abs() < 1e-6,
        "{fy}"
    );
    let e = err_text(&xml("").replace(
        "value=\"45\"/>",
        "value=\"45\"/><string name=\"fov_axis\" value=\"z\"/>",
    ));
    assert!(e.contains("unknown fov_axis `z`"), "{e}");
}

#[test]
fn cornell_box_is_not_mirrored() {
    // Mitsuba: camera +x is the image's left; the red wall (x ≈ 550) is on the left of the
    // image seen from z = -800 looking +z, so it must lie on glint's −right side.
    let i = import(&data("cbox/cbox.xml"), &[]).unwrap();
    let c = &i.scene.camera;
    let fwd = (c.look_at - c.position).normalize();
    let right = fwd.cross(c.up).normalize();
    let red = i.scene.materials.iter().position(|m| m.name == "red").unwrap() as u32;
    let t = i.scene.mesh.material.iter().position(|&m| m == red).unwrap();
    let p = i.scene.mesh.positions[i.scene.mesh.indices[t][0] as usize];
    assert!(
        (p - c.position).dot(right) < 0.0,
        "red wall must be on the image's left"
    );
    // A mirroring camera transform is reported.
    let t = xml(&format!("{LIGHT}<shape type=\"rectangle\"/>"))
        .replace("<lookat origin", "<scale x=\"-1\"/><lookat origin");
    let m = imp_at(&t, Path::new("t.xml"), &[]).unwrap();
    assert!(has(&m, ReportKind::Approximated, "to_world", "mirror"));
}

#[test]
fn thinlens_sampler_and_integrator_depths() {
    let t = xml(&format!("{LIGHT}<shape type=\"rectangle\"/>"))
        .replace("type=\"perspective\"", "type=\"thinlens\"")
        .replace(
            "<float name=\"fov\" value=\"45\"/>",
            "<float name=\"fov\" value=\"45\"/><float name=\"aperture_radius\" value=\"0.1\"/><float name=\"focus_distance\" value=\"4\"/><sampler type=\"independent\"><integer name=\"sample_count\" value=\"9\"/></sampler>",
        );
    let i = imp_at(&t, Path::new("t.xml"), &[]).unwrap();
    assert_eq!(
        i.scene.camera.projection,
        crate::scene::Projection::ThinLens {
            aperture_radius: 0.1,
            focus_distance: 4.0
        }
    );
    assert_eq!(i.scene.render.spp, Some(9));
    let depth = |integrator: &str| {
        ok(&format!("{integrator}{LIGHT}<shape type=\"rectangle\"/>"))
            .scene
            .render
            .max_depth
    };
    assert_eq!(depth(""), Some(64));
    assert_eq!(
        depth("<integrator type=\"path\"><integer name=\"max_depth\" value=\"6\"/></integrator>"),
        Some(5)
    );
    assert_eq!(
        depth("<integrator type=\"volpath\"><integer name=\"max_depth\" value=\"-1\"/></integrator>"),
        Some(64)
    );
    assert_eq!(
        depth("<integrator type=\"path\"><integer name=\"max_depth\" value=\"1\"/></integrator>"),
        Some(1)
    );
    assert_eq!(
        depth("<integrator type=\"stokes\"><integrator type=\"path\"><integer name=\"max_depth\" value=\"3\"/></integrator></integrator>"),
        Some(2)
    );
    let i = ok(&format!(
        "<integrator type=\"direct\"/>{LIGHT}<shape type=\"rectangle\"/>"
    ));
    assert!(has(&i, ReportKind::Approximated, "integrator(direct)", "path tracer"));
}

// ---- parameters, includes, references, transforms ----------------------------------------

#[test]
fn defaults_substitution_defines_and_includes() {
    let dir = temp_dir("include");
    std::fs::write(
        dir.join("part.xml"),
        "<scene version=\"3.0.0\"><default name=\"r\" value=\"0.25\"/><bsdf type=\"diffuse\" id=\"m\"><rgb name=\"reflectance\" value=\"$r\"/></bsdf></scene>",
    )
    .unwrap();
    let text = format!(
        "<scene version=\"3.0.0\"><default name=\"spp\" value=\"8\"/><include filename=\"part.xml\"/>{}{LIGHT}<shape type=\"rectangle\"><ref id=\"m\"/></shape></scene>",
        SENSOR.replace("</film>", "</film><sampler type=\"independent\"><integer name=\"sample_count\" value=\"$spp\"/></sampler>")
    );
    let main = dir.join("main.xml");
    let i = imp_at(&text, &main, &[]).unwrap();
    assert_eq!(i.scene.render.spp, Some(8));
    let m = i.scene.materials.iter().find(|m| m.name == "m").unwrap();
    let MaterialKind::Lambertian(Lambertian { albedo, .. }) = m.kind else {
        panic!()
    };
    let mean = i.scene.spectra[albedo as usize].0.iter().sum::<f32>() / 401.0;
    assert!((mean - 0.25).abs() < 0.03, "{mean}");
    let i = imp_at(&text, &main, &[("spp", "3"), ("r", "0.5")]).unwrap();
    assert_eq!(i.scene.render.spp, Some(3));
    let m = i.scene.materials.iter().find(|m| m.name == "m").unwrap();
    let MaterialKind::Lambertian(Lambertian { albedo, .. }) = m.kind else {
        panic!()
    };
    let mean = i.scene.spectra[albedo as usize].0.iter().sum::<f32>() / 401.0;
    assert!((mean - 0.5).abs() < 0.03, "{mean}");
    // Errors in an included file name that file.
    std::fs::write(
        dir.join("part.xml"),
        "<scene version=\"3.0.0\">\n  <bsdf type=\"velvet\" id=\"m\"/></scene>",
    )
    .unwrap();
    let e = imp_at(&text, &main, &[]).err().unwrap().to_string();
    assert!(
        e.starts_with(&format!("{}:2:3: bsdf(velvet)", dir.join("part.xml").display())),
        "{e}"
    );
    assert!(e.contains("unsupported bsdf type `velvet`"), "{e}");
}

#[test]
fn nested_transforms_compose_in_order() {
    // scale, then rotate 90° about y (x → −z, z → x), then translate.
    let i = ok(&format!(
        "{LIGHT}<shape type=\"rectangle\"><transform name=\"to_world\"><scale x=\"2\"/><rotate y=\"1\" angle=\"90\"/><translate x=\"5\"/></transform></shape>"
    ));
    let (lo, hi) = bounds(&i.scene);
    assert!(lo.abs_diff_eq(Vec3::new(5.0, -1.0, -2.0), 1e-5), "{lo}");
    assert!(hi.abs_diff_eq(Vec3::new(5.0, 1.0, 2.0), 1e-5), "{hi}");
    for n in &i.scene.mesh.normals {
        assert!(n.abs_diff_eq(Vec3::X, 1e-5), "{n}");
    }
    // matrix (row-major) and lookat on a shape.
    let i = ok(&format!(
        "{LIGHT}<shape type=\"rectangle\"><transform name=\"to_world\"><matrix value=\"1 0 0 1  0 1 0 2  0 0 1 3  0 0 0 1\"/></transform></shape>"
    ));
    let (lo, hi) = bounds(&i.scene);
    assert!(lo.abs_diff_eq(Vec3::new(0.0, 1.0, 3.0), 1e-5) && hi.abs_diff_eq(Vec3::new(2.0, 3.0, 3.0), 1e-5));
    let i = ok(&format!(
        "{LIGHT}<shape type=\"rectangle\"><transform name=\"to_world\"><lookat origin=\"0 4 0\" target=\"0 5 0\" up=\"0 0 1\"/></transform></shape>"
    ));
    for n in &i.scene.mesh.normals {
        assert!(n.abs_diff_eq(Vec3::Y, 1e-5), "{n}");
    }
    assert!(i.toml.contains("matrix = ["));
}

#[test]
fn refs_and_ids() {
    let i = ok(&format!(
        "{LIGHT}<bsdf type=\"diffuse\" id=\"a\"/><bsdf type=\"diffuse\" id=\"unused\"/><shape type=\"rectangle\"><ref id=\"a\"/></shape><shape type=\"cube\"><ref name=\"bsdf\" id=\"a\"/></shape>"
    ));
    assert_eq!(i.shapes, 2);
    assert_eq!(i.scene.materials.len(), 1);
    assert!(has(
        &i,
        ReportKind::Ignored,
        "bsdf(diffuse)",
        "`unused` is never referenced"
    ));
    assert_err(
        &xml("<shape type=\"rectangle\">\n<ref id=\"nope\"/></shape>"),
        "t.xml:13:6: ref.id: no element has id `nope`",
        "",
    );
    assert_err(
        &xml("<bsdf type=\"diffuse\" id=\"a\"/>\n<bsdf type=\"diffuse\" id=\"a\"/>"),
        "t.xml:13:22: bsdf.id: duplicate id `a`",
        "",
    );
}

// ---- shapes ------------------------------------------------------------------------------

#[test]
fn procedural_shapes() {
    let i = ok(&format!("{LIGHT}<shape type=\"cube\"/>"));
    assert_eq!(i.scene.mesh.indices.len(), 12);
    let (lo, hi) = bounds(&i.scene);
    assert!(lo.abs_diff_eq(Vec3::splat(-1.0), 1e-6) && hi.abs_diff_eq(Vec3::ONE, 1e-6));
    let i = ok(&format!(
        "{LIGHT}<shape type=\"sphere\"><point name=\"center\" x=\"1\" y=\"2\" z=\"3\"/><float name=\"radius\" value=\"0.5\"/></shape>"
    ));
    for p in &i.scene.mesh.positions {
        assert!(((*p - Vec3::new(1.0, 2.0, 3.0)).length() - 0.5).abs() < 1e-5);
    }
    assert!(has(&i, ReportKind::Approximated, "shape(sphere)", "tessellated"));
    let i = ok(&format!("{LIGHT}<shape type=\"disk\"/>"));
    assert_eq!(i.scene.mesh.indices.len(), 62);
    for n in &i.scene.mesh.normals {
        assert!(n.abs_diff_eq(Vec3::Z, 1e-6));
    }
    let i = ok(&format!(
        "{LIGHT}<shape type=\"cylinder\"><point name=\"p0\" value=\"1, 0, 0\"/><point name=\"p1\" value=\"1, 0, 4\"/><float name=\"radius\" value=\"0.5\"/></shape>"
    ));
    for p in &i.scene.mesh.positions {
        assert!(((p.x - 1.0).hypot(p.y) - 0.5).abs() < 1e-5, "{p}");
        assert!(p.z > -1e-5 && p.z < 4.0 + 1e-5);
    }
    assert_eq!(i.scene.mesh.indices.len(), 128, "open tube");
    // flip_normals
    let i = ok(&format!(
        "{LIGHT}<shape type=\"rectangle\"><boolean name=\"flip_normals\" value=\"true\"/></shape>"
    ));
    for n in &i.scene.mesh.normals {
        assert!(n.abs_diff_eq(-Vec3::Z, 1e-6));
    }
}

#[test]
fn mesh_files_obj_ply_serialized() {
    let dir = temp_dir("meshes");
    std::fs::write(
        dir.join("m.obj"),
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 1\nvn 0 0 1\nvn 0 0 1\nf 1//1 2//2 3//3 4//4\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("m.ply"),
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    )
    .unwrap();
    let tri = (
        vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]],
        vec![[0.0, 0.0, 1.0]; 3],
        vec![[0, 1, 2]],
    );
    let quad = (
        vec![[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [1.0, 1.0, 1.0], [0.0, 1.0, 1.0]],
        vec![],
        vec![[0, 1, 2], [0, 2, 3]],
    );
    std::fs::write(
        dir.join("m.serialized"),
        super::super::serialized::write_serialized(&[tri, quad]),
    )
    .unwrap();
    let run = |shape: &str| {
        let text = xml(&format!("{LIGHT}{shape}"));
        imp_at(&text, &dir.join("s.xml"), &[])
    };
    let i = run("<shape type=\"obj\"><string name=\"filename\" value=\"m.obj\"/></shape>").unwrap();
    assert_eq!(i.scene.mesh.indices.len(), 2);
    let i = run("<shape type=\"obj\"><string name=\"filename\" value=\"m.obj\"/><boolean name=\"face_normals\" value=\"true\"/></shape>").unwrap();
    assert_eq!(i.scene.mesh.positions.len(), 6, "flat: unshared vertices");
    let i = run("<shape type=\"ply\"><string name=\"filename\" value=\"m.ply\"/></shape>").unwrap();
    assert_eq!(i.scene.mesh.indices.len(), 1);
    let i = run("<shape type=\"serialized\"><string name=\"filename\" value=\"m.serialized\"/></shape>").unwrap();
    assert_eq!(i.scene.mesh.indices.len(), 1);
    assert!((bounds(&i.scene).1 - Vec3::new(2.0, 2.0, 0.0)).length() < 1e-6);
    let i = run("<shape type=\"serialized\"><string name=\"filename\" value=\"m.serialized\"/><integer name=\"shape_index\" value=\"1\"/><transform name=\"to_world\"><translate z=\"1\"/></transform></shape>").unwrap();
    assert_eq!(i.scene.mesh.indices.len(), 2);
    for p in &i.scene.mesh.positions {
        assert!((p.z - 2.0).abs() < 1e-6);
    }
    let e = run("<shape type=\"serialized\"><string name=\"filename\" value=\"m.serialized\"/><integer name=\"shape_index\" value=\"2\"/></shape>")
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("shape_index 2 is out of range (the file holds 2 meshes)"),
        "{e}"
    );
    std::fs::write(dir.join("bad.serialized"), b"\x1c\x04\x04\x00garbage").unwrap();
    let e = run("<shape type=\"serialized\"><string name=\"filename\" value=\"bad.serialized\"/></shape>")
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("not a valid Mitsuba serialized file"), "{e}");
}

// ---- BSDFs -------------------------------------------------------------------------------

fn kind_of(body: &str) -> (MaterialKind, Imported) {
    let i = ok(&format!("{LIGHT}<shape type=\"rectangle\">{body}</shape>"));
    (i.scene.materials[0].kind.clone(), i)
}

#[test]
fn bsdfs() {
    let (k, i) = kind_of("<bsdf type=\"diffuse\"><spectrum name=\"reflectance\" value=\"400:0.2, 700:0.6\"/></bsdf>");
    let MaterialKind::Lambertian(Lambertian { albedo, .. }) = k else {
        panic!("{k:?}")
    };
    let s = &i.scene.spectra[albedo as usize].0;
    assert!((s[20] - 0.2).abs() < 1e-5 && (s[320] - 0.6).abs() < 1e-5);
    let (k, _) = kind_of("<bsdf type=\"diffuse\"><float name=\"reflectance\" value=\"0.3\"/></bsdf>");
    assert!(matches!(k, MaterialKind::Lambertian(_)));
    // A checkerboard albedo: baked into a texture on the rectangle's uv (to_uv scales it to 2 × 3
    // checks, 16 texels per check).
    let (k, i) = kind_of("<bsdf type=\"diffuse\"><texture type=\"checkerboard\" name=\"reflectance\"><rgb name=\"color0\" value=\"0.8, 0.1, 0.1\"/><float name=\"color1\" value=\"0.25\"/><transform name=\"to_uv\"><scale x=\"1\" y=\"1.5\"/></transform></texture></bsdf>");
    assert!(has(
        &i,
        ReportKind::Mapped,
        "reflectance",
        "checkerboard → albedo_texture"
    ));
    let MaterialKind::Lambertian(Lambertian { texture: Some(t), .. }) = &k else {
        panic!("{k:?}")
    };
    assert_eq!((t.width, t.height), (32, 48));
    let (red, grey) = ([0.8f32, 0.1, 0.1], [0.25f32; 3]);
    // Mitsuba: color0 where frac(u′) > ½ equals frac(v′) > ½ (u′ = u, v′ = 1.5 v).
    for (u, v, want) in [(0.25, 0.1, red), (0.75, 0.1, grey), (0.25, 0.5, grey), (0.75, 0.5, red)] {
        assert_eq!(t.value(glam::Vec2::new(u, v)), want, "uv ({u}, {v})");
    }
    let (_, i) = kind_of("<bsdf type=\"diffuse\"><rgb name=\"reflectance\" value=\"1.5, 0.2, 0.2\"/></bsdf>");
    assert!(has(&i, ReportKind::Approximated, "reflectance", "clamped"));
    // Dielectrics: a named preset with a glint table, a number, a relative index.
    let (k, i) = kind_of("<bsdf type=\"dielectric\"><string name=\"int_ior\" value=\"bk7\"/></bsdf>");
    let MaterialKind::SmoothDielectric(SmoothDielectric { ior }) = k else {
        panic!("{k:?}")
    };
    assert!(ior.dispersive);
    assert!(i.toml.contains("ior = \"bk7\""));
    let (k, i) = kind_of("<bsdf type=\"dielectric\"><float name=\"int_ior\" value=\"1.6\"/><string name=\"ext_ior\" value=\"water\"/></bsdf>");
    assert!(matches!(k, MaterialKind::SmoothDielectric(_)));
    assert!(has(&i, ReportKind::Approximated, "ext_ior", "relative index 1.20030"));
    let (k, i) = kind_of("<bsdf type=\"thindielectric\"/>");
    assert!(matches!(k, MaterialKind::Birefringent(_)));
    assert!(has(&i, ReportKind::Approximated, "thindielectric", "Δn = 0"));
    // Rough: Gaussian PSD with ℓ = λ_match / (2π α).
    let (k, i) = kind_of("<bsdf type=\"roughdielectric\"><float name=\"alpha\" value=\"0.2\"/></bsdf>");
    let MaterialKind::RoughDielectric(RoughDielectric { surface, .. }) = k else {
        panic!("{k:?}")
    };
    let Psd::Gaussian { correlation_length_um } = surface.psd else {
        panic!()
    };
    assert!((correlation_length_um as f64 - 0.55 / (2.0 * std::f64::consts::PI * 0.2)).abs() < 1e-5);
    assert!(has(&i, ReportKind::Approximated, "alpha", "Harvey–Shack"));
    let (k, i) = kind_of("<bsdf type=\"roughconductor\"><string name=\"material\" value=\"Au\"/><string name=\"distribution\" value=\"ggx\"/></bsdf>");
    assert!(matches!(k, MaterialKind::RoughConductor(_)));
    assert!(has(&i, ReportKind::Approximated, "distribution", "ggx"));
    let (k, i) = kind_of("<bsdf type=\"conductor\"><string name=\"material\" value=\"Cu\"/></bsdf>");
    assert!(matches!(k, MaterialKind::SmoothConductor(_)));
    assert!(i.toml.contains("ior = \"cu\""));
    let (k, i) = kind_of(
        "<bsdf type=\"conductor\"><spectrum name=\"eta\" value=\"400:0.2, 700:0.3\"/><spectrum name=\"k\" value=\"400:3, 700:4\"/></bsdf>",
    );
    let MaterialKind::SmoothConductor(SmoothConductor { ior }) = k else {
        panic!("{k:?}")
    };
    assert!((i.scene.spectra[ior.k as usize].0[320] - 4.0).abs() < 1e-5);
    let (_, i) = kind_of("<bsdf type=\"conductor\"/>");
    assert!(has(&i, ReportKind::Approximated, "material", "perfect mirror"));
    // Wrappers and approximations.
    let (k, i) = kind_of(
        "<bsdf type=\"twosided\"><bsdf type=\"conductor\"><string name=\"material\" value=\"Al\"/></bsdf></bsdf>",
    );
    assert!(matches!(k, MaterialKind::SmoothConductor(_)));
    assert!(has(&i, ReportKind::Mapped, "twosided", "two-sided"));
    let (k, i) = kind_of("<bsdf type=\"bumpmap\"><texture type=\"bitmap\"><string name=\"filename\" value=\"x.png\"/></texture><bsdf type=\"diffuse\"/></bsdf>");
    assert!(matches!(k, MaterialKind::Lambertian(_)));
    assert!(has(&i, ReportKind::Approximated, "bumpmap", "dropped"));
    let (k, i) =
        kind_of("<bsdf type=\"roughplastic\"><rgb name=\"diffuse_reflectance\" value=\"0.1 0.2 0.3\"/></bsdf>");
    assert!(
        matches!(k, MaterialKind::Plastic(ref p) if (p.n - 1.49).abs() < 1e-6),
        "{k:?}"
    );
    assert!(has(&i, ReportKind::Mapped, "roughplastic", "smooth coat of index 1.49"));
    assert!(has(&i, ReportKind::Approximated, "roughplastic", "rendered smooth"));
    assert!(has(&i, ReportKind::Approximated, "nonlinear", "1 − ρ F̄ᵢ"));
    let (k, i) = kind_of(
        "<bsdf type=\"plastic\"><float name=\"int_ior\" value=\"1.6\"/><boolean name=\"nonlinear\" value=\"true\"/></bsdf>",
    );
    assert!(
        matches!(k, MaterialKind::Plastic(ref p) if (p.n - 1.6).abs() < 1e-6),
        "{k:?}"
    );
    assert!(!has(&i, ReportKind::Approximated, "nonlinear", "1 − ρ F̄ᵢ"));
    // Polarizing sheets: the axis in the rectangle's (u, v) frame as Mitsuba 3.9 renders it
    // (polarizer: θ toward −v; retarder: θ toward +v), turned by the shape's to_world.
    let sky = "<emitter type=\"constant\"/>";
    let sheet = |bsdf: &str| -> crate::scene::Polarizer {
        let i = ok(&format!(
            "{sky}<shape type=\"rectangle\"><transform name=\"to_world\"><rotate z=\"1\" angle=\"90\"/></transform>{bsdf}</shape>"
        ));
        match &i.scene.materials[0].kind {
            MaterialKind::Polarizer(p) => p.clone(),
            k => panic!("{k:?}"),
        }
    };
    // u = +y, v = −x after the rotation.
    let p = sheet("<bsdf type=\"polarizer\"><float name=\"theta\" value=\"30\"/><float name=\"transmittance\" value=\"0.8\"/></bsdf>");
    let (c, s30) = (30f32.to_radians().cos(), 30f32.to_radians().sin());
    assert!(p.axis.abs_diff_eq(Vec3::new(s30, c, 0.0), 1e-5), "{:?}", p.axis);
    assert_eq!((p.transmittance, p.cross_transmittance, p.retardance), (0.8, 0.0, 0.0));
    let r = sheet("<bsdf type=\"retarder\"><float name=\"theta\" value=\"30\"/></bsdf>");
    assert!(r.axis.abs_diff_eq(Vec3::new(-s30, c, 0.0), 1e-5), "{:?}", r.axis);
    assert_eq!((r.transmittance, r.cross_transmittance), (1.0, 1.0));
    assert!(
        (r.retardance - std::f32::consts::FRAC_PI_2).abs() < 1e-6,
        "Mitsuba's default δ is 90°"
    );
    let n = sheet("<bsdf type=\"polarizer\"><boolean name=\"polarizing\" value=\"false\"/></bsdf>");
    assert_eq!((n.transmittance, n.cross_transmittance), (0.5, 0.5));
    assert_err(
        &xml(&format!(
            "{sky}<shape type=\"sphere\">\n<bsdf type=\"polarizer\"/></shape>"
        )),
        "t.xml:12:27: shape(sphere)",
        "needs a `rectangle` shape",
    );
    assert_err(
        &xml(&format!("{sky}<shape type=\"rectangle\"><bsdf type=\"polarizer\">\n<float name=\"transmittance\" value=\"2\"/></bsdf></shape>")),
        "t.xml:13:",
        "[0, 1]",
    );
    assert_err(
        &xml(&format!(
            "{sky}<shape type=\"rectangle\">\n<bsdf type=\"circular\"/></shape>"
        )),
        "t.xml:13:1: bsdf(circular): the `circular` bsdf is not supported",
        "",
    );
    assert_err(
        &xml("<shape type=\"rectangle\"><bsdf type=\"conductor\">\n<string name=\"material\" value=\"Hg\"/></bsdf></shape>"),
        "t.xml:13:25: bsdf(conductor).material: conductor `Hg` has no glint table",
        "",
    );
}

// ---- emitters and spectra ----------------------------------------------------------------

#[test]
fn emitters_and_spectra() {
    let i = ok("<shape type=\"rectangle\"><bsdf type=\"diffuse\" id=\"w\"/><emitter type=\"area\"><rgb name=\"radiance\" value=\"2, 1, 1\"/></emitter></shape><shape type=\"cube\"><ref id=\"w\"/></shape>");
    assert_eq!(i.scene.materials.len(), 2, "the emissive copy and the plain material");
    let e = i.scene.materials.iter().find(|m| m.emission.is_some()).unwrap();
    assert_eq!(e.name, "w+emitter1");
    let i = ok("<shape type=\"rectangle\"><emitter type=\"area\"><spectrum name=\"radiance\" value=\"400:0, 700:10\"/></emitter></shape>");
    let em = i.scene.materials[0].emission.as_ref().unwrap();
    assert!((i.scene.spectra[em.spectrum as usize].0[320] - 10.0).abs() < 1e-4 && em.scale == 1.0);
    let i = ok("<shape type=\"rectangle\"><emitter type=\"area\"><spectrum name=\"radiance\" type=\"blackbody\"><float name=\"temperature\" value=\"3000\"/><float name=\"scale\" value=\"2\"/></spectrum></emitter></shape>");
    assert_eq!(i.scene.materials[0].emission.as_ref().unwrap().scale, 2.0);
    assert!(has(&i, ReportKind::Approximated, "radiance", "blackbody"));
    let i = ok("<emitter type=\"directional\"><vector name=\"direction\" x=\"0\" y=\"-2\" z=\"0\"/><float name=\"irradiance\" value=\"3\"/></emitter><shape type=\"rectangle\"/>");
    let d = &i.scene.distant_lights[0];
    assert!(d.direction.abs_diff_eq(-Vec3::Y, 1e-6) && d.irradiance == 3.0);
    let i = ok("<emitter type=\"directional\"><transform name=\"to_world\"><rotate x=\"1\" angle=\"90\"/></transform><rgb name=\"irradiance\" value=\"1, 0.5, 0.2\"/></emitter><shape type=\"rectangle\"/>");
    assert!(
        i.scene.distant_lights[0].direction.abs_diff_eq(-Vec3::Y, 1e-6),
        "+z turned by 90° about x"
    );
    let i = ok("<shape type=\"rectangle\"><emitter type=\"area\"><spectrum name=\"radiance\" wavelengths=\"400, 700\" values=\"1, 3\"/></emitter></shape>");
    let em = i.scene.materials[0].emission.as_ref().unwrap();
    assert!((i.scene.spectra[em.spectrum as usize].0[320] - 3.0).abs() < 1e-4);
    let i =
        ok("<emitter type=\"constant\"><float name=\"radiance\" value=\"0.5\"/></emitter><shape type=\"rectangle\"/>");
    assert_eq!(i.scene.environment.as_ref().unwrap().scale, 0.5);
    assert_err(
        &xml("\n<emitter type=\"projector\"/>"),
        "t.xml:13:1: emitter(projector): `projector` emitters are not supported",
        "",
    );
    // Point and spot emitters: glint's point and spot lights (intensity per steradian).
    let i = ok("<emitter type=\"point\"><point name=\"position\" x=\"0\" y=\"0\" z=\"1\"/><float name=\"intensity\" value=\"7\"/></emitter><shape type=\"rectangle\"/>");
    let l = &i.scene.point_lights[0];
    assert!(l.position.abs_diff_eq(Vec3::Z, 1e-6) && l.intensity == 7.0 && l.spot.is_none());
    assert!(has(&i, ReportKind::Mapped, "emitter(point)", "[[light]] point"));
    let i = ok("<emitter type=\"spot\"><transform name=\"to_world\"><lookat origin=\"1, 2, 3\" target=\"1, 0, 3\" up=\"0, 0, 1\"/></transform><float name=\"cutoff_angle\" value=\"30\"/></emitter><shape type=\"rectangle\"/>");
    let l = &i.scene.point_lights[0];
    let spot = l.spot.expect("a spot");
    assert!(
        l.position.abs_diff_eq(Vec3::new(1.0, 2.0, 3.0), 1e-6),
        "{:?}",
        l.position
    );
    assert!(spot.direction.abs_diff_eq(-Vec3::Y, 1e-6), "{:?}", spot.direction);
    assert!((spot.cutoff.to_degrees() - 30.0).abs() < 1e-4 && (spot.beam_width.to_degrees() - 22.5).abs() < 1e-4);
    assert_eq!(spot.falloff, crate::scene::SpotFalloff::Angle);
    // A loader error in the translation is reported at the XML element.
    assert_err(
        &xml("<shape type=\"rectangle\">\n<emitter type=\"area\"><rgb name=\"radiance\" value=\"-1, 0, 0\"/></emitter></shape>"),
        "t.xml:13:1: emitter(area): the rgb components of an emission must not be negative",
        "material[0].emission",
    );
    assert_err(
        &xml("<shape type=\"rectangle\"/>"),
        "t.xml:1:1: scene: the scene has no light",
        "",
    );
}

#[test]
fn envmap_is_resampled_to_glint_orientation() {
    let dir = data("matpreview");
    let text = xml("<emitter type=\"envmap\"><string name=\"filename\" value=\"envmap.exr\"/></emitter><shape type=\"rectangle\"/>");
    let i = imp_at(&text, &dir.join("x.xml"), &[]).unwrap();
    let map = i.scene.environment.as_ref().unwrap().map.as_ref().unwrap();
    let (w, h, src) = crate::film::exr::read_exr_rgb(&dir.join("envmap.exr")).unwrap();
    assert_eq!(w % 4, 0);
    // With to_world = I, glint's φ is Mitsuba's u·2π − π/2: texel x shows source x + w/4.
    for (x, y) in [(0, h / 2), (w / 3, h / 4), (w - 1, 3 * h / 4)] {
        let got = map.rgb[y * w + x];
        let want = src[y * w + (x + w / 4) % w];
        for k in 0..3 {
            assert!(
                (got[k] - want[k]).abs() <= 1e-3 * want[k].abs().max(1e-3),
                "{got:?} vs {want:?}"
            );
        }
    }
    // to_world = rotate(y, −90°) turns Mitsuba's mapping into glint's: texel for texel.
    let text = xml("<emitter type=\"envmap\"><string name=\"filename\" value=\"envmap.exr\"/><transform name=\"to_world\"><rotate y=\"1\" angle=\"-90\"/></transform></emitter><shape type=\"rectangle\"/>");
    let i = imp_at(&text, &dir.join("x.xml"), &[]).unwrap();
    let map = i.scene.environment.as_ref().unwrap().map.as_ref().unwrap();
    for (x, y) in [(1, h / 2), (w / 3, h / 4), (w - 2, 3 * h / 4)] {
        let (got, want) = (map.rgb[y * w + x], src[y * w + x]);
        for k in 0..3 {
            assert!(
                (got[k] - want[k]).abs() <= 1e-3 * want[k].abs().max(1e-3),
                "{got:?} vs {want:?}"
            );
        }
    }
}

// ---- bad input ---------------------------------------------------------------------------

#[test]
fn bad_input_errors() {
    assert_err(
        "<scene version=\"3.0.0\">\n  <shape type=\"obj\">\n</scene>",
        "t.xml:3:1: xml: XML syntax error",
        "",
    );
    assert_err(
        "<scene>\n</scene>",
        "t.xml:1:1: scene.version: <scene> needs a version attribute",
        "",
    );
    assert_err(
        "<scene version=\"9.0\"/>",
        "t.xml:1:8: scene.version: unsupported version `9.0`",
        "",
    );
    assert_err(
        "<scone version=\"3.0.0\"/>",
        "t.xml:1:1: scone: the root element must be <scene",
        "",
    );
    assert_err(
        &xml("\n<shape type=\"teapot\"/>"),
        "t.xml:13:1: shape(teapot): unsupported shape type `teapot`",
        "obj, ply",
    );
    assert_err(
        &xml("\n<bsdf type=\"diffuse\" id=\"x\"/><widget/>"),
        "t.xml:13:30: widget: unknown element <widget>",
        "",
    );
    assert_err(
        &xml("<shape type=\"obj\">\n  <string name=\"filename\" value=\"missing.obj\"/></shape>"),
        "t.xml:13:27: shape(obj).filename: OBJ file missing.obj not found",
        "",
    );
    let e = err_text(&xml(LIGHT).replace(
        "<float name=\"fov\" value=\"45\"/>",
        "<string name=\"fov\" value=\"45\"/>",
    ));
    assert!(
        e.starts_with("t.xml:3:9: sensor(perspective).fov: `fov` must be a <float>, found <string>"),
        "{e}"
    );
    let e = err_text(&xml(LIGHT).replace(
        "<float name=\"fov\" value=\"45\"/>",
        "<float name=\"fov\" value=\"wide\"/>",
    ));
    assert!(
        e.starts_with("t.xml:3:27: sensor(perspective).fov: `wide` is not a finite number"),
        "{e}"
    );
    let e = err_text(&xml(LIGHT).replace("value=\"64\"", "value=\"$w\""));
    assert!(
        e.starts_with("t.xml:8:35: film(hdrfilm).width: unknown parameter `$w`"),
        "{e}"
    );
    assert!(e.contains("-D w="), "{e}");
    assert_err(
        "<scene version=\"3.0.0\"/>",
        "t.xml:1:1: scene: the scene has no <sensor>",
        "",
    );
    assert_err(
        &xml("<include filename=\"nowhere.xml\"/>"),
        "t.xml:12:10: include.filename: included file nowhere.xml not found",
        "",
    );
}

// ---- the Mitsuba project's scenes --------------------------------------------------------

#[test]
fn cbox_scenes_import() {
    for (f, spp, n_mat) in [
        ("cbox/cbox.xml", 128, 5),
        ("cbox/cbox-rgb.xml", 256, 5),
        ("cbox/cbox-spectral.xml", 256, 5),
    ] {
        let i = import(&data(f), &[]).unwrap_or_else(|e| panic!("{f}: {e}"));
        let s = &i.scene;
        assert_eq!(i.shapes, 8, "{f}");
        assert_eq!(s.materials.len(), n_mat, "{f}");
        assert_eq!(s.materials.iter().filter(|m| m.emission.is_some()).count(), 1, "{f}");
        assert_eq!(s.render.spp, Some(spp), "{f}");
        assert_eq!(s.render.max_depth, Some(5), "{f}");
        assert!(s.camera.position.abs_diff_eq(Vec3::new(278.0, 273.0, -800.0), 1e-4));
        assert!((s.camera.fov_y.to_degrees() - 39.3077).abs() < 1e-3);
        assert_eq!((s.camera.width, s.camera.height), (256, 256));
        assert!(s.mesh.indices.len() >= 30, "{f}: {} triangles", s.mesh.indices.len());
        assert!(s.distant_lights.is_empty() && s.environment.is_none());
    }
    let i = import(
        &data("cbox/cbox-rgb.xml"),
        &[("spp".into(), "7".into()), ("res".into(), "64".into())],
    )
    .unwrap();
    assert_eq!(i.scene.render.spp, Some(7));
    assert_eq!((i.scene.camera.width, i.scene.camera.height), (64, 64));
    // Dispatch by extension.
    assert!(crate::scene::load(&data("cbox/cbox.xml")).is_ok());
    let e = crate::scene::load_with_defines(Path::new("scenes/x.toml"), &[("a".into(), "1".into())]).unwrap_err();
    assert!(e.message.contains("Mitsuba XML and glTF scenes only"));
}

#[test]
fn matpreview_imports_serialized_meshes_and_envmap() {
    let i = import(&data("matpreview/matpreview.xml"), &[]).unwrap();
    assert_eq!(i.shapes, 3);
    assert!(i.scene.mesh.indices.len() > 60_000, "{}", i.scene.mesh.indices.len());
    assert!(i
        .scene
        .environment
        .as_ref()
        .is_some_and(|e| e.map.is_some() && e.scale == 3.0));
    assert!(has(&i, ReportKind::Mapped, "bsdf(plastic)", "→ plastic"));
    // The floor's checkerboard (to_uv scale 8: 16 checks a side) as a texture on the plane's uv.
    assert!(has(
        &i,
        ReportKind::Mapped,
        "reflectance",
        "checkerboard → albedo_texture"
    ));
    let textured = i.scene.materials.iter().find_map(|m| match &m.kind {
        MaterialKind::Lambertian(Lambertian { texture: Some(t), .. }) => Some(t),
        _ => None,
    });
    assert_eq!(textured.map(|t| (t.width, t.height)), Some((256, 256)));
    assert!(i.scene.mesh.uvs.iter().any(|t| t.x > 0.5) && i.scene.mesh.uvs.iter().any(|t| t.y > 0.5));
    assert_eq!(i.scene.render.max_depth, Some(64));
    // The material-preview object sits on the plane, around the origin.
    let (lo, hi) = bounds(&i.scene);
    assert!(lo.z < 0.1 && hi.z > 1.0, "{lo} {hi}");
}

#[test]
fn version_0_6_camel_case_names() {
    let text = r#"<scene version="0.6.0">
    <integrator type="path"><integer name="maxDepth" value="4"/></integrator>
    <sensor type="perspective">
        <string name="fovAxis" value="y"/>
        <float name="fov" value="30"/>
        <transform name="toWorld"><lookAt origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/></transform>
        <sampler type="ldsampler"><integer name="sampleCount" value="5"/></sampler>
        <film type="hdrfilm"><integer name="width" value="32"/><integer name="height" value="16"/></film>
    </sensor>
    <shape type="rectangle">
        <bsdf type="dielectric"><float name="intIOR" value="1.33"/></bsdf>
        <emitter type="area"><srgb name="radiance" value="1, 1, 1"/></emitter>
    </shape>
</scene>"#;
    let i = imp_at(text, Path::new("old.xml"), &[]).unwrap();
    assert_eq!(i.scene.render.max_depth, Some(3));
    assert_eq!(i.scene.render.spp, Some(5));
    assert!((i.scene.camera.fov_y.to_degrees() - 30.0).abs() < 1e-4);
    assert!(i.toml.contains("ior = 1.33"), "{}", i.toml);
    assert!(!has(&i, ReportKind::Ignored, "", "intIOR"));
}

/// A `bitmap` reflectance of a diffuse or plastic bsdf becomes glint's albedo texture on the
/// shape's texture coordinates (a rectangle's: (0, 0) at (−1, −1) to (1, 1) at (1, 1)).
#[test]
fn bitmap_albedos_become_albedo_textures() {
    let dir = crate::test_dir::TempDir::new("mitsuba-bitmap");
    let png_path = dir.join("checker.png");
    let mut enc = png::Encoder::new(std::io::BufWriter::new(std::fs::File::create(&png_path).unwrap()), 2, 2);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header().unwrap().write_image_data(&[255, 0, 0, 255]).unwrap();
    let run = |bsdf: &str| {
        let text = xml(&format!("{LIGHT}<shape type=\"rectangle\">{bsdf}</shape>"));
        imp_at(&text, &dir.join("t.xml"), &[]).unwrap()
    };
    let tex = "<texture type=\"bitmap\" name=\"reflectance\"><string name=\"filename\" value=\"checker.png\"/><boolean name=\"raw\" value=\"true\"/></texture>";
    let i = run(&format!("<bsdf type=\"diffuse\">{tex}</bsdf>"));
    let MaterialKind::Lambertian(Lambertian { texture: Some(t), .. }) = &i.scene.materials[0].kind else {
        panic!("{:?}", i.scene.materials[0].kind)
    };
    assert_eq!(
        t.rgb,
        vec![[1.0; 3], [0.0; 3], [0.0; 3], [1.0; 3]],
        "raw: not sRGB-decoded"
    );
    assert!(has(&i, ReportKind::Mapped, "reflectance", "albedo_texture"));
    let m = &i.scene.mesh;
    let corner = m.positions.iter().position(|p| p.x > 0.0 && p.y > 0.0).unwrap();
    assert_eq!(m.uvs[corner], glam::Vec2::ONE);
    let i = run(&format!(
        "<bsdf type=\"plastic\">{}</bsdf>",
        tex.replace("name=\"reflectance\"", "name=\"diffuse_reflectance\"")
    ));
    let MaterialKind::Plastic(p) = &i.scene.materials[0].kind else {
        panic!()
    };
    assert!(p.texture.is_some());
}

/// `sunsky` → glint's Preetham sky and sun: the sun direction (travel = −sun_direction), the
/// turbidity, the ground albedo and Mitsuba's absolute scale; reported as an approximation.
#[test]
fn sunsky_becomes_a_preetham_sky() {
    let y_up = "<transform name=\"to_world\"><rotate x=\"1\" angle=\"-90\"/></transform>";
    let sky = |inner: &str| format!("<emitter type=\"sunsky\">{inner}</emitter><shape type=\"rectangle\"/>");
    let i = ok(&sky(&format!(
        "{y_up}<vector name=\"sun_direction\" x=\"0\" y=\"1\" z=\"1\"/><float name=\"turbidity\" value=\"4\"/><float name=\"sun_scale\" value=\"0\"/>"
    )));
    assert!(i.toml.contains("type = \"sky\""), "{}", i.toml);
    assert!(i.toml.contains("turbidity = 4"), "{}", i.toml);
    assert!(
        i.toml.contains("ground_albedo = 0.3") && i.toml.contains("sun = false"),
        "{}",
        i.toml
    );
    let scale = 1000.0 / (683.0 * 106.857);
    assert!(
        i.toml
            .contains(&format!("scale = {}", crate::scene::import::toml_number(scale))),
        "{}",
        i.toml
    );
    assert!(has(&i, ReportKind::Approximated, "sunsky", "Preetham"));
    let dir = i.toml.lines().find(|l| l.starts_with("direction")).unwrap().to_string();
    assert!(dir.contains("-0.7071067811865") && !dir.contains("[0.7"), "{dir}");
    for (inner, what) in [
        ("<vector name=\"sun_direction\" x=\"0\" y=\"1\" z=\"1\"/>".to_string(), "+y up"),
        (format!("{y_up}<float name=\"hour\" value=\"12\"/>"), "place and time"),
        (y_up.to_string(), "needs `sun_direction`"),
        (format!("{y_up}<vector name=\"sun_direction\" x=\"0\" y=\"-1\" z=\"1\"/>"), "above the horizon"),
        (format!("{y_up}<vector name=\"sun_direction\" x=\"0\" y=\"1\" z=\"0\"/><float name=\"turbidity\" value=\"12\"/>"), "[1, 10]"),
    ] {
        assert_err(&xml(&sky(&inner)), "t.xml:", what);
    }
}

/// A coloured rgb value, a bitmap and an envmap are reported as uplifted by Smits (Mitsuba:
/// Jakob–Hanika); a grey rgb, a flat spectrum in both, is not.
#[test]
fn rgb_uplift_is_reported_where_the_colour_is_not_grey() {
    let colour = ok("<shape type=\"rectangle\"><bsdf type=\"diffuse\"><rgb name=\"reflectance\" value=\"0.8, 0.2, 0.1\"/></bsdf></shape>\
                     <emitter type=\"constant\"><rgb name=\"radiance\" value=\"1\"/></emitter>");
    assert!(has(&colour, ReportKind::Approximated, "reflectance", "Smits"));
    assert!(!has(&colour, ReportKind::Approximated, "radiance", "Smits"));
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/mitsuba/matpreview/matpreview.xml");
    let i = crate::scene::import::mitsuba::import(&dir, &[]).unwrap_or_else(|e| panic!("{e}"));
    assert!(has(
        &i,
        ReportKind::Approximated,
        "filename",
        "envmap.exr → spectra by glint's Smits"
    ));
}
