//! The run records of DynoFluxBench and the few helpers that every reader
//! and writer of them needs. It is the one definition of the schema
//! `dynoflux-run/1` (docs/records.md): the harness (`dynoflux-bench`) writes
//! these types and the report (`dynoflux-report`) reads them, so the two can
//! never disagree on a field.
//!
//! Module map:
//! - [`record`]: [`RunRecord`] = the fixed part of a run ([`RunSpec`]), what
//!   it measured ([`RunResult`]), where it ran ([`Provenance`]) and its
//!   trajectory file; the rules every record satisfies ([`RunRecord::validate`])
//!   and the JSON line form.
//! - [`stats`]: the Wilson score interval of a success rate and quantiles by
//!   linear interpolation (type 7), the numbers both the terminal summary and
//!   the report show.
//! - [`fnv`]: the FNV-1a 64 hashes of scenario files, run ids and primitive
//!   bodies.
//! - [`atomic`]: writing a file through a temporary file and a rename.
//!
//! Invariant: no dependency on another crate of the workspace and nothing
//! heavy (serde, serde_json, thiserror), so that every crate may use it.
//! Units: seconds for every time and cost (a cost is a trajectory duration).

pub mod atomic;
pub mod fnv;
pub mod record;
pub mod stats;

pub use atomic::write_atomic;
pub use record::{
    Machine, Provenance, RecordRuleError, RunOutcome, RunRecord, RunResult, RunSpec, RunStats, SCHEMA, TagValue,
    run_id, trajectory_file,
};
pub use stats::{Spread, Z_95, quantile, quantile_sorted, wilson_interval};
