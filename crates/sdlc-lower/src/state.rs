//! The lowering state machine of docs/language.md §2: the CT stack, the current material, the
//! settings, and the objects, fed one expanded statement at a time.

mod dialects;
mod meshes;
mod pixmaps;
mod settings;

use crate::affine::Affine;
use crate::booleans::{Booleans, Completion, op_of};
use crate::material::{self, numbers, whole};
use crate::{Options, shapes};
use sdlc_diag::{Diagnostic, registry};
use sdlc_expand::{ExpandedStmt, FrameId, Frames};
use sdlc_ir::{
    Expansion, ExpansionSite, Idx, Interner, Material, Mesh, Node, Origin, Scene, Shape, Transform,
};
use sdlc_parser::Keyword;
use sdlc_parser::MAX_DIAGNOSTICS;
use sdlc_parser::ast::Command;
use sdlc_span::{SourceFile, Span};
use settings::invalid_setting;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

/// Where a statement came from: its span and its innermost expansion.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Site {
    span: Span,
    frame: Option<FrameId>,
}

#[derive(Clone, Debug)]
struct PixmapDef {
    path: String,
    site: Site,
    /// Missing under `--allow-missing`: the IR marks it for a placeholder.
    missing: bool,
}

/// The names of the macros expanded so far, by the span of the name in the `def`, and the
/// last one looked up.
#[derive(Debug, Default)]
struct MacroNames {
    last: Option<(Span, std::sync::Arc<str>)>,
    all: HashMap<Span, std::sync::Arc<str>>,
}

/// The last line a lookup found (see `Lowerer::line_col_cached`).
#[derive(Clone, Copy, Debug)]
struct LineCache {
    start: u32,
    end: u32,
    /// 1-based; 0 before the first lookup.
    line: u32,
    /// The whole line is ASCII.
    ascii: bool,
}

impl LineCache {
    /// Holds no offset (`start > end`).
    const EMPTY: LineCache = LineCache {
        start: 1,
        end: 0,
        line: 0,
        ascii: false,
    };
}

/// Singular-value ratio below which a transform is reported as nearly singular
/// (docs/language.md §5).
const NEAR_SINGULAR: f64 = 1e-10;

/// Lowers expanded statements into a [`Scene`]. Feed it with [`Lowerer::stmt`], then call
/// [`Lowerer::finish`].
#[derive(Debug)]
pub struct Lowerer<'s> {
    src: &'s SourceFile,
    base_dir: PathBuf,
    opts: Options,
    scene: Scene,
    interner: Interner,
    diags: Vec<Diagnostic>,
    /// The CT stack; never empty (the base matrix stays). Each level remembers whether it is
    /// nearly singular, so the warning fires only when a statement crosses the threshold.
    stack: Vec<(Affine, bool)>,
    /// The `push`es still open, innermost last.
    pushes: Vec<Site>,
    /// The interned index of the CT, while it is unchanged.
    ct_idx: Option<Idx<Transform>>,
    cm: Material,
    cm_idx: Option<Idx<Material>>,
    /// The last statement that changed the material.
    cm_site: Option<Site>,
    /// The `texture` statement that set the current texture.
    texture_site: Option<Site>,
    camera: Option<Span>,
    booleans: Booleans,
    meshes: HashMap<PathBuf, meshes::MeshUse>,
    pixmaps: BTreeMap<i32, PixmapDef>,
    /// For each pixmap slot an object uses, the first `texture` statement that asked for it.
    texture_sites: BTreeMap<i32, Site>,
    scratch: Vec<Diagnostic>,
    /// Diagnostics raised inside expansions, by (code, primary span): a statement in a macro
    /// body used a million times is reported once, with a count (the index of the report and
    /// how many repeats were dropped).
    repeats: HashMap<(sdlc_diag::Code, Span), (usize, u64)>,
    /// The last line looked up: (start, end, 1-based number); objects come in source order,
    /// so most lookups hit it.
    line_cache: std::cell::Cell<LineCache>,
    /// The same for the `use` sites of expansion chains, which sit on other lines than the
    /// statements in the macro bodies, so that neither lookup evicts the other.
    use_line_cache: std::cell::Cell<LineCache>,
    /// The chain of `use` sites of each frame, once an origin in it was made.
    frame_chains: std::cell::RefCell<Vec<Option<Expansion>>>,
    /// The frames `chain` is building (kept to save an allocation per new frame).
    chain_scratch: std::cell::RefCell<Vec<FrameId>>,
    /// Each macro's name, by the span of the name in its `def`.
    macro_names: std::cell::RefCell<MacroNames>,
    /// The 0-based index of the file's last line.
    last_line: usize,
    /// Diagnostics not recorded because [`MAX_DIAGNOSTICS`] were recorded already.
    suppressed: u64,
    /// `push`es beyond [`Options::max_push_depth`]: counted, not stacked (an error was
    /// reported at the first), so a `pop` first takes one of these back.
    overflow_pushes: u64,
    /// Booleans ignored for nesting too deep, and the index of the one report about them.
    csg_overflow: u64,
    csg_overflow_report: usize,
}

