//! A real Slurm cluster on this machine (tools/slurm/local-cluster.sh: munged, slurmctld and
//! slurmd with a generated one-node slurm.conf): tools/slurm/submit.sh splits a render over a
//! 4-task job array and a dependent merge job; one task is requeued in mid-render (Slurm sends
//! it SIGTERM, glint writes its film, the task runs again and continues it); the merged image
//! equals a single-process render of the same sample range, and the merge job denoises it
//! (`-- --denoise`: the tasks render AOVs). The daemons are shut down and the
//! folder removed however the test ends. Needs the Debian packages slurm-wlm and munge
//! (tools/ensure-deps.sh).
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn tool(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tools")
        .join("slurm")
        .join(name)
}

/// The running cluster; dropping it shuts the daemons down.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
}

impl Cluster {
    fn start(dir: &Path) -> Cluster {
        let o = Command::new(tool("local-cluster.sh"))
            .arg("start")
            .arg(dir)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "local-cluster.sh start failed (slurm-wlm and munge come with tools/ensure-deps.sh):\n{}",
            String::from_utf8_lossy(&o.stderr)
        );
        Cluster {
            dir: dir.to_path_buf(),
            conf: dir.join("slurm.conf"),
        }
    }

    /// Runs a Slurm client command against this cluster; its stdout.
    fn run(&self, program: &str, args: &[&str]) -> String {
        let o = Command::new(program)
            .args(args)
            .env("SLURM_CONF", &self.conf)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{program} {args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        String::from_utf8_lossy(&o.stdout).into_owned()
    }

    fn log(&self, name: &str) -> String {
        std::fs::read_to_string(self.dir.join("log").join(name)).unwrap_or_default()
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new(tool("local-cluster.sh"))
            .arg("stop")
            .arg(&self.dir)
            .status();
    }
}

fn wait_for(what: &str, timeout: Duration, mut done: impl FnMut() -> bool, cluster: &Cluster) {
    let t = Instant::now();
    while !done() {
        if t.elapsed() > timeout {
            panic!(
                "timed out after {timeout:?} waiting for {what}\nslurmctld.log:\n{}\nslurmd.log:\n{}",
                cluster.log("slurmctld.log"),
                cluster.log("slurmd.log")
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn job_array_with_a_requeued_task_merges_into_the_single_render() {
    let d = crate::common::TempDir::new("slurm");
    let t0 = Instant::now();
    let cluster = Cluster::start(&d.join("cluster"));
    let started = t0.elapsed();
    let glint = env!("CARGO_BIN_EXE_glint");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join("cornell.toml");
    let args = ["--resolution", "64x48", "--seed", "3"];
    let out = d.join("render").join("cornell.exr");
    let parts = d.join("render").join("cornell.parts");
    let o = Command::new(tool("submit.sh"))
        .arg(&scene)
        .arg("-o")
        .arg(&out)
        .args(["--tasks", "4", "--samples", "0..256", "--"])
        .args(args)
        .args(["--checkpoint-every", "0.2", "--denoise"])
        .env("GLINT", glint)
        .env("GLINT_VALIDATION", "1")
        .env("SLURM_CONF", &cluster.conf)
        .output()
        .unwrap();
    assert!(o.status.success(), "submit.sh: {}", String::from_utf8_lossy(&o.stderr));
    let ids = String::from_utf8_lossy(&o.stdout).trim().to_string();
    let (array, merge) = ids.split_once(' ').expect("submit.sh prints the two job ids");
    // Requeue task 0 once its first checkpoint is on disk (it renders 64 passes, one
    // checkpoint every 0.2 s): Slurm signals it, and the task's next run must continue.
    let part0 = parts.join("part-0-64.exr");
    wait_for(
        "task 0's first checkpoint",
        Duration::from_secs(180),
        || part0.exists(),
        &cluster,
    );
    cluster.run("scontrol", &["requeue", &format!("{array}_0")]);
    let jobs = format!("{array},{merge}");
    wait_for(
        "the array and the merge job to end",
        Duration::from_secs(300),
        || cluster.run("squeue", &["-h", "-j", &jobs]).trim().is_empty(),
        &cluster,
    );
    let cluster_time = t0.elapsed();
    let read = |p: &Path| std::fs::read_to_string(p).unwrap_or_else(|e| format!("({}: {e})", p.display()));
    let task0 = read(&parts.join("task-0.log"));
    let merge_log = read(&parts.join("merge.log"));
    println!("task 0's log:\n{}", task0.replace('\r', "\n"));
    println!("merge job's log:\n{merge_log}");
    assert!(
        task0.contains("restart 1"),
        "task 0 ran again after the requeue:\n{task0}"
    );
    assert!(
        task0.contains("interrupted:") && task0.contains("continuing the interrupted render"),
        "the requeued task wrote its film and its second run continued it:\n{task0}"
    );
    assert!(
        merge_log.contains("merged 4 renders (samples 0..64,64..128,128..192,192..256)"),
        "{merge_log}"
    );
    // --denoise: the tasks render the AOVs and the merge job denoises the merged image.
    assert!(
        merge_log.contains("denoised (svgf"),
        "the merge job denoises:\n{merge_log}"
    );
    let merged_channels = glint::film::read_exr_channels(&out).unwrap().2;
    for name in ["denoised.R", "albedo.R", "aov_sum.XX"] {
        assert!(
            merged_channels.iter().any(|(n, _)| n == name),
            "{name} in the merged EXR"
        );
    }
    for i in 0..4 {
        let log = read(&parts.join(format!("task-{i}.log")));
        assert!(log.contains("on device llvmpipe"), "no GPU given: lavapipe\n{log}");
    }
    // The single-process render of the same range.
    let single = d.join("single.exr");
    let o = Command::new(glint)
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(&single)
        .args(["--samples", "0..256"])
        .args(args)
        .env("GLINT_VALIDATION", "1")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The merge adds the parts' f32 sums in f64: equal to the single render's f32 accumulation
    // of n = 256 non-negative samples to within its rounding, at most n·2⁻²⁴ of the sum
    // (src/render/merge.rs).
    let c = crate::common::compare_merged(&single, &out, 256.0 * f32::EPSILON / 2.0);
    let m = glint::film::read_exr_channels(&out).unwrap().2;
    let counts = &m.iter().find(|(n, _)| n == "samples.count").unwrap().1;
    assert!(counts.iter().all(|&c| c == 256.0), "every pixel has all 256 samples");
    println!(
        "slurm: cluster up in {:.1} s; 4-task array (task 0 requeued) + merge done {:.1} s after start; \
         merged vs single render of 0..256: {} of {} values bit-identical, largest difference {:.2e} abs, {:.2e} rel",
        started.as_secs_f64(),
        cluster_time.as_secs_f64(),
        c.identical,
        c.values,
        c.worst_abs,
        c.worst_rel
    );
}
