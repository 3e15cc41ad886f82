//! Benchmark of ankle.fmu driven through its exported fmi2* functions, as an
//! importer drives it: instantiate, set up, initialize, step to the end,
//! read every output after every step, free. Prints tables; asserts
//! nothing (targets are read off the figures, not timed tests).
//!
//!     cargo bench --bench fmu            # all tables
//!     cargo bench --bench fmu -- quick   # fewer repetitions
//!     cargo bench --bench fmu -- throughput   # only the threads table
//!     cargo bench --bench fmu -- profile [case3] [tol=1e-8]   # one scenario, for a profiler
//!     cargo bench --bench fmu -- me      # only the Model Exchange table
//!
//! Work counters (steps, rejections, evaluations) come from running the same
//! scenario on `ankle::simulation::Simulation`, which is what the FMU runs
//! inside: the numbers are bit-identical to the FMU's.

use ankle::fmi2::*;
use ankle::model::params::ModelParams;
use ankle::simulation::Simulation;
use ankle::solver::StiffSystem;
use ankle::variables::{by_name, Causality, GUID, VARIABLES};
use ankle::variables::{DERIVATIVE_VRS, STATE_VRS};
use fmi_sys::fmi2::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Instant;

/// Counts allocations while `COUNTING` is set (on the counting thread's
/// behalf; the benchmark counts on one thread at a time).
struct Counting;
static ALLOCS: AtomicU64 = AtomicU64::new(0);
static COUNTING: AtomicBool = AtomicBool::new(false);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

const MUSCLES: [&str; 4] = ["soleus", "gasmed", "gaslat", "tibant"];

#[derive(Clone, Copy, Debug, PartialEq)]
enum Case {
    /// Soleus alone, u = 0.01 then 1 from 0.05 s (MODEL.md 11).
    One,
    /// Plantarflexors 0.02, tibialis anterior 1 (MODEL.md 11).
    Two,
    /// Case 2 with excitations that change at every communication point.
    Three,
}

/// Excitations over the step starting at `t` (step index `k`).
fn excitation(case: Case, t: f64, k: u64) -> [f64; 4] {
    match case {
        Case::One => [if t < 0.05 - 1e-12 { 0.01 } else { 1.0 }, 0.01, 0.01, 0.01],
        Case::Two => [0.02, 0.02, 0.02, 1.0],
        Case::Three => {
            // A reproducible EMG-like signal: case 2's levels plus a
            // deterministic pseudo-random rectified noise (splitmix64).
            let mut out = [0.0; 4];
            for (m, o) in out.iter_mut().enumerate() {
                let mut z = k
                    .wrapping_mul(4)
                    .wrapping_add(m as u64)
                    .wrapping_add(0x9E37_79B9_7F4A_7C15);
                z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
                z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
                z ^= z >> 31;
                let r = (z >> 11) as f64 / (1u64 << 53) as f64;
                let base = if m == 3 { 0.8 } else { 0.02 };
                *o = (base + 0.2 * r).min(1.0);
            }
            out
        }
    }
}

/// Callbacks with no logger and no memory functions (the FMU needs neither).
fn no_callbacks() -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    }
}

fn vr(name: &str) -> u32 {
    by_name(name).unwrap().vr
}

/// One run through the C API; returns the wall time in s, the allocations
/// counted inside fmi2DoStep, the number of DoStep calls, and the angle at
/// every communication point.
fn run_fmu(case: Case, h: f64, tol: f64, stop: f64, record: bool) -> (f64, u64, u64, Vec<f64>) {
    run_fmu_counting(case, h, tol, stop, record, true)
}

