//! The gear simulation through the real binary: `simulate` writes records that `analyze`
//! reads unchanged, the paper's decoupled presets show the expected physics (table 5 trend,
//! static load sharing, mesh-force spectrum, one crack impulse per planet revolution), and
//! `mesh-stiffness` and the scenario overrides reject bad input by name.
//!
//! The 2 s records of g0, g25 and g75 are simulated once per test process (see
//! [`presets`]) and shared by the tests that need them.

mod common;

use std::path::Path;
use std::sync::OnceLock;

use common::motorgear;
use motorgear::diagnostics::spectrum::{amplitude_spectrum, Spectrum};
use motorgear::gear::geometry::StageGeometry;
use motorgear::scenario::document::{PAPER_LOAD_TORQUE_N_M, PAPER_SUN_SPEED_HZ};
use motorgear::scenario::presets::preset;
use serde_json::Value;

/// The CSV header's leading columns, in order.
const HEADER_START: &str =
    "time,sun_angle,carrier_angle,f_sp1,f_sp2,f_sp3,f_sp4,f_rp1,f_rp2,f_rp3,f_rp4,ring_ax,ring_ay";

const FS: f64 = 20_000.0;

fn json(run: &common::Run) -> Value {
    assert_eq!(run.code, 0, "stderr: {}", run.stderr);
    serde_json::from_str(&run.stdout).expect("valid JSON")
}

/// Runs a command expected to fail and returns its message.
fn failure(args: &[&str]) -> String {
    let run = motorgear(args);
    assert_ne!(run.code, 0, "expected failure, stdout {}", run.stdout);
    assert!(!run.stderr.contains("panicked"), "{}", run.stderr);
    run.stderr
}

/// A simulated record read back from its CSV.
struct Table {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
}

impl Table {
    fn read(path: &Path) -> Table {
        let text = std::fs::read_to_string(path).expect("read the CSV");
        let mut lines = text.lines();
        let names: Vec<String> = lines
            .next()
            .expect("a header row")
            .split(',')
            .map(str::to_string)
            .collect();
        let mut columns = vec![Vec::new(); names.len()];
        for (row, line) in lines.enumerate() {
            let cells: Vec<&str> = line.split(',').collect();
            assert_eq!(cells.len(), names.len(), "line {}: {line}", row + 2);
            for (c, cell) in columns.iter_mut().zip(cells) {
                c.push(
                    cell.parse()
                        .unwrap_or_else(|e| panic!("line {}: {cell:?}: {e}", row + 2)),
                );
            }
        }
        Table { names, columns }
    }

    fn col(&self, name: &str) -> &[f64] {
        let i = self
            .names
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("no column {name}; columns {:?}", self.names));
        &self.columns[i]
    }

    fn rows(&self) -> usize {
        self.columns[0].len()
    }
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// The analysis options every test passes: f_sp1 averaged over planet revolutions with the
/// sun angle as the encoder.
const ANALYZE: [&str; 10] = [
    "--signal",
    "f_sp1",
    "--encoder",
    "sun_angle",
    "--encoder-kind",
    "angle",
    "--target",
    "planet",
    "--gearbox",
    "paper",
];

/// The three 2 s preset records, and their joint analysis.
struct Presets {
    /// `analyze g0 g25 g75 --baseline 1 --json --time time`.
    analysis: Value,
    /// f_sp1 and ring_ax of the three records over planet revolutions without an encoder:
    /// [nominal 3 % low with the default period method, the same with
    /// `--period-method autocorrelation`, the exact period taken as it is].
    without_encoder: [Value; 3],
    g0: Table,
    g75: Table,
}

const PRESET_NAMES: [&str; 3] = ["g0", "g25", "g75"];

