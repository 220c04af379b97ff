//! Exact lookup of the primitives applicable at a state.
//!
//! A primitive applies at `x` when the discontinuity of the jump is at most
//! `delta`: with `anchor` its first state (forward) or last state (reverse,
//! `k_dt = n * dt`), the applied anchor is `shift_state(anchor, offset_to(x,
//! anchor, k_dt), k_dt)` and the discontinuity is `d_Q(x, applied anchor)`.
//! The invariant components (position; the rotor's linear velocity) are
//! shifted onto `x`, so only the others count.
//!
//! The k-d tree (kiddo, Euclidean) holds an embedding of the non-invariant
//! components whose Euclidean distance never exceeds that discontinuity:
//! a real component `v` with weight `w` becomes `w v`, an angle `a` becomes
//! `(w cos a, w sin a)` (the chord `2 w sin(|da| / 2)` is at most `w |da|`),
//! and a Euclidean norm is at most the sum of its terms. A radius query
//! (`delta` plus a rounding margin) therefore returns a superset, which the
//! exact filter reduces to the answer. The weights are read off the model's
//! `distance` along each component; this relies on `d_Q` being a weighted sum
//! of per-component terms on the non-invariant components, which holds for
//! the four robots (the brute-force tests check it).

use dynoflux_dynamics::{Dynamics, MAX_NX, angle};
use kiddo::{ImmutableKdTree, SquaredEuclidean};

use crate::error::PrimitiveError;
use crate::set::PrimitiveSet;

/// Which end of a primitive is matched to the query state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// Match the first state (forward trees).
    Forward,
    /// Match the last state (reverse trees: the primitive ends at the node).
    Reverse,
}

/// Most k-d tree dimensions the embedding may need.
pub const MAX_EMBED_DIMS: usize = 8;

/// An index over the first (forward) or last (reverse) states of a set's
/// primitives, answering "which primitives apply at `x` within `delta`"
/// exactly. Indices refer to `set.primitives`.
pub struct PrimitiveIndex<'m> {
    model: &'m dyn Dynamics,
    direction: Direction,
    anchors: Vec<f64>,
    k_dts: Vec<f64>,
    parts: Vec<Part>,
    /// The anchors' non-invariant components, `parts.len()` per primitive.
    part_values: Vec<f64>,
    tree: Tree,
}

#[derive(Clone, Copy, Debug)]
enum Part {
    Real { index: usize, weight: f64 },
    Angle { index: usize, weight: f64 },
}

macro_rules! trees {
    ($($v:ident = $k:literal),*) => {
        enum Tree {
            /// No primitives, or no non-invariant component: every primitive is a candidate.
            All,
            $($v(ImmutableKdTree<f64, $k>),)*
        }

        fn build_tree(points: &[[f64; MAX_EMBED_DIMS]], dims: usize) -> Result<Tree, PrimitiveError> {
            if points.is_empty() || dims == 0 {
                return Ok(Tree::All);
            }
            match dims {
                $($k => {
                    let pts: Vec<[f64; $k]> = points.iter().map(|p| {
                        let mut q = [0.0; $k];
                        q.copy_from_slice(&p[..$k]);
                        q
                    }).collect();
                    ImmutableKdTree::new_from_slice(&pts)
                        .map(Tree::$v)
                        .map_err(|e| PrimitiveError::Tree(format!("{e:?}")))
                })*
                _ => Err(PrimitiveError::Tree(format!("unsupported embedding dimension {dims}"))),
            }
        }

        impl Tree {
            /// Calls `f` with every item within `sqrt(r2)` of `q` (all items for `All`).
            fn visit(&self, q: &[f64; MAX_EMBED_DIMS], r2: f64, n: usize, mut f: impl FnMut(u32)) {
                match self {
                    Tree::All => (0..n as u32).for_each(f),
                    $(Tree::$v(t) => {
                        let mut p = [0.0; $k];
                        p.copy_from_slice(&q[..$k]);
                        t.query(&p).within::<SquaredEuclidean<f64>>(r2).unsorted().visit(|r| f(r.item));
                    })*
                }
            }
        }
    };
}

