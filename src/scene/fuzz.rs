//! A structure-aware mutation fuzzer of every loader: the TOML scene loader (and, through the
//! scenes, the OBJ, PNG/EXR texture and environment-map readers), OBJ, PLY, Mitsuba
//! `.serialized`, EXR and grayscale textures, and the Mitsuba XML importer.
//!
//! Each input is a shipped file changed by one to four mutations: at the token level for text
//! (a number swapped for an extreme, a string for another keyword, a line deleted, duplicated,
//! swapped or borrowed from another file, an array cut or grown) and at the byte level for
//! everything (flips, inserts, deletions, truncation). A loader must return a value or an
//! error, never panic, and finish within `HANG`; a scene error must name a line and a field.
//!
//! Why a generator of our own: it runs on stable Rust with nothing to download (no `arbitrary`,
//! `proptest` or AFL on this machine), and it knows the formats' tokens, so most inputs get
//! past the parsers into the validation the fuzzing is for.
//!
//! `tools/fuzz.sh MINUTES` runs it long (`fuzz_loaders_long`, ignored by default); the suite
//! runs `fuzz_loaders_briefly` (about 20 s). A crash prints the input; each becomes a
//! regression test.

use crate::test_dir::TempDir;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// A loader that has not returned after this long is a hang.
const HANG: Duration = Duration::from_secs(20);

/// splitmix64.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn pick<'a, T>(&mut self, v: &'a [T]) -> &'a T {
        &v[self.below(v.len())]
    }
}

/// Numbers that break naive code: zeros, signs, the edges of f32/f64/u32/i64, non-finite.
const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "-1",
    "1",
    "0.5",
    "2",
    "3",
    "7",
    "64",
    "65",
    "65536",
    "65537",
    "1e-45",
    "1e-30",
    "1e-7",
    "1e6",
    "1e9",
    "1e18",
    "1e30",
    "3.4e38",
    "1e38",
    "-1e38",
    "1e39",
    "1e308",
    "-1e308",
    "4294967295",
    "4294967296",
    "-2147483649",
    "9223372036854775807",
    "nan",
    "inf",
    "-inf",
    "+inf",
    "0.0",
    "179.999",
    "180",
    "90",
];

/// Strings the formats give meaning to, and a few that mean nothing.
const STRINGS: &[&str] = &[
    "\"\"",
    "\"lambertian\"",
    "\"dielectric\"",
    "\"conductor\"",
    "\"rough_conductor\"",
    "\"rough_dielectric\"",
    "\"thin_film\"",
    "\"coated_rough\"",
    "\"plastic\"",
    "\"grating\"",
    "\"birefringent\"",
    "\"quad\"",
    "\"disk\"",
    "\"box\"",
    "\"sphere\"",
    "\"cylinder\"",
    "\"rock\"",
    "\"obj\"",
    "\"distant\"",
    "\"point\"",
    "\"spot\"",
    "\"angle\"",
    "\"cosine\"",
    "\"environment\"",
    "\"sky\"",
    "\"D65\"",
    "\"E\"",
    "\"au\"",
    "\"bk7\"",
    "\"abc\"",
    "\"gaussian\"",
    "\"sawtooth\"",
    "\"coherent\"",
    "\"ray-optics\"",
    "\"nope\"",
    "\"white\"",
    "\"\\u0000\"",
    "\"ÿ\"",
];

/// The byte spans of the numbers in `s` (ASCII digits with sign, point, exponent).
fn number_spans(s: &str) -> Vec<(usize, usize)> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit() || (b[i] == b'-' && i + 1 < b.len() && b[i + 1].is_ascii_digit());
        let in_word = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if starts && !in_word {
            let j0 = i;
            i += 1;
            while i < b.len() && (b[i].is_ascii_digit() || matches!(b[i], b'.' | b'e' | b'E' | b'+' | b'-')) {
                i += 1;
            }
            out.push((j0, i));
        } else {
            i += 1;
        }
    }
    out
}

