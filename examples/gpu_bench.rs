//! GPU vs CPU timing of the ISPH step on a GenCase case (see tools/gpu_bench.sh).
//!
//! ```text
//! cargo run --release --example gpu_bench -- <case path without extension> [steps]
//! ```
//!
//! Runs `steps` steps (default 50, after 3 warm-up steps) with the same fixed Δt on the CPU
//! (rayon) and the GPU, and prints seconds per step, seconds per million particle-steps,
//! mean PPE iterations, and the CPU/GPU difference at the end (pressure relative L2 and max,
//! position max in dp).

use std::path::PathBuf;
use std::time::Instant;

use isph::case::Case;
use isph::gpu::{GpuDevice, GpuIsph};
use isph::isph::{setup, CpuIsph};

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(case_path) = args.next().map(PathBuf::from) else {
        eprintln!("usage: gpu_bench <case path without extension> [steps]");
        std::process::exit(2);
    };
    let steps: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(50);
    let case = match Case::load(&case_path) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("cannot load {}: {e}", case_path.display());
            std::process::exit(1);
        }
    };
    let opts = setup::options_for(&case);
    let (mut cpu, _) = CpuIsph::from_case(&case, opts);
    let dev = match GpuDevice::new() {
        Ok(d) => d,
        Err(e) => {
            eprintln!("no GPU: {e}");
            std::process::exit(1);
        }
    };
    println!("adapter: {}", dev.report);
    let mut gpu = match GpuIsph::new(dev, cpu.kernel, cpu.opts.clone(), cpu.phys.clone(), &cpu.p) {
        Ok(g) => g,
        Err(e) => {
            eprintln!("GPU solver: {e}");
            std::process::exit(1);
        }
    };
    let n = cpu.p.len();
    let dt = cpu.next_dt();
    cpu.opts.dt_fixed = dt;
    gpu.opts.dt_fixed = dt;
    println!(
        "case {} ({}-D): {} particles ({} fluid), dp {}, dt {dt:.3e} s, {steps} steps",
        case.name,
        case.dim(),
        n,
        cpu.p.n_fluid(),
        case.dp
    );
    let run_cpu = |cpu: &mut CpuIsph, k: usize| -> (f64, usize) {
        let t = Instant::now();
        let mut it = 0;
        for _ in 0..k {
            let rep = cpu.step(dt).expect("CPU step");
            it += rep.ppe.map_or(0, |s| s.iterations);
        }
        (t.elapsed().as_secs_f64(), it)
    };
    let run_gpu = |gpu: &mut GpuIsph, k: usize| -> (f64, usize) {
        let t = Instant::now();
        let mut it = 0;
        for _ in 0..k {
            let rep = gpu.step(dt).expect("GPU step");
            it += rep.ppe.map_or(0, |s| s.iterations);
        }
        (t.elapsed().as_secs_f64(), it)
    };
    run_cpu(&mut cpu, 3);
    run_gpu(&mut gpu, 3);
    let (tc, ic) = run_cpu(&mut cpu, steps);
    let (tg, ig) = run_gpu(&mut gpu, steps);
    // Seconds per million particle-steps.
    let mps = |t: f64| t / (steps as f64 * n as f64 / 1e6);
    println!(
        "CPU: {:.4} s/step, {:.3} s per million particle-steps, {:.1} PPE iterations/step",
        tc / steps as f64,
        mps(tc),
        ic as f64 / steps as f64
    );
    println!(
        "GPU: {:.4} s/step, {:.3} s per million particle-steps, {:.1} PPE iterations/step (f32 inner)",
        tg / steps as f64,
        mps(tg),
        ig as f64 / steps as f64
    );
    println!("speed-up: {:.2}×", tc / tg);
    let mut g = cpu.p.clone();
    gpu.download(&mut g).expect("download");
    if g.len() != cpu.p.len() {
        println!(
            "particle counts differ after exclusion: CPU {} GPU {}",
            cpu.p.len(),
            g.len()
        );
        return;
    }
    let nb = cpu.p.n_bound;
    let num: f64 = (nb..n).map(|i| (g.press[i] - cpu.p.press[i]).powi(2)).sum();
    let den: f64 = (nb..n).map(|i| cpu.p.press[i].powi(2)).sum();
    let pmax = (nb..n).map(|i| cpu.p.press[i].abs()).fold(0.0, f64::max);
    let pinf = (nb..n)
        .map(|i| (g.press[i] - cpu.p.press[i]).abs())
        .fold(0.0, f64::max);
    let dr = (nb..n)
        .map(|i| {
            let (a, b) = (g.pos[i], cpu.p.pos[i]);
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
        })
        .fold(0.0, f64::max);
    println!(
        "CPU/GPU after {} steps: pressure rel L2 {:.2e}, max {:.2e} of max p {pmax:.1} Pa; max |Δr| {:.2e} dp",
        steps + 3,
        (num / den.max(1e-300)).sqrt(),
        pinf / pmax.max(1e-300),
        dr / case.dp
    );
}
