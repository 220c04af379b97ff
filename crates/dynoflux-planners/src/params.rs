//! Typed planner parameters, declared once.
//!
//! A planner's parameters are a plain struct of typed fields (`f64`,
//! `usize`, ...) declared with [`parameters!`](crate::parameters): each field
//! names its [`ParamSpec`] (unit, default and range; the parameters several
//! planners share are the constants of this module) and its doc comment,
//! and the macro derives the struct's `Default`, its [`Parameters`] impl and
//! the `ParamSpec` table from that one declaration. The algorithms read the
//! typed fields; the string names exist only at the boundary, where
//! profiles, sweeps and the command line set values by name
//! (`Planner::set_param`: unknown names and out-of-range values are
//! [`ParamError`]s) and records list them ([`ParamValues`]).

use std::fmt;

/// One declared parameter of a planner.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamSpec {
    /// Name as used in sweep files and records (`"delta"`): the field's name.
    pub name: &'static str,
    /// Unit (`"model distance"`, `"s"`, `"1"` for dimensionless).
    pub unit: &'static str,
    /// Default value.
    pub default: f64,
    /// Smallest accepted value.
    pub min: f64,
    /// Largest accepted value.
    pub max: f64,
    /// Whether only integer values are meaningful (the field has an integer type).
    pub integer: bool,
    /// One sentence on what it does: the field's doc comment.
    pub doc: &'static str,
}

impl ParamSpec {
    /// A spec with `unit`, `default` and the accepted range `[min, max]`;
    /// [`ParamSpec::declare`] (called by `parameters!`) fills in the rest.
    pub const fn new(unit: &'static str, default: f64, min: f64, max: f64) -> Self {
        Self { name: "", unit, default, min, max, integer: false, doc: "" }
    }

    /// The same spec with another default (a planner whose default differs
    /// from the shared one).
    pub const fn with_default(mut self, default: f64) -> Self {
        self.default = default;
        self
    }

    /// The spec of a field: its name, whether its type is an integer, and
    /// its doc comment (surrounding white space removed).
    pub const fn declare(mut self, name: &'static str, integer: bool, doc: &'static str) -> Self {
        self.name = name;
        self.integer = integer;
        self.doc = doc.trim_ascii();
        self
    }

    /// The value to store for `value`: rounded for integer parameters, or
    /// an error when it is not finite or outside `[min, max]`.
    pub fn check(&self, value: f64) -> Result<f64, ParamError> {
        if !value.is_finite() || value < self.min || value > self.max {
            return Err(ParamError::OutOfRange { name: self.name, value, min: self.min, max: self.max });
        }
        Ok(if self.integer { value.round() } else { value })
    }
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

/// A field type a parameter can have: its conversion from and to the
/// numbers of sweep files and records.
pub trait ParamKind: Copy {
    /// Whether the type holds integers (values are rounded before [`ParamKind::from_value`]).
    const INTEGER: bool;
    /// The field value of a checked number.
    fn from_value(value: f64) -> Self;
    /// The field value as a number.
    fn to_value(self) -> f64;
}

impl ParamKind for f64 {
    const INTEGER: bool = false;
    fn from_value(value: f64) -> Self {
        value
    }
    fn to_value(self) -> f64 {
        self
    }
}

macro_rules! integer_kinds {
    ($($t:ty),*) => {$(
        impl ParamKind for $t {
            const INTEGER: bool = true;
            fn from_value(value: f64) -> Self {
                value as $t
            }
            fn to_value(self) -> f64 {
                self as f64
            }
        }
    )*};
}

integer_kinds!(u16, u32, u64, usize);

/// A planner's typed parameter struct. Implemented by
/// [`parameters!`](crate::parameters); the algorithms read the fields.
pub trait Parameters: Copy + Default + fmt::Debug + PartialEq + Send + Sync + 'static {
    /// The declarations, in field order.
    const SPECS: &'static [ParamSpec];

    /// The field values as numbers, in the order of [`Parameters::SPECS`].
    fn values(&self) -> Vec<f64>;

    /// Stores `value` in the field called `name`; false if there is none.
    /// The value is stored as given: range checks are the caller's
    /// ([`set_by_name`] does them).
    fn store(&mut self, name: &str, value: f64) -> bool;
}

