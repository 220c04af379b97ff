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
