//! Benchmark of the coupled target: "one simulated second at 20 kHz output in at most 1 s
//! wall on one core (real time or faster), release build; the paper's nine-scenario
//! campaign uses both cores".
//!
//! `cargo bench --bench coupled_1s` runs `motorgear::scenario::run::simulate` (single-threaded)
//! on the coupled presets b0g0 and b1g75 with a 1 s record and no settling, three times each,
//! and prints the best and median wall time of the whole call, of the integration alone
//! (gear and motor advancing together: `summary.integration_wall_s`, which includes the
//! 64-sample filter warm-up), of the inductance tabulation and of the whole start (table,
//! mesh tables, modes, magnetising). It then runs the paper's campaign (nine scenarios, 8 s
//! records) on one thread and on all cores and prints both walls and the speed-up. Timings
//! are printed, never asserted.

mod common;

use std::time::Instant;

use common::best_median;

use motorgear::progress::Silent;
use motorgear::scenario::campaign::{run_campaign, CampaignSpec, PAPER_DURATION_S};
use motorgear::scenario::presets::preset;
use motorgear::scenario::run::simulate;

const RUNS: usize = 3;

fn bench_coupled(name: &str) {
    let mut s = preset(name).expect("a preset");
    s.duration_s = 1.0;
    s.settle_s = 0.0;
    let (mut whole, mut integration, mut table) = (Vec::new(), Vec::new(), Vec::new());
    let mut last = None;
    for _ in 0..RUNS {
        let t = Instant::now();
        let run = simulate(&s, &Silent).expect("the preset runs");
        whole.push(t.elapsed().as_secs_f64());
        integration.push(run.summary.integration_wall_s);
        table.push(run.summary.motor.as_ref().expect("coupled").table_wall_s);
        last = Some(run);
    }
    let run = last.expect("ran");
    let m = run.summary.motor.as_ref().expect("coupled");
    let (wb, wm) = best_median(&whole);
    let (ib, im) = best_median(&integration);
    let (tb, _) = best_median(&table);
    println!(
        "{name}: 1 s recorded at {} Hz; gear step {:.3e} s ({} per sample), motor {} RK4 step(s) per sample; broken bars {:?}",
        s.sample_rate_hz, run.summary.step.step_s, run.summary.step.substeps, m.electrical_substeps, m.broken_bars
    );
    println!(
        "  simulate(): best {wb:.3} s, median {wm:.3} s; integration (gear + motor): best {ib:.3} s, median {im:.3} s; inductance table {:.1} ms; start-up (mesh and inductance tables, modes, magnetising {} s at constant speed) {:.3} s",
        tb * 1e3,
        m.magnetise_s,
        wb - ib
    );
    println!(
        "  recorded s per wall s of the integration: {:.2}; target 1 recorded s in <= 1 s: {}",
        1.0 / ib,
        if ib <= 1.0 { "met" } else { "NOT met" }
    );
}

fn bench_campaign() {
    let cores = std::thread::available_parallelism().map_or(1, |p| p.get());
    let mut walls = Vec::new();
    for threads in [1, cores] {
        let mut spec = CampaignSpec::paper(PAPER_DURATION_S);
        spec.threads = Some(threads);
        let t = Instant::now();
        let report = run_campaign(&spec, &Silent).expect("the campaign runs");
        let wall = t.elapsed().as_secs_f64();
        println!(
            "paper campaign, 9 scenarios x {PAPER_DURATION_S} s, {} thread(s): {wall:.2} s",
            report.threads
        );
        walls.push(wall);
    }
    if cores > 1 {
        println!("  speed-up on {cores} cores: {:.2}", walls[0] / walls[1]);
    }
}

fn main() {
    println!("coupled simulate(), {RUNS} runs each, one thread");
    for name in ["b0g0", "b1g75"] {
        bench_coupled(name);
    }
    bench_campaign();
}