/// Declares a planner's parameter struct: every field with its doc comment,
/// its type and its [`ParamSpec`] (unit, default, range), optionally led by
/// `#[group]` fields whose types are parameter structs themselves (their
/// parameters are flattened into this one's, under their own names, and
/// their defaults may be overridden). Derives `Clone`, `Copy`, `Debug`,
/// `PartialEq`, `Default` (the specs' defaults; also the const `DEFAULT`)
/// and [`Parameters`] (the spec table: field name = parameter name, integer
/// types mark integer parameters, the doc comment is the spec's doc, the
/// default is the struct's). Field types are `f64`, `u16`, `u32`, `u64` or
/// `usize`.
///
/// ```
/// use dynoflux_planners::params::{DELTA, ParamSpec, Parameters, SpaceTimeParams};
/// dynoflux_planners::parameters! {
///     /// The parameters of a planner that only walks.
///     pub struct WalkParams {
///         #[group]
///         /// Sampling in space-time, with a batch of 300.
///         space_time: SpaceTimeParams = SpaceTimeParams { batch: 300, ..SpaceTimeParams::DEFAULT },
///         /// Discontinuity bound of a jump.
///         delta: f64 = DELTA,
///         /// Steps per walk.
///         steps: usize = ParamSpec::new("steps", 10.0, 1.0, 100.0),
///     }
/// }
/// let p = WalkParams::default();
/// assert_eq!((p.space_time.batch, p.delta, p.steps), (300, 0.3, 10));
/// let steps = WalkParams::SPECS.iter().find(|s| s.name == "steps").unwrap();
/// assert!(steps.integer);
/// assert_eq!(steps.doc, "Steps per walk.");
/// let batch = WalkParams::SPECS.iter().find(|s| s.name == "batch").unwrap();
/// assert_eq!(batch.default, 300.0);
/// ```
#[macro_export]
macro_rules! parameters {
    (
        $(#[$attr:meta])*
        $vis:vis struct $name:ident {
            $(
                #[group]
                $(#[doc = $gdoc:literal])+
                $group:ident : $gty:ty = $gdefault:expr,
            )*
            $(
                $(#[doc = $doc:literal])+
                $field:ident : $ty:ty = $spec:expr
            ),+ $(,)?
        }
    ) => {
        $(#[$attr])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        $vis struct $name {
            $(
                $(#[doc = $gdoc])+
                pub $group: $gty,
            )*
            $(
                $(#[doc = $doc])+
                pub $field: $ty,
            )+
        }

        impl $name {
            /// The defaults.
            pub const DEFAULT: Self = Self {
                $( $group: $gdefault, )*
                $( $field: ($spec).default as $ty, )+
            };

            /// How many parameters the struct declares (a group's included).
            pub const LEN: usize = 0 $( + <$gty>::LEN )* $( + { let _ = stringify!($field); 1 } )+;

            /// The spec table with the defaults taken from `defaults`.
            #[allow(unused_assignments, clippy::unnecessary_cast)]
            pub const fn specs_with(defaults: &Self) -> [$crate::params::ParamSpec; Self::LEN] {
                let mut out = [$crate::params::ParamSpec::new("", 0.0, 0.0, 0.0); Self::LEN];
                let mut i = 0;
                $(
                    let group = <$gty>::specs_with(&defaults.$group);
                    let mut j = 0;
                    while j < group.len() {
                        out[i] = group[j];
                        i += 1;
                        j += 1;
                    }
                )*
                $(
                    out[i] = ($spec)
                        .declare(stringify!($field), <$ty as $crate::params::ParamKind>::INTEGER, concat!($($doc),+))
                        .with_default(defaults.$field as f64);
                    i += 1;
                )+
                out
            }
        }

        impl ::core::default::Default for $name {
            fn default() -> Self {
                Self::DEFAULT
            }
        }

        impl $crate::params::Parameters for $name {
            const SPECS: &'static [$crate::params::ParamSpec] = &Self::specs_with(&Self::DEFAULT);

            fn values(&self) -> ::std::vec::Vec<f64> {
                let mut values = ::std::vec::Vec::with_capacity(Self::LEN);
                $( values.extend($crate::params::Parameters::values(&self.$group)); )*
                $( values.push(<$ty as $crate::params::ParamKind>::to_value(self.$field)); )+
                values
            }

            fn store(&mut self, name: &str, value: f64) -> bool {
                match name {
                    $( stringify!($field) => self.$field = <$ty as $crate::params::ParamKind>::from_value(value), )+
                    _ => return $( $crate::params::Parameters::store(&mut self.$group, name, value) || )* false,
                }
                true
            }
        }
    };
}

/// Sets the parameter `name` of `params` (of planner `planner`) to `value`
/// after checking the name and the range.
pub fn set_by_name<P: Parameters>(
    planner: &'static str,
    params: &mut P,
    name: &str,
    value: f64,
) -> Result<(), ParamError> {
    let Some(spec) = P::SPECS.iter().find(|s| s.name == name) else {
        return Err(ParamError::Unknown {
            planner,
            name: name.to_owned(),
            known: P::SPECS.iter().map(|s| s.name).collect::<Vec<_>>().join(", "),
        });
    };
    let stored = params.store(name, spec.check(value)?);
    debug_assert!(stored, "SPECS and the fields disagree on `{name}`");
    Ok(())
}

/// Checks every field of `params` against its declared range (for typed
/// parameters built in code).
pub fn validate<P: Parameters>(params: &P) -> Result<(), ParamError> {
    for (spec, value) in P::SPECS.iter().zip(params.values()) {
        spec.check(value)?;
    }
    Ok(())
}

/// The parameter values of one planner, by name: a read-only snapshot for
/// records, sweeps and printing.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamValues {
    specs: &'static [ParamSpec],
    values: Vec<f64>,
    planner: &'static str,
}

impl ParamValues {
    /// The values of `params`, a parameter struct of planner `planner`.
    pub fn of<P: Parameters>(planner: &'static str, params: &P) -> Self {
        Self { specs: P::SPECS, values: params.values(), planner }
    }

    /// The planner's name.
    pub fn planner(&self) -> &'static str {
        self.planner
    }

    /// The value of parameter `name`, if the planner declares it.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.specs.iter().position(|s| s.name == name).map(|i| self.values[i])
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

// The parameters several planners declare, with their unit, default and
// range. Their docs are the declaring fields' (what the value does differs
// a little between planners).

/// Discontinuity bound delta of a primitive jump, in the model distance `d_Q`.
pub const DELTA: ParamSpec = ParamSpec::new("model distance", 0.3, 0.01, 5.0);

/// Primitives tried per node in one expansion.
pub const MAX_TRIES: ParamSpec = ParamSpec::new("primitives", 16.0, 1.0, 1e5);

/// A probability (default 0: give the planner's with [`ParamSpec::with_default`]).
pub const PROBABILITY: ParamSpec = ParamSpec::new("1", 0.0, 0.0, 1.0);

/// The probability of a goal-biased expansion (Db-RRT's goal bias, 0.1).
pub const GOAL_BIAS: ParamSpec = PROBABILITY.with_default(0.1);

/// Weight lambda of time in the space-time pseudometric.
pub const LAMBDA: ParamSpec = ParamSpec::new("1", 0.2, 0.0, 0.99);

/// Samples per goal-region batch b (the paper's 1200).
pub const BATCH: ParamSpec = ParamSpec::new("samples", 1200.0, 1.0, 1e7);

/// Growth factor f of the time window's upper bound per batch (the paper's 1.7).
pub const RANGE_FACTOR: ParamSpec = ParamSpec::new("1", 1.7, 1.01, 10.0);

/// Goal roots added per window (at the start and per growth).
pub const GOAL_ROOTS: ParamSpec = ParamSpec::new("roots", 4.0, 1.0, 1e3);

/// Latest arrival time searched \[s\].
pub const HORIZON: ParamSpec = ParamSpec::new("s", 300.0, 1.0, 1e6);

/// Longest random action in seconds; 0 = the robot's default.
pub const ROLLOUT_T_MAX: ParamSpec = ParamSpec::new("s", 0.0, 0.0, 100.0);

/// Most expansions of one Connect.
pub const CONNECT_STEPS: ParamSpec = ParamSpec::new("expansions", 30.0, 1.0, 1e4);

/// DDP iterations per repair.
pub const DDP_MAX_ITER: ParamSpec = ParamSpec::new("iterations", 50.0, 1.0, 1000.0);

/// Weight w of a cost-to-goal heuristic.
pub const HEURISTIC_WEIGHT: ParamSpec = ParamSpec::new("1", 1.0, 0.0, 100.0);

crate::parameters! {
    /// The parameters of expansion with delta-discontinuity-bounded
    /// primitives shared by all the planners.
    pub struct PrimitiveParams {
        /// Discontinuity bound delta of a primitive jump (and the lookup radius of PROP).
        delta: f64 = DELTA,
        /// Primitives tried per node in one expansion.
        max_tries: usize = MAX_TRIES,
    }
}

crate::parameters! {
    /// The parameters of conditional space-time sampling (ST-RRT*) shared
    /// by the space-time planners: the pseudometric's time weight and the
    /// time window that grows batch by batch, with its goal roots.
    pub struct SpaceTimeParams {
        /// Weight of time in the space-time pseudometric.
        lambda: f64 = LAMBDA,
        /// Samples per goal-region batch b.
        batch: u64 = BATCH,
        /// Growth factor f of the time upper bound per batch.
        range_factor: f64 = RANGE_FACTOR,
        /// Goal roots added per window (at start and per growth).
        goal_roots: usize = GOAL_ROOTS,
        /// Latest arrival time searched: the goal window stops growing there (5 times the longest best cost of
        /// the suite); it also bounds the length of every guess a planner repairs.
        horizon: f64 = HORIZON,
    }
}

/// `value`, or `robot_default()` when it is 0: the convention of the
/// parameters whose default depends on the robot (`r_max`, `rollout_t_max`).
pub(crate) fn or_robot_default(value: f64, robot_default: impl FnOnce() -> f64) -> f64 {
    if value > 0.0 { value } else { robot_default() }
}

#[cfg(test)]
mod tests {
    use super::*;

    crate::parameters! {
        /// Two parameters for the tests.
        struct TwoParams {
            #[group]
            /// A group.
            primitives: PrimitiveParams = PrimitiveParams::DEFAULT,
            #[group]
            /// A group with another default.
            space_time: SpaceTimeParams = SpaceTimeParams { goal_roots: 2, ..SpaceTimeParams::DEFAULT },
            /// A length.
            length: f64 = ParamSpec::new("m", 0.5, 0.0, 1.0),
            /// A count over
            /// two doc lines.
            tries: u32 = MAX_TRIES.with_default(3.0),
        }
    }

    #[test]
    fn names_are_checked_and_integers_rounded() {
        let mut p = TwoParams::default();
        assert_eq!((p.primitives.delta, p.length, p.tries, p.space_time.goal_roots), (0.3, 0.5, 3, 2));
        let names: Vec<_> = TwoParams::SPECS.iter().map(|s| s.name).collect();
        let all = ["delta", "max_tries", "lambda", "batch", "range_factor", "goal_roots", "horizon", "length", "tries"];
        assert_eq!(names, all);
        assert_eq!(TwoParams::SPECS[8].doc, "A count over two doc lines.");
        assert_eq!((TwoParams::SPECS[5].default, TwoParams::SPECS[5].integer), (2.0, true));
        set_by_name("two", &mut p, "goal_roots", 5.0).unwrap();
        assert_eq!(p.space_time.goal_roots, 5);
        set_by_name("two", &mut p, "tries", 7.4).unwrap();
        assert_eq!(p.tries, 7);
        let e = set_by_name("two", &mut p, "detla", 0.2).unwrap_err();
        assert_eq!(
            e.to_string(),
            "planner `two` has no parameter `detla` (known: delta, max_tries, lambda, batch, range_factor, goal_roots, \
             horizon, length, tries)"
        );
        let e = set_by_name("two", &mut p, "delta", 9.0).unwrap_err();
        assert!(matches!(e, ParamError::OutOfRange { name: "delta", .. }), "{e}");
        assert!(set_by_name("two", &mut p, "length", f64::NAN).is_err());
        assert_eq!((p.primitives.delta, p.length), (0.3, 0.5), "a refused value changes nothing");
        set_by_name("two", &mut p, "delta", 0.2).unwrap();
        assert_eq!(p.primitives.delta, 0.2);
        assert!(validate(&p).is_ok());
        assert!(validate(&TwoParams { length: -1.0, ..p }).is_err());
        let values = ParamValues::of("two", &p);
        assert_eq!(
            values.to_string(),
            "delta=0.2 max_tries=16 lambda=0.2 batch=1200 range_factor=1.7 goal_roots=5 horizon=300 length=0.5 tries=7"
        );
        assert_eq!(values.get("tries"), Some(7.0));
        assert_eq!(values.get("nothing"), None);
    }
}
