//! Building the 8-wide BVHs (obvhs `CwBvh`) of the scene and of meshes from f32 boxes.
//!
//! obvhs's own builder (PLOC) goes quadratic when many boxes coincide: its merge step pairs
//! two nodes only when each is the other's cheapest neighbour, and with bit-identical merge
//! costs every node picks the same side, so a pass merges one pair instead of half of them.
//! Four thousand identical spheres took 0.6 s, sixteen thousand 10 s, and a mesh file of a
//! million copies of one face would take hours. So sdlc builds the binary tree itself, with
//! a binned surface-area heuristic, and hands it to obvhs only for the conversion to its
//! 8-wide layout, which is linear. (A row of 16,384 cubes at integer positions took PLOC
//! 2.2 s, this builder 0.03 s.) Measured against PLOC with reinsertion: the same trace cost
//! on the teapot, 1.6 % more instructions on `many_32` (more bins, a full sweep or obvhs's
//! reinsertion pass on this tree did not close that gap), and about a third more build time
//! on meshes, since it runs on one thread.
//!
//! Invariants:
//! - `O(n log n)` for any input: a range whose centroids coincide is split at its middle
//!   (a balanced subtree), and a binned split never leaves a side empty;
//! - depth at most [`MAX_DEPTH`] levels of binary tree: below [`MEDIAN_DEPTH`] every split
//!   is a median split, which halves the range; so the conversion (recursive in obvhs) and
//!   the traversal stack (32 entries in obvhs) are safe;
//! - deterministic: one thread, no hashing, ties broken by position.
//!
//! Non-finite boxes are the caller's problem: callers pass boxes that are finite.

use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::node::Bvh2Node;
use obvhs::cwbvh::CwBvh;

/// Bins per axis of the surface-area heuristic.
const BINS: usize = 16;
/// From this depth down every split halves its range.
pub(crate) const MEDIAN_DEPTH: u32 = 40;
/// The deepest leaf: [`MEDIAN_DEPTH`] plus log₂ of the most primitives (2³²).
pub(crate) const MAX_DEPTH: u32 = MEDIAN_DEPTH + 32;

/// The 8-wide BVH over `boxes` (leaf `i` of `primitive_indices` is box `i`'s index); empty
/// for no boxes.
pub(crate) fn build_cwbvh(boxes: &[Aabb]) -> CwBvh {
    let bvh2 = build_bvh2(boxes);
    if bvh2.nodes.is_empty() {
        return CwBvh::default();
    }
    // Up to three primitives per 8-wide leaf, children ordered for traversal, no exact
    // node boxes (the quantised ones are conservative).
    obvhs::cwbvh::bvh2_to_cwbvh::bvh2_to_cwbvh(&bvh2, 3, true, false)
}

/// A range of `indices` waiting to become the subtree at `node`.
struct Task {
    node: usize,
    start: usize,
    end: usize,
    depth: u32,
}

