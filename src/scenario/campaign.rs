//! A fault campaign: a list of scenarios run in parallel, each passed through the same
//! diagnostics pipeline as a rig record, tabulated as the paper's tables 3-5 (FM4, M6A and
//! Kurtosis of the faulty planet's sun-planet mesh force, from its synchronous average over
//! planet revolutions, with IRatio, eq 14, against the healthy case), with the motor current
//! signature, torque harmonics and spectra of every scenario.
//!
//! # Reference of the IRatio
//! Within each group (coupled, decoupled) the reference X₀ is the first scenario with a
//! healthy gear and a healthy cage: `b0g0` and `g0` in the paper's campaign. Without one the
//! IRatio is null and the reason is given.
//!
//! # Threads
//! Scenarios are independent: `threads` workers (default: the available cores) take them in
//! order. Each simulation is single-threaded and deterministic, so the results do not depend
//! on the thread count.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use super::document::Scenario;
use super::presets::preset;
use super::record_analysis::analysis_options;
use super::run::{faulty_planet, simulate, validate, SimulateError};
use super::summary::SimulationSummary;
use crate::analysis::record::{analyze_table, Outputs};
use crate::analysis::AnalysisError;
use crate::diagnostics::spectrum::amplitude_spectrum;
use crate::field_error::{positive, FieldError, Within};
use crate::gear::outputs::SimulationTable;
use crate::ingest::ColumnTable;
use crate::progress::{Progress, Scaled};

/// The paper's nine scenarios: coupled b0g0, b1g0, b1g25, b1g75, b0g25, b0g75 (tables 3-4)
/// and decoupled g0, g25, g75 (table 5).
pub const PAPER_SCENARIOS: [&str; 9] = [
    "b0g0", "b1g0", "b1g25", "b1g75", "b0g25", "b0g75", "g0", "g25", "g75",
];

/// Default recorded duration of the paper campaign (s): 8 s resolves the (1 ± 2s)f₁
/// sidebands (0.8 Hz from the supply line here) with 0.125 Hz bins, and averages about 53
/// planet revolutions.
pub const PAPER_DURATION_S: f64 = 8.0;

/// What to run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignSpec {
    /// The scenarios, in table order.
    pub scenarios: Vec<Scenario>,
    /// Worker threads; `None` = available cores.
    #[serde(default)]
    pub threads: Option<usize>,
    /// Upper frequency of the returned spectra (Hz).
    #[serde(default = "default_spectrum_max_hz")]
    pub spectrum_max_hz: f64,
}

fn default_spectrum_max_hz() -> f64 {
    1000.0
}

impl CampaignSpec {
    /// The paper's campaign, every scenario recorded for `duration_s`.
    pub fn paper(duration_s: f64) -> CampaignSpec {
        CampaignSpec {
            scenarios: PAPER_SCENARIOS
                .iter()
                .filter_map(|name| preset(name))
                .map(|s| Scenario { duration_s, ..s })
                .collect(),
            threads: None,
            spectrum_max_hz: default_spectrum_max_hz(),
        }
    }

    /// Checks the list and every scenario cheaply (the service answers 422 with this); the
    /// error's path names the member of the campaign document (`scenarios[2].gear.x_ring`).
    pub fn validate(&self) -> Result<(), FieldError> {
        if self.scenarios.is_empty() || self.scenarios.len() > 64 {
            return Err(FieldError::new(
                "scenarios",
                format!("1 to 64 scenarios, got {}", self.scenarios.len()),
            ));
        }
        let mut names = std::collections::HashSet::new();
        for (i, s) in self.scenarios.iter().enumerate() {
            if !names.insert(s.name.as_str()) {
                let reason = format!("`{}` appears twice (names label the table rows)", s.name);
                return Err(FieldError::new("name", reason).in_list("scenarios", i));
            }
            validate(s).in_list("scenarios", i)?;
        }
        if self.threads == Some(0) || self.threads.is_some_and(|t| t > 256) {
            return Err(FieldError::new("threads", "must be 1 to 256"));
        }
        positive("spectrum_max_hz", self.spectrum_max_hz)?;
        Ok(())
    }
}