/// [`run_fmu`]; `count` off leaves the shared counters alone (threads).
fn run_fmu_counting(
    case: Case,
    h: f64,
    tol: f64,
    stop: f64,
    record: bool,
    count: bool,
) -> (f64, u64, u64, Vec<f64>) {
    let cb = no_callbacks();
    let guid = std::ffi::CString::new(GUID).unwrap();
    let exc: Vec<u32> = MUSCLES
        .iter()
        .map(|m| vr(&format!("{m}.excitation")))
        .collect();
    let enabled: Vec<u32> = MUSCLES[1..]
        .iter()
        .map(|m| vr(&format!("{m}.enabled")))
        .collect();
    let outs: Vec<u32> = VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| v.vr)
        .collect();
    let angle_idx = outs.iter().position(|r| *r == vr("ankle.angle")).unwrap();
    let mut values = vec![0.0; outs.len()];
    let n = (stop / h).round() as u64;
    let mut angles = Vec::with_capacity(if record { n as usize + 1 } else { 0 });
    let mut allocs = 0;
    let start = Instant::now();
    unsafe {
        let c = fmi2Instantiate(
            c"bench".as_ptr(),
            fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        );
        assert!(!c.is_null());
        fmi2SetupExperiment(c, 1, tol, 0.0, 1, stop);
        if case == Case::One {
            let off = [0; 3];
            fmi2SetBoolean(c, enabled.as_ptr(), 3, off.as_ptr());
        }
        fmi2EnterInitializationMode(c);
        let u = excitation(case, 0.0, 0);
        fmi2SetReal(c, exc.as_ptr(), 4, u.as_ptr());
        assert_eq!(fmi2ExitInitializationMode(c), fmi2Status_fmi2OK);
        for k in 0..n {
            let t = k as f64 * h;
            let u = excitation(case, t, k);
            fmi2SetReal(c, exc.as_ptr(), 4, u.as_ptr());
            let s = if count {
                let before = ALLOCS.load(Ordering::Relaxed);
                COUNTING.store(true, Ordering::Relaxed);
                let s = fmi2DoStep(c, t, h, 1);
                COUNTING.store(false, Ordering::Relaxed);
                allocs += ALLOCS.load(Ordering::Relaxed) - before;
                s
            } else {
                fmi2DoStep(c, t, h, 1)
            };
            assert!(s <= fmi2Status_fmi2Warning, "step failed at {t}");
            fmi2GetReal(c, outs.as_ptr(), outs.len(), values.as_mut_ptr());
            if record {
                angles.push(values[angle_idx]);
            }
        }
        fmi2FreeInstance(c);
    }
    (start.elapsed().as_secs_f64(), allocs, n, angles)
}

