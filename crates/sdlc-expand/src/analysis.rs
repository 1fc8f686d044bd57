//! The static pass over the `def`s, before anything is expanded.
//!
//! It collects the first definition of every name, resolves each `use` in a body to the
//! definition it names, finds recursion (the strongly connected components of the "uses"
//! graph, by an iterative Tarjan), and computes for every macro, saturating, how many
//! statements one expansion produces, how deeply it nests and the last definition it can
//! reach. Those numbers let the expander reject a macro bomb before it allocates anything.

use sdlc_diag::{Diagnostic, registry};
use sdlc_parser::ast::{Name, Scene, Stmt, StmtKind};
use sdlc_span::Span;
use std::collections::HashMap;

/// A body statement the expander cares about (nested `def`s and error nodes are dropped here:
/// the parser has reported them).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Item<'a> {
    Stmt(&'a Stmt),
    Use { name: &'a Name, target: Option<u32> },
}

#[derive(Debug)]
pub(crate) struct MacroDef<'a> {
    pub name: &'a str,
    pub name_span: Span,
    /// Index of the `def` among the top-level statements.
    pub pos: usize,
    pub items: Vec<Item<'a>>,
    /// The body has no `}` (SDL1006): it ran to the end of the file, so the `use`s in it were
    /// probably meant for the top level, and a cycle through it is not reported.
    pub unterminated: bool,
}

#[derive(Debug, Default)]
pub(crate) struct Analysis<'a> {
    /// First definitions, in source order.
    pub defs: Vec<MacroDef<'a>>,
    pub by_name: HashMap<&'a str, u32>,
    /// The cost of one expansion (saturating): its statements and `use`s, plus one per
    /// provenance link, i.e. for each object or light, the number of expansions it sits in
    /// (counted up to this macro's own). Objects and lights carry their expansion chain into
    /// the IR, so this is what bounds the memory of the result.
    pub size: Vec<u64>,
    /// Objects and lights one expansion produces (saturating).
    pub tracked: Vec<u64>,
    /// Nesting depth of one expansion (1 for a body without `use`), saturating.
    pub depth: Vec<u32>,
    /// The largest `pos` of any definition the expansion can reach (itself included).
    pub maxreach: Vec<usize>,
    /// Part of a cycle: never expanded (the cycle was reported).
    pub poisoned: Vec<bool>,
}

impl<'a> Analysis<'a> {
    pub fn lookup(&self, name: &str) -> Option<u32> {
        self.by_name.get(name).copied()
    }
}

pub(crate) fn analyse<'a>(scene: &'a Scene, diags: &mut Vec<Diagnostic>) -> Analysis<'a> {
    let mut an = Analysis::default();
    let mut bodies = Vec::new();
    for (pos, stmt) in scene.stmts.iter().enumerate() {
        let StmtKind::Def(def) = &stmt.kind else {
            continue;
        };
        let name: &str = &def.name.text;
        if let Some(&first) = an.by_name.get(name) {
            let first_span = an.defs[first as usize].name_span;
            diags.push(
                Diagnostic::new(
                    registry::MACRO_REDEFINED,
                    def.name.span,
                    format!("macro `{name}` is defined twice"),
                )
                .with_primary_label("redefined here")
                .with_label(first_span, format!("first definition of `{name}` here"))
                .with_note("the first definition is the one `use` inserts")
                .with_help("rename one of the two macros"),
            );
            continue;
        }
        let id = u32::try_from(an.defs.len()).unwrap_or(u32::MAX);
        an.by_name.insert(name, id);
        an.defs.push(MacroDef {
            name,
            name_span: def.name.span,
            pos,
            items: Vec::new(),
            unterminated: def.close.is_none(),
        });
        bodies.push(&def.body);
    }
    // Resolve the uses in bodies now that every name is known (late binding: a body may name
    // a macro defined after it).
    let names: Vec<&str> = an.defs.iter().map(|d| d.name).collect();
    for (d, body) in an.defs.iter_mut().zip(bodies) {
        d.items.reserve_exact(body.len());
        for stmt in body {
            match &stmt.kind {
                StmtKind::Command(_) => d.items.push(Item::Stmt(stmt)),
                StmtKind::Use(name) => {
                    let target = an.by_name.get(&*name.text).copied();
                    if target.is_none() {
                        diags.push(undefined(name, names.iter().copied()));
                    }
                    d.items.push(Item::Use { name, target });
                }
                StmtKind::Def(_) | StmtKind::Error => {}
            }
        }
    }
    let n = an.defs.len();
    an.size = vec![0; n];
    an.tracked = vec![0; n];
    an.depth = vec![0; n];
    an.maxreach = vec![0; n];
    an.poisoned = vec![false; n];
    tarjan(&mut an, diags);
    an
}