/// IRatio (%) per indicator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IRatios {
    /// FM4.
    pub fm4: Option<f64>,
    /// M6A.
    pub m6a: Option<f64>,
    /// Kurtosis.
    pub kurtosis: Option<f64>,
}

/// One row of a table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignRow {
    /// Scenario name.
    pub scenario: String,
    /// FM4 of the difference signal.
    pub fm4: Option<f64>,
    /// M6A of the difference signal.
    pub m6a: Option<f64>,
    /// Kurtosis of the synchronous average.
    pub kurtosis: Option<f64>,
    /// IRatio (eq 14, %) against the group's reference.
    pub iratio_percent: IRatios,
    /// The reference scenario X₀ of the IRatio.
    pub iratio_reference: Option<String>,
    /// Why the IRatio is null, when it is.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub iratio_undefined: Option<String>,
    /// Planet revolutions averaged.
    pub revolutions: usize,
    /// Mean sun speed over the averaged revolutions (Hz).
    pub sun_speed_hz: Option<f64>,
    /// Motor current signature and torque harmonics (coupled only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motor: Option<MotorSignature>,
    /// The paper's values for this scenario (tables 3-5), for comparison; null for a
    /// scenario that is not one of the nine.
    pub paper: Option<crate::paper_values::PaperValues>,
}

/// A spectral line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Line {
    /// Frequency (Hz).
    pub frequency_hz: f64,
    /// Amplitude (signal units, peak).
    pub amplitude: f64,
    /// Frequency over the rotor speed f_r.
    pub order_of_rotor_speed: f64,
}

/// What the motor's signals show.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotorSignature {
    /// Mean rotor speed f_r (Hz).
    pub rotor_speed_hz: f64,
    /// Slip s = 1 − p f_r/f₁.
    pub slip: f64,
    /// Supply frequency f₁ (Hz).
    pub supply_hz: f64,
    /// Line current at f₁ (A, peak).
    pub fundamental_a: f64,
    /// (1 − 2s) f₁ and (1 + 2s) f₁ (Hz).
    pub sideband_hz: [f64; 2],
    /// Their levels against the fundamental (dB; very negative = absent); null when the
    /// record is too short to separate them from f₁ (2 s f₁ under three frequency bins).
    pub sideband_db: [Option<f64>; 2],
    /// Frequency resolution of the current spectrum (Hz).
    pub bin_width_hz: f64,
    /// Principal slot harmonic R f_r − f₁ (Hz, eq 11) and its level (dB).
    pub principal_slot_harmonic_hz: f64,
    /// See `principal_slot_harmonic_hz`.
    pub principal_slot_harmonic_db: f64,
    /// The other slot harmonic R f_r + f₁ (Hz; zero-sequence, so absent from delta line
    /// currents) and its level (dB).
    pub upper_slot_harmonic_hz: f64,
    /// See `upper_slot_harmonic_hz`.
    pub upper_slot_harmonic_db: f64,
    /// Strongest speed oscillation below 5 Hz: frequency (Hz) and amplitude (Hz); 2 s f₁
    /// with a broken bar.
    pub speed_ripple: Line,
    /// The strongest electromagnetic torque lines between 1 Hz and the spectrum limit.
    pub torque_lines: Vec<Line>,
}

/// A spectrum from 0 Hz in steps of `bin_width_hz`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompactSpectrum {
    /// Bin spacing (Hz).
    pub bin_width_hz: f64,
    /// Amplitudes (signal units, peak; Hann, amplitude-corrected).
    pub amplitude: Vec<f64>,
}