trees!(K1 = 1, K2 = 2, K3 = 3, K4 = 4, K5 = 5, K6 = 6, K7 = 7, K8 = 8);

impl<'m> PrimitiveIndex<'m> {
    /// Indexes the first states of `set`'s primitives.
    pub fn forward(set: &PrimitiveSet, model: &'m dyn Dynamics) -> Result<Self, PrimitiveError> {
        Self::build(set, model, Direction::Forward)
    }

    /// Indexes the last states of `set`'s primitives (reversed primitives for
    /// reverse trees; applying one at `x` places its last state at `x`).
    pub fn reverse(set: &PrimitiveSet, model: &'m dyn Dynamics) -> Result<Self, PrimitiveError> {
        Self::build(set, model, Direction::Reverse)
    }

    /// Indexes `set` in the given direction.
    pub fn build(set: &PrimitiveSet, model: &'m dyn Dynamics, direction: Direction) -> Result<Self, PrimitiveError> {
        let nx = model.nx();
        if set.header.model_id != model.id() {
            return Err(PrimitiveError::BadParameters(format!(
                "set is for `{}`, model is `{}`",
                set.header.model_id,
                model.id()
            )));
        }
        if nx > MAX_NX {
            return Err(PrimitiveError::BadParameters(format!("nx = {nx} exceeds {MAX_NX}")));
        }
        let parts = embedding_parts(model);
        let dims: usize = parts.iter().map(|p| if matches!(p, Part::Angle { .. }) { 2 } else { 1 }).sum();
        if dims > MAX_EMBED_DIMS {
            return Err(PrimitiveError::EmbeddingTooLarge {
                model_id: model.id().to_owned(),
                dims,
                max: MAX_EMBED_DIMS,
            });
        }
        let mut anchors = Vec::with_capacity(set.len() * nx);
        let mut k_dts = Vec::with_capacity(set.len());
        let mut points = Vec::with_capacity(set.len());
        let mut part_values = Vec::with_capacity(set.len() * parts.len());
        for p in &set.primitives {
            let (anchor, k_dt) = match direction {
                Direction::Forward => (p.first(), 0.0),
                Direction::Reverse => (p.last(), p.n_steps() as f64 * model.dt()),
            };
            anchors.extend_from_slice(anchor);
            k_dts.push(k_dt);
            points.push(embed(&parts, anchor));
            part_values.extend(parts.iter().map(|part| anchor[part.index()]));
        }
        let tree = build_tree(&points, dims)?;
        Ok(Self { model, direction, anchors, k_dts, parts, part_values, tree })
    }

    /// Number of indexed primitives.
    pub fn len(&self) -> usize {
        self.k_dts.len()
    }

    /// Whether no primitive is indexed.
    pub fn is_empty(&self) -> bool {
        self.k_dts.is_empty()
    }

    /// The direction of this index.
    pub fn direction(&self) -> Direction {
        self.direction
    }

    /// The discontinuity `d_Q(x, applied anchor)` of applying primitive `i`
    /// at `x` (see the module docs); the quantity `query` compares with `delta`.
    pub fn discontinuity(&self, i: usize, x: &[f64]) -> f64 {
        let nx = self.model.nx();
        let mut buf = [0.0; MAX_NX];
        let a = &mut buf[..nx];
        a.copy_from_slice(&self.anchors[i * nx..(i + 1) * nx]);
        let k_dt = self.k_dts[i];
        let off = self.model.offset_to(x, a, k_dt);
        self.model.shift_state(a, &off, k_dt);
        self.model.distance(x, a)
    }

