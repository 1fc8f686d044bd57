//! The scene's top-level objects as the tracer sees them: those that can show, each boolean
//! with its [`CsgPlan`](crate::scene::csg::CsgPlan) (within the scene's budget of plan
//! entries), split into the ones with finite bounds and the unbounded ones.

use crate::scene::bounds::Aabb64;
use crate::scene::csg::{MAX_PLAN_ENTRIES, csg_plan};
use crate::scene::nodes::node_span;
use crate::scene::prepare::{Object, PNode};
use sdlc_diag::{Diagnostic, registry};
use sdlc_ir as ir;

/// The scene's top-level objects that can show, split into those with finite bounds and the
/// unbounded ones (indices into `objects`).
pub(crate) struct TopLevel {
    pub(crate) objects: Vec<Object>,
    pub(crate) finite: Vec<u32>,
    pub(crate) unbounded: Vec<u32>,
}

/// The top-level objects in the IR's order, each boolean with its [`CsgPlan`]; objects with
/// empty bounds or no renderable node are left out, and so (with a warning) is a boolean
/// past the scene's budget of plan entries.
pub(crate) fn top_level_objects(
    scene: &ir::Scene,
    nodes: &[PNode],
    node_bounds: &[Aabb64],
    diags: &mut Vec<Diagnostic>,
) -> TopLevel {
    // Room for every object at once: a big scene's list grown by doubling took fresh pages
    // (and copies) several times.
    let mut top = TopLevel {
        objects: Vec::with_capacity(scene.objects.len()),
        finite: Vec::with_capacity(scene.objects.len()),
        unbounded: Vec::new(),
    };
    let mut seen = vec![false; nodes.len()];
    // Booleans sharing operands could make the plans quadratic in the IR's size: bound them.
    let mut plan_budget = MAX_PLAN_ENTRIES;
    for o in &scene.objects {
        let n = o.index();
        let Some(bounds) = node_bounds.get(n).copied() else {
            continue;
        };
        if bounds.is_empty() || matches!(nodes.get(n), Some(PNode::Empty) | None) {
            continue;
        }
        let plan = if matches!(nodes[n], PNode::Bool { .. }) {
            let plan = csg_plan(scene, n, &mut seen, plan_budget);
            if plan.order.len() > plan_budget {
                diags.push(
                    Diagnostic::new(
                        registry::IR_INVALID_VALUE,
                        node_span(scene, n),
                        "this boolean object has too many operands to render",
                    )
                    .with_severity(sdlc_diag::Severity::Warning)
                    .with_note(format!(
                        "the booleans of a scene may reach {MAX_PLAN_ENTRIES} nodes in all; the object is not rendered"
                    )),
                );
                continue;
            }
            plan_budget -= plan.order.len();
            Some(plan)
        } else {
            None
        };
        let id = top.objects.len() as u32;
        if bounds.is_finite() {
            top.finite.push(id);
        } else {
            top.unbounded.push(id);
        }
        top.objects.push(Object {
            node: n as u32,
            bounds,
            plan,
        });
    }
    top
}
