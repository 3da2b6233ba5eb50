//! The `glint` binary: scene-file errors are reported with file, line, column and field and a
//! non-zero exit, never a panic; `glint render` writes EXR + PNG with metadata.
use std::path::{Path, PathBuf};
use std::process::Command;

fn glint() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_glint"));
    c.env("GLINT_VALIDATION", "1");
    c
}

/// A command's stdout and stderr together; it must not have panicked.
fn output_text(o: &std::process::Output) -> String {
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!text.contains("panicked"), "{text}");
    text
}

fn temp_dir(name: &str) -> crate::common::TempDir {
    crate::common::TempDir::new(&format!("cli-{name}"))
}

const GOOD: &str = r#"
[camera]
position = [0, 1, 3]
look_at = [0, 1, 0]
fov = 40
resolution = [16, 12]

[[material]]
name = "white"
type = "lambertian"
albedo = 0.5

[[shape]]
type = "sphere"
radius = 0.5
material = "white"

[[light]]
type = "environment"
radiance = 1.0
"#;

/// Runs `glint render` on `text` and returns (exit ok, stderr).
fn render_text(name: &str, text: &str) -> (bool, String, PathBuf) {
    let d = temp_dir(name);
    let scene = d.join("scene.toml");
    std::fs::write(&scene, text).unwrap();
    let out = glint()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(d.join("out.exr"))
        .arg("--spp")
        .arg("1")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "glint panicked: {stderr}");
    (out.status.success(), stderr, scene)
}

fn assert_error(name: &str, text: &str, line: usize, needles: &[&str]) {
    let (ok, stderr, scene) = render_text(name, text);
    assert!(!ok, "{name}: expected failure, stderr: {stderr}");
    let prefix = format!("{}:{line}:", scene.display());
    assert!(stderr.contains(&prefix), "{name}: expected {prefix} in: {stderr}");
    for n in needles {
        assert!(stderr.contains(n), "{name}: expected {n:?} in: {stderr}");
    }
}

#[test]
fn broken_toml_reports_file_line_column() {
    let text = GOOD.replace("fov = 40", "fov = = 40");
    assert_error("broken", &text, 5, &[]);
}

#[test]
fn unknown_field_is_named() {
    let text = GOOD.replace("fov = 40", "fov = 40\nfocal = 3");
    assert_error("unknown", &text, 6, &["focal"]);
}

#[test]
fn missing_obj_names_the_file() {
    let text = GOOD.replace(
        "type = \"sphere\"\nradius = 0.5",
        "type = \"obj\"\nfile = \"meshes/missing.obj\"",
    );
    assert_error("missing-obj", &text, 15, &["missing.obj"]);
}

#[test]
fn negative_resolution_is_rejected() {
    let text = GOOD.replace("resolution = [16, 12]", "resolution = [-16, 12]");
    assert_error("negative", &text, 6, &["resolution"]);
}