/// The spectra of one scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScenarioSpectra {
    /// Faulty planet's sun-planet mesh force (N).
    pub mesh_force_n: CompactSpectrum,
    /// Line current i_a (A), coupled only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub current_a: Option<CompactSpectrum>,
    /// Electromagnetic torque (N m), coupled only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub torque_n_m: Option<CompactSpectrum>,
    /// Motor speed (Hz), coupled only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_hz: Option<CompactSpectrum>,
}

/// Everything about one scenario besides its row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScenarioDetail {
    /// Scenario name.
    pub scenario: String,
    /// The simulation's summary.
    pub summary: SimulationSummary,
    /// Spectra up to the campaign's limit.
    pub spectra: ScenarioSpectra,
}

/// The campaign's result: the tables and the details (`D`: each scenario's
/// [`ScenarioDetail`], or the same as JSON when the service joins its scenario jobs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CampaignReport<D = ScenarioDetail> {
    /// Coupled scenarios (tables 3-4 analogues).
    pub coupled: Vec<CampaignRow>,
    /// Decoupled scenarios (table 5 analogue).
    pub decoupled: Vec<CampaignRow>,
    /// Per scenario, in the given order.
    pub scenarios: Vec<D>,
    /// Worker threads used (the service: its scenario jobs, each run on one worker's
    /// thread).
    pub threads: usize,
    /// Wall time (s; the service: from the submission to the join).
    pub wall_s: f64,
}

/// What one scenario gives the campaign: its row before the IRatio, its details, and what
/// the IRatio needs to know of it. A scenario job's result in the service (`D` is then
/// read back as JSON by the job that joins them).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScenarioOutcome<D = ScenarioDetail> {
    /// Its place in the campaign's list.
    pub index: usize,
    /// Its row, the IRatio not yet set.
    pub row: CampaignRow,
    /// Its summary and spectra.
    pub detail: D,
    /// Healthy gear and cage: a candidate reference X₀.
    pub healthy: bool,
    /// Coupled to the motor (tables 3-4) or not (table 5).
    pub coupled: bool,
}

/// Per-scenario progress slots averaged into the caller's progress.
struct SharedProgress<'a> {
    inner: &'a dyn Progress,
    fractions: Mutex<Vec<f64>>,
}

struct Slot<'a> {
    shared: &'a SharedProgress<'a>,
    index: usize,
    name: String,
}

impl Progress for Slot<'_> {
    fn report(&self, fraction: f64, phrase: &str) {
        let mean = {
            let mut f = self
                .shared
                .fractions
                .lock()
                .unwrap_or_else(|e| e.into_inner());
            f[self.index] = fraction.clamp(0.0, 1.0);
            f.iter().sum::<f64>() / f.len() as f64
        };
        self.shared
            .inner
            .report(mean, &format!("{}: {phrase}", self.name));
    }
    fn cancelled(&self) -> bool {
        self.shared.inner.cancelled()
    }
}

/// Runs a validated campaign, passing each scenario's reduced series (time, sun angle, the
/// faulty planet's mesh force) to the pipeline in memory ([`analyze_table`]): it writes no
/// file.
pub fn run_campaign(
    spec: &CampaignSpec,
    progress: &dyn Progress,
) -> Result<CampaignReport, SimulateError> {
    spec.validate().map_err(SimulateError::Invalid)?;
    let started = std::time::Instant::now();
    let n = spec.scenarios.len();
    let threads = spec
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |p| p.get()))
        .clamp(1, n);
    let shared = SharedProgress {
        inner: progress,
        fractions: Mutex::new(vec![0.0; n]),
    };
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<ScenarioOutcome, SimulateError>>>> =
        Mutex::new((0..n).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= n {
                    break;
                }
                let scenario = &spec.scenarios[i];
                let slot = Slot {
                    shared: &shared,
                    index: i,
                    name: scenario.name.clone(),
                };
                let out = run_scenario(i, scenario, spec.spectrum_max_hz, &slot);
                let failed = out.is_err();
                results.lock().unwrap_or_else(|e| e.into_inner())[i] = Some(out);
                if failed {
                    // Stop taking new scenarios: the campaign fails as a whole.
                    next.store(n, Ordering::SeqCst);
                }
            });
        }
    });
    let mut outcomes = Vec::with_capacity(n);
    for (i, r) in results
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .into_iter()
        .enumerate()
    {
        match r {
            Some(Ok(o)) => outcomes.push(o),
            Some(Err(e)) => return Err(in_campaign(i, &spec.scenarios[i].name, e)),
            None => {
                if progress.cancelled() {
                    return Err(SimulateError::Cancelled);
                }
                return Err(SimulateError::Failed(format!(
                    "scenarios[{i}]: not run (an earlier scenario failed)"
                )));
            }
        }
    }
    progress.report(1.0, "done");
    Ok(assemble(outcomes, threads, started.elapsed().as_secs_f64()))
}

