//! The 75 % crack's impulse in the faulty planet's sun-planet mesh force against the healthy
//! mesh force's peak (paper fig 11 against fig 12: "as high as five times"), measured on the
//! simulator and checked against what the stiffness tables predict.
//!
//! Prediction (quasi-static, derived in docs/validation.md "What the crack's impulse needs"):
//! the largest swing of the mesh force comes where the mesh goes from two pairs to one, and
//! it scales with the jump of the static deflection per unit force there, Δ(1/k) =
//! 1/k_after − 1/k_before. The cracked record's largest Δ(1/k) over the healthy record's
//! is then its impulse ratio. The simulated ratio (largest |F − F̄| of the cracked record over
//! the healthy one's) must lie within 20 % below it (5 % above), and both must stay far from
//! the paper's five:
//! that is the measurement showing that a crack over 75 % of the width, even cut to 90 % of
//! the root, cannot produce fig 11's impulses by softening the tooth.

use motorgear::gear::crack::{CrackModel, CrackProfile, ToothCrack};
use motorgear::progress::Silent;
use motorgear::scenario::presets::preset;
use motorgear::scenario::run::simulate;

/// The faulty planet's mesh force and stiffness over a 1 s record of g0 with `crack`.
fn force_and_stiffness(crack: Option<ToothCrack>) -> (Vec<f64>, Vec<f64>) {
    let mut s = preset("g0").expect("preset g0");
    s.crack = crack;
    s.duration_s = 1.0;
    let run = simulate(&s, &Silent).expect("g0 runs");
    let col = |n: &str| run.table.column(n).expect(n).to_vec();
    (col("f_sp1"), col("k_sp1"))
}

/// Largest |F − F̄| (N).
fn peak_swing(force: &[f64]) -> f64 {
    let mean = force.iter().sum::<f64>() / force.len() as f64;
    force.iter().map(|f| (f - mean).abs()).fold(0.0, f64::max)
}

/// Largest jump of 1/k where the mesh loses a pair (k falls by more than a fifth from one
/// sample to the next).
fn largest_compliance_jump(k: &[f64]) -> f64 {
    k.windows(2)
        .filter(|w| w[1] < 0.8 * w[0])
        .map(|w| 1.0 / w[1] - 1.0 / w[0])
        .fold(0.0, f64::max)
}

fn crack_75(model: CrackModel, profile: CrackProfile, depth_ratio: f64) -> ToothCrack {
    ToothCrack {
        level: 0.75,
        depth_ratio,
        model,
        profile,
        ..ToothCrack::default()
    }
}

#[test]
fn the_75_percent_cracks_impulse_is_what_its_stiffness_predicts_and_far_below_five() {
    let cases = [
        // The presets' crack (section model, half the centre-line depth).
        crack_75(CrackModel::Section, CrackProfile::Parabolic, 0.5),
        // The deepest the fracture model takes, parabolic along the width.
        crack_75(CrackModel::Fracture, CrackProfile::Parabolic, 1.8),
        // The same depth over the whole cracked width.
        crack_75(CrackModel::Fracture, CrackProfile::Uniform, 1.8),
    ];
    let (healthy, cracked) = std::thread::scope(|t| {
        let runs: Vec<_> = cases
            .iter()
            .map(|c| t.spawn(move || force_and_stiffness(Some(c.clone()))))
            .collect();
        let healthy = force_and_stiffness(None);
        (
            healthy,
            runs.into_iter()
                .map(|r| r.join().unwrap())
                .collect::<Vec<_>>(),
        )
    });
    let (swing0, jump0) = (peak_swing(&healthy.0), largest_compliance_jump(&healthy.1));
    let mut last = 0.0;
    for (case, (f, k)) in cases.iter().zip(&cracked) {
        let measured = peak_swing(f) / swing0;
        let predicted = largest_compliance_jump(k) / jump0;
        println!("{case:?}: impulse ratio {measured:.3}, predicted {predicted:.3}");
        // The prediction is quasi-static. In the dynamics the softened pair also lowers the
        // mode it rings and sheds part of its load to the other planets (2 % of it at the
        // deepest crack here), so the measured ratio falls below the prediction as the crack
        // deepens (by 17 % at the deepest).
        assert!(
            measured <= 1.05 * predicted && measured >= 0.8 * predicted,
            "{case:?}: measured {measured}, predicted {predicted}"
        );
        assert!(
            measured > last,
            "deeper or wider cracks give larger impulses"
        );
        assert!(
            measured < 4.0,
            "{case:?}: {measured} (the paper's five needs more)"
        );
        last = measured;
    }
    assert!(
        last > 2.0,
        "the deepest uniform crack doubles the healthy peak: {last}"
    );
}
