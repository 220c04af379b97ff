//! Planners by name, for the command line and the harness.

use crate::algorithms::kist::Kist;
use crate::algorithms::naive_db_rrt::NaiveDbRrt;
use crate::algorithms::st_db_rrt::StDbRrt;
use crate::algorithms::st_gbrrt::StGbrrt;
use crate::planner::Planner;

/// A planner name that is not registered.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown planner `{0}` (known: {known})", known = planner_names().join(", "))]
pub struct UnknownPlanner(pub String);

/// The registered planner names, in the paper's order.
pub fn planner_names() -> &'static [&'static str] {
    &["naive-db-rrt", "st-db-rrt", "st-gbrrt", "kist"]
}

/// A planner with its default parameters.
pub fn make_planner(name: &str) -> Result<Box<dyn Planner>, UnknownPlanner> {
    match name {
        "naive-db-rrt" => Ok(Box::new(NaiveDbRrt::default())),
        "st-db-rrt" => Ok(Box::new(StDbRrt::default())),
        "st-gbrrt" => Ok(Box::new(StGbrrt::default())),
        "kist" => Ok(Box::new(Kist::default())),
        _ => Err(UnknownPlanner(name.to_owned())),
    }
}
