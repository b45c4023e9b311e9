//! `cargo xtask fuzz [TARGET] --seconds N`: the readers and the stream decoder under AFL++ (fuzz/, a Cargo
//! workspace of its own).
//!
//! Installs cargo-afl [`CARGO_AFL_VERSION`] when it is absent (`cargo install --locked`, which builds AFL++'s
//! runtime from the sources the crate ships), builds the targets instrumented (`cargo afl build --release`,
//! into fuzz/target), runs each for N seconds from its seed corpus `fuzz/corpus/<target>/` with its
//! dictionary `fuzz/dict/<target>.dict` (findings in `fuzz/target/afl/<target>/default/`), prints AFL++'s
//! figures (`fuzzer_stats`: executions, paths, edges, crashes, hangs) and fails when any target found a
//! crash or a hang, naming the files.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};

/// The cargo-afl release installed (it builds AFL++ 4.40c); the fuzz crate pins the matching `afl` crate.
pub const CARGO_AFL_VERSION: &str = "0.18.2";

/// The fuzz targets: the binaries of fuzz/Cargo.toml, the folders of fuzz/corpus and the dictionaries.
pub const TARGETS: [&str; 4] = ["mvnx", "bvh", "urdf", "stream"];

/// Time allowed for one input before AFL++ calls it a hang (ms). The readers take well under 50 ms on the
/// largest seed; the margin is for a machine shared with builds.
pub const EXEC_TIMEOUT_MS: u64 = 2000;
/// Memory limit of the target process (MB): an input that needs more is an out-of-memory crash.
pub const MEMORY_LIMIT_MB: u64 = 1024;

/// What one run of a target found, from AFL++'s `fuzzer_stats`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stats {
    /// Wall time fuzzing (s).
    pub run_time_s: u64,
    /// Executions.
    pub execs: u64,
    /// Executions per second.
    pub execs_per_sec: f64,
    /// Paths: inputs in the queue (the seeds and what AFL++ found).
    pub paths: u64,
    /// Coverage-map edges hit, of the instrumented total.
    pub edges: (u64, u64),
    /// Crashes saved (unique by coverage).
    pub crashes: u64,
    /// Hangs saved.
    pub hangs: u64,
    /// AFL++'s stability (share of the map that is the same on re-runs), as it prints it.
    pub stability: String,
}

/// Parses AFL++'s `fuzzer_stats` (`key : value` lines).
pub fn parse_stats(text: &str) -> Result<Stats> {
    let get = |key: &str| -> Result<&str> {
        text.lines()
            .filter_map(|l| l.split_once(':'))
            .find(|(k, _)| k.trim() == key)
            .map(|(_, v)| v.trim())
            .with_context(|| format!("fuzzer_stats has no `{key}`"))
    };
    let int = |key: &str| -> Result<u64> {
        let v = get(key)?;
        v.parse()
            .with_context(|| format!("fuzzer_stats: `{key}` is `{v}`, not a count"))
    };
    Ok(Stats {
        run_time_s: int("run_time")?,
        execs: int("execs_done")?,
        execs_per_sec: get("execs_per_sec")?.parse().unwrap_or(0.0),
        paths: int("corpus_count")?,
        edges: (int("edges_found")?, int("total_edges")?),
        crashes: int("saved_crashes")?,
        hangs: int("saved_hangs")?,
        stability: get("stability")?.to_string(),
    })
}

/// The report line of one target.
pub fn stats_line(target: &str, s: &Stats, cpu_s: Option<f64>) -> String {
    let cpu = cpu_s.map_or_else(|| "-".to_string(), |c| format!("{c:.0}"));
    format!(
        "{target:<6} {:>6} {cpu:>6} {:>11} {:>8.0} {:>6} {:>7}/{:<7} {:>7} {:>5} {:>5}",
        s.run_time_s,
        s.execs,
        s.execs_per_sec,
        s.paths,
        s.edges.0,
        s.edges.1,
        s.stability,
        s.crashes,
        s.hangs
    )
}

/// The header of [`stats_line`]'s table.
pub const STATS_HEADER: &str =
    "target  run_s  cpu_s       execs  execs/s  paths   edges/total   stab. crash  hang";

fn cargo() -> String {
    std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string())
}

