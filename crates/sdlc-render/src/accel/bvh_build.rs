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
//! on meshes. Since then the build halved (callgrind, `many_128`'s 16,401 boxes: 70.6 M →
//! 34 M instructions, the tree unchanged node for node): each range's bounds come down from
//! its parent's bins instead of a pass over its boxes, the cost sweep visits only the
//! non-empty bins (most ranges are small), two boxes take a shortcut, and on a worker of a
//! rayon pool the subtrees of big ranges are built in parallel. obvhs's conversion (24 M
//! there) stays on one thread.
//!
//! Invariants:
//! - `O(n log n)` for any input: a range whose centroids coincide is split at its middle
//!   (a balanced subtree), and a binned split never leaves a side empty;
//! - depth at most [`MAX_DEPTH`] levels of binary tree: below [`MEDIAN_DEPTH`] every split
//!   is a median split, which halves the range; so the conversion (recursive in obvhs) and
//!   the traversal stack (32 entries in obvhs) are safe;
//! - deterministic: no hashing, ties broken by position, and the node layout fixed before
//!   any subtree is built (see [`build_bvh2`]), so the tree is the same for any number of
//!   threads.
//!
//! Non-finite boxes are the caller's problem: callers pass boxes that are finite.

use glam::Vec3A;
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::node::Bvh2Node;
use obvhs::cwbvh::CwBvh;

/// Primitives per leaf of the 8-wide BVH, at most.
const MAX_LEAF: u32 = 2;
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
    // Up to two primitives per 8-wide leaf (three, obvhs's most, cost 1.7 % more trace
    // instructions on `many_32` and `many_128`: one primitive test costs more than the
    // converter assumes), children ordered for traversal, no exact node boxes (the quantised
    // ones are conservative).
    obvhs::cwbvh::bvh2_to_cwbvh::bvh2_to_cwbvh(&bvh2, MAX_LEAF, true, false)
}

/// Ranges of at least this many boxes are built in parallel (their two subtrees at once),
/// when the build runs on a worker of a rayon pool.
const PARALLEL_MIN: usize = 2048;

/// What every subtree's build reads.
struct Input<'a> {
    boxes: &'a [Aabb],
    centres: &'a [Vec3A],
    /// Build subtrees of [`PARALLEL_MIN`] boxes or more in parallel.
    parallel: bool,
}

/// A range of boxes: the bounds of their boxes and of their centres.
#[derive(Clone, Copy)]
struct Bounds {
    boxes: Aabb,
    centres: Aabb,
}

impl Bounds {
    fn of(range: &[u32], input: &Input) -> Bounds {
        let mut b = Bounds {
            boxes: Aabb::empty(),
            centres: Aabb::empty(),
        };
        for &i in range {
            b.boxes = b.boxes.union(&input.boxes[i as usize]);
            b.centres.extend(input.centres[i as usize]);
        }
        b
    }
}

/// The binary BVH over `boxes`: one primitive per leaf (what obvhs's converter expects),
/// siblings adjacent, the root at 0.
///
/// The layout is fixed before any subtree is built: a node over `m` boxes has `2m − 2`
/// descendants, stored right after its pair of children as the left child's descendants then
/// the right child's (the order of a depth-first build, left first). So subtrees built in
/// parallel write disjoint slices and the tree is the same for any number of threads.
pub(crate) fn build_bvh2(boxes: &[Aabb]) -> Bvh2 {
    let n = boxes.len();
    let mut bvh = Bvh2::default();
    if n == 0 || u32::try_from(n).is_err() {
        return bvh;
    }
    let input = Input {
        boxes,
        centres: &boxes.iter().map(Aabb::center).collect::<Vec<_>>(),
        parallel: rayon::current_thread_index().is_some(),
    };
    let mut indices: Vec<u32> = (0..n as u32).collect();
    let mut nodes = vec![Bvh2Node::default(); 2 * n - 1];
    let bounds = Bounds::of(&indices, &input);
    let (root, below) = nodes.split_at_mut(1);
    let root = &mut root[0];
    let deepest = subtree(
        &input,
        Range {
            indices: &mut indices,
            start: 0,
            slot: root,
            below,
            below_at: 1,
            bounds,
            depth: 0,
        },
    );
    // Impossible by construction, whatever the boxes: from MEDIAN_DEPTH on every split is a
    // median split, which halves the range, so no path is longer than MAX_DEPTH (the
    // module's invariants).
    debug_assert!(deepest <= MAX_DEPTH);
    bvh.nodes = nodes;
    bvh.primitive_indices = indices;
    bvh.max_depth = bvh.max_depth.max(deepest as usize + 1);
    bvh
}