/// The same scenario on `Simulation`, for the integrator's work counters.
fn work(case: Case, h: f64, tol: f64, stop: f64) -> ankle::solver::Stats {
    let mut p = ModelParams::default();
    if case == Case::One {
        p.muscles.iter_mut().skip(1).for_each(|m| m.enabled = false);
    }
    let mut sim = Simulation::new(p);
    sim.set_tolerance(tol);
    for (i, x) in excitation(case, 0.0, 0).iter().enumerate() {
        sim.set_excitation(i, *x);
    }
    sim.initialize(0.0).unwrap();
    let n = (stop / h).round() as u64;
    for k in 0..n {
        let t = k as f64 * h;
        for (i, x) in excitation(case, t, k).iter().enumerate() {
            sim.set_excitation(i, *x);
        }
        sim.step_to(t, t + h).unwrap();
    }
    sim.solver_stats()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn repetitions(quick: bool, h: f64, stop: f64) -> usize {
    let steps = stop / h;
    let base = if quick { 5.0 } else { 40.0 };
    ((base * 200.0 / steps).ceil() as usize).clamp(3, if quick { 5 } else { 40 })
}

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    if std::env::args().any(|a| a == "throughput") {
        throughput(quick);
        return;
    }
    if std::env::args().any(|a| a == "me") {
        model_exchange(quick);
        return;
    }
    if std::env::args().any(|a| a == "profile") {
        // For a profiler (callgrind, perf): case 2 (or `case3`), 1 ms, 1e-6
        // (or `tol=1e-8` etc.), 20 runs (ANKLE_BENCH_RUNS overrides).
        let runs = std::env::var("ANKLE_BENCH_RUNS")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(20);
        let case = if std::env::args().any(|a| a == "case3") {
            Case::Three
        } else {
            Case::Two
        };
        let tol = std::env::args()
            .find_map(|a| a.strip_prefix("tol=").and_then(|t| t.parse().ok()))
            .unwrap_or(1e-6);
        for _ in 0..runs {
            run_fmu(case, 1e-3, tol, 0.2, false);
        }
        return;
    }
    println!("ankle.fmu benchmark (through the exported fmi2* functions)");
    println!(
        "machine: {} cores; {}",
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1),
        cpu_name()
    );
    println!();
    println!("| case | step | tol | median | min | real-time factor | accepted | rejected | rhs evals | Jacobians | allocs/DoStep | max angle error vs tol 1e-12 [rad] |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let stop = 0.2;
    for case in [Case::One, Case::Two, Case::Three] {
        for h in [1e-4, 1e-3, 1e-2] {
            let (_, _, _, tight) = run_fmu(case, h, 1e-12, stop, true);
            for tol in [1e-4, 1e-6, 1e-8] {
                let reps = repetitions(quick, h, stop);
                let mut times = Vec::with_capacity(reps);
                let mut allocs = 0;
                let mut steps = 0;
                let mut angles = Vec::new();
                for r in 0..reps {
                    let (t, a, n, ang) = run_fmu(case, h, tol, stop, r == 0);
                    times.push(t);
                    allocs += a;
                    steps += n;
                    if r == 0 {
                        angles = ang;
                    }
                }
                let err = angles
                    .iter()
                    .zip(&tight)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                let w = work(case, h, tol, stop);
                let med = median(times.clone());
                let min = times.iter().cloned().fold(f64::INFINITY, f64::min);
                println!(
                    "| {} | {} ms | {:.0e} | {} | {} | {:.0} | {} | {} | {} | {} | {:.2} | {:.1e} |",
                    match case { Case::One => 1, Case::Two => 2, Case::Three => 3 },
                    h * 1e3,
                    tol,
                    fmt_time(med),
                    fmt_time(min),
                    stop / med,
                    w.accepted,
                    w.rejected,
                    w.rhs_evals,
                    w.jacobian_evals,
                    allocs as f64 / steps as f64,
                    err
                );
            }
        }
    }
    println!();
    throughput(quick);
    println!();
    duration_scaling(quick);
    println!();
    model_exchange(quick);
}

/// A Model Exchange instance of case 2 in `joint_mode`, in continuous-time mode.
unsafe fn me_instance(
    cb: &fmi2CallbackFunctions,
    guid: &std::ffi::CString,
    joint_mode: i32,
) -> fmi2Component {
    unsafe {
        let c = fmi2Instantiate(
            c"bench-me".as_ptr(),
            fmi2Type_fmi2ModelExchange,
            guid.as_ptr(),
            std::ptr::null(),
            cb,
            0,
            0,
        );
        fmi2SetupExperiment(c, 1, 1e-6, 0.0, 0, 0.0);
        let jm = vr("jointMode");
        fmi2SetInteger(c, &jm, 1, &joint_mode);
        fmi2EnterInitializationMode(c);
        let exc: Vec<u32> = MUSCLES
            .iter()
            .map(|m| vr(&format!("{m}.excitation")))
            .collect();
        let u = excitation(Case::Two, 0.0, 0);
        fmi2SetReal(c, exc.as_ptr(), 4, u.as_ptr());
        fmi2ExitInitializationMode(c);
        let mut info = std::mem::zeroed::<fmi2EventInfo>();
        fmi2NewDiscreteStates(c, &mut info);
        fmi2EnterContinuousTimeMode(c);
        c
    }
}

/// Best time per call of `f` in ns over `rounds` rounds of `n` calls, and
/// the heap allocations per call counted in one further round.
fn per_call(n: usize, rounds: usize, mut f: impl FnMut(usize)) -> (f64, f64) {
    let mut best = f64::INFINITY;
    for _ in 0..rounds {
        let start = Instant::now();
        for k in 0..n {
            f(k);
        }
        best = best.min(start.elapsed().as_secs_f64() / n as f64);
    }
    let before = ALLOCS.load(Ordering::Relaxed);
    COUNTING.store(true, Ordering::Relaxed);
    for k in 0..n {
        f(k);
    }
    COUNTING.store(false, Ordering::Relaxed);
    let allocs = (ALLOCS.load(Ordering::Relaxed) - before) as f64 / n as f64;
    (best * 1e9, allocs)
}