#[test]
fn render_writes_exr_and_png_with_metadata() {
    let d = temp_dir("ok");
    let scene = d.join("scene.toml");
    std::fs::write(&scene, GOOD).unwrap();
    let exr = d.join("out.exr");
    let out = glint()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(&exr)
        .args(["--spp", "2", "--seed", "5"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("Msamples/s") && stdout.contains("Mrays/s"), "{stdout}");
    let (w, h, px) = glint::film::read_exr_rgb(&exr).unwrap();
    assert_eq!((w, h), (16, 12));
    assert!(px.iter().all(|p| p.iter().all(|c| c.is_finite())));
    let meta = glint::film::read_exr_metadata(&exr).unwrap();
    let get = |k: &str| meta.iter().find(|(n, _)| n == k).map(|(_, v)| v.clone());
    assert_eq!(get("glint.spp").as_deref(), Some("2"));
    assert_eq!(get("glint.seed").as_deref(), Some("5"));
    assert!(get("glint.device").is_some() && get("glint.scene").is_some() && get("glint.time_s").is_some());
    assert_eq!(get("glint.dropped_samples").as_deref(), Some("0"));
    // The per-pixel sample count: 2 everywhere.
    let (_, _, channels) = glint::film::read_exr_channels(&exr).unwrap();
    let count = &channels
        .iter()
        .find(|(n, _)| n == "samples.count")
        .expect("samples.count layer")
        .1;
    assert!(count.len() == 16 * 12 && count.iter().all(|&n| n == 2.0), "{count:?}");
    assert!(Path::new(&d.join("out.png")).exists());
}

/// Starts `glint render` with far more samples than it can finish, sends it `signal` once it
/// has started rendering, and checks the partial image was written.
fn signal_writes_the_partial_image(signal: &str) {
    let d = temp_dir(&format!("interrupt-{signal}"));
    let scene = d.join("scene.toml");
    std::fs::write(&scene, GOOD.replace("resolution = [16, 12]", "resolution = [64, 64]")).unwrap();
    let exr = d.join("out.exr");
    let mut child = glint()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(&exr)
        .args(["--spp", "1000000", "--wave-size", "1024"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for the start line (printed once the Ctrl-C handler is installed), then a moment.
    let mut stderr_pipe = std::io::BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    use std::io::BufRead;
    while stderr_pipe.read_line(&mut line).unwrap() > 0 && !line.contains("glint: rendering") {
        line.clear();
    }
    assert!(line.contains("glint: rendering"), "no start line");
    std::thread::sleep(std::time::Duration::from_millis(1000));
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stderr_pipe, &mut rest).unwrap();
    let stderr = rest;
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!out.status.success(), "an interrupted render exits non-zero");
    let meta = glint::film::read_exr_metadata(&exr).expect("partial EXR written");
    let get = |k: &str| meta.iter().find(|(n, _)| n == k).map(|(_, v)| v.clone());
    assert_eq!(get("glint.interrupted").as_deref(), Some("true"));
    let samples: u64 = get("glint.samples").unwrap().parse().unwrap();
    assert!(samples > 0, "some samples were accumulated");
    let (_, _, px) = glint::film::read_exr_rgb(&exr).unwrap();
    assert!(px.iter().any(|p| p[1] > 0.0) && px.iter().all(|p| p.iter().all(|c| c.is_finite())));
    assert!(d.join("out.png").exists());
}

#[test]
fn ctrl_c_writes_the_partial_image() {
    signal_writes_the_partial_image("INT");
}

/// What a cluster scheduler sends before it kills a job.
#[test]
fn sigterm_writes_the_partial_image() {
    signal_writes_the_partial_image("TERM");
}

/// Runs glint with `args` (no scene needed where the options fail first) and checks it fails
/// at once with a message containing every needle, without a panic.
fn assert_cli_error(args: &[&str], needles: &[&str]) {
    let out = glint().args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    assert!(
        !stderr.contains("glint: rendering"),
        "{args:?} started rendering: {stderr}"
    );
    for n in needles {
        assert!(stderr.contains(n), "{args:?}: {n:?} not in {stderr}");
    }
}

#[test]
fn out_of_range_numbers_are_named_errors() {
    let d = temp_dir("numbers");
    let scene = d.join("scene.toml");
    std::fs::write(&scene, GOOD).unwrap();
    let s = scene.to_str().unwrap();
    let out = d.join("out.exr");
    let o = out.to_str().unwrap();
    for (flag, value, needle) in [
        ("--time-limit", "1e30", "out of range"),
        ("--time-limit", "0", "positive"),
        ("--checkpoint-every", "1e30", "out of range"),
        ("--checkpoint-every", "inf", "out of range"),
        ("--checkpoint-every", "nan", "out of range"),
        ("--checkpoint-every", "-5", "out of range"),
        ("--spp", "-1", "out of range"),
        ("--spp", "0", "out of range"),
        ("--seed", "-1", "out of range"),
        ("--max-depth", "-3", "out of range"),
        ("--wave-size", "-1", "out of range"),
        ("--resolution", "-5x5", "width and height must be in 1..=65536"),
    ] {
        assert_cli_error(&["render", s, "-o", o, flag, value], &[flag, needle]);
    }
    let r = d.join("ref.exr");
    assert_cli_error(
        &["converge", s, "--reference", r.to_str().unwrap(), "--budget", "1e30"],
        &["--budget", "out of range"],
    );
}

#[test]
fn render_refuses_outputs_that_would_lose_data_before_it_starts() {
    let d = temp_dir("outputs");
    let scene = d.join("scene.toml");
    std::fs::write(&scene, GOOD).unwrap();
    let s = scene.to_str().unwrap();
    // An EXR overwritten by its own preview, or the scene overwritten by the output.
    let png = d.join("out.png");
    assert_cli_error(&["render", s, "-o", png.to_str().unwrap()], &["out.png", ".exr path"]);
    assert_cli_error(&["render", s, "-o", s], &["scene.toml", ".exr path"]);
    // The preview of a.exr is a.png: here that is the scene.
    let scene_png = d.join("a.png");
    std::fs::write(&scene_png, GOOD).unwrap();
    let a = d.join("a.exr");
    assert_cli_error(
        &["render", scene_png.to_str().unwrap(), "-o", a.to_str().unwrap()],
        &["a.png", "overwrite the scene file"],
    );
    assert_eq!(std::fs::read_to_string(&scene_png).unwrap(), GOOD);
    // A folder that does not exist fails before the render, not after it.
    let missing = d.join("no-such-dir").join("out.exr");
    assert_cli_error(
        &["render", s, "-o", missing.to_str().unwrap()],
        &["no-such-dir", "cannot write"],
    );
}

#[test]
fn stale_temporaries_of_a_killed_run_are_removed() {
    let d = temp_dir("stale");
    let scene = d.join("scene.toml");
    std::fs::write(&scene, GOOD).unwrap();
    // A pid above Linux's largest pid_max (2^22) belongs to no process.
    let stale = d.join(".out.exr.tmp-4194999");
    let stale_png = d.join(".out.png.tmp-4194999");
    std::fs::write(&stale, "partial").unwrap();
    std::fs::write(&stale_png, "partial").unwrap();
    let out = glint()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(d.join("out.exr"))
        .args(["--spp", "1"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(!stale.exists() && !stale_png.exists());
    assert!(d.join("out.exr").exists() && d.join("out.png").exists());
}

#[test]
fn time_limit_stops_the_render() {
    let d = temp_dir("time-limit");
    let scene = d.join("scene.toml");
    std::fs::write(&scene, GOOD).unwrap();
    let exr = d.join("out.exr");
    let t = std::time::Instant::now();
    let out = glint()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(&exr)
        .args(["--spp", "100000000", "--time-limit", "1.0", "--wave-size", "64"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(t.elapsed().as_secs_f64() < 60.0);
    let meta = glint::film::read_exr_metadata(&exr).unwrap();
    let spp: u64 = meta.iter().find(|(n, _)| n == "glint.spp").unwrap().1.parse().unwrap();
    assert!(spp < 100000000);
}

/// The watchdog: a render whose GPU work never finishes (injected: from pass 2 on, each wave
/// waits for an event nobody sets) ends after `--watchdog` seconds with an error that says what
/// was running, and the image read back last (the first pass) is written, marked interrupted.
#[test]
fn watchdog_ends_a_hung_render_and_keeps_the_image() {
    let d = temp_dir("watchdog");
    let scene = d.join("scene.toml");
    std::fs::write(&scene, GOOD).unwrap();
    let exr = d.join("out.exr");
    let t = std::time::Instant::now();
    let out = glint()
        .env("GLINT_FAULT", "hang@2")
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(&exr)
        .args(["--spp", "8", "--watchdog", "2"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{stderr}");
    assert!(
        !stderr.contains("panicked") && !stderr.contains("validation"),
        "{stderr}"
    );
    assert!(
        stderr.contains("watchdog: the GPU made no progress on one submission for 2 s")
            && stderr.contains("in pass 3 of 8")
            && stderr.contains("wave buffers"),
        "{stderr}"
    );
    assert!(t.elapsed().as_secs_f64() < 60.0, "the watchdog ends the render");
    let meta = glint::film::read_exr_metadata(&exr).unwrap();
    let get = |k: &str| meta.iter().find(|(n, _)| n == k).unwrap().1.clone();
    assert_eq!(get("glint.interrupted"), "true");
    assert_eq!(get("glint.spp"), "1");
    let (_, _, layers) = glint::film::read_exr_channels(&exr).unwrap();
    let count = &layers.iter().find(|(n, _)| n == "samples.count").unwrap().1;
    assert!(count.iter().all(|&n| n == 1.0), "every pixel holds the first pass");
}

/// An image too large for the device's memory (lavapipe: a 2 GiB heap) is refused before
/// anything is allocated, naming the resolution, instead of failing in the allocator.
#[test]
fn oversized_film_is_refused_before_allocation() {
    let d = temp_dir("huge-film");
    let scene = d.join("scene.toml");
    std::fs::write(&scene, GOOD).unwrap();
    // On lavapipe, whose heap is 2 GiB (a GPU with more memory would render it).
    let out = glint()
        .args(["--device", "llvmpipe", "render"])
        .arg(&scene)
        .arg("-o")
        .arg(d.join("out.exr"))
        .args(["--resolution", "20000x20000", "--spp", "1"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && !stderr.contains("panicked"), "{stderr}");
    // Where the disk is too small for the 12 GB output, that is said first, also before the render.
    assert!(
        stderr.contains("resolution 20000x20000: the film needs 6.0 GiB of device memory")
            || stderr.contains("the output needs up to"),
        "{stderr}"
    );
}

/// A mesh too large for one storage buffer is refused before the BVH build (which took 5 s for
/// these 4 M triangles), not after it.
#[test]
fn oversized_mesh_is_refused_before_the_bvh_build() {
    let text = GOOD.replace(
        "type = \"sphere\"\nradius = 0.5",
        "type = \"cylinder\"\nradius = 0.5\nheight = 1.0\nsegments = 1048576",
    );
    let t = std::time::Instant::now();
    let (ok, stderr, _) = render_text("huge-cylinder", &text);
    assert!(!ok, "{stderr}");
    if stderr.contains("llvmpipe") {
        assert!(
            stderr.contains("its 4048372 triangles need at least 185.3 MiB in bvh_triangles"),
            "{stderr}"
        );
    }
    assert!(t.elapsed().as_secs_f64() < 60.0, "no hang");
}

/// A full disk, on a small tmpfs mounted in a private user and mount namespace (`unshare -rm`):
/// 64 KiB is refused before the render starts; a disk that fills up during the render makes
/// the checkpoints warn and the final write fail with a clear error, leaving no truncated
/// file and no temporary behind. Skipped, saying so, where user namespaces are not allowed.
#[test]
fn full_disk_is_a_clear_error_and_leaves_no_truncated_file() {
    if !Command::new("unshare")
        .args(["-rm", "true"])
        .status()
        .is_ok_and(|s| s.success())
    {
        eprintln!("SKIPPED full_disk test: `unshare -rm` is not allowed here");
        return;
    }
    let d = temp_dir("full-disk");
    let scene = d.join("scene.toml");
    std::fs::write(&scene, GOOD.replace("resolution = [16, 12]", "resolution = [128, 128]")).unwrap();
    let mnt = d.join("mnt");
    std::fs::create_dir_all(&mnt).unwrap();
    let glint_bin = env!("CARGO_BIN_EXE_glint");
    let run = |size: &str, fill_after: Option<f32>| {
        let (m, sc, d) = (mnt.display(), scene.display(), d.display());
        let render = format!("GLINT_VALIDATION=1 {glint_bin} render {sc} -o {m}/out.exr");
        let script = match fill_after {
            None => format!("mount -t tmpfs -o size={size} tmpfs {m} && {render} --spp 1; echo rc=$?; ls -A {m}"),
            Some(t) => format!(
                "mount -t tmpfs -o size={size} tmpfs {m} && ({render} --spp 100000000 --time-limit 4 \
                 --checkpoint-every 0.2 & sleep {t}; head -c 100000000 /dev/zero > {m}/filler 2>/dev/null; \
                 wait $!; echo rc=$?; rm {m}/filler; ls -A {m}; cp {m}/out.exr {d}/left.exr 2>/dev/null)"
            ),
        };
        let out = Command::new("unshare")
            .args(["-rm", "sh", "-c", &script])
            .output()
            .unwrap();
        output_text(&out)
    };
    let before = run("64k", None);
    assert!(before.contains("rc=1"), "{before}");
    assert!(
        before.contains("out.exr: the output needs up to 0.7 MiB, but its file system has"),
        "{before}"
    );
    assert!(
        !before.contains("glint: rendering"),
        "refused before the render: {before}"
    );
    assert!(!before.contains("out.exr\n") && !before.contains(".tmp-"), "{before}");
    let during = run("4m", Some(1.5));
    assert!(during.contains("rc=1"), "{during}");
    assert!(during.contains("No space left on device"), "{during}");
    // What is left is at most the last complete checkpoint: an EXR that reads, and its PNG.
    assert!(!during.contains(".tmp-"), "a temporary was left behind: {during}");
    if during.contains("out.exr\n") {
        let (w, h, _) = glint::film::read_exr_rgb(&d.join("left.exr")).expect("the last checkpoint reads whole");
        assert_eq!((w, h), (128, 128));
    }
}

/// `glint info SCENE [--mode M]` prints the models chosen and why.
/// `glint info SCENE | head -1`: the reader goes away, and glint ends without a panic.
#[test]
fn info_into_a_closed_pipe_does_not_panic() {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes").join("cd.toml");
    let mut child = glint()
        .arg("info")
        .arg(&scene)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn info_prints_the_models_and_why() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let info = |scene: &str, mode: Option<&str>| {
        let mut c = glint();
        c.arg("info").arg(root.join("scenes").join(scene));
        if let Some(m) = mode {
            c.arg("--mode").arg(m);
        }
        let out = c.output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    let metals = info("rough_metals.toml", None);
    for want in [
        "mode: sample-solve",
        "polarization: on",
        "coherence solve: on",
        // The lamp reflected in the metals' specular parts: manifold NEE's reflection chain.
        "kernels: stages_sample_bsdf, stages_manifold_nee, stages_solve",
        "specialization: material kinds lambertian, rough_conductor (constant 0x9)",
        "features coherence (constant 0x1)",
        "traits polarizing, coherence-sensitive, mirror caster, depolarizing (constant 0x1ff7)",
        "hero-wavelength MIS",
        "why:",
    ] {
        assert!(metals.contains(want), "missing {want:?} in\n{metals}");
    }
    let coherent = info("rough_metals.toml", Some("coherent"));
    assert!(
        coherent.contains("coherence solve: off") && coherent.contains("features none (constant 0x0)"),
        "{coherent}"
    );
    let rays = info("rough_metals.toml", Some("ray-optics"));
    // Ray-optics' microfacet lobes have no specular part to reflect the lamp in.
    assert!(
        rays.contains("Beckmann microfacet") && rays.contains("kernels: stages_sample_bsdf, stages_solve\n"),
        "{rays}"
    );
    let cornell = info("cornell.toml", None);
    assert!(
        cornell.contains("polarization: off")
            && cornell.contains("stages_solve_lambertian")
            && cornell.contains("material kinds lambertian (constant 0x1)"),
        "{cornell}"
    );
}

#[test]
fn bad_mode_and_coherence_settings_name_the_field() {
    for (text, field) in [
        (
            GOOD.replace("[[material]]", "[render]\nmode = \"wave\"\n\n[[material]]"),
            "render.mode",
        ),
        (
            GOOD.replace("[[material]]", "[coherence]\nc_src = -1\n\n[[material]]"),
            "coherence.c_src",
        ),
        (
            GOOD.replace("[[material]]", "[coherence]\nmax_solid_angle = 20.0\n\n[[material]]"),
            "coherence.max_solid_angle",
        ),
        (
            GOOD.replace("[[material]]", "[coherence]\nsource_area = 0\n\n[[material]]"),
            "coherence.source_area",
        ),
    ] {
        let (ok, err, _) = render_text("badmode", &text);
        assert!(!ok, "accepted: {text}");
        assert!(err.contains(field) && err.contains("scene.toml:"), "{field}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

/// `glint converge`: a reference from `glint render`, a time budget per mode, the CSV with the
/// whole image and a `[[region]]`, the charts and the equal-error lines; a reference of another
/// size and an unknown mode are errors.
#[test]
fn converge_writes_csv_charts_and_equal_error() {
    let d = temp_dir("converge");
    let scene = d.join("scene.toml");
    std::fs::write(
        &scene,
        format!("{GOOD}\n[[region]]\nname = \"sphere\"\nrect = [0.3, 0.2, 0.7, 0.8]\n"),
    )
    .unwrap();
    let reference = d.join("ref.exr");
    let out = glint()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(&reference)
        .args(["--spp", "64", "--seed", "5"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let dir = d.join("out");
    let out = glint()
        .arg("converge")
        .arg(&scene)
        .args(["--modes", "sample-solve,ray-optics", "--budget", "0.5", "--reference"])
        .arg(&reference)
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        stdout.contains("image: sample-solve reaches ray-optics's final relMSE"),
        "{stdout}"
    );
    assert!(
        stdout.contains("sphere: sample-solve reaches ray-optics's final relMSE"),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(dir.join("converge.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    for mode in ["sample-solve", "ray-optics"] {
        for region in ["image", "sphere"] {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r[0] == mode && r[3] == region)
                .map(|r| (r[1].parse().unwrap(), r[2].parse().unwrap()))
                .collect();
            assert!(pts.len() >= 3, "{mode} {region}: {csv}");
            assert!(pts.windows(2).all(|w| w[1].0 > w[0].0 && w[1].1 > w[0].1), "{csv}");
            // The budget is render time: the last snapshot comes after it, within a pass or two.
            let t = pts.last().unwrap().1;
            assert!((0.5..5.0).contains(&t), "{mode}: last snapshot at {t} s");
        }
    }
    for chart in [
        "error_vs_time_image",
        "error_vs_spp_image",
        "error_vs_time_sphere",
        "error_vs_spp_sphere",
    ] {
        for ext in ["svg", "png"] {
            let p = dir.join(format!("{chart}.{ext}"));
            assert!(std::fs::metadata(&p).is_ok_and(|m| m.len() > 1000), "{}", p.display());
        }
    }
    let out = glint()
        .arg("converge")
        .arg(&scene)
        .args(["--budget", "0.5", "--resolution", "8x8", "--reference"])
        .arg(&reference)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("--resolution 16x12"),
        "{stderr}"
    );
    let out = glint()
        .arg("converge")
        .arg(&scene)
        .args(["--budget", "0.5", "--modes", "sample-solve,fast", "--reference"])
        .arg(&reference)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("--modes: unknown mode \"fast\""),
        "{stderr}"
    );
}

/// Renders with AOVs merge with their AOV sums: 0..2 + 2..5 against 0..5, the `aov_sum` layer
/// to within f32 rounding, and the AOV layers made from it.
#[test]
fn aov_sums_merge_into_the_single_render() {
    let d = temp_dir("merge-aov");
    let scene = d.join("scene.toml");
    std::fs::write(&scene, GOOD).unwrap();
    let render_with = |name: &str, range: &str, aov: bool| -> PathBuf {
        let exr = d.join(name);
        let out = glint()
            .arg("render")
            .args(aov.then_some("--aov"))
            .args(["--samples", range, "-o"])
            .arg(&exr)
            .arg(&scene)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", output_text(&out));
        exr
    };
    let render = |name: &str, range: &str| render_with(name, range, true);
    let single = render("single.exr", "0..5");
    let (a, b) = (render("a.exr", "0..2"), render("b.exr", "2..5"));
    let o = glint()
        .arg("merge")
        .arg(&a)
        .arg(&b)
        .arg("-o")
        .arg(d.join("m.exr"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", output_text(&o));
    let channels = |p: &Path| glint::film::read_exr_channels(p).unwrap().2;
    let (s, m) = (channels(&single), channels(&d.join("m.exr")));
    for prefix in ["aov_sum.", "albedo.", "normal.", "depth.", "variance."] {
        let names: Vec<&String> = s.iter().map(|(n, _)| n).filter(|n| n.starts_with(prefix)).collect();
        assert!(!names.is_empty(), "{prefix}");
        for name in names {
            let sv = &s.iter().find(|(n, _)| n == name).unwrap().1;
            let mv = &m
                .iter()
                .find(|(n, _)| n == name)
                .unwrap_or_else(|| panic!("merged {name}"))
                .1;
            let get = |n: &str| &s.iter().find(|(k, _)| k == n).unwrap().1;
            let count = get("samples.count");
            for (i, (x, y)) in sv.iter().zip(mv.iter()).enumerate() {
                // The variance is a difference of sums: its rounding is relative to the second
                // moment's share, Σc² / (n (n − 1)).
                let scale = match name.strip_prefix("variance.") {
                    Some(c) => get(&format!("aov_sum.{c}{c}"))[i] / (count[i] * (count[i] - 1.0)),
                    None => x.abs(),
                };
                assert!(
                    (x - y).abs() <= 1e-5 * scale.max(1e-6),
                    "{name}[{i}]: single {x}, merged {y}"
                );
            }
        }
    }
    // A part without AOV sums: the merge keeps the image, drops the AOV layers and says so.
    let plain = render_with("plain.exr", "2..5", false);
    let o = glint()
        .arg("merge")
        .arg(&a)
        .arg(&plain)
        .arg("-o")
        .arg(d.join("mixed.exr"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", output_text(&o));
    assert!(
        output_text(&o).contains("rendered without --aov"),
        "{}",
        output_text(&o)
    );
    let mixed = channels(&d.join("mixed.exr"));
    assert!(mixed.iter().any(|(n, _)| n == "R"));
    assert!(!mixed
        .iter()
        .any(|(n, _)| n.starts_with("albedo.") || n.starts_with("aov_sum.")));
}

/// Sample ranges and `glint merge`: renders of 0..3 and 3..8 (one of them with another wave
/// size) merge into the render of 0..8 to within f32 rounding, layer by layer, Stokes too; the
/// merge refuses overlaps, gaps (unless --allow-gaps), other settings, other scenes, and
/// truncated or foreign files, each with a message naming the file.
#[test]
fn sample_ranges_merge_into_the_single_render() {
    let d = temp_dir("merge");
    let scene = d.join("scene.toml");
    std::fs::write(&scene, GOOD).unwrap();
    let render = |name: &str, extra: &[&str]| -> PathBuf {
        let exr = d.join(name);
        let out = glint()
            .arg("render")
            .arg(&scene)
            .arg("-o")
            .arg(&exr)
            .arg("--stokes")
            .args(extra)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        exr
    };
    let merge = |parts: &[&PathBuf], out: &str, extra: &[&str]| {
        let o = glint()
            .arg("merge")
            .args(parts.iter().map(|p| p.as_os_str()))
            .arg("-o")
            .arg(d.join(out))
            .args(extra)
            .output()
            .unwrap();
        (o.status.success(), output_text(&o))
    };
    let single = render("single.exr", &["--samples", "0..8"]);
    let a = render("a.exr", &["--samples", "0..3"]);
    let b = render("b.exr", &["--samples", "3..8", "--wave-size", "100"]);
    let (ok, text) = merge(&[&b, &a], "m.exr", &[]);
    assert!(ok, "{text}");
    let c = crate::common::compare_merged(&single, &d.join("m.exr"), 4e-6);
    let channels = |p: &Path| glint::film::read_exr_channels(p).unwrap().2;
    println!(
        "merge of 0..3 + 3..8 against 0..8: {} of {} values bit-identical, largest relative difference {:.2e}",
        c.identical, c.values, c.worst_rel
    );
    let meta = glint::film::read_exr_metadata(&d.join("m.exr")).unwrap();
    let get = |k: &str| meta.iter().find(|(n, _)| n == k).unwrap().1.clone();
    assert_eq!(get("glint.sample_ranges"), "0..3,3..8");
    assert_eq!(get("glint.samples_end"), "8");
    assert_eq!(get("glint.spp"), "8");
    // Overlaps, gaps, other settings, other scenes, foreign and truncated files.
    let (ok, text) = merge(&[&a, &single], "x.exr", &[]);
    assert!(!ok && text.contains("overlap") && text.contains("a.exr"), "{text}");
    let c = render("c.exr", &["--samples", "5..8"]);
    let (ok, text) = merge(&[&a, &c], "x.exr", &[]);
    assert!(
        !ok && text.contains("gaps: 3..5") && text.contains("--allow-gaps"),
        "{text}"
    );
    let (ok, text) = merge(&[&a, &c], "gappy.exr", &["--allow-gaps"]);
    assert!(ok && text.contains("samples 3..5 are missing"), "{text}");
    // A merge is a part too: its gap filled later, or more samples added after it.
    let gap = render("gap.exr", &["--samples", "3..5"]);
    let (ok, text) = merge(&[&d.join("gappy.exr"), &gap], "filled.exr", &[]);
    assert!(ok && text.contains("samples 0..3,3..5,5..8"), "{text}");
    let (ok, text) = merge(&[&d.join("gappy.exr"), &b], "x.exr", &[]);
    assert!(
        !ok && text.contains("overlap") && text.contains("samples 5..8"),
        "{text}"
    );
    let more = render("more.exr", &["--samples", "8..10"]);
    let (ok, text) = merge(&[&more, &d.join("m.exr")], "more-merged.exr", &[]);
    assert!(ok && text.contains("samples 0..3,3..8,8..10"), "{text}");
    let meta = glint::film::read_exr_metadata(&d.join("more-merged.exr")).unwrap();
    let get = |k: &str| meta.iter().find(|(n, _)| n == k).unwrap().1.clone();
    assert_eq!(
        (get("glint.spp").as_str(), get("glint.samples_end").as_str()),
        ("10", "10")
    );
    let single10 = render("single10.exr", &["--samples", "0..10"]);
    let (y10, ym) = (
        channels(&single10).into_iter().find(|(n, _)| n == "xyz.Y").unwrap().1,
        channels(&d.join("more-merged.exr"))
            .into_iter()
            .find(|(n, _)| n == "xyz.Y")
            .unwrap()
            .1,
    );
    for (x, y) in y10.iter().zip(&ym) {
        assert!(
            (x - y).abs() <= 10.0 * f32::EPSILON * x.abs() + 1e-9,
            "0..10 single {x}, merged {y}"
        );
    }
    let other_seed = render("seed.exr", &["--samples", "3..8", "--seed", "9"]);
    let (ok, text) = merge(&[&a, &other_seed], "x.exr", &[]);
    assert!(!ok && text.contains("differ in `glint.options`"), "{text}");
    std::fs::write(&scene, GOOD.replace("albedo = 0.5", "albedo = 0.6")).unwrap();
    let other_scene = render("scene2.exr", &["--samples", "3..8"]);
    let (ok, text) = merge(&[&a, &other_scene], "x.exr", &[]);
    assert!(!ok && text.contains("differ in `glint.scene_hash`"), "{text}");
    let bytes = std::fs::read(&b).unwrap();
    let truncated = d.join("truncated.exr");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    let (ok, text) = merge(&[&a, &truncated], "x.exr", &[]);
    assert!(!ok && text.contains("truncated.exr"), "{text}");
    let (ok, text) = merge(&[&a, &scene], "x.exr", &[]);
    assert!(!ok && text.contains("scene.toml"), "{text}");
    // The output may not overwrite a part.
    let (ok, text) = merge(&[&a, &b], "a.exr", &[]);
    assert!(!ok && text.contains("overwrite the part"), "{text}");
}

/// Resume after SIGKILL: a render killed at three moments (checkpoints every 0.1 s) and then
/// continued from what it left (`--resume`, or by rendering to the same output again) equals
/// the uninterrupted render bit for bit (the film's f32 sums are stored exactly and the
/// additions continue in the same order). `--fresh` starts over; a checkpoint of other
/// settings is refused.
#[test]
fn resume_after_sigkill_equals_the_uninterrupted_render() {
    let d = temp_dir("resume");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join("cornell.toml");
    let args = ["--resolution", "32x24", "--spp", "160", "--seed", "3"];
    let run = |out: &Path, extra: &[&str]| -> String {
        let o = glint()
            .arg("render")
            .arg(&scene)
            .arg("-o")
            .arg(out)
            .args(args)
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let whole = d.join("whole.exr");
    let t = std::time::Instant::now();
    run(&whole, &[]);
    let full_time = t.elapsed().as_secs_f64();
    let bits = |p: &Path| -> Vec<(String, Vec<u32>)> {
        let (_, _, ch) = glint::film::read_exr_channels(p).unwrap();
        ch.into_iter()
            .map(|(n, v)| (n, v.iter().map(|x| x.to_bits()).collect()))
            .collect()
    };
    let reference = bits(&whole);
    let mut resumed = 0;
    // Three moments: as soon as the first checkpoint is on disk, and 5 % and 15 % of the whole
    // render's time later (waiting for the checkpoint, not a fixed time, keeps a slow start
    // under a loaded machine from killing the render before it has anything to resume).
    for (k, fraction) in [0.0, 0.05, 0.15].into_iter().enumerate() {
        let out = d.join(format!("killed{k}.exr"));
        let mut child = glint()
            .arg("render")
            .arg(&scene)
            .arg("-o")
            .arg(&out)
            .args(args)
            .args(["--checkpoint-every", "0.1", "--wave-size", "256"])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let started = std::time::Instant::now();
        while !out.exists() && started.elapsed().as_secs_f64() < 60.0 && child.try_wait().unwrap().is_none() {
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        std::thread::sleep(std::time::Duration::from_secs_f64(full_time * fraction));
        child.kill().unwrap();
        let status = child.wait().unwrap();
        if status.success() || !out.exists() {
            // The render ended before the kill, or before its first checkpoint: nothing to resume.
            println!(
                "kill {k} at {:.2} s: success={} checkpoint={}",
                started.elapsed().as_secs_f64(),
                status.success(),
                out.exists()
            );
            continue;
        }
        let meta = glint::film::read_exr_metadata(&out).unwrap();
        let get = |key: &str| meta.iter().find(|(n, _)| n == key).unwrap().1.clone();
        println!(
            "kill {k} at {:.2} s after start: checkpoint of {} complete passes after {} s of rendering, interrupted {}",
            started.elapsed().as_secs_f64(),
            get("glint.spp"),
            get("glint.time_s"),
            get("glint.interrupted")
        );
        if get("glint.interrupted") == "true" {
            if k == 1 {
                // An interrupted render at -o is continued without being asked to; --fresh
                // (on a copy) starts over and ends at the same image.
                let copy = d.join("fresh.exr");
                std::fs::copy(&out, &copy).unwrap();
                let log = run(&out, &[]);
                assert!(log.contains("continuing the interrupted render"), "{log}");
                let log = run(&copy, &["--fresh"]);
                assert!(!log.contains("continuing"), "{log}");
                assert!(bits(&copy) == reference, "--fresh renders the whole image again");
            } else {
                run(&out, &["--resume", out.to_str().unwrap()]);
            }
            resumed += 1;
        }
        assert_eq!(
            bits(&out).iter().find(|(n, _)| n == "xyz_sum.Y"),
            reference.iter().find(|(n, _)| n == "xyz_sum.Y")
        );
        for ((n, a), (m, b)) in bits(&out).iter().zip(&reference) {
            assert_eq!(n, m);
            assert!(a == b, "kill {k}: layer {n} differs from the uninterrupted render");
        }
    }
    assert_eq!(resumed, 3, "every kill left a checkpoint to resume");
    // Other settings: refused, naming the file.
    let o = glint()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(d.join("x.exr"))
        .args(["--resolution", "32x24", "--spp", "160", "--seed", "4", "--resume"])
        .arg(&whole)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && stderr.contains("whole.exr: the checkpoint was rendered with other settings"),
        "{stderr}"
    );
    // A truncated checkpoint: refused, naming the file, not crashed on.
    let bytes = std::fs::read(&whole).unwrap();
    let truncated = d.join("truncated.exr");
    std::fs::write(&truncated, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let o = glint()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(d.join("y.exr"))
        .args(args)
        .arg("--resume")
        .arg(&truncated)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && stderr.contains("truncated.exr") && !stderr.contains("panicked"),
        "{stderr}"
    );
    println!("truncated checkpoint: {}", stderr.trim());
}

/// `--device` takes a device's UUID as `glint info --devices` prints it, bare or as nvidia-smi's
/// `GPU-…` (how tools/slurm/render-task.sh names a task's GPU); an unknown one is an error that
/// lists the devices with their UUIDs.
#[test]
fn device_is_chosen_by_uuid() {
    let render_on = |name: &str, device: &str| -> (bool, String) {
        let d = temp_dir(name);
        let scene = d.join("scene.toml");
        std::fs::write(&scene, GOOD).unwrap();
        let o = glint()
            .args(["--device", device, "render"])
            .arg(&scene)
            .arg("-o")
            .arg(d.join("out.exr"))
            .args(["--spp", "1"])
            .output()
            .unwrap();
        (o.status.success(), String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let o = glint().args(["info", "--devices"]).output().unwrap();
    let list = String::from_utf8_lossy(&o.stdout).into_owned();
    let uuid = list
        .split("uuid ")
        .nth(1)
        .and_then(|r| r.split(')').next())
        .unwrap_or_else(|| panic!("no uuid in {list}"))
        .to_string();
    assert_eq!(uuid.len(), 36, "{uuid}");
    let (ok, err) = render_on("uuid", &uuid);
    assert!(ok, "--device {uuid}: {err}");
    let (ok, err) = render_on("uuid-gpu", &format!("GPU-{}", uuid.to_uppercase()));
    assert!(ok, "--device GPU-{uuid}: {err}");
    let (ok, err) = render_on("uuid-bad", "GPU-00000000-0000-0000-0000-000000000000");
    assert!(
        !ok && err.contains(&uuid) && err.contains("no device has this UUID"),
        "{err}"
    );
}

/// A glTF file (a Lambertian quad under a directional light, one named camera) renders with
/// `glint render`; `glint info` prints its import report; `-D camera=NAME` must name a camera.
#[test]
fn gltf_scene_renders_and_reports_its_import() {
    let dir = temp_dir("gltf");
    let mut doc = crate::common::gltf_quad(&dir);
    let more = serde_json::json!({
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": { "KHR_lights_punctual": { "lights": [{ "type": "directional", "intensity": 2.0 }] } },
        "materials": [{ "name": "paper", "pbrMetallicRoughness": { "baseColorFactor": [0.8, 0.7, 0.6, 1.0], "metallicFactor": 0.0 } }],
        "cameras": [{ "name": "front", "type": "perspective", "perspective": { "yfov": 0.8, "aspectRatio": 1.5, "znear": 0.1 } }],
        "nodes": [
            { "mesh": 0 },
            { "camera": 0, "translation": [0.0, 0.0, 4.0] },
            { "rotation": [-0.3826834, 0.0, 0.0, 0.9238795], "extensions": { "KHR_lights_punctual": { "light": 0 } } }
        ],
        "scenes": [{ "nodes": [0, 1, 2] }]
    });
    for (k, v) in more.as_object().unwrap() {
        doc[k] = v.clone();
    }
    let scene = dir.join("quad.gltf");
    std::fs::write(&scene, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    let info = glint().arg("info").arg(&scene).output().unwrap();
    let text = output_text(&info);
    assert!(info.status.success(), "{text}");
    for want in [
        "import report:",
        "materials[0]: APPROXIMATED: dielectric base → Lambertian of albedo rgb [0.8, 0.7, 0.6]",
        "directional light → distant delta light",
        "0_paper: Lambertian",
    ] {
        assert!(text.contains(want), "missing {want:?} in\n{text}");
    }
    let out = dir.join("quad.exr");
    let r = glint()
        .args(["render", "--resolution", "12x8", "--spp", "2", "-o"])
        .arg(&out)
        .arg(&scene)
        .args(["-D", "camera=front"])
        .output()
        .unwrap();
    let text = output_text(&r);
    assert!(
        r.status.success() && out.exists() && dir.join("quad.png").exists(),
        "{text}"
    );
    let bad = glint()
        .arg("info")
        .arg(&scene)
        .args(["-D", "camera=back"])
        .output()
        .unwrap();
    let text = output_text(&bad);
    assert!(
        !bad.status.success() && text.contains("-D camera=back") && text.contains("front"),
        "{text}"
    );
}

/// One packet of tev's protocol, as a server reads it (src/film/tev.rs).
struct TevPacket {
    kind: u8,
    body: Vec<u8>,
}

fn tev_packets(bytes: &[u8]) -> Vec<TevPacket> {
    let mut out = Vec::new();
    let mut at = 0;
    while at + 5 <= bytes.len() {
        let len = u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        assert!(len >= 5 && at + len <= bytes.len(), "a truncated packet at byte {at}");
        out.push(TevPacket {
            kind: bytes[at + 4],
            body: bytes[at + 5..at + len].to_vec(),
        });
        at += len;
    }
    assert_eq!(at, bytes.len(), "trailing bytes");
    out
}

/// A reader of a packet's fields.
struct Fields<'a>(&'a [u8]);
impl Fields<'_> {
    fn take(&mut self, n: usize) -> &[u8] {
        let (a, b) = self.0.split_at(n);
        self.0 = b;
        a
    }
    fn u8(&mut self) -> u8 {
        self.take(1)[0]
    }
    fn i32(&mut self) -> i32 {
        i32::from_le_bytes(self.take(4).try_into().unwrap())
    }
    fn i64(&mut self) -> i64 {
        i64::from_le_bytes(self.take(8).try_into().unwrap())
    }
    fn f32(&mut self) -> f32 {
        f32::from_le_bytes(self.take(4).try_into().unwrap())
    }
    fn string(&mut self) -> String {
        let end = self.0.iter().position(|&c| c == 0).expect("a zero-terminated string");
        let s = String::from_utf8(self.0[..end].to_vec()).unwrap();
        self.0 = &self.0[end + 1..];
        s
    }
}

/// Renders GOOD at 200 × 150 with `extra` arguments to a tev server in the test, checks every
/// packet (lengths, names, tile bounds, offsets and strides) and returns the EXR path and the
/// last whole frame, reassembled from its tiles.
fn render_to_tev(dir: &std::path::Path, extra: &[&str]) -> (std::path::PathBuf, Vec<[f32; 3]>) {
    use std::io::Read;
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap().to_string();
    let server = std::thread::spawn(move || {
        let (mut s, _) = listener.accept().unwrap();
        s.set_read_timeout(Some(std::time::Duration::from_secs(300))).unwrap();
        let mut bytes = Vec::new();
        s.read_to_end(&mut bytes).unwrap();
        bytes
    });
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, GOOD).unwrap();
    let out = dir.join("live.exr");
    let (w, h) = (200usize, 150usize);
    let r = glint()
        .args(["render", "--resolution", "200x150", "--spp", "3", "--display", &addr])
        .args(extra)
        .arg("-o")
        .arg(&out)
        .arg(&scene)
        .output()
        .unwrap();
    let text = output_text(&r);
    assert!(r.status.success(), "{text}");
    let packets = tev_packets(&server.join().unwrap());
    assert_eq!(packets[0].kind, 4, "the first packet creates the image");
    let mut f = Fields(&packets[0].body);
    let _grab = f.u8();
    assert_eq!(f.string(), "live.exr");
    assert_eq!((f.i32(), f.i32(), f.i32()), (w as i32, h as i32, 3));
    assert_eq!([f.string(), f.string(), f.string()], ["R", "G", "B"]);
    let mut image = vec![[f32::NAN; 3]; w * h];
    let (mut painted, mut frames) = (0usize, 0usize);
    for p in &packets[1..] {
        assert_eq!(p.kind, 6, "updates (v3) only");
        let mut f = Fields(&p.body);
        let _grab = f.u8();
        assert_eq!(f.string(), "live.exr");
        assert_eq!(f.i32(), 3);
        assert_eq!([f.string(), f.string(), f.string()], ["R", "G", "B"]);
        let (x, y, tw, th) = (f.i32() as usize, f.i32() as usize, f.i32() as usize, f.i32() as usize);
        assert!(
            tw <= 128 && th <= 128 && x + tw <= w && y + th <= h,
            "tile {x} {y} {tw} {th}"
        );
        let offsets = [f.i64(), f.i64(), f.i64()];
        let strides = [f.i64(), f.i64(), f.i64()];
        assert_eq!((offsets, strides), ([0, 1, 2], [3, 3, 3]));
        for j in 0..th {
            for i in 0..tw {
                image[(y + j) * w + x + i] = [f.f32(), f.f32(), f.f32()];
            }
        }
        assert!(f.0.is_empty(), "the tile's data fills its packet");
        painted += tw * th;
        if painted % (w * h) == 0 {
            frames += 1;
        }
    }
    assert_eq!(painted % (w * h), 0, "whole frames only");
    assert!(
        frames >= 2,
        "{frames} frames: the first pass and the final image at least"
    );
    (out, image)
}

/// Whether two images are equal bit for bit.
fn same_bits(a: &[[f32; 3]], b: &[[f32; 3]]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.map(f32::to_bits) == y.map(f32::to_bits))
}

/// `glint render --display`: a TCP server speaking tev's protocol sees the image created once,
/// then whole frames of 128 × 128 tiles (after the first pass, then at most once a second,
/// and the final image), and the last frame is the EXR's image, bit for bit. An unreachable
/// display is an error before the render starts.
#[test]
fn display_streams_the_render_to_a_tev_server() {
    let dir = temp_dir("tev");
    let (out, image) = render_to_tev(&dir, &[]);
    let (w, h) = (200usize, 150usize);
    let (ew, eh, exr) = glint::film::read_exr_rgb(&out).unwrap();
    assert_eq!((ew, eh), (w, h));
    assert!(same_bits(&image, &exr), "the last frame is the EXR's image");
    let scene = dir.join("scene.toml");

    let closed = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let dead = closed.local_addr().unwrap().to_string();
    drop(closed);
    let r = glint()
        .args(["render", "--spp", "1", "--display", &dead, "-o"])
        .arg(dir.join("none.exr"))
        .arg(&scene)
        .output()
        .unwrap();
    let text = output_text(&r);
    assert!(!r.status.success() && text.contains("cannot reach tev"), "{text}");
    assert!(!dir.join("none.exr").exists());
}

/// With `--denoise` the live preview's last frame and the PNG are the `denoised` layer, while
/// R, G, B stay the raw estimate (the same bits as without denoising) beside the AOV layers.
#[test]
fn denoise_writes_its_layer_and_previews_it() {
    let dir = temp_dir("tev-denoise");
    let (out, image) = render_to_tev(&dir, &["--denoise"]);
    let (_, _, channels) = glint::film::read_exr_channels(&out).unwrap();
    let layer = |channels: &[(String, Vec<f32>)], prefix: &str| -> Vec<[f32; 3]> {
        let get = |c: &str| &channels.iter().find(|(n, _)| n == &format!("{prefix}{c}")).unwrap().1;
        let (r, g, b) = (get("R"), get("G"), get("B"));
        (0..r.len()).map(|i| [r[i], g[i], b[i]]).collect()
    };
    let (raw, denoised) = (layer(&channels, ""), layer(&channels, "denoised."));
    assert!(same_bits(&image, &denoised), "the last frame is the denoised layer");
    assert!(
        !same_bits(&raw, &denoised),
        "the denoised layer differs from the raw one"
    );
    for name in ["albedo.R", "normal.Y", "depth.Z", "variance.Y", "aov_sum.XX"] {
        assert!(channels.iter().any(|(n, _)| n == name), "{name}");
    }
    let meta = glint::film::read_exr_metadata(&out).unwrap();
    assert!(
        meta.iter().any(|(k, v)| k == "glint.denoiser" && v.starts_with("svgf")),
        "{meta:?}"
    );
    // The raw layers are those of the same render without a denoiser.
    let plain = dir.join("plain.exr");
    let r = glint()
        .args(["render", "--resolution", "200x150", "--spp", "3", "-o"])
        .arg(&plain)
        .arg(dir.join("scene.toml"))
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", output_text(&r));
    let (_, _, plain_rgb) = glint::film::read_exr_rgb(&plain).unwrap();
    assert!(same_bits(&raw, &plain_rgb), "R, G, B are the raw estimate");
    // The PNG preview shows the denoised image: its pixels are the denoised layer's encoding.
    let png = std::fs::read(dir.join("live.png")).unwrap();
    let plain_png = std::fs::read(dir.join("plain.png")).unwrap();
    assert_ne!(png, plain_png, "the preview is not the raw image's");
    // `glint [GLOBAL] merge --denoise -o OUT PART`.
    let merge_denoise = |global: &[&str], output: &Path, part: &Path| {
        glint()
            .args(global)
            .args(["merge", "--denoise", "-o"])
            .arg(output)
            .arg(part)
            .output()
            .unwrap()
    };
    // `glint merge --denoise` denoises the merged sums: of one part, the render's own layer.
    let merged = dir.join("merged.exr");
    let r = merge_denoise(&[], &merged, &out);
    assert!(r.status.success(), "{}", output_text(&r));
    let merged_denoised = layer(&glint::film::read_exr_channels(&merged).unwrap().2, "denoised.");
    assert!(
        same_bits(&merged_denoised, &denoised),
        "merge --denoise: the render's denoised layer"
    );
    // A device that cannot be had costs the denoised layer, not the merge.
    let undenoised = dir.join("undenoised.exr");
    let r = merge_denoise(&["--device", "no-such-device"], &undenoised, &out);
    let text = output_text(&r);
    assert!(r.status.success() && text.contains("denoising failed"), "{text}");
    let channels = glint::film::read_exr_channels(&undenoised).unwrap().2;
    assert!(
        !channels.iter().any(|(n, _)| n.starts_with("denoised.")),
        "no denoised layer"
    );
    // Parts without AOVs cannot be denoised: an error naming the part, and no output.
    let refused = dir.join("refused.exr");
    let r = merge_denoise(&[], &refused, &plain);
    let text = output_text(&r);
    assert!(
        !r.status.success() && text.contains("--aov") && text.contains("plain.exr"),
        "{text}"
    );
    assert!(!refused.exists(), "nothing is written");
}
