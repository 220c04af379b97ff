//! Planners by name, for the command line, the profiles and the harness.
//!
//! The registry is one table: a planner is registered by one line in
//! [`PLANNERS`], and its name is its strategy's [`Strategy::NAME`].

use crate::algorithms::ist_db_rrt::IstDbRrt;
use crate::algorithms::kist::Kist;
use crate::algorithms::naive_db_rrt::NaiveDbRrt;
use crate::algorithms::st_db_rrt::StDbRrt;
use crate::algorithms::st_gbrrt::StGbrrt;
use crate::planner::Planner;
use crate::strategy::{Strategy, StrategyPlanner};

/// A planner name that is not registered.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown planner `{0}` (known: {known})", known = planner_names().join(", "))]
pub struct UnknownPlanner(pub String);

/// One registered planner: its name and how to make it with its defaults.
struct Entry {
    name: &'static str,
    make: fn() -> Box<dyn Planner>,
}

const fn entry<S: Strategy + 'static>() -> Entry {
    fn make<S: Strategy + 'static>() -> Box<dyn Planner> {
        Box::new(StrategyPlanner::<S>::default())
    }
    Entry { name: S::NAME, make: make::<S> }
}

/// The registered planners: the paper's four in its order, then ours.
const PLANNERS: &[Entry] =
    &[entry::<NaiveDbRrt>(), entry::<StDbRrt>(), entry::<StGbrrt>(), entry::<Kist>(), entry::<IstDbRrt>()];

/// The names of [`PLANNERS`].
const NAMES: [&str; PLANNERS.len()] = {
    let mut names = [""; PLANNERS.len()];
    let mut i = 0;
    while i < PLANNERS.len() {
        names[i] = PLANNERS[i].name;
        i += 1;
    }
    names
};

/// The registered planner names, in the paper's order.
pub fn planner_names() -> &'static [&'static str] {
    &NAMES
}

/// A planner with its default parameters.
pub fn make_planner(name: &str) -> Result<Box<dyn Planner>, UnknownPlanner> {
    PLANNERS.iter().find(|e| e.name == name).map(|e| (e.make)()).ok_or_else(|| UnknownPlanner(name.to_owned()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_registered_planner_has_consistent_declarations() {
        for &name in planner_names() {
            let planner = make_planner(name).unwrap();
            assert_eq!(planner.name(), name);
            let values = planner.params();
            assert_eq!(values.planner(), name);
            for (spec, (n, v)) in values.specs().iter().zip(values.iter()) {
                assert_eq!(spec.name, n);
                assert!(!spec.doc.is_empty() && !spec.unit.is_empty(), "{name}: `{n}` needs a doc and a unit");
                assert_eq!(spec.check(v), Ok(v), "{name}: the default of `{n}` is outside its range or not integral");
            }
        }
        assert!(make_planner("st-db-rr").is_err());
    }
}