/// A scenario's error as the campaign reports it: its place and name in the list.
pub fn in_campaign(index: usize, name: &str, e: SimulateError) -> SimulateError {
    match e {
        SimulateError::Cancelled => SimulateError::Cancelled,
        SimulateError::Invalid(e) => SimulateError::Invalid(e.in_list("scenarios", index)),
        SimulateError::Failed(m) => {
            SimulateError::Failed(format!("scenarios[{index}] ({name}): {m}"))
        }
    }
}

/// The campaign's tables from its scenarios' outcomes (in list order): the rows of each
/// group (coupled, decoupled) with their IRatio against the group's reference, and the
/// details in list order. The one assembly of both ways to run a campaign (threads here,
/// scenario jobs in the service), so both give the same result.
pub fn assemble<D>(
    outcomes: Vec<ScenarioOutcome<D>>,
    threads: usize,
    wall_s: f64,
) -> CampaignReport<D> {
    let mut details = Vec::with_capacity(outcomes.len());
    let mut groups: [Vec<(CampaignRow, bool)>; 2] = [Vec::new(), Vec::new()];
    for o in outcomes {
        groups[usize::from(!o.coupled)].push((o.row, o.healthy));
        details.push(o.detail);
    }
    let [coupled, decoupled] = groups.map(with_iratios);
    CampaignReport {
        coupled,
        decoupled,
        scenarios: details,
        threads,
        wall_s,
    }
}

/// IRatio (eq 14) of every row against the group's first healthy row.
fn with_iratios(rows: Vec<(CampaignRow, bool)>) -> Vec<CampaignRow> {
    let reference = rows.iter().find(|(_, h)| *h).map(|(r, _)| r.clone());
    rows.into_iter()
        .map(|(mut row, _)| {
            match &reference {
                Some(r) => {
                    let ratio = |x: Option<f64>, x0: Option<f64>| match (x, x0) {
                        (Some(x), Some(x0)) if x0 != 0.0 => Some((x - x0) / x0 * 100.0),
                        _ => None,
                    };
                    row.iratio_percent = IRatios {
                        fm4: ratio(row.fm4, r.fm4),
                        m6a: ratio(row.m6a, r.m6a),
                        kurtosis: ratio(row.kurtosis, r.kurtosis),
                    };
                    row.iratio_reference = Some(r.scenario.clone());
                }
                None => {
                    row.iratio_undefined = Some(
                        "no scenario of this group has a healthy gear and cage to serve as X₀"
                            .into(),
                    )
                }
            }
            row
        })
        .collect()
}