/// Simulates g0, g25 and g75 for 2 s each (in parallel), analyses them together and keeps
/// the result and the g0 and g75 tables; the files are removed again.
fn presets() -> &'static Presets {
    static PRESETS: OnceLock<Presets> = OnceLock::new();
    PRESETS.get_or_init(|| {
        let dir = tempfile::tempdir().expect("temp dir");
        let paths: Vec<String> = PRESET_NAMES
            .iter()
            .map(|p| {
                dir.path()
                    .join(format!("{p}.csv"))
                    .to_str()
                    .expect("UTF-8 temp path")
                    .to_string()
            })
            .collect();
        std::thread::scope(|s| {
            let runs: Vec<_> = PRESET_NAMES
                .iter()
                .zip(&paths)
                .map(|(p, path)| {
                    s.spawn(move || {
                        motorgear(&[
                            "simulate",
                            "--preset",
                            p,
                            "--duration",
                            "2",
                            "--out",
                            path.as_str(),
                        ])
                    })
                })
                .collect();
            for (p, run) in PRESET_NAMES.iter().zip(runs) {
                let run = run.join().expect("simulate thread");
                assert_eq!(run.code, 0, "simulate {p}: {}", run.stderr);
            }
        });
        let mut args: Vec<&str> = vec!["analyze"];
        args.extend(paths.iter().map(String::as_str));
        args.extend(ANALYZE);
        args.extend(["--time", "time", "--baseline", "1", "--json"]);
        let analysis = json(&motorgear(&args));
        let exact = format!("{}", FS / PAPER_SUN_SPEED_HZ);
        let nominal_low = format!("{}", PAPER_SUN_SPEED_HZ * 0.97);
        let without_encoder = [
            vec!["--shaft-hz", nominal_low.as_str()],
            vec![
                "--shaft-hz",
                nominal_low.as_str(),
                "--period-method",
                "autocorrelation",
            ],
            vec![
                "--period-samples",
                exact.as_str(),
                "--period-tolerance",
                "0",
            ],
        ]
        .map(|how| {
            let mut args: Vec<&str> = vec!["analyze"];
            args.extend(paths.iter().map(String::as_str));
            args.extend([
                "--signal",
                "f_sp1",
                "--signal",
                "ring_ax",
                "--target",
                "planet",
                "--time",
                "time",
                "--zs",
                "13",
                "--zp",
                "24",
                "--zr",
                "62",
                "--planets",
                "4",
                "--json",
            ]);
            args.extend(how);
            json(&motorgear(&args))
        });
        Presets {
            analysis,
            without_encoder,
            g0: Table::read(Path::new(&paths[0])),
            g75: Table::read(Path::new(&paths[2])),
        }
    })
}

/// Mesh frequency f_m (eq 8, Z_r times the carrier speed) and the planet's spin relative to
/// the carrier f_m / Z_p, at the presets' sun speed: 160.24 Hz and 6.677 Hz.
fn stage_frequencies() -> (f64, f64) {
    let g = preset("g0").expect("preset").gear;
    let (zs, zp, zr) = (
        g.sun_teeth as f64,
        g.planet_teeth as f64,
        g.ring_teeth as f64,
    );
    let fm = zr * PAPER_SUN_SPEED_HZ * zs / (zs + zr);
    (fm, fm / zp)
}