impl<'s> Lowerer<'s> {
    pub fn new(src: &'s SourceFile, base_dir: &Path, opts: &Options) -> Self {
        let mut scene = Scene::empty();
        scene.origins.file = src.name().to_string();
        Lowerer {
            src,
            base_dir: base_dir.to_path_buf(),
            opts: *opts,
            scene,
            interner: Interner::new(),
            diags: Vec::new(),
            stack: vec![(Affine::IDENTITY, false)],
            pushes: Vec::new(),
            ct_idx: None,
            cm: Material::default(),
            cm_idx: None,
            cm_site: None,
            texture_site: None,
            camera: None,
            booleans: Booleans::default(),
            meshes: HashMap::new(),
            pixmaps: BTreeMap::new(),
            texture_sites: BTreeMap::new(),
            scratch: Vec::new(),
            repeats: HashMap::new(),
            line_cache: std::cell::Cell::new(LineCache::EMPTY),
            use_line_cache: std::cell::Cell::new(LineCache::EMPTY),
            frame_chains: std::cell::RefCell::new(Vec::new()),
            chain_scratch: std::cell::RefCell::new(Vec::new()),
            macro_names: std::cell::RefCell::new(MacroNames::default()),
            last_line: src.line_index(u32::MAX),
            suppressed: 0,
            overflow_pushes: 0,
            csg_overflow: 0,
            csg_overflow_report: 0,
        }
    }

    fn ct(&self) -> Affine {
        self.stack.last().map_or(Affine::IDENTITY, |l| l.0)
    }

    fn set_ct(&mut self, m: Affine, near_singular: bool) {
        if let Some(top) = self.stack.last_mut() {
            *top = (m, near_singular);
        }
        self.ct_idx = None;
    }

    fn report(&mut self, d: Diagnostic, frame: Option<FrameId>, frames: &Frames<'_>) {
        // The same cap as the parser's: a million `union`s must not make a million reports.
        if self.diags.len() >= MAX_DIAGNOSTICS {
            self.suppressed += 1;
            return;
        }
        if frame.is_some() {
            let key = (d.code, d.primary_span());
            if let Some(seen) = self.repeats.get_mut(&key) {
                seen.1 += 1;
                return;
            }
            self.repeats.insert(key, (self.diags.len(), 0));
        }
        self.diags.push(d.with_expansion(frames.steps(frame)));
    }

    /// 1-based line and column of a byte offset, as `SourceFile::line_col` computes them,
    /// with a fast path for ASCII lines and a one-line cache.
    fn line_col(&self, offset: u32) -> (u32, u32) {
        self.line_col_cached(&self.line_cache, offset)
    }

