//! A primitive set: header, primitives in spread order, and where each came from.

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use dynoflux_dynamics::{Dynamics, RobotKind};
use serde::{Deserialize, Serialize};

use crate::error::PrimitiveError;
use crate::file;
use crate::generator::Generator;
use crate::primitive::Primitive;
use crate::spread::spread_order;

/// The file format version this build reads and writes.
pub const FORMAT_VERSION: u32 = 1;

/// File extension of primitive files.
pub const EXTENSION: &str = "dfp";

/// The self-describing part of a primitive file (stored as JSON).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// File format version ([`FORMAT_VERSION`]).
    pub format_version: u32,
    /// Model id (Dynobench's, e.g. `"unicycle1_v0"`).
    pub model_id: String,
    /// Robot name (`RobotKind::name`, e.g. `"unicycle1"`).
    pub robot: String,
    /// State dimension of the model.
    pub nx: usize,
    /// Control dimension of the model.
    pub nu: usize,
    /// Time step [s] between consecutive states.
    pub dt: f64,
    /// The generator and all its parameters.
    pub generator: Generator,
    /// Master seed; draw `i` uses its own stream `i` of a ChaCha8 generator
    /// seeded with it (`generator::draw_rng`).
    pub seed: u64,
    /// Number of primitives.
    pub count: usize,
    /// Sum of the primitives' step counts.
    pub total_steps: u64,
    /// Length of the binary body in bytes.
    pub body_bytes: u64,
    /// `fnv1a64w:` and `file::fnv1a64` of the body, 16 hex digits.
    pub content_hash: String,
}

/// Where a primitive came from: the generator's draw index and, for a draw
/// that was split into pieces, the piece index (0 otherwise). Together with
/// the header's seed and parameters this regenerates the primitive.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Origin {
    /// Draw index (random stream of the master seed).
    pub draw: u32,
    /// Piece of that draw.
    pub piece: u32,
}

/// The two generator kinds, as named on the command line and in file names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum GeneratorKind {
    /// Random piecewise-constant controls (`"random"`).
    Random,
    /// Pieces of time-optimal trajectories (`"time-optimal"`).
    TimeOptimal,
}

impl GeneratorKind {
    /// The command-line name: `"random"` or `"time-optimal"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Random => "random",
            Self::TimeOptimal => "time-optimal",
        }
    }

    /// The file-name stem: `"random"` or `"time_optimal"`.
    pub fn file_stem(self) -> &'static str {
        match self {
            Self::Random => "random",
            Self::TimeOptimal => "time_optimal",
        }
    }
}

impl fmt::Display for GeneratorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A generator name that is neither `random` nor `time-optimal`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown generator kind `{0}` (expected random or time-optimal)")]
pub struct UnknownGeneratorKind(pub String);

impl FromStr for GeneratorKind {
    type Err = UnknownGeneratorKind;
    /// Accepts `random`, `time-optimal` and `time_optimal`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "random" => Ok(Self::Random),
            "time-optimal" | "time_optimal" => Ok(Self::TimeOptimal),
            _ => Err(UnknownGeneratorKind(s.to_owned())),
        }
    }
}

/// Number of primitives in a shipped default set: 1000, or 3000 for the
/// planar rotor.
pub fn default_count(robot: RobotKind) -> usize {
    match robot {
        RobotKind::PlanarRotor => 3000,
        _ => 1000,
    }
}

/// The recorded master seed of a shipped default set.
pub fn default_seed(robot: RobotKind, kind: GeneratorKind) -> u64 {
    let r = match robot {
        RobotKind::Unicycle1 => 1,
        RobotKind::Unicycle2 => 2,
        RobotKind::CarWithTrailer => 3,
        RobotKind::PlanarRotor => 4,
    };
    let k = match kind {
        GeneratorKind::Random => 1,
        GeneratorKind::TimeOptimal => 2,
    };
    20_250_000 + 10 * r + k
}

/// `root/<robot>/<kind>_<count>.dfp`, e.g. `primitives/unicycle1/random_1000.dfp`.
pub fn set_path(root: &Path, robot: RobotKind, kind: GeneratorKind, count: usize) -> PathBuf {
    root.join(robot.name()).join(format!("{}_{count}.{EXTENSION}", kind.file_stem()))
}

/// A set of canonical primitives for one model, in spread order: for every
/// `n`, the first `n` primitives are a well-spread subset (greedy
/// farthest-point order over first and last states).
///
/// `origins[i]` says how `primitives[i]` was drawn; both vectors have
/// `header.count` entries. `save_atomic` recomputes the header's `count`,
/// `total_steps`, `body_bytes` and `content_hash` from the data.
#[derive(Clone, Debug, PartialEq)]
pub struct PrimitiveSet {
    /// The self-describing header.
    pub header: Header,
    /// The primitives, in spread order.
    pub primitives: Vec<Primitive>,
    /// The draw behind each primitive.
    pub origins: Vec<Origin>,
}

