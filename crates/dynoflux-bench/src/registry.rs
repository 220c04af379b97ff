//! The planners the harness can run: the planners crate's registry, plus the
//! built-in test planners when they are enabled.

use dynoflux_planners::Planner;

use crate::test_planners::{TEST_PLANNER_NAMES, TEST_PREFIX, make_test_planner};

/// A planner name that is not available.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown planner `{name}` (known: {known})")]
pub struct UnknownPlannerName {
    /// The name asked for.
    pub name: String,
    /// The available names, comma-separated.
    pub known: String,
}

/// The names available: the registry's, then the test planners' if enabled.
pub fn available(test_planners: bool) -> Vec<&'static str> {
    let mut names = dynoflux_planners::planner_names().to_vec();
    if test_planners {
        names.extend(TEST_PLANNER_NAMES);
    }
    names
}

/// The planner called `name`, with its default parameters.
pub fn make(name: &str, test_planners: bool) -> Result<Box<dyn Planner>, UnknownPlannerName> {
    if test_planners
        && name.starts_with(TEST_PREFIX)
        && let Some(p) = make_test_planner(name)
    {
        return Ok(p);
    }
    dynoflux_planners::make_planner(name)
        .map_err(|_| UnknownPlannerName { name: name.to_owned(), known: available(test_planners).join(", ") })
}