    /// [`Lowerer::line_col`] with the one-line cache `cache`: the line's start, end and
    /// 1-based number, and whether it is all ASCII (so a column is an offset, without
    /// scanning the line again for every lookup: `use`s of a body sit on one long line).
    fn line_col_cached(&self, cache: &std::cell::Cell<LineCache>, offset: u32) -> (u32, u32) {
        let c = cache.get();
        let c = if c.start <= offset && offset <= c.end {
            c
        } else {
            // Usually one of the next few lines (objects come in order); otherwise a binary
            // search.
            let ahead =
                (c.line as usize..(c.line as usize + 4).min(self.last_line + 1)).find(|&i| {
                    let r = self.src.line_range(i);
                    offset > c.end && r.start as u32 <= offset && offset <= r.end as u32
                });
            let i = ahead.unwrap_or_else(|| self.src.line_index(offset));
            let r = self.src.line_range(i);
            let ascii = self
                .src
                .bytes()
                .get(r.clone())
                .is_some_and(<[u8]>::is_ascii);
            let c = LineCache {
                start: r.start as u32,
                end: r.end as u32,
                line: u32::try_from(i + 1).unwrap_or(u32::MAX),
                ascii,
            };
            cache.set(c);
            c
        };
        // (An offset between lines, in a CRLF, is not in the line found: the general case.)
        if c.ascii && c.start <= offset && offset <= c.end {
            return (c.line, offset - c.start + 1);
        }
        match self.src.bytes().get(c.start as usize..offset as usize) {
            Some(p) if p.is_ascii() => (c.line, offset - c.start + 1),
            _ => {
                let lc = self.src.line_col(offset);
                (lc.line, lc.column)
            }
        }
    }

    fn origin(&self, site: Site, frames: &Frames<'_>) -> Origin {
        let (line, column) = self.line_col(site.span.start);
        Origin {
            span: [site.span.start, site.span.end],
            line,
            column,
            expansion: site
                .frame
                .map_or_else(Expansion::new, |id| self.chain(id, frames)),
        }
    }

    /// The chain of `use` sites of frame `id` (`Frames::chain`, innermost first), built once
    /// per frame and shared by every origin in it: a macro body's objects share their
    /// frames, so no origin copies a site, and the line and column of each `use` (which sits
    /// on another line than the body, defeating `line_col`'s one-line cache) are looked up
    /// once.
    fn chain(&self, id: FrameId, frames: &Frames<'_>) -> Expansion {
        let mut cache = self.frame_chains.borrow_mut();
        if let Some(Some(chain)) = cache.get(id.index()) {
            return chain.clone();
        }
        // The frames from `id` outwards up to the first one built already (parents point
        // strictly backwards, `Frames`' invariant, so this ends), then built outside in.
        let mut todo = std::mem::take(&mut *self.chain_scratch.borrow_mut());
        todo.clear();
        let mut next = Some(id);
        let mut outer = Expansion::new();
        while let Some(at) = next {
            if let Some(Some(chain)) = cache.get(at.index()) {
                outer = chain.clone();
                break;
            }
            let Some(f) = frames.get(at) else {
                break;
            };
            todo.push(at);
            next = f.parent.filter(|p| *p < at);
        }
        if cache.len() <= id.index() {
            cache.resize(id.index() + 1, None);
        }
        for &at in todo.iter().rev() {
            let Some(f) = frames.get(at) else {
                continue;
            };
            let (line, column) = self.line_col_cached(&self.use_line_cache, f.use_span.start);
            outer = Expansion::within(
                ExpansionSite {
                    name: self.macro_name(f),
                    span: [f.use_span.start, f.use_span.end],
                    line,
                    column,
                },
                &outer,
            );
            if let Some(slot) = cache.get_mut(at.index()) {
                *slot = Some(outer.clone());
            }
        }
        *self.chain_scratch.borrow_mut() = todo;
        outer
    }