/// The binary BVH over `boxes`: one primitive per leaf (what obvhs's converter expects),
/// siblings adjacent, the root at 0.
pub(crate) fn build_bvh2(boxes: &[Aabb]) -> Bvh2 {
    let n = boxes.len();
    let mut bvh = Bvh2::default();
    if n == 0 || u32::try_from(n).is_err() {
        return bvh;
    }
    let centres: Vec<_> = boxes.iter().map(Aabb::center).collect();
    let mut indices: Vec<u32> = (0..n as u32).collect();
    let mut nodes: Vec<Bvh2Node> = Vec::with_capacity(2 * n - 1);
    nodes.push(Bvh2Node::default());
    let mut stack = vec![Task {
        node: 0,
        start: 0,
        end: n,
        depth: 0,
    }];
    let mut deepest = 0;
    while let Some(t) = stack.pop() {
        deepest = deepest.max(t.depth);
        let range = &mut indices[t.start..t.end];
        let mut bounds = Aabb::empty();
        let mut cb = Aabb::empty();
        for &i in range.iter() {
            bounds = bounds.union(&boxes[i as usize]);
            cb.extend(centres[i as usize]);
        }
        if range.len() == 1 {
            nodes[t.node] = Bvh2Node::new(bounds, 1, t.start as u32);
            continue;
        }
        let mid = split(range, boxes, &centres, &cb, t.depth >= MEDIAN_DEPTH);
        let left = nodes.len();
        nodes.push(Bvh2Node::default());
        nodes.push(Bvh2Node::default());
        nodes[t.node] = Bvh2Node::new(bounds, 0, left as u32);
        let mid = t.start + mid;
        stack.push(Task {
            node: left + 1,
            start: mid,
            end: t.end,
            depth: t.depth + 1,
        });
        stack.push(Task {
            node: left,
            start: t.start,
            end: mid,
            depth: t.depth + 1,
        });
    }
    // Impossible by construction, whatever the boxes: from MEDIAN_DEPTH on every split is a
    // median split, which halves the range, so no path is longer than MAX_DEPTH (the
    // module's invariants).
    debug_assert!(deepest <= MAX_DEPTH);
    bvh.nodes = nodes;
    bvh.primitive_indices = indices;
    bvh.max_depth = bvh.max_depth.max(deepest as usize + 1);
    bvh
}