/// `cargo afl --version`, when cargo-afl is installed: e.g. `cargo-afl 0.18.2 (AFL++ version 4.40c)`.
fn cargo_afl_version() -> Option<String> {
    let out = Command::new(cargo())
        .args(["afl", "--version"])
        .stderr(Stdio::null())
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn run_step(what: &str, cmd: &mut Command) -> Result<Duration> {
    let t = Instant::now();
    let status = cmd
        .status()
        .with_context(|| format!("{what}: could not start {cmd:?}"))?;
    if !status.success() {
        bail!("{what} failed ({status}); the output above says why");
    }
    Ok(t.elapsed())
}

/// Installs cargo-afl [`CARGO_AFL_VERSION`] and AFL++'s runtime when they are missing.
fn ensure_cargo_afl() -> Result<()> {
    let want = format!("cargo-afl {CARGO_AFL_VERSION}");
    let have = cargo_afl_version();
    if !have.as_deref().is_some_and(|v| v.starts_with(&want)) {
        println!(
            "fuzz: installing {want} (found: {}): cargo install --locked cargo-afl@{CARGO_AFL_VERSION}",
            have.as_deref().unwrap_or("none")
        );
        let spent = run_step(
            "installing cargo-afl",
            Command::new(cargo())
                .args(["install", "--locked", "--force"])
                .arg(format!("cargo-afl@{CARGO_AFL_VERSION}")),
        )?;
        println!("fuzz: cargo-afl installed in {:.0} s", spent.as_secs_f64());
    }
    if !cargo_afl_version().is_some_and(|v| v.contains("AFL++ version")) {
        // cargo-afl builds AFL++ when it is installed; a new toolchain needs the build again.
        println!("fuzz: building AFL++ for this toolchain: cargo afl config --build --force");
        let spent = run_step(
            "building AFL++",
            Command::new(cargo()).args(["afl", "config", "--build", "--force"]),
        )?;
        println!("fuzz: AFL++ built in {:.0} s", spent.as_secs_f64());
        if !cargo_afl_version().is_some_and(|v| v.contains("AFL++ version")) {
            bail!("cargo afl config --build succeeded but `cargo afl --version` still names no AFL++");
        }
    }
    Ok(())
}

/// The CPU time (user + system, s) of the process tree under `root` (its own, and that of the children it
/// reaped), from /proc (Linux; fields `utime stime cutime cstime` in clock ticks of 1/100 s, the kernel's
/// fixed USER_HZ); `None` where there is no /proc. AFL++ runs the target in processes of their own
/// sessions, still children of afl-fuzz, so the tree is walked by parent, not by session.
fn tree_cpu_s(root: u32) -> Option<f64> {
    let mut procs: Vec<(u32, u32, u64)> = Vec::new();
    for e in std::fs::read_dir("/proc").ok()?.flatten() {
        let Some(pid) = e.file_name().to_str().and_then(|n| n.parse::<u32>().ok()) else {
            continue;
        };
        let Ok(stat) = std::fs::read_to_string(e.path().join("stat")) else {
            continue;
        };
        let Some(rest) = stat.rfind(')').map(|i| &stat[i + 2..]) else {
            continue;
        };
        let f: Vec<&str> = rest.split_whitespace().collect();
        let num = |i: usize| f.get(i).and_then(|x| x.parse::<u64>().ok()).unwrap_or(0);
        let ppid = f.get(1).and_then(|x| x.parse::<u32>().ok()).unwrap_or(0);
        procs.push((pid, ppid, num(11) + num(12) + num(13) + num(14)));
    }
    let mut tree = vec![root];
    let mut i = 0;
    while i < tree.len() {
        let p = tree[i];
        tree.extend(procs.iter().filter(|(_, pp, _)| *pp == p).map(|(pid, _, _)| *pid));
        i += 1;
    }
    let ticks: u64 = procs
        .iter()
        .filter(|(pid, _, _)| tree.contains(pid))
        .map(|(_, _, t)| t)
        .sum();
    procs
        .iter()
        .any(|(pid, _, _)| *pid == root)
        .then_some(ticks as f64 / 100.0)
}

/// The input files AFL++ saved in `dir` (`id:...`; its README.txt left out).
fn findings(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .map(|e| e.path())
                .filter(|p| {
                    p.file_name()
                        .is_some_and(|n| n.to_string_lossy().starts_with("id:"))
                })
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// The result of one target's run.
struct Outcome {
    stats: Stats,
    cpu_s: Option<f64>,
    found: Vec<PathBuf>,
}

/// Fuzzes `target` for `seconds` from its corpus; its findings go to fuzz/target/afl/<target> (emptied first).
fn fuzz_target(fuzz: &Path, target: &str, seconds: u64) -> Result<Outcome> {
    let out = fuzz.join("target").join("afl").join(target);
    if out.exists() {
        std::fs::remove_dir_all(&out).with_context(|| format!("emptying {}", out.display()))?;
    }
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let log_path = fuzz.join("target").join("afl").join(format!("{target}.log"));
    let log = std::fs::File::create(&log_path).with_context(|| format!("creating {}", log_path.display()))?;
    let mut cmd = Command::new(cargo());
    cmd.args(["afl", "fuzz", "-i"])
        .arg(fuzz.join("corpus").join(target))
        .arg("-o")
        .arg(&out)
        .arg("-x")
        .arg(fuzz.join("dict").join(format!("{target}.dict")))
        .args([
            "-t",
            &EXEC_TIMEOUT_MS.to_string(),
            "-m",
            &MEMORY_LIMIT_MB.to_string(),
        ])
        .args(["-V", &seconds.to_string()])
        .arg(fuzz.join("target").join("release").join(target))
        // No terminal UI (a status line per interval in the log); no CPU binding (the machine is shared);
        // no refusal over the CPU governor or the core-dump handler of a machine we do not administer.
        .env("AFL_NO_UI", "1")
        .env("AFL_NO_AFFINITY", "1")
        .env("AFL_SKIP_CPUFREQ", "1")
        .env("AFL_I_DONT_CARE_ABOUT_MISSING_CRASHES", "1")
        .stdin(Stdio::null())
        .stdout(log.try_clone()?)
        .stderr(log);
    {
        use std::os::unix::process::CommandExt;
        cmd.process_group(0);
    }
    let mut child = cmd.spawn().context("starting `cargo afl fuzz`")?;
    // AFL++ stops itself after `-V` seconds of fuzzing; calibrating the seeds comes on top. Past a generous
    // margin the run is stopped (SIGTERM to its process group: AFL++ writes its stats and ends its children).
    let deadline = Instant::now() + Duration::from_secs(seconds + 120 + seconds / 2);
    let mut cpu_s: Option<f64> = None;
    let mut sampled = Instant::now() - Duration::from_secs(1);
    let status = loop {
        if sampled.elapsed() >= Duration::from_secs(1) {
            // Cumulative: the largest total seen (a process that ends takes its last second with it).
            if let Some(c) = tree_cpu_s(child.id()) {
                cpu_s = Some(cpu_s.map_or(c, |m: f64| m.max(c)));
            }
            sampled = Instant::now();
        }
        if let Some(s) = child.try_wait()? {
            break s;
        }
        if Instant::now() > deadline {
            let _ = Command::new("kill")
                .arg("-TERM")
                .arg(format!("-{}", child.id()))
                .status();
            let s = child.wait()?;
            eprintln!("fuzz: {target}: stopped after running past its {seconds} s");
            break s;
        }
        std::thread::sleep(Duration::from_millis(250));
    };
    let stats_path = out.join("default").join("fuzzer_stats");
    let stats_text = std::fs::read_to_string(&stats_path).ok();
    if !status.success() || stats_text.is_none() {
        let text = std::fs::read_to_string(&log_path).unwrap_or_default();
        let tail: Vec<&str> = text.lines().rev().take(25).collect();
        for l in tail.iter().rev() {
            eprintln!("  {l}");
        }
        bail!(
            "fuzz: {target}: AFL++ ended with {status} before fuzzing (a seed that crashes or hangs stops it \
             there); its log, {}, ends as above",
            log_path.display()
        );
    }
    let stats = parse_stats(stats_text.as_deref().unwrap_or_default())
        .with_context(|| format!("reading {}", stats_path.display()))?;
    let mut found = findings(&out.join("default").join("crashes"));
    found.extend(findings(&out.join("default").join("hangs")));
    Ok(Outcome { stats, cpu_s, found })
}

/// `cargo xtask fuzz [TARGET] --seconds N`.
pub fn run(root: &Path, target: Option<&str>, seconds: u64) -> Result<()> {
    let fuzz = root.join("fuzz");
    let targets: Vec<&str> = match target {
        Some(t) => vec![t],
        None => TARGETS.to_vec(),
    };
    let t0 = Instant::now();
    ensure_cargo_afl()?;
    let installed = t0.elapsed();
    println!("fuzz: building the targets: cargo afl build --release (fuzz/, into fuzz/target)");
    let built = run_step(
        "building the fuzz targets",
        Command::new(cargo())
            .args(["afl", "build", "--release", "--locked", "--target-dir"])
            .arg(fuzz.join("target"))
            .env_remove("CARGO_TARGET_DIR")
            .current_dir(&fuzz),
    )?;
    println!(
        "fuzz: set-up {:.0} s (cargo-afl {:.0} s, build {:.0} s); {} target(s), {seconds} s each",
        t0.elapsed().as_secs_f64(),
        installed.as_secs_f64(),
        built.as_secs_f64(),
        targets.len()
    );
    let mut table = String::new();
    let mut bad = Vec::new();
    for t in &targets {
        println!("fuzz: {t}: {seconds} s from fuzz/corpus/{t} with fuzz/dict/{t}.dict");
        let o = fuzz_target(&fuzz, t, seconds)?;
        let line = stats_line(t, &o.stats, o.cpu_s);
        println!("{STATS_HEADER}\n{line}");
        let _ = writeln!(table, "{line}");
        if o.stats.crashes + o.stats.hangs > 0 || !o.found.is_empty() {
            bad.push((t.to_string(), o));
        }
    }
    println!("\n{STATS_HEADER}\n{table}");
    if !bad.is_empty() {
        let mut msg = String::new();
        for (t, o) in &bad {
            let _ = write!(
                msg,
                "{t}: {} crash(es), {} hang(s):",
                o.stats.crashes, o.stats.hangs
            );
            for f in &o.found {
                let _ = write!(msg, " {}", f.display());
            }
            let _ = write!(msg, "; ");
        }
        bail!(
            "{msg}reproduce one with `fuzz/target/release/TARGET < FILE` (fuzz/README.md), fix the reader and \
             add the input as a regression test of its crate"
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const STATS: &str = "start_time        : 1797540458\nrun_time          : 60\nexecs_done        : 63653\n\
        execs_per_sec     : 1059.59\ncorpus_count      : 236\nstability         : 99.41%\n\
        saved_crashes     : 1\nsaved_hangs       : 0\nedges_found       : 2031\ntotal_edges       : 4320\n\
        command_line      : afl-fuzz -i corpus/bvh -o x -- target/release/bvh\n";

    #[test]
    fn fuzzer_stats_are_read() {
        let s = parse_stats(STATS).unwrap();
        assert_eq!(
            s,
            Stats {
                run_time_s: 60,
                execs: 63653,
                execs_per_sec: 1059.59,
                paths: 236,
                edges: (2031, 4320),
                crashes: 1,
                hangs: 0,
                stability: "99.41%".to_string(),
            }
        );
        let line = stats_line("bvh", &s, Some(59.6));
        assert!(
            line.starts_with("bvh") && line.contains(" 63653 ") && line.contains("2031/4320"),
            "{line}"
        );
        assert_eq!(
            line.split_whitespace().count(),
            STATS_HEADER.split_whitespace().count()
        );
    }

    #[test]
    fn a_missing_or_bad_figure_is_an_error_that_names_it() {
        let e = parse_stats(&STATS.replace("execs_done", "execs")).unwrap_err();
        assert!(e.to_string().contains("execs_done"), "{e}");
        let e = parse_stats(&STATS.replace("236", "many")).unwrap_err();
        assert!(e.to_string().contains("corpus_count"), "{e}");
    }

    #[test]
    fn findings_are_the_saved_inputs_only() {
        let dir = tempfile::tempdir().unwrap();
        for name in ["README.txt", "id:000001,sig:06", "id:000000,sig:06"] {
            std::fs::write(dir.path().join(name), b"x").unwrap();
        }
        let f = findings(dir.path());
        let names: Vec<String> = f
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["id:000000,sig:06", "id:000001,sig:06"]);
        assert!(findings(&dir.path().join("absent")).is_empty());
    }

    #[test]
    fn every_target_has_a_corpus_a_dictionary_and_a_binary() {
        let fuzz = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz");
        let manifest = std::fs::read_to_string(fuzz.join("Cargo.toml")).unwrap();
        for t in TARGETS {
            assert!(
                findings(&fuzz.join("corpus").join(t)).is_empty(),
                "{t}: no `id:` names in seeds"
            );
            let seeds = std::fs::read_dir(fuzz.join("corpus").join(t)).unwrap().count();
            assert!(seeds >= 3, "{t}: {seeds} seeds");
            assert!(
                fuzz.join("dict").join(format!("{t}.dict")).is_file(),
                "{t}: dictionary"
            );
            assert!(
                manifest.contains(&format!("name = \"{t}\"")),
                "{t}: binary in fuzz/Cargo.toml"
            );
        }
    }
}