/// Runs scenario `index` of a campaign: its simulation, the pipeline on the faulty planet's
/// mesh force, its spectra and (coupled) its motor signature. Its errors are the
/// scenario's own ([`in_campaign`] places them in the list).
pub fn run_scenario(
    index: usize,
    scenario: &Scenario,
    max_hz: f64,
    progress: &dyn Progress,
) -> Result<ScenarioOutcome, SimulateError> {
    let sim = simulate(scenario, &Scaled::new(progress, 0.0, 0.85))?;
    let planet = faulty_planet(scenario);
    let force_col = format!("f_sp{planet}");
    let table = reduced_table(&scenario.name, &sim.table, &force_col)?;
    let opts = analysis_options(scenario, vec![force_col.clone()]);
    let source = opts
        .validate()
        .map_err(|e| SimulateError::Failed(e.to_string()))?;
    let results = analyze_table(
        table,
        &opts,
        &source,
        Outputs {
            spectra: false,
            waveforms: false,
        },
        &Scaled::new(progress, 0.85, 0.95),
    )
    .map_err(|e| match e {
        AnalysisError::Cancelled => SimulateError::Cancelled,
        e => SimulateError::Failed(e.to_string()),
    })?;
    let report = results
        .into_iter()
        .next()
        .map(|r| r.report)
        .ok_or_else(|| SimulateError::Failed("the pipeline returned no channel".into()))?;
    let fs = scenario.sample_rate_hz;
    let column = |name: &str| -> Result<&[f64], SimulateError> {
        sim.table
            .column(name)
            .ok_or_else(|| SimulateError::Failed(format!("column {name} missing")))
    };
    let compact = |x: &[f64]| -> Result<CompactSpectrum, SimulateError> {
        let s = amplitude_spectrum(x, fs, x.len())
            .map_err(|e| SimulateError::Failed(format!("spectrum: {e}")))?;
        let keep = ((max_hz / s.bin_width).floor() as usize + 1).min(s.value.len());
        Ok(CompactSpectrum {
            bin_width_hz: s.bin_width,
            amplitude: s.value[..keep].to_vec(),
        })
    };
    let mut spectra = ScenarioSpectra {
        mesh_force_n: compact(column(&force_col)?)?,
        current_a: None,
        torque_n_m: None,
        speed_hz: None,
    };
    let mut motor = None;
    if let Some(ms) = &scenario.motor {
        let current = column("i_a")?;
        let torque = column("torque_em")?;
        let speed = column("motor_speed_hz")?;
        motor = Some(motor_signature(
            current,
            torque,
            speed,
            fs,
            ms.supply.frequency_hz,
            ms.design.pole_pairs() as f64,
            ms.design.rotor_bars as f64,
            max_hz,
        )?);
        spectra.current_a = Some(compact(current)?);
        spectra.torque_n_m = Some(compact(torque)?);
        spectra.speed_hz = Some(compact(speed)?);
    }
    let healthy = scenario.crack.as_ref().is_none_or(|c| !c.is_effective())
        && scenario
            .motor
            .as_ref()
            .is_none_or(|m| m.bar_faults.is_empty());
    let row = CampaignRow {
        scenario: scenario.name.clone(),
        fm4: report.indicators.fm4,
        m6a: report.indicators.m6a,
        kurtosis: report.indicators.kurtosis,
        iratio_percent: IRatios {
            fm4: None,
            m6a: None,
            kurtosis: None,
        },
        iratio_reference: None,
        iratio_undefined: None,
        revolutions: report.asa.revolutions,
        sun_speed_hz: report.asa.encoder_mean_speed_hz,
        motor,
        paper: crate::paper_values::paper_values(&scenario.name),
    };
    progress.report(1.0, "done");
    Ok(ScenarioOutcome {
        index,
        row,
        detail: ScenarioDetail {
            scenario: scenario.name.clone(),
            summary: sim.summary,
            spectra,
        },
        healthy,
        coupled: scenario.motor.is_some(),
    })
}

/// The reduced record the campaign analyses, named `name`: time, the sun angle (the
/// encoder) and the faulty planet's sun-planet mesh force, taken from the simulation's table.
fn reduced_table(
    name: &str,
    table: &SimulationTable,
    force: &str,
) -> Result<ColumnTable, SimulateError> {
    let column = |c: &str| {
        table
            .column(c)
            .map(<[f64]>::to_vec)
            .ok_or_else(|| SimulateError::Failed(format!("column {c} missing")))
    };
    let columns = vec![
        ("time".to_string(), column("time")?),
        ("sun_angle".to_string(), column("sun_angle")?),
        (force.to_string(), column(force)?),
    ];
    ColumnTable::from_columns(name, columns)
        .ok_or_else(|| SimulateError::Failed("the simulated columns differ in length".into()))
}