#[test]
fn simulated_record_is_read_by_analyze_unchanged() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("g75.csv");
    let csv = csv.to_str().unwrap();
    let run = motorgear(&[
        "simulate",
        "--preset",
        "g75",
        "--duration",
        "1",
        "--out",
        csv,
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let text = std::fs::read_to_string(csv).unwrap();
    let header = text.lines().next().unwrap();
    assert!(header.starts_with(HEADER_START), "header {header}");
    assert_eq!(text.lines().count(), 1 + 20_000, "1 s at 20 kHz");

    let mut args = vec!["analyze", csv];
    args.extend(ANALYZE);
    let table = motorgear(&args);
    assert_eq!(table.code, 0, "{}", table.stderr);
    args.push("--json");
    let v = json(&motorgear(&args));
    let r = &v["records"][0];
    assert_eq!(r["channel"], "f_sp1");
    let asa = &r["asa"];
    assert_eq!(asa["target"], "planet");
    assert_eq!(asa["source"], "angle");
    assert_eq!(asa["mesh_order"].as_f64(), Some(24.0));
    let revs = asa["revolutions"].as_u64().unwrap();
    assert!(revs >= 2, "{revs} planet revolutions in 1 s");
    for k in ["fm4", "m6a"] {
        let x = r["indicators"][k].as_f64();
        assert!(x.is_some_and(f64::is_finite), "{k}: {}", r["indicators"]);
    }
}

#[test]
fn fm4_and_m6a_rise_with_the_crack_level_as_in_table_5() {
    let v = &presets().analysis;
    let recs = v["records"].as_array().unwrap();
    assert_eq!(recs.len(), 3);
    for (r, p) in recs.iter().zip(PRESET_NAMES) {
        assert!(r["file"].as_str().unwrap().ends_with(&format!("{p}.csv")));
        assert_eq!(r["channel"], "f_sp1");
        assert!((r["fs_hz"].as_f64().unwrap() - FS).abs() < 1e-6);
        let planet_hz = r["asa"]["mean_speed_hz"].as_f64().unwrap();
        assert!(
            (planet_hz - stage_frequencies().1).abs() < 0.01,
            "{planet_hz}"
        );
    }
    assert_eq!(recs[0]["baseline"], true);
    assert_eq!(recs[1]["baseline"], false);
    for k in ["fm4", "m6a"] {
        let x: Vec<f64> = recs
            .iter()
            .map(|r| r["indicators"][k].as_f64().unwrap())
            .collect();
        assert!(x[0] < x[1] && x[1] < x[2], "{k} g0, g25, g75: {x:?}");
        let ir: Vec<f64> = recs
            .iter()
            .map(|r| r["iratio_percent"][k].as_f64().unwrap())
            .collect();
        assert_eq!(ir[0], 0.0);
        assert!(0.0 < ir[1] && ir[1] < ir[2], "{k} IRatio: {ir:?}");
    }
}

#[test]
fn planetary_records_without_encoder_get_their_period_from_the_mesh() {
    let [auto, by_revolution, exact] = &presets().without_encoder;
    let period = FS / PAPER_SUN_SPEED_HZ;
    let mesh_order = 13.0 * 62.0 / 75.0;
    let records = |v: &Value| v["records"].as_array().unwrap().clone();
    let fm4 = |r: &Value| r["indicators"]["fm4"].as_f64().unwrap();
    for ((a, r), x) in records(auto)
        .iter()
        .zip(records(by_revolution))
        .zip(records(exact))
    {
        let name = format!("{} {}", a["file"], a["channel"]);
        // The mesh (10.7467 events per sun revolution) dominates both the planet's mesh force
        // and the ring's acceleration; the kinematics give the period to better than 1e-7.
        assert_eq!(a["asa"]["period_method"], "mesh", "{name}");
        let p = a["asa"]["period_samples"].as_f64().unwrap();
        assert!(
            ((p - period) / period).abs() < 1e-7,
            "{name}: {p} against {period}"
        );
        let mesh = a["asa"]["period_mesh_samples"].as_f64().unwrap();
        assert!((mesh * mesh_order - p).abs() < 1e-6, "{name}");
        assert!(
            a["warnings"].as_array().unwrap().is_empty(),
            "{name}: {}",
            a["warnings"]
        );
        // So the indicators are those of the exact period.
        assert!(
            (fm4(a) - fm4(&x)).abs() < 0.01 * fm4(&x),
            "{name}: FM4 {} against {} with the exact period",
            fm4(a),
            fm4(&x)
        );
        // Whole revolutions alone lock onto 11 mesh periods, 2.4 % long.
        let q = r["asa"]["period_samples"].as_f64().unwrap();
        assert!(
            (q - 11.0 * period / mesh_order).abs() < 0.5,
            "{name}: revolution autocorrelation gave {q}"
        );
    }
    // The crack's trend survives: FM4 of the planet's mesh force rises g0 < g25 < g75.
    let f: Vec<f64> = records(auto)
        .iter()
        .filter(|r| r["channel"] == "f_sp1")
        .map(fm4)
        .collect();
    assert!(f.len() == 3 && f[0] < f[1] && f[1] < f[2], "{f:?}");
}

#[test]
fn static_balance_of_the_sun_and_load_sharing_of_the_planets() {
    let p = presets();
    let g = StageGeometry::new(&preset("g0").unwrap().gear).unwrap();
    let (rbs, rbr) = (g.sun.base_radius_m, g.ring.base_radius_m);
    // Base radii are proportional to the tooth counts: the ratio is Z_s / (Z_s + Z_r).
    assert!((rbs / (rbs + rbr) - 13.0 / 75.0).abs() < 1e-12);
    let expected_torque = PAPER_LOAD_TORQUE_N_M * rbs / (rbs + rbr);
    assert!((expected_torque - 144.8 * 13.0 / 75.0).abs() < 1e-9);
    for (name, t) in [("g0", &p.g0), ("g75", &p.g75)] {
        let forces: Vec<f64> = (1..=4).map(|n| mean(t.col(&format!("f_sp{n}")))).collect();
        let torque = mean(t.col("sun_torque"));
        let from_forces = 4.0 * mean(&forces) * rbs;
        assert!(
            (from_forces - torque).abs() < 0.01 * torque,
            "{name}: 4 r_bs mean(F_sp) = {from_forces} N m, mean sun torque {torque} N m"
        );
        assert!(
            (torque - expected_torque).abs() < 0.01 * expected_torque,
            "{name}: mean sun torque {torque} N m, load × r_bs/(r_bs + r_br) = {expected_torque} N m"
        );
        let lo = forces.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = forces.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert!(
            lo > 0.0 && hi < 1.2 * lo,
            "{name}: mean mesh forces {forces:?} N"
        );
    }
}

/// The largest amplitude within ±1 bin of `f`.
fn level(s: &Spectrum, f: f64) -> f64 {
    let k = (f / s.bin_width).round() as usize;
    s.value[k - 1..=k + 1].iter().copied().fold(0.0, f64::max)
}

#[test]
fn mesh_force_spectrum_has_mesh_harmonics_and_crack_sidebands() {
    let p = presets();
    let (fm, fp) = stage_frequencies();
    let spectrum = |t: &Table| {
        let x = t.col("f_sp1");
        // One Hann segment over the whole 2 s record: 0.5 Hz bins.
        amplitude_spectrum(x, FS, x.len()).unwrap()
    };
    let (s0, s75) = (spectrum(&p.g0), spectrum(&p.g75));
    for (name, s) in [("g0", &s0), ("g75", &s75)] {
        let (f, a) = s
            .frequency
            .iter()
            .zip(&s.value)
            .filter(|(f, _)| **f > 20.0 && **f < 2000.0)
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(f, a)| (*f, *a))
            .unwrap();
        let harmonic = (f / fm).round().max(1.0);
        assert!(
            (f - harmonic * fm).abs() < 1.0,
            "{name}: largest peak below 2 kHz at {f} Hz ({a} N) is not a multiple of f_m = {fm} Hz"
        );
    }
    // The crack modulates the mesh once per planet revolution relative to the carrier:
    // sidebands at k f_m ± f_p, far above the healthy record's level there, and standing out
    // of their own neighbourhood (half-way towards the mesh line and as far outside).
    for k in [1.0, 2.0] {
        for side in [-1.0, 1.0] {
            let f = k * fm + side * fp;
            let (healthy, cracked) = (level(&s0, f), level(&s75, f));
            assert!(
                cracked > 5.0 * healthy,
                "{k} f_m {side:+} f_p = {f:.2} Hz: g75 {cracked} N vs g0 {healthy} N"
            );
            for offset in [-3.0, 3.0] {
                let around = level(&s75, f + offset);
                assert!(
                    cracked > 2.0 * around,
                    "g75 sideband at {f:.2} Hz: {cracked} N, at {:.2} Hz {around} N",
                    f + offset
                );
            }
        }
    }
}

