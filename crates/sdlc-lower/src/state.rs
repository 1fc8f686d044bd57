//! The lowering state machine of docs/language.md §2: the CT stack, the current material, the
//! settings, and the objects, fed one expanded statement at a time.
//!
//! This module holds the state and the dispatch of a statement; the submodules hold the
//! statements by what they change: `transforms` (the CT stack), `settings` (scene settings,
//! lights, the camera), `objects` (primitives, booleans and their nodes), `origins` (spans,
//! lines and columns, expansion chains), `meshes`, `pixmaps` and `dialects` (the ECE
//! statements).

mod dialects;
mod meshes;
mod objects;
mod origins;
mod pixmaps;
mod settings;
mod transforms;

use crate::Options;
use crate::booleans::Booleans;
use crate::material;
use origins::{LineCache, MacroNames};
use sdlc_diag::{Diagnostic, registry};
use sdlc_expand::{ExpandedStmt, FrameId, Frames};
use sdlc_ir::{Expansion, Idx, Interner, Material, Scene, Transform};
use sdlc_parser::Keyword;
use sdlc_parser::MAX_DIAGNOSTICS;
use sdlc_parser::ast::Command;
use sdlc_span::{SourceFile, Span};
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use transforms::Level;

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
    /// The CT stack; never empty (the base matrix stays).
    stack: Vec<Level>,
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
        if opts.origins {
            scene.origins.file = src.name().to_string();
        }
        Lowerer {
            src,
            base_dir: base_dir.to_path_buf(),
            opts: *opts,
            scene,
            interner: Interner::new(),
            diags: Vec::new(),
            stack: vec![Level::IDENTITY],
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
            suppressed: 0,
            overflow_pushes: 0,
            csg_overflow: 0,
            csg_overflow_report: 0,
        }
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

    /// The material statements of docs/language.md §2.3: the current material changes.
    fn material_stmt(&mut self, kw: Keyword, cmd: &Command, site: Site, frames: &Frames<'_>) {
        // Only the material keywords come here (`stmt`'s exhaustive dispatch).
        let mut scratch = std::mem::take(&mut self.scratch);
        material::apply(&mut self.cm, cmd, &mut scratch);
        // Almost every material statement is fine: no diagnostic, nothing to hand on.
        let rejected = scratch.iter().any(|d| d.is_error());
        if !scratch.is_empty() {
            for d in scratch.drain(..) {
                self.report(d, site.frame, frames);
            }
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