    /// Clears `out` and fills it with the indices, ascending, of every
    /// primitive whose discontinuity at `x` is at most `delta` (in d_Q units).
    ///
    /// Each k-d tree candidate is first measured with the weighted sum over
    /// the non-invariant components (no model calls); only candidates within
    /// a rounding band of `delta` are decided by [`Self::discontinuity`], so
    /// the answer is that of the exact filter.
    pub fn query(&self, x: &[f64], delta: f64, out: &mut Vec<u32>) {
        out.clear();
        let n = self.len();
        if n == 0 || delta.is_nan() || delta < 0.0 {
            return;
        }
        // The embedding distance is at most the discontinuity; the margin
        // covers rounding in the embedding so that no candidate is lost.
        let r = delta + 1e-9 * (1.0 + delta);
        // The fast sum differs from the exact discontinuity only by rounding
        // in the shifted invariant components; the band is far wider.
        let invariant: f64 = self.model.offset_indices().iter().map(|&j| x[j].abs()).sum();
        let band = 1e-9 * (1.0 + delta + invariant);
        let q = embed(&self.parts, x);
        let np = self.parts.len();
        let mut xs = [0.0; MAX_NX];
        for (v, part) in xs.iter_mut().zip(&self.parts) {
            *v = x[part.index()];
        }
        // Hits are marked in a bitmap and read out in ascending order.
        let words = n.div_ceil(64);
        let mut stack = [0u64; 64];
        let mut heap = Vec::new();
        let bits: &mut [u64] = if words <= stack.len() {
            &mut stack[..words]
        } else {
            heap.resize(words, 0);
            &mut heap
        };
        self.tree.visit(&q, r * r, n, |i| {
            let values = &self.part_values[i as usize * np..(i as usize + 1) * np];
            let mut fast = 0.0;
            for ((part, &a), &b) in self.parts.iter().zip(values).zip(&xs[..np]) {
                fast += match *part {
                    Part::Real { weight, .. } => weight * (a - b).abs(),
                    Part::Angle { weight, .. } => weight * angle::distance(a, b),
                };
            }
            let hit = if fast <= delta - band {
                true
            } else if fast > delta + band {
                false
            } else {
                self.discontinuity(i as usize, x) <= delta
            };
            if hit {
                bits[i as usize / 64] |= 1 << (i % 64);
            }
        });
        for (w, &word) in bits.iter().enumerate() {
            let mut word = word;
            while word != 0 {
                out.push((w * 64) as u32 + word.trailing_zeros());
                word &= word - 1;
            }
        }
    }
}

impl Part {
    fn index(&self) -> usize {
        match *self {
            Part::Real { index, .. } | Part::Angle { index, .. } => index,
        }
    }
}

/// The weighted embedding parts of the non-invariant components, weights
/// probed from `distance` along each unit axis.
fn embedding_parts(model: &dyn Dynamics) -> Vec<Part> {
    let nx = model.nx();
    let zero = [0.0; MAX_NX];
    let mut parts = Vec::new();
    for index in 0..nx {
        if model.offset_indices().contains(&index) {
            continue;
        }
        let mut e = zero;
        e[index] = 1.0;
        let weight = model.distance(&zero[..nx], &e[..nx]);
        if weight > 0.0 {
            parts.push(if model.angle_indices().contains(&index) {
                Part::Angle { index, weight }
            } else {
                Part::Real { index, weight }
            });
        }
    }
    parts
}

fn embed(parts: &[Part], x: &[f64]) -> [f64; MAX_EMBED_DIMS] {
    let mut p = [0.0; MAX_EMBED_DIMS];
    let mut d = 0;
    for part in parts {
        match *part {
            Part::Real { index, weight } => {
                p[d] = weight * x[index];
                d += 1;
            }
            Part::Angle { index, weight } => {
                let (s, c) = x[index].sin_cos();
                p[d] = weight * c;
                p[d + 1] = weight * s;
                d += 2;
            }
        }
    }
    p
}