#[test]
fn cracked_mesh_stiffness_dips_once_per_planet_revolution() {
    let p = presets();
    let (_, fp) = stage_frequencies();
    let (k0, k75) = (p.g0.col("k_sp1"), p.g75.col("k_sp1"));
    assert_eq!(k0.len(), k75.len());
    assert_eq!(p.g0.col("time"), p.g75.col("time"));
    // Outside the cracked tooth's contact the two stiffnesses are the same function of
    // slightly different rolls (the dynamic deflections differ by a hair): they agree to
    // 1e-6. Inside it the crack removes several per cent.
    let rel: Vec<f64> = k0.iter().zip(k75).map(|(h, c)| (c - h) / h).collect();
    let raised = rel.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!(raised < 1e-4, "the crack raised k_sp1 by {raised}");
    let changed: Vec<usize> = (0..rel.len()).filter(|&i| rel[i] < -1e-3).collect();
    assert!(!changed.is_empty(), "the crack never changed k_sp1");
    // Windows of consecutive changed samples (gaps of more than 20 ms separate them).
    let mut windows: Vec<(usize, usize)> = Vec::new();
    for &i in &changed {
        match windows.last_mut() {
            Some((_, end)) if i - *end <= 400 => *end = i,
            _ => windows.push((i, i)),
        }
    }
    let period = FS / fp;
    assert!(
        windows.len() >= 12,
        "{} windows in 2 s (expected 13 at {fp:.3} Hz): {windows:?}",
        windows.len()
    );
    for (start, end) in &windows {
        // One tooth's contact: contact ratio 1.21 mesh periods, 7.5 ms, out of 150 ms.
        assert!(
            ((end - start + 1) as f64) < 0.1 * period,
            "window {start}..={end} is too long for one tooth contact"
        );
        let depth = rel[*start..=*end].iter().copied().fold(0.0, f64::min);
        assert!(depth < -0.01, "window {start}..={end}: dip {depth}");
    }
    for w in windows.windows(2) {
        let gap = (w[1].0 - w[0].0) as f64;
        assert!(
            (gap - period).abs() < 0.01 * period,
            "windows {:?} and {:?} are {gap} samples apart, 1/f_p is {period:.1}",
            w[0],
            w[1]
        );
    }
    let inside = |i: usize| windows.iter().any(|(s, e)| (*s..=*e).contains(&i));
    let outside = (0..rel.len())
        .filter(|&i| !inside(i))
        .map(|i| rel[i].abs())
        .fold(0.0, f64::max);
    assert!(
        outside < 1e-4,
        "k_sp1 differs by {outside} (relative) outside the crack windows"
    );
}

