//! The paper's cases as named scenarios (tables 3-5).

use super::document::Scenario;
use super::motor_scenario::MotorScenario;
use crate::gear::crack::ToothCrack;
use crate::motor::cage::BarFault;

/// Names of the presets.
pub const PRESETS: [&str; 10] = [
    "g0", "g25", "g50", "g75", "b0g0", "b1g0", "b1g25", "b1g75", "b0g25", "b0g75",
];

/// Settling time of the coupled presets (s): the electromechanical transient after the
/// magnetised start (see `scenario::start_up`), with margin.
pub const COUPLED_SETTLE_S: f64 = 0.5;

/// A preset: the paper's cases (tables 3-5). `gN`: decoupled, sun driven at 14.911 Hz, a
/// root crack of level N % on tooth 0 of planet 1 (`g0` healthy). `bKgN`: coupled with the
/// default motor on the 30 Hz supply, K broken bars (bar 0), the same crack; 35 % load.
pub fn preset(name: &str) -> Option<Scenario> {
    let (broken, level) = match name {
        "g0" => (None, 0.0),
        "g25" => (None, 0.25),
        "g50" => (None, 0.5),
        "g75" => (None, 0.75),
        "b0g0" => (Some(0), 0.0),
        "b1g0" => (Some(1), 0.0),
        "b1g25" => (Some(1), 0.25),
        "b1g75" => (Some(1), 0.75),
        "b0g25" => (Some(0), 0.25),
        "b0g75" => (Some(0), 0.75),
        _ => return None,
    };
    let motor = broken.map(|k| MotorScenario {
        bar_faults: (0..k)
            .map(|bar| BarFault {
                bar,
                resistance_factor: None,
            })
            .collect(),
        ..MotorScenario::default()
    });
    Some(Scenario {
        name: name.to_string(),
        crack: (level > 0.0).then(|| ToothCrack {
            level,
            ..ToothCrack::default()
        }),
        settle_s: if motor.is_some() {
            COUPLED_SETTLE_S
        } else {
            Scenario::default().settle_s
        },
        motor,
        ..Scenario::default()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_differ_only_in_the_crack_level() {
        let g0 = preset("g0").unwrap();
        assert!(g0.crack.is_none() && g0.motor.is_none());
        let b1g25 = preset("b1g25").unwrap();
        assert_eq!(b1g25.motor.as_ref().unwrap().bar_faults.len(), 1);
        assert_eq!(b1g25.crack.as_ref().unwrap().level, 0.25);
        assert!(preset("b0g0").unwrap().motor.unwrap().bar_faults.is_empty());
        for (name, level) in [("g25", 0.25), ("g50", 0.5), ("g75", 0.75)] {
            let s = preset(name).unwrap();
            assert_eq!(s.crack.as_ref().unwrap().level, level);
            assert_eq!(
                Scenario {
                    crack: None,
                    name: "g0".into(),
                    ..s
                },
                g0
            );
        }
        assert!(preset("g100").is_none());
    }
}
