//! Objects, docs/language.md §2.4 and §2.5: primitives with the current transformation and
//! material (both interned), mesh objects, booleans, and the nodes and origins they make.

use super::{Lowerer, Site, meshes};
use crate::booleans::{Completion, op_of};
use crate::material::numbers;
use crate::shapes;
use sdlc_diag::{Diagnostic, registry};
use sdlc_expand::Frames;
use sdlc_ir::{Idx, Mesh, Node, Shape};
use sdlc_parser::Keyword;
use sdlc_parser::ast::Command;
use sdlc_span::Span;

impl Lowerer<'_> {
    /// The objects of docs/language.md §2.4 that are one primitive (a shape or a mesh).
    pub(super) fn object(&mut self, kw: Keyword, cmd: &Command, site: Site, frames: &Frames<'_>) {
        match kw {
            Keyword::Mesh => {
                let Some(arg) = cmd.args.first() else {
                    return;
                };
                let Some(word) = arg.word(self.src.bytes()) else {
                    return;
                };
                self.mesh_object(word, cmd.keyword_span, arg.span, site, frames);
            }
            Keyword::Pawn => {
                self.mesh_object("pawn.3vn", cmd.keyword_span, cmd.keyword_span, site, frames)
            }
            Keyword::Wineglass => self.mesh_object(
                "wineglass.3vn",
                cmd.keyword_span,
                cmd.keyword_span,
                site,
                frames,
            ),
            Keyword::TaperedCylinder => {
                if let Some([r]) = numbers::<1>(cmd) {
                    self.primitive(Shape::TaperedCylinder(r), site, frames);
                }
            }
            // The argument-free shapes: shapes::builtin is their one list.
            _ => {
                if let Some(shape) = shapes::builtin(kw) {
                    self.primitive(shape, site, frames);
                }
            }
        }
    }

    /// A boolean of docs/language.md §2.5: opens a node waiting for its two operands.
    pub(super) fn boolean(&mut self, kw: Keyword, cmd: &Command, site: Site, frames: &Frames<'_>) {
        match kw {
            Keyword::Union | Keyword::Intersection | Keyword::Difference => {
                let Some(op) = op_of(kw) else {
                    return;
                };
                if self.booleans.depth() >= self.opts.max_csg_depth {
                    // Reported once: every later boolean this deep is ignored the same way.
                    self.csg_overflow += 1;
                    if self.csg_overflow > 1 {
                        return;
                    }
                    self.csg_overflow_report = self.diags.len();
                    let d = Diagnostic::new(
                        registry::CSG_TOO_DEEP,
                        cmd.keyword_span,
                        format!("booleans nested more than {} deep", self.opts.max_csg_depth),
                    )
                    .with_primary_label("this boolean is ignored")
                    .with_note("its operands become ordinary objects");
                    self.report(d, site.frame, frames);
                    return;
                }
                self.booleans.open(op, cmd.keyword_span, site.frame);
            }
            // Parsed into `def`/`use` nodes, which expansion removes.
            _ => {}
        }
    }

    /// An object whose geometry is the mesh file `word` (`mesh`, `pawn`, `wineglass`).
    pub(super) fn mesh_object(
        &mut self,
        word: &str,
        kw_span: Span,
        arg_span: Span,
        site: Site,
        frames: &Frames<'_>,
    ) {
        match self.mesh(word, kw_span, arg_span, site.frame, frames) {
            meshes::MeshUse::Mesh(i) => self.primitive(Shape::Mesh(i), site, frames),
            meshes::MeshUse::Builtin(shape) => self.primitive(shape, site, frames),
            meshes::MeshUse::Missing => self.missing_object(word, site, frames),
        }
    }

    /// An object whose file is missing under `--allow-missing`: left out, unless a boolean
    /// waits for it, which then gets an empty mesh so that its operands stay the same.
    pub(super) fn missing_object(&mut self, word: &str, site: Site, frames: &Frames<'_>) {
        if self.booleans.depth() == 0 {
            return;
        }
        let idx = Idx::next(&self.scene.meshes);
        self.scene.meshes.push(Mesh {
            path: word.to_string(),
            vertices: Vec::new(),
            normals: Vec::new(),
            faces: Vec::new(),
        });
        self.primitive(Shape::Mesh(idx), site, frames);
    }

    pub(super) fn primitive(&mut self, shape: Shape, site: Site, frames: &Frames<'_>) {
        let transform = match self.ct_idx {
            Some(i) => i,
            None => {
                let t = self.ct().to_transform();
                let (i, _) = self.interner.transform(&mut self.scene.transforms, &t);
                self.ct_idx = Some(i);
                i
            }
        };
        let material = match self.cm_idx {
            Some(i) => i,
            None => {
                let (i, new) = self.interner.material(&mut self.scene.materials, &self.cm);
                if new && self.opts.origins {
                    let o = self.origin(self.cm_site.unwrap_or(site), frames);
                    self.scene.origins.materials.push(o);
                }
                self.cm_idx = Some(i);
                i
            }
        };
        if self.cm.texture > 0 && !self.texture_sites.contains_key(&self.cm.texture) {
            self.texture_sites
                .insert(self.cm.texture, self.texture_site.unwrap_or(site));
        }
        let node = self.push_node(
            Node::Primitive {
                shape,
                transform,
                material,
            },
            site,
            frames,
        );
        self.complete(node, frames);
    }

    pub(super) fn push_node(&mut self, node: Node, site: Site, frames: &Frames<'_>) -> Idx<Node> {
        let idx = Idx::next(&self.scene.nodes);
        self.scene.nodes.push(node);
        if self.opts.origins {
            let o = self.origin(site, frames);
            self.scene.origins.nodes.push(o);
        }
        idx
    }

    pub(super) fn complete(&mut self, mut node: Idx<Node>, frames: &Frames<'_>) {
        loop {
            match self.booleans.complete(node) {
                Completion::Object(n) => {
                    self.scene.objects.push(n);
                    return;
                }
                Completion::Left => return,
                Completion::Finish(p, right) => {
                    let left = p.left.unwrap_or(right);
                    node = self.push_node(
                        Node::Boolean {
                            op: p.op,
                            left,
                            right,
                        },
                        Site {
                            span: p.span,
                            frame: p.frame,
                        },
                        frames,
                    );
                }
            }
        }
    }
}
