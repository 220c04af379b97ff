//! A static bounding-volume hierarchy over boxes, built once by median splits.

use crate::aabb::Aabb;

/// Boxes per leaf.
const LEAF_SIZE: usize = 2;

/// Deepest traversal stack; median splits give depth about log2(n), so this
/// covers far more boxes than memory does.
const STACK: usize = 64;

/// A binary tree of boxes over item indices.
#[derive(Clone, Debug, Default)]
pub(crate) struct Bvh {
    nodes: Vec<Node>,
    items: Vec<u32>,
    /// `boxes[k]` is the box of `items[k]` (leaf order, for a cache-friendly scan).
    boxes: Vec<Aabb>,
}

#[derive(Clone, Copy, Debug)]
struct Node {
    aabb: Aabb,
    /// Leaf: first item; inner node: index of the left child (the right one follows its subtree).
    first: u32,
    /// Leaf: number of items; inner node: 0.
    count: u32,
    /// Inner node: index of the right child.
    right: u32,
}

impl Bvh {
    /// Builds the tree over `boxes` (item `i` is `boxes[i]`).
    pub(crate) fn build(boxes: &[Aabb]) -> Bvh {
        let mut bvh = Bvh { nodes: Vec::with_capacity(2 * boxes.len()), items: Vec::new(), boxes: Vec::new() };
        let mut items: Vec<u32> = (0..boxes.len() as u32).collect();
        if !boxes.is_empty() {
            bvh.build_node(boxes, &mut items, 0);
        }
        bvh.boxes = items.iter().map(|&i| boxes[i as usize]).collect();
        bvh.items = items;
        bvh
    }

    fn build_node(&mut self, boxes: &[Aabb], items: &mut [u32], first: usize) -> usize {
        let aabb = items.iter().fold(Aabb::EMPTY, |b, &i| b.union(boxes[i as usize]));
        let id = self.nodes.len();
        self.nodes.push(Node { aabb, first: first as u32, count: items.len() as u32, right: 0 });
        if items.len() <= LEAF_SIZE {
            return id;
        }
        // Split at the median centre along the wider axis of the centres.
        let centres = items.iter().fold(Aabb::EMPTY, |b, &i| {
            let c = boxes[i as usize].center();
            b.union(Aabb { min: c, max: c })
        });
        let axis = usize::from(centres.max[1] - centres.min[1] > centres.max[0] - centres.min[0]);
        let key = |i: &u32| boxes[*i as usize].center()[axis];
        items.sort_by(|a, b| key(a).total_cmp(&key(b)));
        let mid = items.len() / 2;
        let (lo, hi) = items.split_at_mut(mid);
        let left = self.build_node(boxes, lo, first);
        let right = self.build_node(boxes, hi, first + mid);
        self.nodes[id].first = left as u32;
        self.nodes[id].count = 0;
        self.nodes[id].right = right as u32;
        id
    }

    /// Calls `visit(item)` for every item whose box overlaps `query`, until
    /// `visit` returns true; returns whether it did.
    #[inline]
    pub(crate) fn any(&self, query: &Aabb, mut visit: impl FnMut(usize) -> bool) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let mut stack = [0u32; STACK];
        let mut len = 1;
        while len > 0 {
            len -= 1;
            let node = &self.nodes[stack[len] as usize];
            if !node.aabb.overlaps(query) {
                continue;
            }
            if node.count > 0 {
                let range = node.first as usize..(node.first + node.count) as usize;
                for (item, aabb) in self.items[range.clone()].iter().zip(&self.boxes[range]) {
                    if aabb.overlaps(query) && visit(*item as usize) {
                        return true;
                    }
                }
            } else if len + 2 <= STACK {
                stack[len] = node.right;
                stack[len + 1] = node.first;
                len += 2;
            } else {
                // Unreachable for median-split trees; stay correct anyway by visiting the subtree's items.
                if self.visit_all(node, query, &mut visit) {
                    return true;
                }
            }
        }
        false
    }

    fn visit_all(&self, node: &Node, query: &Aabb, visit: &mut impl FnMut(usize) -> bool) -> bool {
        if node.count > 0 {
            let range = node.first as usize..(node.first + node.count) as usize;
            return self.items[range.clone()]
                .iter()
                .zip(&self.boxes[range])
                .any(|(&i, b)| b.overlaps(query) && visit(i as usize));
        }
        self.visit_all(&self.nodes[node.first as usize], query, visit)
            || self.visit_all(&self.nodes[node.right as usize], query, visit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_exactly_the_overlapping_boxes() {
        let boxes: Vec<Aabb> = (0..37)
            .map(|i| {
                let x = (i * 7 % 37) as f64;
                let y = (i * 11 % 37) as f64 * 0.5;
                Aabb { min: [x, y], max: [x + 1.5, y + 0.7] }
            })
            .collect();
        let bvh = Bvh::build(&boxes);
        for qx in 0..40 {
            let q = Aabb { min: [qx as f64 - 0.3, 2.0], max: [qx as f64 + 2.1, 9.0] };
            let mut found = Vec::new();
            bvh.any(&q, |i| {
                found.push(i);
                false
            });
            found.sort();
            let expected: Vec<usize> = (0..boxes.len()).filter(|&i| boxes[i].overlaps(&q)).collect();
            assert_eq!(found, expected);
        }
        assert!(!Bvh::build(&[]).any(&Aabb::EVERYTHING, |_| true));
    }
}