    /// The name of the macro a frame expands, shared by every site of that macro (one
    /// string per `def`, not one per expansion).
    fn macro_name(&self, f: &sdlc_expand::Frame<'_>) -> std::sync::Arc<str> {
        let mut names = self.macro_names.borrow_mut();
        // Most new frames expand the macro the previous one did: check it before hashing.
        if let Some((span, name)) = &names.last
            && *span == f.def_span
        {
            return name.clone();
        }
        let name = names
            .all
            .entry(f.def_span)
            .or_insert_with(|| f.name.into())
            .clone();
        names.last = Some((f.def_span, name.clone()));
        name
    }

    /// Lowers one statement. `frames` must hold the statement's frame.
    pub fn stmt(&mut self, s: ExpandedStmt<'_>, frames: &Frames<'_>) {
        let Some(cmd) = s.command() else {
            return;
        };
        let site = Site {
            span: s.stmt.span,
            frame: s.frame,
        };
        let kw = cmd.keyword;
        match kw {
            Keyword::Background
            | Keyword::GlobalAmbient
            | Keyword::MinReflectivity
            | Keyword::MinTransparency
            | Keyword::MaxRecursionDepth => self.setting(kw, cmd, site, frames),
            Keyword::Light => self.light(cmd, site, frames),
            Keyword::Camera => self.camera(cmd, site, frames),
            Keyword::Translate
            | Keyword::Scale
            | Keyword::Rotate
            | Keyword::IdentityAffine
            | Keyword::Push
            | Keyword::Pop => self.transform_stmt(kw, cmd, site, frames),
            Keyword::Ambient
            | Keyword::Diffuse
            | Keyword::Specular
            | Keyword::Emissive
            | Keyword::SpecularExponent
            | Keyword::SpecularFraction
            | Keyword::SurfaceRoughness
            | Keyword::SpeedOfLight
            | Keyword::Transparency
            | Keyword::Reflectivity
            | Keyword::Texture
            | Keyword::TextureType
            | Keyword::Parameters
            | Keyword::DefaultMaterials => self.material_stmt(kw, cmd, site, frames),
            Keyword::MakePixmap => self.make_pixmap(cmd, site, frames),
            Keyword::Mesh
            | Keyword::Pawn
            | Keyword::Wineglass
            | Keyword::TaperedCylinder
            | Keyword::Sphere
            | Keyword::Cube
            | Keyword::Cylinder
            | Keyword::Cone
            | Keyword::Torus
            | Keyword::Plane
            | Keyword::Square
            | Keyword::Tetrahedron
            | Keyword::Octahedron
            | Keyword::Dodecahedron
            | Keyword::Icosahedron
            | Keyword::Buckyball
            | Keyword::Diamond
            | Keyword::Teapot => self.object(kw, cmd, site, frames),
            Keyword::Extrude => self.extrude(cmd, site, frames),
            Keyword::TaperedTube => self.tapered_tube(cmd, site, frames),
            Keyword::TexturedCube => self.textured_cube(cmd, site, frames),
            Keyword::BackgroundImage => self.background_image(cmd, site, frames),
            Keyword::Union | Keyword::Intersection | Keyword::Difference => {
                self.boolean(kw, cmd, site, frames)
            }
            // Parsed into `def`/`use` nodes, which expansion removes.
            Keyword::Def | Keyword::Use => {}
        }
    }

    /// The scene settings of docs/language.md §2.1 (other than lights and the camera).
    fn setting(&mut self, kw: Keyword, cmd: &Command, site: Site, frames: &Frames<'_>) {
        match kw {
            Keyword::Background => {
                if let Some(c) = numbers::<3>(cmd) {
                    self.scene.settings.background = c;
                }
            }
            Keyword::GlobalAmbient => {
                if let Some(c) = numbers::<3>(cmd) {
                    self.scene.settings.global_ambient = c;
                }
            }
            Keyword::MinReflectivity | Keyword::MinTransparency => {
                let Some([v]) = numbers::<1>(cmd) else {
                    return;
                };
                if v < 0.0 {
                    let d = invalid_setting(cmd, 0, format!("negative `{}`", kw.name()))
                        .with_primary_label("must be 0 or more");
                    self.report(d, site.frame, frames);
                } else if kw == Keyword::MinReflectivity {
                    self.scene.settings.min_reflectivity = v;
                } else {
                    self.scene.settings.min_transparency = v;
                }
            }
            Keyword::MaxRecursionDepth => {
                let Some([v]) = numbers::<1>(cmd) else {
                    return;
                };
                let n = whole(v);
                let max = sdlc_ir::MAX_RECURSION_DEPTH;
                if n < 0 || n as u32 > max {
                    let d = invalid_setting(
                        cmd,
                        0,
                        format!("`maxRecursionDepth` {n} is outside 0 to {max}"),
                    )
                    .with_primary_label(format!("expected 0 to {max}"));
                    self.report(d, site.frame, frames);
                } else {
                    self.scene.settings.max_recursion_depth = n as u32;
                }
            }
            _ => {}
        }
    }