/// Reorders `range` (at least two indices) into a left and a right part and returns the
/// length of the left one, in `1..range.len()`. `cb` bounds the centroids of the range.
fn split(
    range: &mut [u32],
    boxes: &[Aabb],
    centres: &[glam::Vec3A],
    cb: &Aabb,
    median: bool,
) -> usize {
    let half = range.len() / 2;
    let extent = cb.max - cb.min;
    let axis = cb.largest_axis();
    // Coincident centroids: any order is as good as another, and halving keeps the
    // subtree balanced.
    if !(extent[axis] > 0.0) {
        return half;
    }
    if median {
        range.select_nth_unstable_by(half, |&a, &b| {
            centres[a as usize][axis]
                .total_cmp(&centres[b as usize][axis])
                .then(a.cmp(&b))
        });
        return half;
    }
    // Binned SAH over every axis with some extent: the cost of a split is
    // area(left)·count(left) + area(right)·count(right).
    let mut best: Option<(f32, usize, usize)> = None;
    for ax in 0..3 {
        if !(extent[ax] > 0.0) {
            continue;
        }
        let scale = BINS as f32 / extent[ax];
        let bin_of = |i: u32| -> usize {
            let b = ((centres[i as usize][ax] - cb.min[ax]) * scale) as usize;
            b.min(BINS - 1)
        };
        let mut bin_box = [Aabb::empty(); BINS];
        let mut bin_count = [0usize; BINS];
        for &i in range.iter() {
            let b = bin_of(i);
            bin_box[b] = bin_box[b].union(&boxes[i as usize]);
            bin_count[b] += 1;
        }
        // Right-to-left sweep: cost of the right side of each plane.
        let mut right_cost = [0.0f32; BINS];
        let (mut acc, mut count) = (Aabb::empty(), 0usize);
        for b in (1..BINS).rev() {
            acc = acc.union(&bin_box[b]);
            count += bin_count[b];
            right_cost[b] = if count > 0 {
                acc.half_area() * count as f32
            } else {
                f32::INFINITY
            };
        }
        let (mut acc, mut count) = (Aabb::empty(), 0usize);
        for plane in 1..BINS {
            acc = acc.union(&bin_box[plane - 1]);
            count += bin_count[plane - 1];
            if count == 0 || count == range.len() {
                continue;
            }
            let cost = acc.half_area() * count as f32 + right_cost[plane];
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, ax, plane));
            }
        }
    }
    let Some((_, ax, plane)) = best else {
        // Every centroid in one bin of every axis (the extent is below f32 resolution of
        // the bin width): fall back on the median, which always separates.
        return split(range, boxes, centres, cb, true);
    };
    let scale = BINS as f32 / extent[ax];
    let left_of = |i: u32| {
        let b = ((centres[i as usize][ax] - cb.min[ax]) * scale) as usize;
        b.min(BINS - 1) < plane
    };
    // In-place partition (order within a side is irrelevant, and deterministic).
    let mut l = 0;
    for r in 0..range.len() {
        if left_of(range[r]) {
            range.swap(l, r);
            l += 1;
        }
    }
    // Impossible by construction: the chosen plane had primitives on both sides (the cost
    // sweep only considers such planes), and the clamp below keeps even a violation safe.
    debug_assert!(l > 0 && l < range.len());
    l.clamp(1, range.len() - 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3A;

    fn unit_at(p: Vec3A) -> Aabb {
        Aabb::new(p - 1.0, p + 1.0)
    }

    /// Depth of the binary tree, and that every primitive sits in exactly one leaf whose box
    /// holds it.
    fn check(bvh: &Bvh2, boxes: &[Aabb]) -> usize {
        let mut seen = vec![false; boxes.len()];
        let mut deepest = 0;
        let mut stack = vec![(0usize, 0usize)];
        while let Some((n, d)) = stack.pop() {
            deepest = deepest.max(d);
            let node = &bvh.nodes[n];
            if node.prim_count > 0 {
                assert_eq!(node.prim_count, 1);
                let p = bvh.primitive_indices[node.first_index as usize] as usize;
                assert!(!seen[p]);
                seen[p] = true;
                let b = &boxes[p];
                assert!(node.aabb().min.cmple(b.min).all() && node.aabb().max.cmpge(b.max).all());
            } else {
                let c = node.first_index as usize;
                for child in [c, c + 1] {
                    let cb = bvh.nodes[child].aabb();
                    assert!(
                        node.aabb().min.cmple(cb.min).all() && node.aabb().max.cmpge(cb.max).all()
                    );
                    stack.push((child, d + 1));
                }
            }
        }
        assert!(seen.iter().all(|&s| s));
        deepest
    }

    #[test]
    fn coincident_boxes_give_a_balanced_tree_quickly() {
        let boxes = vec![unit_at(Vec3A::ZERO); 100_000];
        let bvh = build_bvh2(&boxes);
        assert_eq!(check(&bvh, &boxes), 17);
        let cw = build_cwbvh(&boxes);
        assert_eq!(cw.primitive_indices.len(), boxes.len());
    }

    #[test]
    fn nearly_coincident_and_skewed_boxes_stay_shallow() {
        // Centres 1e-7 apart (below f32 resolution of the bins), and centres growing
        // geometrically (each binned split peels off a few).
        let near: Vec<_> = (0..20_000)
            .map(|i| unit_at(Vec3A::splat(1.0 + i as f32 * 1e-7)))
            .collect();
        let skewed: Vec<_> = (0..2_000)
            .map(|i| unit_at(Vec3A::splat(1.02f32.powi(i).min(1e30))))
            .collect();
        for boxes in [near, skewed] {
            let bvh = build_bvh2(&boxes);
            assert!(check(&bvh, &boxes) as u32 <= MAX_DEPTH);
            let cw = build_cwbvh(&boxes);
            assert_eq!(cw.primitive_indices.len(), boxes.len());
        }
    }

    #[test]
    fn a_grid_is_split_by_area() {
        let boxes: Vec<_> = (0..32 * 32)
            .map(|i| {
                unit_at(Vec3A::new(
                    (i % 32) as f32 * 3.0,
                    (i / 32) as f32 * 3.0,
                    0.0,
                ))
            })
            .collect();
        let bvh = build_bvh2(&boxes);
        // A perfect split of 1024 is 10 levels; binning costs a level or two.
        assert!(check(&bvh, &boxes) <= 13);
        assert!(build_bvh2(&[]).nodes.is_empty());
        let one = build_bvh2(&boxes[..1]);
        assert_eq!(check(&one, &boxes[..1]), 0);
    }
}
