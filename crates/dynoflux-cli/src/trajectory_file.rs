//! Reading a trajectory argument: our JSON format, or a Dynobench solution YAML.

use std::path::Path;

use anyhow::Context as _;
use dynoflux_dynamics::RobotKind;
use dynoflux_scenario::Trajectory;

/// Loads `path` as a trajectory. Files ending in `.yaml` or `.yml` are read
/// as Dynobench solutions (keys `states`, `actions`) for `robot`; every other
/// file as our JSON trajectory format.
pub(crate) fn load(path: &Path, robot: RobotKind) -> anyhow::Result<Trajectory> {
    let is_yaml = path.extension().is_some_and(|e| e == "yaml" || e == "yml");
    if is_yaml {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).with_context(|| format!("{origin}: cannot read"))?;
        Ok(Trajectory::from_dynobench_solution(&text, &origin, robot)?)
    } else {
        Ok(Trajectory::load(path)?)
    }
}
