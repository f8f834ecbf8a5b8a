//! motorgear: simulation and vibration diagnostics of an induction motor driving a planetary
//! gearbox, after "Vibration feature evaluation of the motor-gear system with gear tooth crack
//! and rotor bar error".
//!
//! # Layers
//! Each module imports only from the layers below it (and from the utilities).
//!
//! 1. Physics and signal processing, pure and deterministic (no I/O, no async), importing
//!    neither each other nor anything above:
//!    - [`gear`]: planetary gear physics, paper section 2.2, eqs 4-7 (geometry, mesh
//!      stiffness with a root crack, the lateral-torsional dynamics and its integrator);
//!    - [`motor`]: cage induction motor physics, paper section 2.1, eqs 1-3 (permeance
//!      network, broken bars, supply, equivalent circuit);
//!    - [`diagnostics`]: signal processing, eqs 8-14 (ASA, difference signal, FM4/M6A/
//!      Kurtosis, IRatio, spectra, characteristic frequencies);
//!    - [`ingest`]: streaming, parallel CSV reading with line/column errors.
//! 2. [`analysis`]: one analysis of rig records end to end (options → report), on
//!    [`ingest`] and [`diagnostics`]; reads files, nothing async.
//! 3. [`scenario`]: a scenario run end to end, the only module joining [`gear`] and
//!    [`motor`] (the coupled system), its record analysed by [`analysis`]; campaigns of
//!    scenarios with the paper's published values beside them ([`paper_values`]).
//! 4. [`plot`]: SVG figures of reports, trends, mesh stiffness and series.
//! 5. The service, async: [`jobs`] (each job kind as a function of its input, on
//!    [`analysis`] and [`scenario`], its result finished into the store), [`store`] (the
//!    job queue and records behind one backend trait, implemented on SQLite), [`queue`]
//!    (workers, leases), [`data_dir`] (the files beside the store), [`metrics`], [`api`]
//!    (axum routes), and [`serve`] (the `serve` command that assembles them). The other
//!    commands of the binary call layers 1-4 directly (`frequencies` and `mesh-stiffness`
//!    the physics, `analyze` the analysis, `simulate` and `campaign` the scenarios, their
//!    `--plot` options the figures).
//!
//! Utilities any layer may use, knowing nothing of their callers: [`progress`] (the progress
//! and cancellation trait a long computation polls, so the gear integrator may use it) and
//! [`field_error`] (the one error of invalid input, a member's path and the reason, built up
//! as it passes outward: the gear's `x_ring` is the scenario's `gear.x_ring` and the API's
//! 422 `field`; with the range checks every layer shares).
//!
//! # Finding an equation of the paper
//! `docs/equations.md` maps every numbered equation to its file and function; the module
//! docs of [`gear`], [`motor`] and [`diagnostics`] name theirs.

pub mod analysis;
pub mod api;
pub mod data_dir;
pub mod diagnostics;
pub mod field_error;
pub mod gear;
pub mod ingest;
pub mod jobs;
pub mod metrics;
pub mod motor;
pub mod paper_values;
pub mod plot;
pub mod progress;
pub mod queue;
pub mod scenario;
pub mod serve;
pub mod store;