/// The byte spans of the double-quoted strings in `s`.
fn string_spans(s: &str) -> Vec<(usize, usize)> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'"' {
            let j0 = i;
            i += 1;
            while i < b.len() && b[i] != b'"' && b[i] != b'\n' {
                i += 1;
            }
            if i < b.len() && b[i] == b'"' {
                out.push((j0, i + 1));
            }
        }
        i += 1;
    }
    out
}

/// One token-level mutation of text `s`; `pool` holds lines of other inputs of the format.
fn mutate_text(rng: &mut Rng, s: &str, pool: &[String]) -> String {
    let lines: Vec<&str> = s.lines().collect();
    match rng.below(9) {
        0 | 1 | 2 => {
            let spans = number_spans(s);
            if spans.is_empty() {
                return s.to_string();
            }
            let (a, b) = *rng.pick(&spans);
            format!("{}{}{}", &s[..a], rng.pick(NUMBERS), &s[b..])
        }
        3 => {
            let spans = string_spans(s);
            if spans.is_empty() {
                return s.to_string();
            }
            let (a, b) = *rng.pick(&spans);
            format!("{}{}{}", &s[..a], rng.pick(STRINGS), &s[b..])
        }
        4 => {
            // Delete a line.
            let k = rng.below(lines.len());
            join(lines.iter().enumerate().filter(|(i, _)| *i != k).map(|(_, l)| *l))
        }
        5 => {
            // Duplicate a line.
            let k = rng.below(lines.len());
            let mut v = lines.clone();
            if !v.is_empty() {
                v.insert(k, lines[k]);
            }
            join(v.into_iter())
        }
        6 => {
            // Swap two lines.
            let mut v = lines.clone();
            if v.len() > 1 {
                let (i, j) = (rng.below(v.len()), rng.below(v.len()));
                v.swap(i, j);
            }
            join(v.into_iter())
        }
        7 => {
            // Borrow a line from another input.
            let mut v: Vec<&str> = lines.clone();
            let k = rng.below(v.len() + 1);
            let l = rng.pick(pool);
            v.insert(k, l);
            join(v.into_iter())
        }
        _ => {
            // Cut or grow an array.
            match s.find('[').and_then(|_| {
                let opens: Vec<usize> = s.match_indices('[').map(|(i, _)| i).collect();
                let o = *rng.pick(&opens);
                s[o..].find(']').map(|c| (o, o + c))
            }) {
                Some((o, c)) if rng.below(2) == 0 => format!("{}{}", &s[..o + 1], &s[c..]),
                Some((_, c)) => format!("{}, {}{}", &s[..c], rng.pick(NUMBERS), &s[c..]),
                None => s.to_string(),
            }
        }
    }
}

fn join<'a>(lines: impl Iterator<Item = &'a str>) -> String {
    let mut out = String::new();
    for l in lines {
        out.push_str(l);
        out.push('\n');
    }
    out
}

/// One byte-level mutation.
fn mutate_bytes(rng: &mut Rng, b: &[u8]) -> Vec<u8> {
    let mut v = b.to_vec();
    if v.is_empty() {
        return vec![rng.next() as u8];
    }
    match rng.below(6) {
        0 | 1 => {
            let k = rng.below(v.len());
            v[k] ^= 1 << rng.below(8);
        }
        2 => {
            let k = rng.below(v.len());
            v[k] = *rng.pick(&[0u8, 0xff, 0x7f, 0x80, b'\n', b'"', b'[', b'{', b'<', b'-']);
        }
        3 => {
            let k = rng.below(v.len() + 1);
            v.insert(k, rng.next() as u8);
        }
        4 => {
            let k = rng.below(v.len());
            v.remove(k);
        }
        _ => {
            let k = rng.below(v.len());
            v.truncate(k);
        }
    }
    v
}

/// One format and the reader it feeds.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Format {
    Toml,
    MitsubaXml,
    Obj,
    Ply,
    Serialized,
    Exr,
    Png,
}

impl Format {
    fn text(self) -> bool {
        matches!(self, Format::Toml | Format::MitsubaXml | Format::Obj | Format::Ply)
    }
}