    /// The transformations and the CT stack of docs/language.md §2.2.
    fn transform_stmt(&mut self, kw: Keyword, cmd: &Command, site: Site, frames: &Frames<'_>) {
        match kw {
            Keyword::Translate => {
                if let Some([x, y, z]) = numbers::<3>(cmd) {
                    self.transform(Affine::translation(x, y, z), cmd, site, frames);
                }
            }
            Keyword::Scale => {
                let Some([x, y, z]) = numbers::<3>(cmd) else {
                    return;
                };
                if let Some(i) = [x, y, z].iter().position(|v| *v == 0.0) {
                    let span = cmd.args.get(i).map_or(cmd.keyword_span, |a| a.span);
                    let d =
                        Diagnostic::new(registry::SINGULAR_TRANSFORM, span, "scale factor of zero")
                            .with_primary_label("this flattens every object to nothing")
                            .with_note("the statement is ignored")
                            .with_help("to make something thin, use a small factor such as 0.01");
                    self.report(d, site.frame, frames);
                    return;
                }
                self.transform(Affine::scaling(x, y, z), cmd, site, frames);
            }
            Keyword::Rotate => {
                let Some([a, x, y, z]) = numbers::<4>(cmd) else {
                    return;
                };
                match Affine::rotation(a, [x, y, z]) {
                    Some(m) => self.transform(m, cmd, site, frames),
                    None => {
                        let span = match (cmd.args.get(1), cmd.args.get(3)) {
                            (Some(b), Some(e)) => b.span.to(e.span),
                            _ => cmd.keyword_span,
                        };
                        let d = Diagnostic::new(
                            registry::ZERO_ROTATION_AXIS,
                            span,
                            "rotation about the zero vector",
                        )
                        .with_primary_label("this axis has no direction")
                        .with_note("the statement is ignored")
                        .with_help("give the axis as a non-zero vector, such as `0 0 1` for z");
                        self.report(d, site.frame, frames);
                    }
                }
            }
            Keyword::IdentityAffine => self.set_ct(Affine::IDENTITY, false),
            Keyword::Push if self.stack.len() > self.opts.max_push_depth => {
                if self.overflow_pushes == 0 {
                    let d = Diagnostic::new(
                        registry::TRANSFORM_STACK_TOO_DEEP,
                        site.span,
                        format!(
                            "`push` nests deeper than {} levels",
                            self.opts.max_push_depth
                        ),
                    )
                    .with_primary_label("the transform stack is full here")
                    .with_help("every `push` needs a matching `pop`; look for a macro that pushes without popping");
                    self.report(d, site.frame, frames);
                }
                self.overflow_pushes += 1;
            }
            Keyword::Pop if self.overflow_pushes > 0 => self.overflow_pushes -= 1,
            Keyword::Push => {
                let top = self
                    .stack
                    .last()
                    .copied()
                    .unwrap_or((Affine::IDENTITY, false));
                self.stack.push(top);
                self.pushes.push(site);
            }
            Keyword::Pop => {
                if self.stack.len() <= 1 {
                    let d = Diagnostic::new(
                        registry::POP_UNDERFLOW,
                        site.span,
                        "`pop` without a matching `push`",
                    )
                    .with_primary_label("nothing to pop")
                    .with_note("the statement is ignored");
                    self.report(d, site.frame, frames);
                } else {
                    self.stack.pop();
                    self.pushes.pop();
                    self.ct_idx = None;
                }
            }
            _ => {}
        }
    }