/// Model Exchange's cost (issue 12): fmi2SetContinuousStates +
/// fmi2GetDerivatives, fmi2GetEventIndicators, and a full 10x10 Jacobian
/// from fmi2GetDirectionalDerivative (one known per call), next to the
/// crate's own right-hand side and dual-number Jacobian at the same states
/// (case 2's start, perturbed per call so nothing is cached).
fn model_exchange(quick: bool) {
    let (n, rounds) = if quick { (20_000, 3) } else { (200_000, 5) };
    let mut sim = Simulation::new(ModelParams::default());
    for (i, u) in excitation(Case::Two, 0.0, 0).iter().enumerate() {
        sim.set_excitation(i, *u);
    }
    sim.initialize(0.0).unwrap();
    let x0 = sim.state().to_vec();
    let point = |k: usize, x: &mut [f64]| {
        x.copy_from_slice(&x0);
        x[0] += 1e-9 * (k % 7) as f64;
    };
    let mut sys = sim.system().clone();
    let mut x = x0.clone();
    let mut dx = vec![0.0; x0.len()];
    let mut dfdt = vec![0.0; x0.len()];
    let rows = [
        (
            "crate: AnkleSystem::rhs",
            per_call(n, rounds, |k| {
                point(k, &mut x);
                sys.rhs(0.0, &x, &mut dx);
            }),
        ),
        (
            "crate: AnkleSystem::jacobian (dual numbers, arrow blocks)",
            per_call(n, rounds, |k| {
                point(k, &mut x);
                sys.jacobian(0.0, &x, &mut dfdt);
            }),
        ),
    ];
    let cb = no_callbacks();
    let guid = std::ffi::CString::new(GUID).unwrap();
    let nz = ankle::variables::NUMBER_OF_EVENT_INDICATORS;
    let mut z = vec![0.0; nz];
    let mut column = vec![0.0; x0.len()];
    let fmu_rows = unsafe {
        let c = me_instance(&cb, &guid, 1);
        let nx = x0.len();
        let rows = [
            (
                "FMU: fmi2SetContinuousStates + fmi2GetDerivatives",
                per_call(n, rounds, |k| {
                    point(k, &mut x);
                    fmi2SetContinuousStates(c, x.as_ptr(), nx);
                    fmi2GetDerivatives(c, dx.as_mut_ptr(), nx);
                }),
            ),
            (
                "FMU: fmi2SetContinuousStates + fmi2GetEventIndicators",
                per_call(n, rounds, |k| {
                    point(k, &mut x);
                    fmi2SetContinuousStates(c, x.as_ptr(), nx);
                    fmi2GetEventIndicators(c, z.as_mut_ptr(), nz);
                }),
            ),
            (
                "FMU: fmi2SetContinuousStates + 10 fmi2GetDirectionalDerivative (full Jacobian)",
                per_call(n / 10, rounds, |k| {
                    point(k, &mut x);
                    fmi2SetContinuousStates(c, x.as_ptr(), nx);
                    for known in &STATE_VRS {
                        fmi2GetDirectionalDerivative(
                            c,
                            DERIVATIVE_VRS.as_ptr(),
                            nx,
                            known,
                            1,
                            &1.0,
                            column.as_mut_ptr(),
                        );
                    }
                }),
            ),
        ];
        fmi2FreeInstance(c);
        // prescribedKinematics: the plant sets the angle inputs every call.
        let p = me_instance(&cb, &guid, 2);
        let angle_in = [vr("ankle.angleIn"), vr("ankle.angularVelocityIn")];
        let prescribed = (
            "FMU, prescribedKinematics: fmi2SetReal (angle inputs) + fmi2SetContinuousStates + fmi2GetDerivatives",
            per_call(n, rounds, |k| {
                point(k, &mut x);
                let theta = [1e-9 * (k % 7) as f64, 0.1];
                fmi2SetReal(p, angle_in.as_ptr(), 2, theta.as_ptr());
                fmi2SetContinuousStates(p, x.as_ptr(), nx);
                fmi2GetDerivatives(p, dx.as_mut_ptr(), nx);
            }),
        );
        fmi2FreeInstance(p);
        let mut rows = rows.to_vec();
        rows.push(prescribed);
        rows
    };
    println!("| Model Exchange (case 2 start) | time per call | heap allocations per call |");
    println!("|---|---|---|");
    for (name, (ns, allocs)) in rows.iter().chain(&fmu_rows) {
        println!("| {name} | {ns:.0} ns | {allocs:.2} |");
    }
}

