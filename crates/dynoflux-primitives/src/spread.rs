//! Spread ordering: a greedy farthest-point order over first and last states.

use dynoflux_dynamics::Dynamics;

use crate::primitive::Primitive;

/// The distance between two primitives used for spreading:
/// `d_Q(first_a, first_b) + d_Q(last_a, last_b)`, on the stored (canonical)
/// states, so end positions count and canonical start positions do not.
pub fn primitive_distance(model: &dyn Dynamics, a: &Primitive, b: &Primitive) -> f64 {
    model.distance(a.first(), b.first()) + model.distance(a.last(), b.last())
}

/// A permutation of `0..prims.len()` in greedy farthest-point order: it starts
/// with primitive 0 (the first draw), then repeatedly takes the primitive
/// whose distance ([`primitive_distance`]) to the nearest already chosen one
/// is largest (ties: lowest index). Every prefix is therefore a well-spread
/// subset. Cost: `O(n^2)` distance evaluations.
pub fn spread_order(model: &dyn Dynamics, prims: &[&Primitive]) -> Vec<usize> {
    let n = prims.len();
    let mut order = Vec::with_capacity(n);
    if n == 0 {
        return order;
    }
    let mut nearest = vec![f64::INFINITY; n];
    let mut taken = vec![false; n];
    let mut current = 0;
    for _ in 0..n {
        order.push(current);
        taken[current] = true;
        let mut best: Option<(usize, f64)> = None;
        for i in 0..n {
            if taken[i] {
                continue;
            }
            let d = primitive_distance(model, prims[current], prims[i]);
            if d < nearest[i] {
                nearest[i] = d;
            }
            // Strictly greater keeps the lowest index on ties.
            if best.is_none_or(|(_, bd)| nearest[i] > bd) {
                best = Some((i, nearest[i]));
            }
        }
        match best {
            Some((i, _)) => current = i,
            None => break,
        }
    }
    order
}
