//! The evaluation plans of top-level booleans: the nodes each one reaches, in the order in
//! which they are evaluated bottom-up (the IR's booleans point backwards, so ascending order
//! is an order of evaluation), found with an explicit stack.

use sdlc_ir as ir;

/// Bottom-up evaluation order of one top-level boolean.
#[derive(Clone, Debug)]
pub(crate) struct CsgPlan {
    /// Node indices (into [`crate::scene::prepare::Prepared::nodes`]), ascending; the object's own node last.
    pub order: Vec<u32>,
    /// Per entry of `order`: for a boolean, the positions of its operands in `order`.
    pub operands: Vec<(u32, u32)>,
}

/// The most CSG plan entries (nodes reached by top-level booleans, counted per boolean).
pub(crate) const MAX_PLAN_ENTRIES: usize = 1 << 22;

/// The nodes a boolean reaches, ascending, with operand positions. Iterative (an explicit
/// stack), so a deep chain of booleans cannot overflow the call stack; `seen` is scratch of
/// the nodes' length, left all `false` on return. Stops once more than `budget` nodes are
/// reached.
pub(crate) fn csg_plan(
    scene: &ir::Scene,
    root: usize,
    seen: &mut [bool],
    budget: usize,
) -> CsgPlan {
    let mut stack = vec![root];
    let mut reached = Vec::new();
    while let Some(n) = stack.pop() {
        // Over budget: stop early (the caller drops the plan), so the work stays bounded.
        if reached.len() > budget {
            break;
        }
        if n >= seen.len() || seen[n] {
            continue;
        }
        seen[n] = true;
        reached.push(n as u32);
        if let Some(ir::Node::Boolean { left, right, .. }) = scene.nodes.get(n) {
            stack.push(left.index());
            stack.push(right.index());
        }
    }
    reached.sort_unstable();
    for &n in &reached {
        seen[n as usize] = false;
    }
    let pos = |n: usize| reached.binary_search(&(n as u32)).unwrap_or(0) as u32;
    let operands = reached
        .iter()
        .map(|&n| match scene.nodes.get(n as usize) {
            Some(ir::Node::Boolean { left, right, .. }) => (pos(left.index()), pos(right.index())),
            _ => (0, 0),
        })
        .collect();
    CsgPlan {
        order: reached,
        operands,
    }
}