/// A range of `indices` (starting at `start` of the whole list) waiting to become the subtree
/// whose root is `slot` and whose descendants are `below` (`2m − 2` nodes for `m` indices,
/// the first at `below_at` of the whole tree).
struct Range<'a> {
    indices: &'a mut [u32],
    start: usize,
    slot: &'a mut Bvh2Node,
    below: &'a mut [Bvh2Node],
    below_at: usize,
    bounds: Bounds,
    depth: u32,
}

/// Builds the subtree of `r`; the depth of its deepest leaf.
fn subtree(input: &Input, r: Range) -> u32 {
    let m = r.indices.len();
    if !(input.parallel && m >= PARALLEL_MIN) {
        return subtree_here(input, r);
    }
    let (mid, left_bounds, right_bounds) =
        split(r.indices, input, &r.bounds, r.depth >= MEDIAN_DEPTH);
    *r.slot = Bvh2Node::new(r.bounds.boxes, 0, r.below_at as u32);
    let (pair, rest) = r.below.split_at_mut(2);
    let (left_slot, right_slot) = pair.split_at_mut(1);
    let (left_below, right_below) = rest.split_at_mut(2 * mid - 2);
    let (left_indices, right_indices) = r.indices.split_at_mut(mid);
    let left = Range {
        indices: left_indices,
        start: r.start,
        slot: &mut left_slot[0],
        below: left_below,
        below_at: r.below_at + 2,
        bounds: left_bounds,
        depth: r.depth + 1,
    };
    let right = Range {
        indices: right_indices,
        start: r.start + mid,
        slot: &mut right_slot[0],
        below: right_below,
        below_at: r.below_at + 2 * mid,
        bounds: right_bounds,
        depth: r.depth + 1,
    };
    let (a, b) = rayon::join(|| subtree(input, left), || subtree(input, right));
    a.max(b)
}

/// A range still to be split in [`subtree_here`]: its root at `node` (0 the subtree's root,
/// `k` its `k − 1`-th descendant), its indices at `start..end` of the subtree's.
struct Task {
    node: usize,
    start: usize,
    end: usize,
    depth: u32,
    bounds: Bounds,
}

/// Builds the subtree of `r` on this thread, depth first with an explicit stack.
fn subtree_here(input: &Input, r: Range) -> u32 {
    let Range {
        indices,
        start: offset,
        slot,
        below,
        below_at,
        bounds,
        depth,
    } = r;
    let mut put = |node: usize, value: Bvh2Node| {
        if node == 0 {
            *slot = value;
        } else {
            below[node - 1] = value;
        }
    };
    let mut next = 1;
    let mut stack = vec![Task {
        node: 0,
        start: 0,
        end: indices.len(),
        depth,
        bounds,
    }];
    let mut deepest = 0;
    while let Some(t) = stack.pop() {
        deepest = deepest.max(t.depth);
        let range = &mut indices[t.start..t.end];
        if range.len() == 1 {
            put(
                t.node,
                Bvh2Node::new(t.bounds.boxes, 1, (offset + t.start) as u32),
            );
            continue;
        }
        let (mid, left_bounds, right_bounds) =
            split(range, input, &t.bounds, t.depth >= MEDIAN_DEPTH);
        let left = next;
        next += 2;
        put(
            t.node,
            Bvh2Node::new(t.bounds.boxes, 0, (below_at + left - 1) as u32),
        );
        let mid = t.start + mid;
        stack.push(Task {
            node: left + 1,
            start: mid,
            end: t.end,
            depth: t.depth + 1,
            bounds: right_bounds,
        });
        stack.push(Task {
            node: left,
            start: t.start,
            end: mid,
            depth: t.depth + 1,
            bounds: left_bounds,
        });
    }
    deepest
}

