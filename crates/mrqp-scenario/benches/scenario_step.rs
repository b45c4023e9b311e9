//! `Controller::step` over the real tick sequences of the two paper scenarios at 1 kHz
//! (`step/scenario_balance_assist`, `step/scenario_pole_placement`, and balance-assist with the feet's exact
//! friction cones, `step/scenario_balance_assist_exact_cones`: `--set contacts.friction="exact"`, ADR 0022,
//! whose whole run also prints the largest cone residual and the refinement rounds): the scenario runner
//! itself runs
//! (`mrqp_scenario::run::run_observed`: the shipped take, the file's tuning, the single MRQP, the kinematic
//! integrator), every tick in order, warm-started as in the run; only the step is timed.
//!
//! The runner runs on a thread of its own and hands each step's time over a rendezvous channel, so criterion's
//! `iter_custom` consumes the ticks of consecutive whole runs in order (a run that ends starts again from its
//! first, cold, tick): one criterion iteration is one tick. Before criterion, one whole run is recorded and its
//! per-tick median, p99 and max (and the stage medians from the step's own timers) are printed.
//!
//! With each whole run it prints what the machine took (`machine_share`): per tick the step minus the time its
//! thread waited on the kernel's run queue ([`StepRecord::run_queue_wait`]), the ticks over 2 ms with and
//! without that wait, and the hypervisor's steal over the run; and each slow tick's stages and wait.
//!
//! `MRQP_BENCH_QUICK=1` shortens criterion's part (50 ms warm-up, 200 ms measurement, 10 samples); the whole
//! run is always recorded (about 10 s of ticks for balance-assist, 30 s with the runner's own work).
#![allow(clippy::unwrap_used, clippy::expect_used)] // bench helpers outside #[test] functions

use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use mrqp_scenario::run::{RunOptions, StepRecord, run_observed};
use mrqp_scenario::spec::ScenarioSpec;

/// The control rate of the benchmark (Hz): the project's 1 kHz goal.
const RATE_HZ: f64 = 1000.0;

/// The bound on the slowest tick (µs): two control periods at 1 kHz.
const MAX_TICK_US: f64 = 2000.0;

/// What the runner's thread hands over.
enum Msg {
    Step(StepRecord),
    /// A whole run ended (its tick count), the next message starts a new run.
    End(usize),
    Failed(String),
}

/// The scenario file's options at 1 kHz, with the `--set` assignments `sets`.
fn options(scenario: &str, sets: &[String]) -> RunOptions {
    let root = mrqp_test_support::workspace_root();
    let spec = ScenarioSpec::load(&root.join("scenarios").join(format!("{scenario}.toml")), sets)
        .unwrap_or_else(|e| panic!("{e}"));
    RunOptions {
        rate_hz: RATE_HZ,
        height_m: Some(1.75),
        tuning: spec.tuning(),
        ..RunOptions::new(
            scenario,
            mrqp_test_support::model_urdf_path("jvrc1").unwrap_or_else(|e| panic!("{e}")),
            root.join("fixtures")
                .join("mocap")
                .join(format!("{scenario}.mvnx")),
        )
    }
}

/// Runs the scenario again and again on a thread, sending every step; stops when the receiver is gone.
fn spawn_runner(opts: RunOptions) -> Receiver<Msg> {
    let (tx, rx): (SyncSender<Msg>, Receiver<Msg>) = sync_channel(0);
    std::thread::spawn(move || {
        loop {
            let mut gone = false;
            let mut observer = |r: &StepRecord| {
                if !gone && tx.send(Msg::Step(*r)).is_err() {
                    gone = true;
                }
            };
            let res = run_observed(&opts, None, &mut observer);
            if gone {
                return;
            }
            let msg = match res {
                Ok(r) if r.stopped.is_none() => Msg::End(r.ticks.len()),
                Ok(r) => Msg::Failed(format!("the run stopped: {:?}", r.stopped)),
                Err(e) => Msg::Failed(e.to_string()),
            };
            let failed = matches!(msg, Msg::Failed(_));
            if tx.send(msg).is_err() || failed {
                return;
            }
        }
    });
    rx
}