/// Amplitude of the strongest bin within ±`half` Hz of `f`.
fn line_near(freq: &[f64], amp: &[f64], f: f64, half: f64) -> f64 {
    freq.iter()
        .zip(amp)
        .filter(|(x, _)| (**x - f).abs() <= half)
        .map(|(_, a)| *a)
        .fold(0.0, f64::max)
}

#[allow(clippy::too_many_arguments)]
fn motor_signature(
    current: &[f64],
    torque: &[f64],
    speed: &[f64],
    fs: f64,
    f1: f64,
    pole_pairs: f64,
    bars: f64,
    max_hz: f64,
) -> Result<MotorSignature, SimulateError> {
    let spec = |x: &[f64]| {
        amplitude_spectrum(x, fs, x.len()).map_err(|e| SimulateError::Failed(e.to_string()))
    };
    let fr = speed.iter().sum::<f64>() / speed.len().max(1) as f64;
    let slip = 1.0 - pole_pairs * fr / f1;
    let ic = spec(current)?;
    let bin = ic.bin_width;
    let db = |a: f64, r: f64| 20.0 * (a.max(1e-300) / r).log10();
    let fundamental = line_near(&ic.frequency, &ic.value, f1, 1.5 * bin);
    let sb = [(1.0 - 2.0 * slip) * f1, (1.0 + 2.0 * slip) * f1];
    let resolved = (2.0 * slip * f1).abs() >= 3.0 * bin;
    let sideband_db = sb.map(|f| {
        resolved.then(|| {
            db(
                line_near(&ic.frequency, &ic.value, f, 1.5 * bin),
                fundamental,
            )
        })
    });
    let psh = bars * fr - f1;
    let upper = bars * fr + f1;
    let sp = spec(speed)?;
    let (mut best, mut best_a) = (0.0, 0.0);
    for (f, a) in sp.frequency.iter().zip(&sp.value) {
        if *f > 1.5 * sp.bin_width && *f < 5.0 && *a > best_a {
            best = *f;
            best_a = *a;
        }
    }
    let tq = spec(torque)?;
    // Local maxima above 1 Hz, strongest first.
    let mut lines: Vec<Line> = (1..tq.value.len().saturating_sub(1))
        .filter(|&k| {
            let f = tq.frequency[k];
            f > 1.0
                && f <= max_hz
                && tq.value[k] > tq.value[k - 1]
                && tq.value[k] >= tq.value[k + 1]
        })
        .map(|k| Line {
            frequency_hz: tq.frequency[k],
            amplitude: tq.value[k],
            order_of_rotor_speed: tq.frequency[k] / fr,
        })
        .collect();
    lines.sort_by(|a, b| b.amplitude.total_cmp(&a.amplitude));
    lines.truncate(8);
    Ok(MotorSignature {
        rotor_speed_hz: fr,
        slip,
        supply_hz: f1,
        fundamental_a: fundamental,
        sideband_hz: sb,
        sideband_db,
        bin_width_hz: bin,
        principal_slot_harmonic_hz: psh,
        principal_slot_harmonic_db: db(
            line_near(&ic.frequency, &ic.value, psh, 1.5 * bin.max(0.5)),
            fundamental,
        ),
        upper_slot_harmonic_hz: upper,
        upper_slot_harmonic_db: db(
            line_near(&ic.frequency, &ic.value, upper, 1.5 * bin.max(0.5)),
            fundamental,
        ),
        speed_ripple: Line {
            frequency_hz: best,
            amplitude: best_a,
            order_of_rotor_speed: best / fr,
        },
        torque_lines: lines,
    })
}