/// `mesh-stiffness --json` of `pair` at `level`: angles, stiffnesses.
fn mesh_curve(pair: &str, level: &str) -> (Vec<f64>, Vec<f64>) {
    let v = json(&motorgear(&[
        "mesh-stiffness",
        "--pair",
        pair,
        "--crack-level",
        level,
        "--json",
    ]));
    assert_eq!(v["pair"], pair);
    assert!(v["summary"].is_object(), "{}", v["summary"]);
    let arr = |k: &str| -> Vec<f64> {
        v[k].as_array()
            .unwrap_or_else(|| panic!("{k} is not an array"))
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let (a, k) = (arr("angle_rad"), arr("stiffness_n_per_m"));
    assert_eq!(a.len(), k.len(), "{pair} {level}");
    assert!(a.len() >= 2);
    for (i, x) in k.iter().enumerate() {
        assert!(
            *x > 1e8 && *x < 2e9,
            "{pair} level {level}: stiffness {x} N/m at {}",
            a[i]
        );
    }
    (a, k)
}

#[test]
fn mesh_stiffness_cli_curves_and_bad_input() {
    for pair in ["sun-planet", "ring-planet"] {
        let (ah, healthy) = mesh_curve(pair, "0");
        let (ac, cracked) = mesh_curve(pair, "0.25");
        assert_eq!(ah, ac, "{pair}: same angles");
        let mut lower = 0;
        for (i, (h, c)) in healthy.iter().zip(&cracked).enumerate() {
            assert!(c <= h, "{pair}: cracked {c} > healthy {h} at {}", ah[i]);
            if *c < h * (1.0 - 1e-3) {
                lower += 1;
            }
        }
        assert!(lower > 0, "{pair}: the crack lowers the stiffness nowhere");
    }
    let e = failure(&["mesh-stiffness", "--crack-level", "1.5", "--json"]);
    assert!(e.contains("level") && e.contains("1.5"), "{e}");
    let e = failure(&["mesh-stiffness", "--pair", "sun-ring", "--json"]);
    assert!(e.contains("--pair") && e.contains("sun-ring"), "{e}");
}

#[test]
fn scenario_overrides_are_checked_and_printed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.csv");
    let out = out.to_str().unwrap();
    let e = failure(&[
        "simulate",
        "--preset",
        "g0",
        "--set",
        "nonsense=1",
        "--out",
        out,
    ]);
    assert!(e.contains("nonsense") && e.contains("unknown field"), "{e}");
    let e = failure(&[
        "simulate",
        "--preset",
        "g0",
        "--set",
        "duration_s=-1",
        "--out",
        out,
    ]);
    assert!(e.contains("duration_s") && e.contains("-1"), "{e}");
    assert!(!Path::new(out).exists(), "no record is written");
    let e = failure(&["simulate", "--preset", "g100", "--out", out]);
    assert!(e.contains("g100") && e.contains("g75"), "{e}");

    let v = json(&motorgear(&[
        "simulate",
        "--print-scenario",
        "--preset",
        "g25",
    ]));
    assert_eq!(v["name"], "g25");
    assert_eq!(v["crack"]["level"].as_f64(), Some(0.25));
    assert_eq!(v["crack"]["planet"].as_u64(), Some(0));
    assert_eq!(
        v["operating"]["load_torque_n_m"].as_f64(),
        Some(PAPER_LOAD_TORQUE_N_M)
    );
}

#[test]
fn first_row_without_settling_is_the_running_state() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("s0.csv");
    let csv = csv.to_str().unwrap();
    let run = motorgear(&[
        "simulate",
        "--preset",
        "g0",
        "--duration",
        "0.05",
        "--set",
        "settle_s=0",
        "--out",
        csv,
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let t = Table::read(Path::new(csv));
    assert_eq!(t.rows(), 1000);
    let sun = t.col("sun_speed_hz")[0];
    assert!(
        (sun - PAPER_SUN_SPEED_HZ).abs() < 0.01,
        "first row sun speed {sun} Hz"
    );
    for n in 1..=4 {
        let f = t.col(&format!("f_sp{n}"));
        let m = mean(&f[1..]);
        assert!(
            (f[0] - m).abs() < 0.2 * m,
            "first row f_sp{n} = {} N, mean of the rest {m} N",
            f[0]
        );
    }
    let torque = t.col("sun_torque")[0];
    assert!(torque > 20.0, "first row sun torque {torque} N m");
}
