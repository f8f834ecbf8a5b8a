//! Benchmark of the simulation target: "decoupled: one simulated second at 20 kHz output in at
//! most 0.2 s wall on one core, release build".
//!
//! `cargo bench --bench simulate_1s` runs `motorgear::scenario::run::simulate` (single-threaded) on
//! the presets g0 and g75 with a 1 s record, without settling (`settle_s = 0`) and with the
//! default 0.2 s of settling, five times each, and prints the best and median wall time of the
//! whole call and of the integration alone (`summary.integration_wall_s`: static equilibrium,
//! step choice, settling and recording), the step, the samples and the simulated seconds per
//! wall second. It also times the mesh stiffness tabulation (potential energy method, eight
//! meshes) and the model build (resampling the tables onto the jump-aligned segments) on
//! their own. Timings are printed, never asserted.

mod common;

use std::time::Instant;

use common::best_median;

use motorgear::gear::geometry::StageGeometry;
use motorgear::progress::Silent;
use motorgear::scenario::document::Scenario;
use motorgear::scenario::presets::preset;
use motorgear::scenario::run::simulate;
use motorgear::scenario::stage_model::{build_model, stage_meshes};

const RUNS: usize = 5;

fn scenario(name: &str, settle_s: f64) -> Scenario {
    let mut s = preset(name).expect("a preset");
    s.duration_s = 1.0;
    s.settle_s = settle_s;
    s
}

fn bench_simulate(name: &str, settle_s: f64) {
    let s = scenario(name, settle_s);
    let mut whole = Vec::with_capacity(RUNS);
    let mut integration = Vec::with_capacity(RUNS);
    let mut last = None;
    for _ in 0..RUNS {
        let t = Instant::now();
        let run = simulate(&s, &Silent).expect("the preset runs");
        whole.push(t.elapsed().as_secs_f64());
        integration.push(run.summary.integration_wall_s);
        last = Some(run);
    }
    let run = last.expect("ran");
    let sum = &run.summary;
    let (wb, wm) = best_median(&whole);
    let (ib, im) = best_median(&integration);
    let simulated = s.duration_s + s.settle_s;
    println!(
        "{name}, duration {} s, settle {} s: {} samples at {} Hz; step {:.4e} s ({} substeps, omega_max h {:.3}, highest mode {:.0} Hz)",
        s.duration_s,
        s.settle_s,
        sum.samples,
        s.sample_rate_hz,
        sum.step.step_s,
        sum.step.substeps,
        sum.step.omega_h,
        sum.step.max_natural_frequency_hz
    );
    println!(
        "  simulate(): best {wb:.3} s, median {wm:.3} s; integration: best {ib:.3} s, median {im:.3} s (runs {:?})",
        whole
            .iter()
            .map(|t| (t * 1000.0).round() / 1000.0)
            .collect::<Vec<_>>()
    );
    println!(
        "  simulated s per wall s (best, whole call): {:.2} recorded, {:.2} including settling; target 1 recorded s in <= 0.2 s: {}",
        s.duration_s / wb,
        simulated / wb,
        if wb <= 0.2 { "met" } else { "NOT met" }
    );
}

fn bench_meshes(name: &str) {
    let s = scenario(name, 0.0);
    let geometry = StageGeometry::new(&s.gear).expect("geometry");
    let mut tabulate = Vec::with_capacity(RUNS);
    let mut build = Vec::with_capacity(RUNS);
    for _ in 0..RUNS {
        let t = Instant::now();
        let meshes =
            stage_meshes(&geometry, s.crack.as_ref(), &s.mesh).expect("mesh stiffness tables");
        tabulate.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        let model = build_model(
            &geometry,
            &s.physics,
            meshes,
            s.operating.load_torque_n_m,
            s.operating.load_damping_n_m_s,
            1.0,
            None,
        )
        .expect("model");
        build.push(t.elapsed().as_secs_f64());
        std::hint::black_box(model);
    }
    let (tb, tm) = best_median(&tabulate);
    let (bb, bm) = best_median(&build);
    println!(
        "{name}: mesh stiffness tabulation ({} meshes, {} points, {} crack slices): best {:.2} ms, median {:.2} ms; model build (segment tables): best {:.2} ms, median {:.2} ms",
        2 * geometry.n_planets,
        s.mesh.table_points,
        s.mesh.crack_slices,
        tb * 1e3,
        tm * 1e3,
        bb * 1e3,
        bm * 1e3
    );
}

fn main() {
    println!("simulate(), {RUNS} runs each, one thread");
    for name in ["g0", "g75"] {
        for settle_s in [0.0, 0.2] {
            bench_simulate(name, settle_s);
        }
    }
    for name in ["g0", "g75"] {
        bench_meshes(name);
    }
}