/// The next step of the sequence (skipping run ends).
fn next_step(rx: &Receiver<Msg>) -> StepRecord {
    loop {
        match rx.recv().expect("the scenario runner's thread ended") {
            Msg::Step(r) => return r,
            Msg::End(_) => {}
            Msg::Failed(why) => panic!("{why}"),
        }
    }
}

/// Median, p99 and max of `v` (sorted in place).
fn stats(v: &mut [f64]) -> (f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    let at = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    (at(0.5), at(0.99), v[v.len() - 1])
}

/// One whole run's per-tick figures, printed; then criterion over the ticks of consecutive runs.
fn bench_scenario(c: &mut Criterion, scenario: &str, sets: &[String], id: &str) {
    let steal_before = steal_ms();
    let rx = spawn_runner(options(scenario, sets));
    let steps = record_run(&rx, scenario);
    let steal = steal_before.zip(steal_ms()).map(|(a, b)| b - a);
    let fallbacks = steps.iter().filter(|r| r.fallback).count();
    let mut total: Vec<f64> = steps.iter().map(|r| r.step.as_secs_f64() * 1e6).collect();
    let (med, p99, max) = stats(&mut total);
    println!(
        "step/{id} whole run: {} ticks at {RATE_HZ} Hz, {fallbacks} fallbacks; per tick median {med:.1} us, \
         p99 {p99:.1} us, max {max:.1} us",
        steps.len()
    );
    machine_share(id, &steps, steal);
    // The same run again: a tick slow in both runs is the problem's own work, a tick slow in one the machine's.
    let again = record_run(&rx, scenario);
    lesser_of_two_runs(id, &steps, &again);
    // The slowest ticks, each with its place in the run: the same ticks again in a second run are the
    // problem's own work (working-set changes, cone rounds), other ticks each time are the machine's. Then
    // the ticks of the most working-set changes (or cone rounds): the problem's own worst case.
    let mut slow: Vec<&StepRecord> = steps.iter().collect();
    slow.sort_by_key(|r| std::cmp::Reverse(r.step));
    let mut busy: Vec<&StepRecord> = steps.iter().collect();
    busy.sort_by_key(|r| std::cmp::Reverse((r.iterations, r.cone_rounds)));
    for (what, list, k) in [("slow", &slow, 5), ("busiest", &busy, 3)] {
        for r in list.iter().take(k) {
            println!(
                "step/{id} {what} tick {} (t {:.3} s): {:.1} us (dynamics {:.1}, rows {:.1}, assembly {:.1}, solve \
                 {:.1}, output {:.1} us; run-queue wait {:.1} us), {} working-set changes, {} cone rounds, {:?}",
                r.tick,
                r.t,
                r.step.as_secs_f64() * 1e6,
                r.timings.dynamics.as_secs_f64() * 1e6,
                r.timings.rows.as_secs_f64() * 1e6,
                r.timings.assembly.as_secs_f64() * 1e6,
                r.timings.solve.as_secs_f64() * 1e6,
                r.timings.output.as_secs_f64() * 1e6,
                r.run_queue_wait.map_or(f64::NAN, |w| w.as_secs_f64() * 1e6),
                r.iterations,
                r.cone_rounds,
                r.status
            );
        }
    }
    type Stage = fn(&mrqp::StepTimings) -> Duration;
    let stages: [(&str, Stage); 6] = [
        ("first_stage", |t| t.first_stage),
        ("dynamics", |t| t.dynamics),
        ("rows", |t| t.rows),
        ("assembly", |t| t.assembly),
        ("solve", |t| t.solve),
        ("output", |t| t.output),
    ];
    for (name, f) in stages {
        let mut v: Vec<f64> = steps.iter().map(|r| f(&r.timings).as_secs_f64() * 1e6).collect();
        let (m, p, x) = stats(&mut v);
        println!("step/{id} stage {name}: median {m:.1} us, p99 {p:.1} us, max {x:.1} us");
    }
    let mut it: Vec<f64> = steps.iter().map(|r| f64::from(r.iterations)).collect();
    let (m, p, x) = stats(&mut it);
    println!("step/{id} working-set changes per tick: median {m}, p99 {p}, max {x}");
    let cone = steps.iter().map(|r| r.cone_residual).fold(0.0, f64::max);
    let rounds: u64 = steps.iter().map(|r| u64::from(r.cone_rounds)).sum();
    let refined = steps.iter().filter(|r| r.cone_rounds > 0).count();
    println!(
        "step/{id} friction cones: max cone residual {cone:e} N, {rounds} refinement rounds over {refined} ticks"
    );

    let mut g = c.benchmark_group("step");
    if std::env::var_os("MRQP_BENCH_QUICK").is_some() {
        g.warm_up_time(Duration::from_millis(50))
            .measurement_time(Duration::from_millis(200))
            .sample_size(10);
    }
    g.bench_function(id, |b| {
        b.iter_custom(|iters| {
            let mut sum = Duration::ZERO;
            for _ in 0..iters {
                sum += next_step(&rx).step;
            }
            sum
        })
    });
    g.finish();
}

