//! The DynoFluxBench harness: experiments of scenarios x planner
//! configurations x seeds, run in worker processes, recorded as versioned
//! JSON Lines, resumable, shardable, and summarised in plain Rust.
//!
//! What goes in: an experiment file (a profile such as `profiles/quick.toml`,
//! or a sweep with a `[grid]`), the scenario files and the primitive files
//! of the repository. What comes out: `results/<experiment>/records.jsonl`
//! (schema `dynoflux-run/1`, docs/records.md), one trajectory file per
//! solved run under `results/<experiment>/trajectories/`, the summary table,
//! and on request the instances' witness files.
//!
//! Module map, in the order data flows:
//! - `profile`: [`ExperimentFile`] (TOML) and the command-line [`Overrides`].
//! - `select`, `primitive_files`, `registry`: finding scenario files by glob,
//!   choosing primitive files, making planners by name.
//! - `matrix`: [`resolve`] an experiment file into an [`Experiment`] and its
//!   [`RunPlan`]s (the records' [`RunSpec`]) in matrix order; [`Shard`].
//! - `worker`: [`execute`] one run in this process ([`WorkerRequest`] in,
//!   [`RunResult`] out).
//! - `runner`: [`run_experiment`], the parent that keeps worker processes
//!   busy, kills hung runs and appends records.
//! - `record`, `store`: [`RunRecord`] and its rules (the shared schema of
//!   the `dynoflux-records` crate, which the report reads too); reading
//!   (with repair), appending and [`merge`]-ing records files.
//! - `summary`: [`summarize`] records into the terminal table.
//! - `witness`: [`update_witnesses`] and the calibration check.
//! - `test_planners`: planners for testing the harness (`test-*`, only when
//!   enabled).
//!
//! Invariants: a run's seed index `i` gives its RNG
//! `ChaCha8Rng::seed_from_u64(i)`; a failed run keeps empty metrics (null,
//! never 0); every record on disk is complete and passes
//! [`RunRecord::validate`]. Units: seconds for times and costs.

pub mod error;
pub mod matrix;
pub mod primitive_files;
pub mod profile;
pub mod provenance;
pub mod record;
pub mod registry;
pub mod runner;
pub mod select;
pub mod store;
pub mod summary;
pub mod test_planners;
pub mod witness;
pub mod worker;

pub use error::BenchError;
pub use matrix::{Experiment, ResolveOptions, RunPlan, Shard, resolve};
pub use profile::{ExperimentFile, Overrides};
pub use record::{RunOutcome, RunRecord, RunResult, RunSpec, SCHEMA};
pub use runner::{Grace, RunnerOptions, RunnerReport, run_experiment};
pub use store::{PruneReport, ReadMode, merge, prune_trajectories, read_records};
pub use summary::{Summary, summarize};
pub use witness::update_witnesses;
pub use worker::{WorkerRequest, execute};