/// Whether a statement carries its expansion chain into the IR (objects and lights).
pub(crate) fn is_tracked(stmt: &Stmt) -> bool {
    match &stmt.kind {
        StmtKind::Command(c) => c.keyword.is_object() || c.keyword == sdlc_parser::Keyword::Light,
        _ => false,
    }
}

/// `cannot find macro` for a name no `def` defines.
pub(crate) fn undefined<'n>(name: &Name, defined: impl IntoIterator<Item = &'n str>) -> Diagnostic {
    let mut d = Diagnostic::new(
        registry::UNDEFINED_MACRO,
        name.span,
        format!("cannot find macro `{}`", name.text),
    )
    .with_primary_label("not defined");
    if let Some(s) = sdlc_diag::suggest::suggest(&name.text, defined) {
        d = d.with_help(format!("a macro with a similar name exists: `{s}`"));
    }
    d
}

const UNSET: u32 = u32::MAX;

/// Iterative Tarjan over the "uses" graph. Components come out sinks first, so when one is
/// complete every macro it uses is already sized.
fn tarjan(an: &mut Analysis<'_>, diags: &mut Vec<Diagnostic>) {
    let n = an.defs.len();
    let mut index = vec![UNSET; n];
    let mut low = vec![0u32; n];
    let mut on_stack = vec![false; n];
    let mut scc: Vec<u32> = Vec::new();
    let mut call: Vec<(u32, usize)> = Vec::new();
    let mut counter = 0u32;
    for root in 0..n {
        if index[root] != UNSET {
            continue;
        }
        index[root] = counter;
        low[root] = counter;
        counter += 1;
        scc.push(root as u32);
        on_stack[root] = true;
        call.push((root as u32, 0));
        while let Some(&(v, i)) = call.last() {
            let vu = v as usize;
            if let Some(item) = an.defs[vu].items.get(i) {
                if let Some(top) = call.last_mut() {
                    top.1 += 1;
                }
                if let Item::Use {
                    target: Some(w), ..
                } = *item
                {
                    let wu = w as usize;
                    if index[wu] == UNSET {
                        index[wu] = counter;
                        low[wu] = counter;
                        counter += 1;
                        scc.push(w);
                        on_stack[wu] = true;
                        call.push((w, 0));
                    } else if on_stack[wu] {
                        low[vu] = low[vu].min(index[wu]);
                    }
                }
                continue;
            }
            call.pop();
            if let Some(&(u, _)) = call.last() {
                low[u as usize] = low[u as usize].min(low[vu]);
            }
            if low[vu] == index[vu] {
                let mut members = Vec::new();
                while let Some(w) = scc.pop() {
                    on_stack[w as usize] = false;
                    members.push(w);
                    if w == v {
                        break;
                    }
                }
                complete(an, &members, diags);
            }
        }
    }
}

