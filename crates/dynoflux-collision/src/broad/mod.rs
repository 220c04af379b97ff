//! Broad phase: which obstacles can touch a query at all.
//!
//! Static obstacles live in a bounding-volume hierarchy built once
//! (`bvh.rs`); moving obstacles are tested by their conservative boxes over
//! the query's time (`Obstacle::swept_aabb`, `Obstacle::all_time_aabb`).
//! Every test here is conservative: the broad phase may keep an obstacle that
//! cannot touch the query, never the reverse.

pub(crate) mod bvh;