/// Reorders `range` (at least two indices, whose bounds are `b`) into a left and a right
/// part; the length of the left one, in `1..range.len()`, and the bounds of both.
fn split(range: &mut [u32], input: &Input, b: &Bounds, median: bool) -> (usize, Bounds, Bounds) {
    let (boxes, centres) = (input.boxes, input.centres);
    let half = range.len() / 2;
    let cb = &b.centres;
    let extent = cb.max - cb.min;
    let axis = cb.largest_axis();
    let halves = |range: &mut [u32], mid: usize| {
        let (l, r) = range.split_at(mid);
        (mid, Bounds::of(l, input), Bounds::of(r, input))
    };
    // Coincident centroids: any order is as good as another, and halving keeps the
    // subtree balanced.
    if !(extent[axis] > 0.0) {
        return halves(range, half);
    }
    if median {
        range.select_nth_unstable_by(half, |&a, &b| {
            centres[a as usize][axis]
                .total_cmp(&centres[b as usize][axis])
                .then(a.cmp(&b))
        });
        return halves(range, half);
    }
    if let [a, b] = *range {
        // Two boxes: on every axis with some extent their centres fall in the first and the
        // last bin, so every plane of every such axis costs area(a) + area(b), and the sweep
        // below keeps the first axis with some extent, with the lower centre on the left.
        let ax = (0..3).find(|&ax| extent[ax] > 0.0).unwrap_or(axis);
        let (lo, hi) = if centres[b as usize][ax] < centres[a as usize][ax] {
            (b, a)
        } else {
            (a, b)
        };
        range[0] = lo;
        range[1] = hi;
        let one = |i: u32| Bounds {
            boxes: boxes[i as usize],
            centres: Aabb::from_point(centres[i as usize]),
        };
        return (1, one(lo), one(hi));
    }
    // Binned SAH over every axis with some extent, all three binned in one pass: the cost
    // of a split is area(left)·count(left) + area(right)·count(right).
    let active = [extent.x > 0.0, extent.y > 0.0, extent.z > 0.0];
    let scale = Vec3A::select(
        extent.cmpgt(Vec3A::ZERO),
        Vec3A::splat(BINS as f32) / extent,
        Vec3A::ZERO,
    );
    let mut bin_box = [[Aabb::empty(); BINS]; 3];
    let mut bin_count = [[0u32; BINS]; 3];
    for &i in range.iter() {
        let i = i as usize;
        // Centres are inside `cb`, so the products are ≥ 0 and the casts exact truncations.
        let f = ((centres[i] - cb.min) * scale).to_array();
        for ax in 0..3 {
            if active[ax] {
                let k = (f[ax] as i32).clamp(0, BINS as i32 - 1) as usize;
                bin_box[ax][k] = bin_box[ax][k].union(&boxes[i]);
                bin_count[ax][k] += 1;
            }
        }
    }
    let mut best: Option<(f32, usize, usize)> = None;
    for ax in 0..3 {
        if !active[ax] {
            continue;
        }
        let (bin_box, bin_count) = (&bin_box[ax], &bin_count[ax]);
        // Only the planes just above a non-empty bin: every plane up to the next non-empty
        // bin splits the same way at the same cost (a union with an empty bin is exact), and
        // the first of them is the one a sweep over every plane would keep.
        let mut full = [0usize; BINS];
        let mut n_full = 0;
        for (k, &c) in bin_count.iter().enumerate() {
            if c > 0 {
                full[n_full] = k;
                n_full += 1;
            }
        }
        let full = &full[..n_full];
        // Right-to-left sweep: cost of the right side starting at each non-empty bin.
        let mut right_cost = [0.0f32; BINS];
        let (mut acc, mut count) = (Aabb::empty(), 0u32);
        for j in (1..full.len()).rev() {
            acc = acc.union(&bin_box[full[j]]);
            count += bin_count[full[j]];
            right_cost[j] = acc.half_area() * count as f32;
        }
        let (mut acc, mut count) = (Aabb::empty(), 0u32);
        for j in 1..full.len() {
            acc = acc.union(&bin_box[full[j - 1]]);
            count += bin_count[full[j - 1]];
            let cost = acc.half_area() * count as f32 + right_cost[j];
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, ax, full[j - 1] + 1));
            }
        }
    }
    let Some((_, ax, plane)) = best else {
        // Every centroid in one bin of every axis (the extent is below f32 resolution of
        // the bin width): fall back on the median, which always separates.
        return split(range, input, b, true);
    };
    let (mut left, mut right) = (Aabb::empty(), Aabb::empty());
    for (k, bb) in bin_box[ax].iter().enumerate() {
        if k < plane {
            left = left.union(bb);
        } else {
            right = right.union(bb);
        }
    }
    let (scale, min) = (scale[ax], cb.min[ax]);
    let left_of = |i: u32| {
        let b = ((centres[i as usize][ax] - min) * scale) as i32;
        (b.clamp(0, BINS as i32 - 1) as usize) < plane
    };
    // In-place partition (order within a side is irrelevant, and deterministic), bounding
    // each side's centres on the way.
    let (mut lc, mut rc) = (Aabb::empty(), Aabb::empty());
    let mut l = 0;
    for r in 0..range.len() {
        let i = range[r];
        if left_of(i) {
            lc.extend(centres[i as usize]);
            range.swap(l, r);
            l += 1;
        } else {
            rc.extend(centres[i as usize]);
        }
    }
    // Impossible by construction: the chosen plane had primitives on both sides (the cost
    // sweep only considers such planes), and the clamp below keeps even a violation safe.
    debug_assert!(l > 0 && l < range.len());
    if !(l > 0 && l < range.len()) {
        return halves(range, l.clamp(1, range.len() - 1));
    }
    (
        l,
        Bounds {
            boxes: left,
            centres: lc,
        },
        Bounds {
            boxes: right,
            centres: rc,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3A;

    // The builder before the parallel one (one thread, every plane swept, bounds recomputed
    // per range): the trees must be the same, node for node.
    /// A range of `indices` waiting to become the subtree at `node`.
    struct RefTask {
        node: usize,
        start: usize,
        end: usize,
        depth: u32,
    }

    /// The binary BVH over `boxes`: one primitive per leaf (what obvhs's converter expects),
    /// siblings adjacent, the root at 0.
    fn reference_bvh2(boxes: &[Aabb]) -> Bvh2 {
        let n = boxes.len();
        let mut bvh = Bvh2::default();
        if n == 0 || u32::try_from(n).is_err() {
            return bvh;
        }
        let centres: Vec<_> = boxes.iter().map(Aabb::center).collect();
        let mut indices: Vec<u32> = (0..n as u32).collect();
        let mut nodes: Vec<Bvh2Node> = Vec::with_capacity(2 * n - 1);
        nodes.push(Bvh2Node::default());
        let mut stack = vec![RefTask {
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
            let mid = reference_split(range, boxes, &centres, &cb, t.depth >= MEDIAN_DEPTH);
            let left = nodes.len();
            nodes.push(Bvh2Node::default());
            nodes.push(Bvh2Node::default());
            nodes[t.node] = Bvh2Node::new(bounds, 0, left as u32);
            let mid = t.start + mid;
            stack.push(RefTask {
                node: left + 1,
                start: mid,
                end: t.end,
                depth: t.depth + 1,
            });
            stack.push(RefTask {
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
    fn reference_split(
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
            return reference_split(range, boxes, centres, cb, true);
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

    fn same_tree(a: &Bvh2, b: &Bvh2) -> bool {
        let key = |n: &Bvh2Node| {
            (
                n.aabb().min.to_array().map(f32::to_bits),
                n.aabb().max.to_array().map(f32::to_bits),
                n.prim_count,
                n.first_index,
            )
        };
        a.nodes.len() == b.nodes.len()
            && a.nodes.iter().zip(&b.nodes).all(|(x, y)| key(x) == key(y))
            && a.primitive_indices == b.primitive_indices
            && a.max_depth == b.max_depth
    }

    #[test]
    fn the_tree_is_the_reference_builders_for_any_number_of_threads() {
        let mut rng = crate::testkit::Rng(11);
        let mut sets: Vec<Vec<Aabb>> = vec![
            vec![unit_at(Vec3A::ZERO); 5000],
            (0..3000)
                .map(|i| unit_at(Vec3A::new((i % 7) as f32, (i % 5) as f32, 0.0)))
                .collect(),
            (0..3000)
                .map(|i| unit_at(Vec3A::splat(1.0 + i as f32 * 1e-7)))
                .collect(),
            (0..2000)
                .map(|i| unit_at(Vec3A::splat(1.02f32.powi(i).min(1e30))))
                .collect(),
        ];
        for n in [2usize, 3, 17, 100, 2047, 2048, 2049, 9000] {
            sets.push(
                (0..n)
                    .map(|_| {
                        let c = Vec3A::new(
                            rng.next_f64() as f32 * 100.0,
                            rng.next_f64() as f32 * 3.0,
                            rng.next_f64() as f32 * 40.0,
                        );
                        let r = Vec3A::splat(rng.next_f64() as f32 * 2.0);
                        Aabb::new(c - r, c + r)
                    })
                    .collect(),
            );
        }
        for boxes in &sets {
            let reference = reference_bvh2(boxes);
            assert!(
                same_tree(&build_bvh2(boxes), &reference),
                "{} boxes",
                boxes.len()
            );
            for threads in [1, 2, 3] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .expect("a pool");
                let tree = pool.install(|| build_bvh2(boxes));
                assert!(
                    same_tree(&tree, &reference),
                    "{} boxes, {threads} threads",
                    boxes.len()
                );
            }
        }
    }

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