/// One whole run's steps from the runner's thread, in tick order.
fn record_run(rx: &Receiver<Msg>, scenario: &str) -> Vec<StepRecord> {
    let mut steps = Vec::new();
    loop {
        match rx.recv().expect("the scenario runner's thread ended") {
            Msg::Step(r) => steps.push(r),
            Msg::End(ticks) => {
                assert_eq!(ticks, steps.len(), "{scenario}: every tick is stepped once");
                return steps;
            }
            Msg::Failed(why) => panic!("{scenario}: {why}"),
        }
    }
}

/// Per tick the lesser of its times in two whole runs of the same sequence: the runs are deterministic (the
/// same working-set changes and cone rounds at every tick, checked), so each tick does the same work twice and
/// a stall of the machine shows in both only if it hits that tick both times. The largest of these minima is
/// the run's slowest tick as the code makes it.
fn lesser_of_two_runs(id: &str, a: &[StepRecord], b: &[StepRecord]) {
    let differ = a
        .iter()
        .zip(b)
        .filter(|(x, y)| (x.iterations, x.cone_rounds) != (y.iterations, y.cone_rounds))
        .count();
    if a.len() != b.len() || differ > 0 {
        println!(
            "step/{id} second run: {} ticks, {differ} with other working-set changes: not the same work, no \
             lesser-of-two figures",
            b.len()
        );
        return;
    }
    let mut lesser: Vec<f64> = a
        .iter()
        .zip(b)
        .map(|(x, y)| x.step.min(y.step).as_secs_f64() * 1e6)
        .collect();
    let over = lesser.iter().filter(|&&us| us > MAX_TICK_US).count();
    let worst = lesser
        .iter()
        .enumerate()
        .max_by(|p, q| p.1.total_cmp(q.1))
        .map_or(0, |(i, _)| a[i].tick);
    let (m, p, x) = stats(&mut lesser);
    println!(
        "step/{id} lesser of two whole runs per tick (the same work twice): median {m:.1} us, p99 {p:.1} us, \
         max {x:.1} us (tick {worst}); ticks over 2 ms: {over}"
    );
}