fn complete(an: &mut Analysis<'_>, members: &[u32], diags: &mut Vec<Diagnostic>) {
    let v = members[0] as usize;
    let self_loop = an.defs[v]
        .items
        .iter()
        .any(|it| matches!(it, Item::Use { target: Some(w), .. } if *w as usize == v));
    if members.len() > 1 || self_loop {
        for &m in members {
            an.poisoned[m as usize] = true;
        }
        // A body with no `}` already has its error, which explains the "cycle" too.
        if !members.iter().any(|&m| an.defs[m as usize].unterminated) {
            diags.push(cycle_diagnostic(an, members));
        }
        return;
    }
    let mut size = 0u64;
    let mut tracked = 0u64;
    let mut depth = 1u32;
    let mut maxreach = an.defs[v].pos;
    for item in &an.defs[v].items {
        size = size.saturating_add(1);
        match *item {
            Item::Stmt(stmt) => {
                if is_tracked(stmt) {
                    // The statement itself was counted; this is its link to `v`'s frame.
                    size = size.saturating_add(1);
                    tracked = tracked.saturating_add(1);
                }
            }
            Item::Use {
                target: Some(w), ..
            } => {
                let w = w as usize;
                if !an.poisoned[w] {
                    // Every object of `w` gains one more link: the frame of this `use`.
                    size = size
                        .saturating_add(an.size[w])
                        .saturating_add(an.tracked[w]);
                    tracked = tracked.saturating_add(an.tracked[w]);
                    depth = depth.max(an.depth[w].saturating_add(1));
                    maxreach = maxreach.max(an.maxreach[w]);
                }
            }
            Item::Use { target: None, .. } => {}
        }
    }
    an.size[v] = size;
    an.tracked[v] = tracked;
    an.depth[v] = depth;
    an.maxreach[v] = maxreach;
}

/// One diagnostic per cyclic component, showing one cycle through its first-defined macro.
fn cycle_diagnostic(an: &Analysis<'_>, members: &[u32]) -> Diagnostic {
    let start = members.iter().copied().min().unwrap_or(0);
    let in_scc = |w: u32| members.contains(&w);
    // Breadth-first search from `start` back to `start` inside the component.
    let mut parent: HashMap<u32, (u32, &Name)> = HashMap::new();
    let mut queue = std::collections::VecDeque::from([start]);
    let mut closing: Option<(u32, &Name)> = None;
    'bfs: while let Some(v) = queue.pop_front() {
        for item in &an.defs[v as usize].items {
            if let Item::Use {
                name,
                target: Some(w),
            } = *item
            {
                if w == start {
                    closing = Some((v, name));
                    break 'bfs;
                }
                if in_scc(w) && !parent.contains_key(&w) {
                    parent.insert(w, (v, name));
                    queue.push_back(w);
                }
            }
        }
    }
    // The edges of the cycle, in order: (user, the `use` name).
    let mut edges: Vec<(u32, &Name)> = Vec::new();
    if let Some((last, name)) = closing {
        edges.push((last, name));
        let mut at = last;
        while at != start {
            let Some(&(from, name)) = parent.get(&at) else {
                break;
            };
            edges.push((from, name));
            at = from;
        }
    }
    edges.reverse();
    let start_name = an.defs[start as usize].name;
    let fallback = an.defs[start as usize].name_span;
    let first_span = edges.first().map_or(fallback, |(_, n)| n.span);
    if edges.len() <= 1 {
        return Diagnostic::new(
            registry::RECURSIVE_MACRO,
            first_span,
            format!("macro `{start_name}` uses itself"),
        )
        .with_primary_label("recursive use")
        .with_label(fallback, format!("`{start_name}` is defined here"))
        .with_help("a macro cannot use itself; repeat its statements instead");
    }
    let mut note = format!("`{start_name}` uses `{}`", edges[0].1.text);
    for (i, (_, name)) in edges.iter().enumerate().skip(1) {
        if i >= 8 {
            note.push_str(", …");
            break;
        }
        note.push_str(&format!(", which uses `{}`", name.text));
    }
    let mut d = Diagnostic::new(
        registry::RECURSIVE_MACRO,
        first_span,
        format!("macro `{start_name}` uses itself through other macros"),
    )
    .with_primary_label(format!("`{start_name}` uses `{}`", edges[0].1.text));
    for &(from, name) in edges.iter().skip(1) {
        let user = an.defs[from as usize].name;
        d = d.with_label(name.span, format!("`{user}` uses `{}`", name.text));
    }
    d.with_note(note)
        .with_help("a macro cannot use itself, directly or through other macros")
}
