//! Declared, typed planner parameters with ranges and defaults, so that a
//! sweep can be generated from them and every run record can name them.

use std::fmt;

/// One declared parameter of a planner.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamSpec {
    /// Name as used in sweep files and records (`"delta"`).
    pub name: &'static str,
    /// Unit (`"model distance"`, `"s"`, `"1"` for dimensionless).
    pub unit: &'static str,
    /// Default value.
    pub default: f64,
    /// Smallest accepted value.
    pub min: f64,
    /// Largest accepted value.
    pub max: f64,
    /// Whether only integer values are meaningful.
    pub integer: bool,
    /// One sentence on what it does.
    pub doc: &'static str,
}

/// A parameter set that was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// The planner has no parameter of that name.
    #[error("planner `{planner}` has no parameter `{name}` (known: {known})")]
    Unknown {
        /// The planner's name.
        planner: &'static str,
        /// The name asked for.
        name: String,
        /// The planner's parameter names, comma-separated.
        known: String,
    },
    /// The value is outside the declared range or not finite.
    #[error("parameter `{name}` = {value} is outside [{min}, {max}]")]
    OutOfRange {
        /// Parameter name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// Lower end of the range.
        min: f64,
        /// Upper end of the range.
        max: f64,
    },
}

/// Values for declared parameters, in declaration order.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamValues {
    specs: &'static [ParamSpec],
    values: Vec<f64>,
    planner: &'static str,
}

impl ParamValues {
    /// The defaults of `specs`.
    pub fn defaults(planner: &'static str, specs: &'static [ParamSpec]) -> Self {
        Self { specs, values: specs.iter().map(|s| s.default).collect(), planner }
    }

    /// Sets one value, checking name and range.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        let Some(i) = self.specs.iter().position(|s| s.name == name) else {
            return Err(ParamError::Unknown {
                planner: self.planner,
                name: name.to_owned(),
                known: self.specs.iter().map(|s| s.name).collect::<Vec<_>>().join(", "),
            });
        };
        let s = &self.specs[i];
        if !value.is_finite() || value < s.min || value > s.max {
            return Err(ParamError::OutOfRange { name: s.name, value, min: s.min, max: s.max });
        }
        self.values[i] = if s.integer { value.round() } else { value };
        Ok(())
    }

    /// The value of a declared parameter.
    ///
    /// # Panics
    /// If `name` is not declared: that is a programming error in the planner.
    pub fn get(&self, name: &str) -> f64 {
        let i = self.specs.iter().position(|s| s.name == name).unwrap_or_else(|| panic!("undeclared parameter {name}"));
        self.values[i]
    }

    /// The value of `name`, or `robot_default` when it is 0 (the convention of
    /// the parameters whose default depends on the robot, such as `r_max`
    /// and `rollout_t_max`).
    pub fn get_or_robot_default(&self, name: &str, robot_default: impl FnOnce() -> f64) -> f64 {
        match self.get(name) {
            v if v > 0.0 => v,
            _ => robot_default(),
        }
    }

    /// `(name, value)` pairs in declaration order.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, f64)> + '_ {
        self.specs.iter().zip(&self.values).map(|(s, &v)| (s.name, v))
    }

    /// The declarations.
    pub fn specs(&self) -> &'static [ParamSpec] {
        self.specs
    }
}

impl fmt::Display for ParamValues {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = self.iter().map(|(n, v)| format!("{n}={v}")).collect();
        f.write_str(&parts.join(" "))
    }
}

// Parameters several planners declare with the same meaning, default and range.

/// `lambda`, shared by the planners that declare it.
pub(crate) const LAMBDA: ParamSpec = ParamSpec {
    name: "lambda",
    unit: "1",
    default: 0.2,
    min: 0.0,
    max: 0.99,
    integer: false,
    doc: "weight of time in the space-time pseudometric",
};

/// `batch`, shared by the planners that declare it.
pub(crate) const BATCH: ParamSpec = ParamSpec {
    name: "batch",
    unit: "samples",
    default: 1200.0,
    min: 1.0,
    max: 1e7,
    integer: true,
    doc: "samples per goal-region batch b",
};

/// `range_factor`, shared by the planners that declare it.
pub(crate) const RANGE_FACTOR: ParamSpec = ParamSpec {
    name: "range_factor",
    unit: "1",
    default: 1.7,
    min: 1.01,
    max: 10.0,
    integer: false,
    doc: "growth factor f of the time upper bound per batch",
};

/// `goal_roots`, shared by the planners that declare it.
pub(crate) const GOAL_ROOTS: ParamSpec = ParamSpec {
    name: "goal_roots",
    unit: "roots",
    default: 4.0,
    min: 1.0,
    max: 1e3,
    integer: true,
    doc: "goal roots added per window (at start and per growth)",
};

/// `rollout_t_max`, shared by the planners that declare it.
pub(crate) const ROLLOUT_T_MAX: ParamSpec = ParamSpec {
    name: "rollout_t_max",
    unit: "s",
    default: 0.0,
    min: 0.0,
    max: 100.0,
    integer: false,
    doc: "longest random action; 0 = the robot's default (2 s, rotor 0.3 s)",
};

/// `connect_steps`, shared by the planners that declare it.
pub(crate) const CONNECT_STEPS: ParamSpec = ParamSpec {
    name: "connect_steps",
    unit: "expansions",
    default: 30.0,
    min: 1.0,
    max: 1e4,
    integer: true,
    doc: "most expansions of one Connect",
};

/// `ddp_max_iter`, shared by the planners that declare it.
pub(crate) const DDP_MAX_ITER: ParamSpec = ParamSpec {
    name: "ddp_max_iter",
    unit: "iterations",
    default: 50.0,
    min: 1.0,
    max: 1000.0,
    integer: true,
    doc: "DDP iterations per repair",
};

/// Latest arrival time searched (all planners with a goal window).
pub(crate) const HORIZON: ParamSpec = ParamSpec {
    name: "horizon",
    unit: "s",
    default: 300.0,
    min: 1.0,
    max: 1e6,
    integer: false,
    doc: "latest arrival time searched: the goal window stops growing there (5 times the longest best cost \
          of the suite); it also bounds the length of every DDP guess",
};