impl PrimitiveSet {
    /// Builds a set from drawn primitives (in draw order): orders them by
    /// spread and fills the header. The result does not depend on how the
    /// draws were computed (threads), only on their content and order.
    pub fn assemble(
        model: &dyn Dynamics,
        generator: Generator,
        seed: u64,
        drawn: Vec<(Origin, Primitive)>,
    ) -> Result<Self, PrimitiveError> {
        let kind = RobotKind::from_dynobench_id(model.id())
            .map_err(|_| PrimitiveError::BadParameters(format!("model `{}` is not a shipped robot", model.id())))?;
        if let Some(i) = drawn.iter().position(|(_, p)| p.nx() != model.nx() || p.nu() != model.nu()) {
            return Err(PrimitiveError::InvalidPrimitive {
                index: i,
                reason: "dimensions differ from the model".into(),
            });
        }
        let prims: Vec<&Primitive> = drawn.iter().map(|(_, p)| p).collect();
        let order = spread_order(model, &prims);
        let mut slots: Vec<Option<(Origin, Primitive)>> = drawn.into_iter().map(Some).collect();
        let (mut origins, mut primitives) = (Vec::with_capacity(order.len()), Vec::with_capacity(order.len()));
        for i in order {
            if let Some((o, p)) = slots[i].take() {
                origins.push(o);
                primitives.push(p);
            }
        }
        let header = Header {
            format_version: FORMAT_VERSION,
            model_id: model.id().to_owned(),
            robot: kind.name().to_owned(),
            nx: model.nx(),
            nu: model.nu(),
            dt: model.dt(),
            generator,
            seed,
            count: 0,
            total_steps: 0,
            body_bytes: 0,
            content_hash: String::new(),
        };
        let mut set = Self { header, primitives, origins };
        set.refresh_header();
        Ok(set)
    }

    /// Number of primitives.
    pub fn len(&self) -> usize {
        self.primitives.len()
    }

    /// Whether the set has no primitives.
    pub fn is_empty(&self) -> bool {
        self.primitives.is_empty()
    }

    /// Keeps the first `n` primitives (a well-spread subset, by the spread
    /// order) and updates the header.
    pub fn truncate(&mut self, n: usize) {
        self.primitives.truncate(n);
        self.origins.truncate(n);
        self.refresh_header();
    }

    /// Recomputes `count`, `total_steps`, `body_bytes` and `content_hash`.
    fn refresh_header(&mut self) {
        let body = file::encode_body(&self.primitives, &self.origins);
        self.header.count = self.primitives.len();
        self.header.total_steps = self.primitives.iter().map(|p| p.n_steps() as u64).sum();
        self.header.body_bytes = body.len() as u64;
        self.header.content_hash = file::content_hash_string(&body);
    }

    /// The whole file as bytes (see the `file` module for the layout).
    pub fn to_bytes(&self) -> Vec<u8> {
        file::encode(self)
    }

    /// Decodes a file held in memory; `path` only names it in errors.
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Self, PrimitiveError> {
        file::decode(bytes, path, None)
    }

    /// Writes the set to `path` atomically (temporary file, then rename),
    /// creating the folder if needed.
    pub fn save_atomic(&self, path: &Path) -> Result<(), PrimitiveError> {
        if self.primitives.len() != self.origins.len() {
            return Err(PrimitiveError::BadParameters(format!(
                "{} primitives but {} origins",
                self.primitives.len(),
                self.origins.len()
            )));
        }
        file::write_atomic(path, &self.to_bytes())
    }

    /// Loads and checks a file (any of the four models).
    pub fn load(path: &Path) -> Result<Self, PrimitiveError> {
        let bytes = std::fs::read(path).map_err(|e| PrimitiveError::Io { path: path.to_owned(), source: e })?;
        file::decode(&bytes, path, None)
    }

    /// Loads and checks a file that must hold primitives for `model`.
    pub fn load_for(path: &Path, model: &dyn Dynamics) -> Result<Self, PrimitiveError> {
        let bytes = std::fs::read(path).map_err(|e| PrimitiveError::Io { path: path.to_owned(), source: e })?;
        file::decode(&bytes, path, Some(model))
    }

    /// Checks every primitive against `model`: it replays (stored states equal
    /// a rollout of its controls within `tol`), starts canonical (invariant
    /// components exactly 0) and stays within the state bounds (hitch limit
    /// included) and the control box.
    pub fn validate(&self, model: &dyn Dynamics, tol: f64) -> Result<(), PrimitiveError> {
        if self.header.model_id != model.id() {
            return Err(PrimitiveError::BadParameters(format!(
                "set is for `{}`, model is `{}`",
                self.header.model_id,
                model.id()
            )));
        }
        for (index, p) in self.primitives.iter().enumerate() {
            let fail = |reason: String| PrimitiveError::InvalidPrimitive { index, reason };
            if p.nx() != model.nx() || p.nu() != model.nu() {
                return Err(fail("dimensions differ from the model".into()));
            }
            let e = p.replay_error(model);
            if e > tol {
                return Err(fail(format!("replay error {e:e} > {tol:e}")));
            }
            let c = p.canonical_error(model);
            if c != 0.0 {
                return Err(fail(format!("first state not canonical (invariant component {c:e})")));
            }
            let b = p.bound_violation(model);
            if b != 0.0 {
                return Err(fail(format!("bound violation {b:e}")));
            }
        }
        Ok(())
    }
}