/// What the machine took from the whole run: per tick the step minus the time its thread waited on the
/// run queue (another task on the core), the ticks over 2 ms with and without that wait, and the hypervisor's
/// steal over the run (all cores, `/proc/stat`), which the thread cannot see.
fn machine_share(id: &str, steps: &[StepRecord], steal_ms: Option<f64>) {
    let Some(waits) = steps.iter().map(|r| r.run_queue_wait).collect::<Option<Vec<_>>>() else {
        println!("step/{id} run-queue wait: not available on this system");
        return;
    };
    let mut on_core: Vec<f64> = steps
        .iter()
        .zip(&waits)
        .map(|(r, w)| r.step.saturating_sub(*w).as_secs_f64() * 1e6)
        .collect();
    let over = steps
        .iter()
        .filter(|r| r.step.as_secs_f64() * 1e6 > MAX_TICK_US)
        .count();
    let over_on_core = on_core.iter().filter(|&&us| us > MAX_TICK_US).count();
    let total_wait: Duration = waits.iter().sum();
    let (m, p, x) = stats(&mut on_core);
    println!(
        "step/{id} on a core (step minus its run-queue wait): median {m:.1} us, p99 {p:.1} us, max {x:.1} us; \
         ticks over 2 ms: {over} of wall time, {over_on_core} on a core; run-queue wait over the run {:.1} ms; \
         hypervisor steal over the run {}",
        total_wait.as_secs_f64() * 1e3,
        steal_ms.map_or("not available".to_string(), |s| format!("{s:.0} ms (all cores)"))
    );
}

/// The hypervisor's steal time so far, all cores (ms): the eighth field of `/proc/stat`'s `cpu` line, in
/// `USER_HZ` ticks of 10 ms (`None` where it cannot be read).
fn steal_ms() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/stat").ok()?;
    let line = stat.lines().next()?;
    let ticks: f64 = line.split_ascii_whitespace().nth(8)?.parse().ok()?;
    Some(ticks * 10.0)
}

/// Whether criterion's filter (the command line's positional argument; `cargo xtask bench --filter` passes a
/// substring escaped as a regex) selects `step/{id}`: the whole-run recording is skipped for others.
fn selected(id: &str) -> bool {
    let full = format!("step/{id}");
    let mut filters = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .peekable();
    if filters.peek().is_none() {
        return true;
    }
    filters.any(|f| {
        let mut plain = String::with_capacity(f.len());
        let mut escaped = false;
        for ch in f.chars() {
            if ch == '\\' && !escaped {
                escaped = true;
                continue;
            }
            escaped = false;
            plain.push(ch);
        }
        full.contains(&plain)
    })
}

/// The machine's own stalls, beside the ticks': a fixed arithmetic workload of about `work_us` µs, timed
/// `count` times on a thread of its own as the runner's steps are. Its p99 and max above its median are what
/// the machine (preemption, the hypervisor) adds to any work of that length, whatever the code.
fn machine_baseline(count: usize, work_us: f64) {
    let handle = std::thread::spawn(move || {
        // Calibrate the workload's length once.
        let work = |n: u64| {
            let mut x = 1.0f64;
            for i in 0..n {
                x = x.mul_add(0.999_999_9, (i & 7) as f64 * 1e-9);
            }
            std::hint::black_box(x)
        };
        let mut n = 1000u64;
        loop {
            let t = std::time::Instant::now();
            work(n);
            let us = t.elapsed().as_secs_f64() * 1e6;
            if us > work_us {
                n = (n as f64 * work_us / us) as u64;
                break;
            }
            n *= 2;
        }
        let mut times: Vec<f64> = (0..count)
            .map(|_| {
                let t = std::time::Instant::now();
                work(n);
                t.elapsed().as_secs_f64() * 1e6
            })
            .collect();
        stats(&mut times)
    });
    let (med, p99, max) = handle.join().expect("the baseline's thread");
    println!(
        "machine baseline: a fixed {work_us:.0} us workload {count} times: median {med:.1} us, p99 {p99:.1} us, \
         max {max:.1} us (the machine's own stalls)"
    );
}

fn scenario_steps(c: &mut Criterion) {
    machine_baseline(10_000, 450.0);
    let exact = ["contacts.friction=\"exact\"".to_string()];
    for (scenario, sets, id) in [
        ("balance-assist", &[][..], "scenario_balance_assist"),
        ("pole-placement", &[][..], "scenario_pole_placement"),
        (
            "balance-assist",
            &exact[..],
            "scenario_balance_assist_exact_cones",
        ),
    ] {
        if selected(id) {
            bench_scenario(c, scenario, sets, id);
        }
    }
}

criterion_group!(benches, scenario_steps);
criterion_main!(benches);