fn fmt_time(s: f64) -> String {
    if s < 1e-3 {
        format!("{:.0} us", s * 1e6)
    } else {
        format!("{:.2} ms", s * 1e3)
    }
}

fn cpu_name() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into())
}

/// Independent instances (case 2, 1 ms, 1e-6) on 1 and 2 threads.
fn throughput(quick: bool) {
    let per_thread = if quick { 50 } else { 400 };
    println!("| threads | instances | wall time | instances per second | speed-up |");
    println!("|---|---|---|---|---|");
    let mut base = 0.0;
    for threads in [1usize, 2] {
        // Best of 5 rounds (each round runs `per_thread` instances per thread).
        let wall = (0..5)
            .map(|_| {
                let start = Instant::now();
                std::thread::scope(|s| {
                    for _ in 0..threads {
                        s.spawn(|| {
                            for _ in 0..per_thread {
                                run_fmu_counting(Case::Two, 1e-3, 1e-6, 0.2, false, false);
                            }
                        });
                    }
                });
                start.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min);
        let rate = (threads * per_thread) as f64 / wall;
        if threads == 1 {
            base = rate;
        }
        println!(
            "| {threads} | {} | {:.2} s | {:.0} | {:.2} |",
            threads * per_thread,
            wall,
            rate,
            rate / base
        );
    }
    // What the machine itself allows at this moment: the same two-thread
    // speed-up for a kernel that touches no memory (a chain of exp, ln and
    // divisions, like the model's right-hand side). On a VM whose vCPUs share
    // a physical core or a busy host, this falls below 2 too.
    let n = if quick { 2_000_000 } else { 10_000_000 };
    let kernel = move || {
        let (mut x, mut acc) = (0.1f64, 0.0);
        for _ in 0..n {
            x = std::hint::black_box((x.exp() - 0.5).ln().abs() * 0.5 + 0.1);
            acc += x / (1.0 + x);
        }
        acc
    };
    let mut rates = [0.0; 2];
    for (k, threads) in [1usize, 2].into_iter().enumerate() {
        let wall = (0..5)
            .map(|_| {
                let start = Instant::now();
                std::thread::scope(|s| {
                    for _ in 0..threads {
                        s.spawn(|| std::hint::black_box(kernel()));
                    }
                });
                start.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min);
        rates[k] = threads as f64 / wall;
    }
    println!(
        "| reference: arithmetic kernel, no memory | | | | {:.2} |",
        rates[1] / rates[0]
    );
}

/// Cost against simulated duration (case 2, 1 ms, 1e-6).
fn duration_scaling(quick: bool) {
    println!("| simulated | median wall time | wall time per simulated second |");
    println!("|---|---|---|");
    for stop in [0.2, 2.0, 20.0] {
        let reps = if quick {
            3
        } else if stop > 10.0 {
            5
        } else {
            15
        };
        let times: Vec<f64> = (0..reps)
            .map(|_| run_fmu(Case::Two, 1e-3, 1e-6, stop, false).0)
            .collect();
        let med = median(times);
        println!(
            "| {stop} s | {} | {} |",
            fmt_time(med),
            fmt_time(med / stop)
        );
    }
}