/// A seed input: its format, where its relative references resolve, and its bytes.
struct Seed {
    format: Format,
    /// The file name the mutated input is written under, in `dir`.
    name: String,
    dir: PathBuf,
    bytes: Vec<u8>,
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every shipped input of every format, copied with its neighbours into `work` (so mutated
/// files are written beside the files they reference, outside the repository).
fn seeds(work: &Path) -> Vec<Seed> {
    let mut out = Vec::new();
    let copy_tree = |from: &Path, to: &Path| {
        fn walk(from: &Path, to: &Path) {
            std::fs::create_dir_all(to).unwrap();
            for e in std::fs::read_dir(from).unwrap().flatten() {
                let p = e.path();
                let t = to.join(e.file_name());
                if p.is_dir() {
                    walk(&p, &t);
                } else {
                    std::fs::copy(&p, &t).unwrap();
                }
            }
        }
        walk(from, to)
    };
    let scenes = work.join("scenes");
    copy_tree(&repo().join("scenes"), &scenes);
    let mitsuba = work.join("mitsuba");
    copy_tree(&repo().join("tests/data/mitsuba"), &mitsuba);
    let cornell = work.join("mitsuba_cornell");
    std::fs::create_dir_all(&cornell).unwrap();
    std::fs::copy(
        repo().join("tests/data/mitsuba_cornell/scene.toml"),
        cornell.join("scene.toml"),
    )
    .unwrap();
    let mut add = |format: Format, dir: &Path, name: &str| {
        let bytes = std::fs::read(dir.join(name)).unwrap();
        out.push(Seed {
            format,
            name: format!("fuzz-{name}"),
            dir: dir.to_path_buf(),
            bytes,
        });
    };
    for e in std::fs::read_dir(&scenes).unwrap().flatten() {
        let n = e.file_name().to_string_lossy().to_string();
        // The big sky and mesh scenes load in tenths of seconds; the rest in milliseconds.
        if n.ends_with(".toml") && n != "dense.toml" {
            add(Format::Toml, &scenes, &n);
        }
    }
    add(Format::Toml, &cornell, "scene.toml");
    add(Format::MitsubaXml, &mitsuba.join("cbox"), "cbox.xml");
    add(Format::MitsubaXml, &mitsuba.join("cbox"), "cbox-spectral.xml");
    add(Format::MitsubaXml, &mitsuba.join("matpreview"), "matpreview.xml");
    add(Format::Obj, &scenes.join("meshes"), "prism.obj");
    add(Format::Obj, &mitsuba.join("cbox/meshes"), "cbox_smallbox.obj");
    add(Format::Png, &scenes.join("textures"), "lever_stress.png");
    add(Format::Exr, &mitsuba.join("matpreview"), "envmap.exr");
    let ply_dir = work.join("ply");
    std::fs::create_dir_all(&ply_dir).unwrap();
    std::fs::write(
        ply_dir.join("quad.ply"),
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
         element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n",
    )
    .unwrap();
    add(Format::Ply, &ply_dir, "quad.ply");
    let ser_dir = work.join("serialized");
    std::fs::create_dir_all(&ser_dir).unwrap();
    std::fs::write(
        ser_dir.join("tri.serialized"),
        crate::scene::import::serialized::write_serialized(&[(
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            vec![[0.0, 0.0, 1.0]; 3],
            vec![[0, 1, 2]],
        )]),
    )
    .unwrap();
    add(Format::Serialized, &ser_dir, "tri.serialized");
    out
}

/// Runs the reader of `format` on `path`: Ok(true) when it loaded the input, Ok(false) when it
/// returned an error that names the problem, Err(why) when the error is malformed.
fn read(format: Format, path: &Path) -> Result<bool, String> {
    let scene_error = |e: crate::scene::SceneError| {
        if e.line == 0 || e.field.is_empty() || e.message.is_empty() {
            Err(format!("an error without a line or field: {e}"))
        } else {
            Ok(false)
        }
    };
    match format {
        Format::Toml => crate::scene::load(path).map(|_| true).or_else(scene_error),
        Format::MitsubaXml => crate::scene::import::mitsuba::import(path, &[])
            .map(|_| true)
            .or_else(scene_error),
        Format::Obj => crate::scene::obj::load_obj(path)
            .map(|_| true)
            .or_else(|e| non_empty(&e)),
        Format::Ply => crate::scene::import::ply::read_ply(path)
            .map(|_| true)
            .or_else(|e| non_empty(&e)),
        Format::Serialized => crate::scene::import::serialized::read_serialized(path, 0)
            .map(|_| true)
            .or_else(|e| non_empty(&e)),
        Format::Exr => crate::film::exr::read_exr_rgb(path)
            .map(|_| true)
            .or_else(|e| non_empty(&e)),
        Format::Png => crate::scene::texture::read_gray_texture(path)
            .map(|_| true)
            .or_else(|e| non_empty(&e)),
    }
}

fn non_empty(e: &str) -> Result<bool, String> {
    if e.trim().is_empty() {
        Err("an empty error message".into())
    } else {
        Ok(false)
    }
}

/// What a run found.
#[derive(Default, Debug)]
pub(crate) struct FuzzReport {
    pub executions: u64,
    /// Inputs that loaded (the rest were refused with an error).
    pub loaded: u64,
    pub per_format: Vec<(String, u64)>,
    /// (format, input written to disk, what went wrong).
    pub crashes: Vec<(String, PathBuf, String)>,
}

/// Fuzzes every loader for `budget` on `workers` threads, from `seed`; crashing inputs are
/// kept in `keep`.
pub(crate) fn fuzz(budget: Duration, seed: u64, keep: &Path, workers: usize) -> FuzzReport {
    let reports: Vec<FuzzReport> = std::thread::scope(|scope| {
        let jobs: Vec<_> = (0..workers as u64)
            .map(|w| scope.spawn(move || fuzz_worker(budget, seed.wrapping_mul(1000).wrapping_add(w), keep, w)))
            .collect();
        jobs.into_iter().map(|j| j.join().unwrap()).collect()
    });
    let mut total = FuzzReport::default();
    for r in reports {
        total.executions += r.executions;
        total.loaded += r.loaded;
        for (name, n) in r.per_format {
            match total.per_format.iter_mut().find(|(m, _)| *m == name) {
                Some((_, c)) => *c += n,
                None => total.per_format.push((name, n)),
            }
        }
        total.crashes.extend(r.crashes);
    }
    total
}

fn fuzz_worker(budget: Duration, seed: u64, keep: &Path, worker: u64) -> FuzzReport {
    let work = TempDir::new(&format!("fuzz-{seed}-{worker}"));
    let seeds = seeds(&work);
    let pools: Vec<Vec<String>> = seeds
        .iter()
        .map(|s| {
            seeds
                .iter()
                .filter(|o| o.format == s.format && o.format.text())
                .flat_map(|o| {
                    String::from_utf8_lossy(&o.bytes)
                        .lines()
                        .map(str::to_string)
                        .collect::<Vec<_>>()
                })
                .collect()
        })
        .collect();
    let mut rng = Rng(seed);
    let mut report = FuzzReport::default();
    let mut counts = vec![0u64; seeds.len()];
    let start = Instant::now();
    while start.elapsed() < budget {
        let k = rng.below(seeds.len());
        let s = &seeds[k];
        let mut bytes = s.bytes.clone();
        for _ in 0..1 + rng.below(4) {
            bytes = if s.format.text() && rng.below(4) != 0 {
                mutate_text(&mut rng, &String::from_utf8_lossy(&bytes), &pools[k]).into_bytes()
            } else {
                mutate_bytes(&mut rng, &bytes)
            };
        }
        let path = s.dir.join(&s.name);
        std::fs::write(&path, &bytes).unwrap();
        // What runs now, for an abort (a failed allocation) that ends the process: the work
        // folder is then left behind with this note in it.
        std::fs::write(work.join("RUNNING"), format!("{:?} {}\n", s.format, path.display())).unwrap();
        let (tx, rx) = mpsc::channel();
        let (format, p) = (s.format, path.clone());
        std::thread::spawn(move || {
            let r = catch_unwind(AssertUnwindSafe(|| read(format, &p)));
            let _ = tx.send(r);
        });
        let outcome = match rx.recv_timeout(HANG) {
            Ok(Ok(Ok(loaded))) => {
                report.loaded += loaded as u64;
                None
            }
            Ok(Ok(Err(why))) => Some(why),
            Ok(Err(panic)) => Some(format!(
                "panic: {}",
                panic
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default()
            )),
            Err(_) => Some(format!("no answer after {} s", HANG.as_secs())),
        };
        report.executions += 1;
        counts[k] += 1;
        if let Some(why) = outcome {
            std::fs::create_dir_all(keep).unwrap();
            let kept = keep.join(format!("crash-{worker}-{}-{}", report.crashes.len(), s.name));
            std::fs::write(&kept, &bytes).unwrap();
            report.crashes.push((format!("{:?}", s.format), kept, why));
            if report.crashes.len() >= 20 {
                break;
            }
        }
    }
    for (s, c) in seeds.iter().zip(counts) {
        report
            .per_format
            .push((format!("{:?} {}", s.format, s.name.trim_start_matches("fuzz-")), c));
    }
    report
}

/// Runs for `seconds` from `seed` and fails on the first crash, printing every input found.
fn run_and_check(seconds: u64, seed: u64) {
    let keep = std::env::temp_dir().join(format!("glint-fuzz-crashes-{}", std::process::id()));
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get());
    let r = fuzz(Duration::from_secs(seconds), seed, &keep, workers);
    eprintln!(
        "fuzz: {} executions in {seconds} s on {workers} threads (seed {seed}): {} loaded, {} refused with an error",
        r.executions,
        r.loaded,
        r.executions - r.loaded - r.crashes.len() as u64
    );
    for (name, n) in &r.per_format {
        eprintln!("  {name}: {n}");
    }
    for (format, path, why) in &r.crashes {
        eprintln!("CRASH {format} {}: {why}", path.display());
    }
    assert!(
        r.crashes.is_empty(),
        "{} crashing inputs kept in {}",
        r.crashes.len(),
        keep.display()
    );
    let _ = std::fs::remove_dir_all(&keep);
}

/// Runs one input again: FUZZ_INPUT (a path) read as FUZZ_FORMAT (Toml, MitsubaXml, Obj, Ply,
/// Serialized, Exr, Png), as `RUNNING` in a fuzz work folder names them.
#[test]
#[ignore]
fn fuzz_reproduce() {
    let path = PathBuf::from(std::env::var("FUZZ_INPUT").expect("FUZZ_INPUT"));
    let format = match std::env::var("FUZZ_FORMAT").expect("FUZZ_FORMAT").as_str() {
        "Toml" => Format::Toml,
        "MitsubaXml" => Format::MitsubaXml,
        "Obj" => Format::Obj,
        "Ply" => Format::Ply,
        "Serialized" => Format::Serialized,
        "Exr" => Format::Exr,
        "Png" => Format::Png,
        other => panic!("unknown format {other}"),
    };
    eprintln!("{format:?} {}: {:?}", path.display(), read(format, &path));
}

/// The suite's short fuzz run (about 20 s; a different seed each day).
#[test]
fn fuzz_loaders_briefly() {
    let day = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs() / 86400);
    run_and_check(20, day);
}

/// The long run of `tools/fuzz.sh` (FUZZ_SECONDS, FUZZ_SEED).
#[test]
#[ignore]
fn fuzz_loaders_long() {
    let env = |k: &str, d: u64| std::env::var(k).ok().and_then(|v| v.parse().ok()).unwrap_or(d);
    run_and_check(env("FUZZ_SECONDS", 600), env("FUZZ_SEED", 1));
}
