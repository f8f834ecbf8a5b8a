//! `motorgear torque-speed --supply-hz 50`: the motor's steady torque-speed curve from the
//! permeance network beside the equivalent circuit of the same geometry.

use motorgear::motor::cage::BarFault;
use motorgear::motor::design::MotorDesign;
use motorgear::motor::supply::Supply;
use motorgear::motor::torque_speed::torque_speed_curve;

/// Arguments of `torque-speed`.
#[derive(clap::Args)]
pub struct TorqueSpeedArgs {
    /// Supply frequency f₁ (Hz).
    #[arg(long, default_value_t = 50.0)]
    supply_hz: f64,
    /// Line voltage (V rms); default the rated 415 V scaled by f₁/50 (constant V/f).
    #[arg(long, value_name = "V")]
    line_voltage: Option<f64>,
    /// Slips to evaluate (comma-separated).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "-0.01,0.005,0.01,0.0233,0.05,0.1,0.2,0.4,1"
    )]
    slips: Vec<f64>,
    /// Broken (open) bars, comma-separated indices.
    #[arg(long, value_delimiter = ',')]
    broken_bars: Vec<usize>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Runs `torque-speed`.
pub fn run(args: TorqueSpeedArgs) -> Result<(), String> {
    let design = MotorDesign::default();
    let supply = Supply {
        frequency_hz: args.supply_hz,
        line_voltage_v: args.line_voltage,
    };
    let faults: Vec<BarFault> = args
        .broken_bars
        .iter()
        .map(|&bar| BarFault {
            bar,
            resistance_factor: None,
        })
        .collect();
    let points =
        torque_speed_curve(&design, &supply, &faults, &args.slips).map_err(|e| e.to_string())?;
    if args.json {
        super::emit(&serde_json::to_string_pretty(&points).map_err(|e| e.to_string())?)?;
    } else {
        let mut text = format!(
            "{:>8} {:>9} {:>12} {:>12} {:>7} {:>11} {:>11}\n",
            "slip", "rpm", "network N m", "circuit N m", "diff %", "network A", "circuit A"
        );
        for p in &points {
            text.push_str(&format!(
                "{:>8.4} {:>9.1} {:>12.2} {:>12.2} {:>7.1} {:>11.2} {:>11.2}\n",
                p.slip,
                p.speed_rpm,
                p.network_torque_n_m,
                p.circuit_torque_n_m,
                100.0 * (p.network_torque_n_m / p.circuit_torque_n_m - 1.0),
                p.network_line_current_a,
                p.circuit_line_current_a
            ));
        }
        super::emit(text.trim_end())?;
    }
    Ok(())
}