    /// The material statements of docs/language.md §2.3: the current material changes.
    fn material_stmt(&mut self, kw: Keyword, cmd: &Command, site: Site, frames: &Frames<'_>) {
        // Only the material keywords come here (`stmt`'s exhaustive dispatch).
        let mut scratch = std::mem::take(&mut self.scratch);
        let before = scratch.len();
        material::apply(&mut self.cm, cmd, &mut scratch);
        let rejected = scratch.len() > before && scratch.iter().any(|d| d.is_error());
        for d in scratch.drain(..) {
            self.report(d, site.frame, frames);
        }
        self.scratch = scratch;
        if !rejected {
            self.cm_idx = None;
            self.cm_site = Some(site);
            if matches!(kw, Keyword::Texture | Keyword::TextureType) {
                let span = cmd.args.first().map_or(site.span, |a| a.span);
                self.texture_site = Some(Site { span, ..site });
                // Checked at the end even if no object takes this texture (SDL2010).
                if self.cm.texture > 0 {
                    self.texture_sites
                        .entry(self.cm.texture)
                        .or_insert(Site { span, ..site });
                }
            }
        }
    }

    /// The objects of docs/language.md §2.4 that are one primitive (a shape or a mesh).
    fn object(&mut self, kw: Keyword, cmd: &Command, site: Site, frames: &Frames<'_>) {
        match kw {
            Keyword::Mesh => {
                let Some(arg) = cmd.args.first() else {
                    return;
                };
                let Some(word) = arg.word() else {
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
    fn boolean(&mut self, kw: Keyword, cmd: &Command, site: Site, frames: &Frames<'_>) {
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

    fn transform(&mut self, m: Affine, cmd: &Command, site: Site, frames: &Frames<'_>) {
        let (old, was_bad) = self
            .stack
            .last()
            .copied()
            .unwrap_or((Affine::IDENTITY, false));
        let new = old.then(&m);
        if !new.is_finite() {
            let d = Diagnostic::new(
                registry::SINGULAR_TRANSFORM,
                site.span,
                "this transform makes the current transformation overflow",
            )
            .with_primary_label("the matrix would hold infinite numbers")
            .with_note("the statement is ignored");
            self.report(d, site.frame, frames);
            return;
        }
        // Translations leave the 3x3 part alone and rotations are orthogonal, so only a
        // `scale` changes the singular values.
        let bad = if cmd.keyword == Keyword::Scale {
            new.conditioning() < NEAR_SINGULAR
        } else {
            was_bad
        };
        if bad && !was_bad {
            let d = Diagnostic::new(
                registry::NEAR_SINGULAR_TRANSFORM,
                site.span,
                "the current transformation is nearly singular",
            )
            .with_primary_label(format!(
                "after this `{}` the transformation squashes space by a factor of more than 10^10",
                cmd.keyword.name()
            ))
            .with_note("objects under a nearly singular transform render badly")
            .with_help("use scale factors of similar size, or undo the squashing with `pop`");
            self.report(d, site.frame, frames);
        }
        self.set_ct(new, bad);
    }

    /// An object whose geometry is the mesh file `word` (`mesh`, `pawn`, `wineglass`).
    fn mesh_object(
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
    fn missing_object(&mut self, word: &str, site: Site, frames: &Frames<'_>) {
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

    fn primitive(&mut self, shape: Shape, site: Site, frames: &Frames<'_>) {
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
                if new {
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

    fn push_node(&mut self, node: Node, site: Site, frames: &Frames<'_>) -> Idx<Node> {
        let idx = Idx::next(&self.scene.nodes);
        self.scene.nodes.push(node);
        let o = self.origin(site, frames);
        self.scene.origins.nodes.push(o);
        idx
    }

    fn complete(&mut self, mut node: Idx<Node>, frames: &Frames<'_>) {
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

    /// The end of the stream: unfinished booleans and pushes, pixmaps, the `needs` summary.
    pub fn finish(mut self, frames: &Frames<'_>) -> (Scene, Vec<Diagnostic>) {
        let pending = std::mem::take(&mut self.booleans.pending);
        for p in &pending {
            let (msg, label) = match p.left {
                Some(_) => (
                    "is missing its right operand",
                    "one object follows, two are needed",
                ),
                None => ("is missing both operands", "no object follows"),
            };
            let word = match p.op {
                sdlc_ir::BoolOp::Union => "union",
                sdlc_ir::BoolOp::Intersection => "intersection",
                sdlc_ir::BoolOp::Difference => "difference",
            };
            let d = Diagnostic::new(registry::MISSING_OPERAND, p.span, format!("`{word}` {msg}"))
                .with_primary_label(label)
                .with_note("a boolean combines the next two objects of the scene");
            self.report(d, p.frame, frames);
            // Keep what was built, so the partial scene shows it.
            if let Some(left) = p.left {
                self.scene.objects.push(left);
            }
        }
        // The fix (docs/editors.md): a `pop` at the end of the file, on a line of its own;
        // it changes no object, since none follows it.
        let bytes = self.src.bytes();
        let end = u32::try_from(bytes.len()).unwrap_or(u32::MAX);
        let pop = if bytes.is_empty() || bytes.ends_with(b"\n") {
            "pop\n"
        } else {
            "\npop\n"
        };
        for site in std::mem::take(&mut self.pushes) {
            let d = Diagnostic::new(registry::UNCLOSED_PUSH, site.span, "`push` is never popped")
                .with_primary_label("still open at the end of the file")
                .with_help("add a matching `pop`")
                .with_fix(
                    "add `pop` at the end of the file",
                    Span::new(site.span.file, end, end),
                    pop,
                    sdlc_diag::Applicability::MachineApplicable,
                );
            self.report(d, site.frame, frames);
        }
        self.finish_pixmaps(frames);
        self.scene.needs = sdlc_ir::Needs::of(&self.scene);
        for &(idx, more) in self.repeats.values() {
            if more > 0
                && let Some(d) = self.diags.get_mut(idx)
            {
                d.notes.push(format!(
                    "reported once: other expansions of this statement give the same problem {more} more times"
                ));
            }
        }
        if self.csg_overflow > 1
            && let Some(d) = self.diags.get_mut(self.csg_overflow_report)
            && d.code == registry::CSG_TOO_DEEP
        {
            d.notes.push(format!(
                "{} more booleans nested this deep were ignored too",
                self.csg_overflow - 1
            ));
        }
        if self.suppressed > 0
            && let Some(last) = self.diags.last_mut()
        {
            last.notes.push(format!(
                "sdlc reports at most {MAX_DIAGNOSTICS} diagnostics per stage and file; \
                 {} more were found but not reported",
                self.suppressed
            ));
        }
        (self.scene, self.diags)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cached_line_col_agrees_with_the_source_file() {
        for text in [
            b"ab\r\ncube \xe2\x80\x93x\n\nsphere \x96 y\nlast".to_vec(),
            b"a\n".to_vec(),
            b"\n\n\nx\n".to_vec(),
        ] {
            check_line_col(text);
        }
    }

    fn check_line_col(text: Vec<u8>) {
        let src = SourceFile::new("t", text.clone());
        let l = Lowerer::new(&src, Path::new("."), &Options::default());
        // In order, backwards, and jumping about: the cache must never change the answer.
        let offsets: Vec<u32> = (0..=text.len() as u32)
            .chain((0..=text.len() as u32).rev())
            .chain([3, 20, 0, 9, 9, 27, 4])
            .collect();
        for o in offsets {
            let lc = src.line_col(o);
            assert_eq!(l.line_col(o), (lc.line, lc.column), "offset {o}");
        }
    }
}
