//! Validation: after it passes, back ends may index the arenas without checks.
//!
//! Checks, each with its own code: references in range and booleans pointing backwards
//! (SDL4003), finite numbers (SDL4004), and values in their meaningful ranges (SDL4005: among
//! them origin spans that start after they end). A transform that a primitive uses and that
//! is singular ([`Transform::inverse`]) is an SDL4005 *warning*: the object is left out of
//! the image. Every diagnostic names the offending field by its JSON path; given the IR's
//! text ([`validate_text`]), it also points at that value, otherwise at offset 0.
//!
//! A back end takes a [`Validated`] scene, which only this module can make: the one check of
//! the IR that every back end trusts.

use crate::{
    FORMAT, MAX_RECURSION_DEPTH, MaterialField, Node, Scene, Shape, Transform, VERSION, Vec3,
};
use sdlc_diag::{Code, Diagnostic, Severity, registry};
use sdlc_span::{FileId, Span};

/// Stop after this many problems: a broken file needs no more to be understood.
const MAX_REPORTS: usize = 100;

/// A scene that passed validation with no errors (warnings allowed): every index is in
/// range, every boolean points backwards, every number is finite and in range, every origin
/// span is ordered. Only [`validated`] (and [`Validated::new`]) make one.
#[derive(Clone, Copy, Debug)]
pub struct Validated<'a> {
    scene: &'a Scene,
}

impl<'a> Validated<'a> {
    /// Validates `scene`: the scene, or the errors [`validated`] reports (warnings are
    /// dropped). The one warning, a singular transform, is not even looked for when the
    /// scene has no errors: warnings never make a scene invalid, and a back end diagnoses a
    /// singular transform itself when it inverts it (the renderer, in its own words, at the
    /// object), so it need not be inverted twice. Only for a scene with errors is the whole
    /// validation run, so that the errors are [`validated`]'s to the letter (its warnings
    /// count towards the limit of reports).
    pub fn new(scene: &'a Scene) -> Result<Self, Vec<Diagnostic>> {
        let errors_only = run(scene, FileId::default(), Warnings::Skip);
        if !errors_only.iter().any(|(d, _)| d.is_error()) {
            return Ok(Validated { scene });
        }
        match validated(scene, FileId::default()) {
            (Some(v), _) => Ok(v),
            (None, diags) => Err(diags.into_iter().filter(Diagnostic::is_error).collect()),
        }
    }

    pub fn scene(&self) -> &'a Scene {
        self.scene
    }
}

impl std::ops::Deref for Validated<'_> {
    type Target = Scene;
    fn deref(&self) -> &Scene {
        self.scene
    }
}

/// Validates a scene: the validated scene when there are no errors, and every diagnostic
/// (errors and warnings, in file `file` at offset 0).
pub fn validated(scene: &Scene, file: FileId) -> (Option<Validated<'_>>, Vec<Diagnostic>) {
    let diags = validate_in(scene, file);
    let ok = !diags.iter().any(Diagnostic::is_error);
    (ok.then_some(Validated { scene }), diags)
}

/// Validates a scene (diagnostics in file 0).
pub fn validate(scene: &Scene) -> Vec<Diagnostic> {
    validate_in(scene, FileId::default())
}

/// Validates a scene, with diagnostics at the start of `file`.
pub fn validate_in(scene: &Scene, file: FileId) -> Vec<Diagnostic> {
    run(scene, file, Warnings::Report)
        .into_iter()
        .map(|(d, _)| d)
        .collect()
}

/// Validates a scene read from `text` (the JSON it was parsed from, file `file`): each
/// diagnostic points at the offending value, or at the innermost part of its path that the
/// text has (a missing field's object).
pub fn validate_text(scene: &Scene, file: FileId, text: &[u8]) -> Vec<Diagnostic> {
    run(scene, file, Warnings::Report)
        .into_iter()
        .map(|(mut d, path)| {
            if let Some(range) = crate::locate::locate(text, &path) {
                let span = Span::from_range(file, range);
                if let Some(label) = d.labels.iter_mut().find(|l| l.primary) {
                    label.span = span;
                }
                d = d.with_primary_label("this value");
            }
            d
        })
        .collect()
}

/// SDL4005 errors for the origin spans that reach past the end of the file they name, which
/// is `source_len` bytes long (the caller read it: validation never touches the file
/// system). Located in the IR `text` (file `file`) like [`validate_text`]. A span past the end
/// means the IR was lowered from another version of the file, so its diagnostics would point
/// at the wrong text.
pub fn validate_origins_within(
    scene: &Scene,
    file: FileId,
    text: &[u8],
    source_len: u32,
) -> Vec<Diagnostic> {
    let o = &scene.origins;
    let mut out = Vec::new();
    for (name, list) in [
        ("nodes", &o.nodes),
        ("lights", &o.lights),
        ("materials", &o.materials),
    ] {
        for (i, origin) in list.iter().enumerate() {
            let sites = origin.expansion.iter().enumerate().map(|(k, site)| {
                (
                    format!("origins.{name}[{i}].expansion[{k}].span"),
                    site.span,
                )
            });
            for (path, [start, end]) in
                std::iter::once((format!("origins.{name}[{i}].span"), origin.span)).chain(sites)
            {
                if out.len() >= MAX_REPORTS || end <= source_len {
                    continue;
                }
                let mut d = Diagnostic::new(
                    registry::IR_INVALID_VALUE,
                    Span::new(file, 0, 0),
                    format!(
                        "`{path}` is [{start}, {end}], past the end of `{}` ({source_len} bytes)",
                        o.file
                    ),
                )
                .with_help(
                    "lower the scene again: the IR was made from another version of the file",
                );
                if let Some(range) = crate::locate::locate(text, &path) {
                    d = d.with_primary_label("this value");
                    if let Some(label) = d.labels.iter_mut().find(|l| l.primary) {
                        label.span = Span::from_range(file, range);
                    }
                }
                out.push(d);
            }
        }
    }
    out
}

/// Whether a validation looks for the problems that are only warnings (singular transforms).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Warnings {
    Report,
    Skip,
}

fn run(scene: &Scene, file: FileId, warnings: Warnings) -> Vec<(Diagnostic, String)> {
    let mut v = Validator {
        span: Span::new(file, 0, 0),
        diags: Vec::new(),
        warnings,
    };
    v.scene(scene);
    v.diags
}

struct Validator {
    span: Span,
    /// Each problem with the JSON path of the value it is about.
    diags: Vec<(Diagnostic, String)>,
    warnings: Warnings,
}

impl Validator {
    /// SDL4005 warnings for the singular transforms that primitives use, once per transform.
    fn singular(&mut self, s: &Scene) {
        let mut used = vec![false; s.transforms.len()];
        for n in &s.nodes {
            if let Node::Primitive { transform, .. } = n
                && let Some(u) = used.get_mut(transform.index())
            {
                *u = true;
            }
        }
        for (i, t) in s.transforms.iter().enumerate() {
            if used[i] && t.0.iter().all(|v| v.is_finite()) && Transform::inverse(t).is_none() {
                let d = Diagnostic::new(
                    registry::IR_INVALID_VALUE,
                    self.span,
                    format!("`transforms[{i}]` is singular: it has no inverse"),
                )
                .with_severity(Severity::Warning)
                .with_note("the objects that use it are left out of the image");
                self.push(d, format!("transforms[{i}]"));
            }
        }
    }

    /// SDL4005 for origin spans that start after they end.
    fn origins(&mut self, s: &Scene) {
        let o = &s.origins;
        for (name, list) in [
            ("nodes", &o.nodes),
            ("lights", &o.lights),
            ("materials", &o.materials),
        ] {
            for (i, origin) in list.iter().enumerate() {
                self.span_pair(&|| format!("origins.{name}[{i}].span"), origin.span);
                for (k, site) in origin.expansion.iter().enumerate() {
                    self.span_pair(
                        &|| format!("origins.{name}[{i}].expansion[{k}].span"),
                        site.span,
                    );
                }
            }
        }
    }

    /// `path` is built only for a span that is out of order (most scenes have none, and a big
    /// one has a span per node).
    fn span_pair(&mut self, path: &dyn Fn() -> String, [start, end]: [u32; 2]) {
        if Span::checked(self.span.file, start, end).is_none() {
            let path = path();
            self.report(
                registry::IR_INVALID_VALUE,
                path.clone(),
                format!("`{path}` is [{start}, {end}]: it starts after it ends"),
            );
        }
    }

    fn report(&mut self, code: Code, path: String, msg: String) {
        self.push(Diagnostic::new(code, self.span, msg), path);
    }

    fn push(&mut self, d: Diagnostic, path: String) {
        if self.diags.len() < MAX_REPORTS {
            self.diags.push((d, path));
        }
    }

    fn finite(&mut self, path: &dyn Fn() -> String, v: f64) {
        if !v.is_finite() {
            let path = path();
            self.report(
                registry::IR_NON_FINITE,
                path.clone(),
                format!("`{path}` is {v}"),
            );
        }
    }

    fn vec3(&mut self, path: &dyn Fn() -> String, v: &Vec3) {
        for (i, c) in v.iter().enumerate() {
            self.finite(&|| format!("{}[{i}]", path()), *c);
        }
    }

    fn non_negative(&mut self, path: &dyn Fn() -> String, v: &Vec3) {
        if v.iter().any(|c| *c < 0.0) {
            let path = path();
            self.report(
                registry::IR_INVALID_VALUE,
                path.clone(),
                format!("`{path}` has a negative component"),
            );
        }
    }

    fn index(&mut self, path: &dyn Fn() -> String, idx: usize, len: usize, what: &str) {
        if idx >= len {
            let path = path();
            self.report(
                registry::IR_BAD_REFERENCE,
                path.clone(),
                format!("`{path}` is {idx}, but there are {len} {what}"),
            );
        }
    }

    /// The format and version, the settings and the lights.
    fn settings(&mut self, s: &Scene) {
        if s.format != FORMAT || s.version != VERSION {
            self.report(
                registry::IR_VERSION,
                "format".into(),
                format!(
                    "format `{}` version {} is not `{FORMAT}` version {VERSION}",
                    s.format, s.version
                ),
            );
        }
        let st = &s.settings;
        self.vec3(&|| "settings.background".into(), &st.background);
        self.vec3(&|| "settings.global_ambient".into(), &st.global_ambient);
        self.finite(&|| "settings.min_reflectivity".into(), st.min_reflectivity);
        self.finite(&|| "settings.min_transparency".into(), st.min_transparency);
        if st.max_recursion_depth > MAX_RECURSION_DEPTH {
            self.report(
                registry::IR_INVALID_VALUE,
                "settings.max_recursion_depth".into(),
                format!(
                    "`settings.max_recursion_depth` is {}, the most is {MAX_RECURSION_DEPTH}",
                    st.max_recursion_depth
                ),
            );
        }
        let c = &st.camera;
        self.vec3(&|| "settings.camera.eye".into(), &c.eye);
        self.vec3(&|| "settings.camera.look".into(), &c.look);
        self.vec3(&|| "settings.camera.up".into(), &c.up);
        self.finite(&|| "settings.camera.view_angle".into(), c.view_angle);
        if !(c.view_angle > 0.0 && c.view_angle < 180.0) && c.view_angle.is_finite() {
            self.report(
                registry::IR_INVALID_VALUE,
                "settings.camera.view_angle".into(),
                format!(
                    "`settings.camera.view_angle` is {}, expected between 0 and 180",
                    c.view_angle
                ),
            );
        }
        for (i, l) in s.lights.iter().enumerate() {
            self.vec3(&|| format!("lights[{i}].position"), &l.position);
            self.vec3(&|| format!("lights[{i}].color"), &l.color);
        }
    }

    /// Every material's fields, by the one walk of `Material::fields`.
    fn materials(&mut self, s: &Scene) {
        for (i, m) in s.materials.iter().enumerate() {
            let p = |f: &str| format!("materials[{i}].{f}");
            for field in m.fields() {
                match field {
                    MaterialField::Colour(name, c) => {
                        self.vec3(&|| p(name), c);
                        self.non_negative(&|| p(name), c);
                    }
                    MaterialField::Scalar(name, v) => self.finite(&|| p(name), v),
                    // Checked against the pixmaps below.
                    MaterialField::Texture(_) => {}
                    MaterialField::Parameters(params) => {
                        for (k, v) in params.iter().enumerate() {
                            self.finite(&|| format!("materials[{i}].parameters[{k}]"), *v);
                        }
                    }
                }
            }
            if m.speed_of_light <= 0.0 {
                self.report(
                    registry::IR_INVALID_VALUE,
                    p("speed_of_light"),
                    format!(
                        "`{}` is {}, it must be positive",
                        p("speed_of_light"),
                        m.speed_of_light
                    ),
                );
            }
            if m.specular_exponent < 0.0 {
                self.report(
                    registry::IR_INVALID_VALUE,
                    p("specular_exponent"),
                    format!("`{}` is negative", p("specular_exponent")),
                );
            }
            if m.texture > 0 && !s.pixmaps.iter().any(|px| px.slot == m.texture as u32) {
                self.report(
                    registry::IR_BAD_REFERENCE,
                    p("texture"),
                    format!(
                        "`{}` is {}, but no pixmap has that slot",
                        p("texture"),
                        m.texture
                    ),
                );
            }
        }
    }

    /// Every transform: twelve finite numbers.
    fn transforms(&mut self, s: &Scene) {
        for (i, t) in s.transforms.iter().enumerate() {
            for (k, v) in t.0.iter().enumerate() {
                self.finite(&|| format!("transforms[{i}][{k}]"), *v);
            }
        }
    }

    /// The nodes and objects: indices in range, booleans referring backwards only.
    fn nodes(&mut self, s: &Scene) {
        for (i, n) in s.nodes.iter().enumerate() {
            match n {
                Node::Primitive {
                    shape,
                    transform,
                    material,
                } => {
                    let p = |f: &str| format!("nodes[{i}].primitive.{f}");
                    self.index(
                        &|| p("transform"),
                        transform.index(),
                        s.transforms.len(),
                        "transforms",
                    );
                    self.index(
                        &|| p("material"),
                        material.index(),
                        s.materials.len(),
                        "materials",
                    );
                    match shape {
                        Shape::Mesh(m) => {
                            self.index(&|| p("shape.mesh"), m.index(), s.meshes.len(), "meshes")
                        }
                        Shape::TaperedCylinder(r) => {
                            self.finite(&|| p("shape.tapered_cylinder"), *r)
                        }
                        // Named shapes carry no data to check.
                        Shape::Sphere
                        | Shape::Cube
                        | Shape::Cylinder
                        | Shape::Cone
                        | Shape::Torus
                        | Shape::Plane
                        | Shape::Square
                        | Shape::Tetrahedron
                        | Shape::Octahedron
                        | Shape::Dodecahedron
                        | Shape::Icosahedron
                        | Shape::Buckyball
                        | Shape::Diamond
                        | Shape::Teapot => {}
                    }
                }
                Node::Boolean { left, right, .. } => {
                    for (side, idx) in [("left", left), ("right", right)] {
                        if idx.index() >= i {
                            self.report(
                                registry::IR_BAD_REFERENCE,
                                format!("nodes[{i}].boolean.{side}"),
                                format!(
                                    "`nodes[{i}].boolean.{side}` is {}, but a boolean may only refer to earlier nodes",
                                    idx.index()
                                ),
                            );
                        }
                    }
                }
            }
        }
        for (i, o) in s.objects.iter().enumerate() {
            self.index(
                &|| format!("objects[{i}]"),
                o.index(),
                s.nodes.len(),
                "nodes",
            );
        }
    }

    /// Meshes (faces against their vertex and normal lists) and pixmap slots.
    fn meshes(&mut self, s: &Scene) {
        for (i, m) in s.meshes.iter().enumerate() {
            for (k, v) in m.vertices.iter().enumerate() {
                self.vec3(&|| format!("meshes[{i}].vertices[{k}]"), v);
            }
            for (k, v) in m.normals.iter().enumerate() {
                self.vec3(&|| format!("meshes[{i}].normals[{k}]"), v);
            }
            for (f, face) in m.faces.iter().enumerate() {
                let p = format!("meshes[{i}].faces[{f}]");
                if face.vertices.len() < 3 {
                    self.report(
                        registry::IR_INVALID_VALUE,
                        format!("{p}.vertices"),
                        format!("`{p}` has {} vertices, a face needs 3", face.vertices.len()),
                    );
                }
                if face.normals.len() != face.vertices.len() {
                    self.report(
                        registry::IR_INVALID_VALUE,
                        format!("{p}.normals"),
                        format!(
                            "`{p}` has {} vertices but {} normals",
                            face.vertices.len(),
                            face.normals.len()
                        ),
                    );
                }
                if let Some(v) = face
                    .vertices
                    .iter()
                    .find(|&&v| v as usize >= m.vertices.len())
                {
                    self.report(
                        registry::IR_INVALID_VALUE,
                        format!("{p}.vertices"),
                        format!(
                            "`{p}` uses vertex {v}, but the mesh has {}",
                            m.vertices.len()
                        ),
                    );
                }
                if let Some(v) = face
                    .normals
                    .iter()
                    .find(|&&v| v as usize >= m.normals.len())
                {
                    self.report(
                        registry::IR_INVALID_VALUE,
                        format!("{p}.normals"),
                        format!(
                            "`{p}` uses normal {v}, but the mesh has {}",
                            m.normals.len()
                        ),
                    );
                }
            }
        }
        for (i, px) in s.pixmaps.iter().enumerate() {
            if px.slot == 0 {
                self.report(
                    registry::IR_INVALID_VALUE,
                    format!("pixmaps[{i}].slot"),
                    format!("`pixmaps[{i}].slot` is 0; slots start at 1"),
                );
            }
        }
    }

    fn scene(&mut self, s: &Scene) {
        self.settings(s);
        self.materials(s);
        self.transforms(s);
        self.nodes(s);
        self.meshes(s);
        if self.warnings == Warnings::Report {
            self.singular(s);
        }
        self.origins(s);
        let o = &s.origins;
        for (name, got, want) in [
            ("nodes", o.nodes.len(), s.nodes.len()),
            ("lights", o.lights.len(), s.lights.len()),
            ("materials", o.materials.len(), s.materials.len()),
        ] {
            if got != 0 && got != want {
                self.report(
                    registry::IR_BAD_REFERENCE,
                    format!("origins.{name}"),
                    format!("`origins.{name}` has {got} entries for {want} {name}"),
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{BoolOp, Face, Idx, Material, Mesh, Transform};

    fn codes(s: &Scene) -> Vec<&'static str> {
        validate(s).iter().map(|d| d.code.as_str()).collect()
    }

    #[test]
    fn catches_each_kind_of_problem() {
        let mut s = Scene::empty();
        assert!(codes(&s).is_empty());
        s.transforms.push(Transform::IDENTITY);
        s.materials.push(Material::default());
        s.nodes.push(Node::Primitive {
            shape: Shape::Sphere,
            transform: Idx::new(0),
            material: Idx::new(0),
        });
        s.nodes.push(Node::Boolean {
            op: BoolOp::Union,
            left: Idx::new(0),
            right: Idx::new(1),
        });
        s.objects.push(Idx::new(1));
        assert_eq!(codes(&s), ["SDL4003"]);
        s.nodes.pop();
        s.objects[0] = Idx::new(0);
        s.transforms[0].0[3] = f64::NAN;
        assert_eq!(codes(&s), ["SDL4004"]);
        s.transforms[0].0[3] = 0.0;
        s.materials[0].speed_of_light = 0.0;
        assert_eq!(codes(&s), ["SDL4005"]);
        s.materials[0].speed_of_light = 1.0;
        s.meshes.push(Mesh {
            path: "m".into(),
            vertices: vec![[0.0; 3]; 3],
            normals: vec![[0.0, 0.0, 1.0]],
            faces: vec![Face {
                vertices: vec![0, 1, 3],
                normals: vec![0, 0],
            }],
        });
        assert_eq!(codes(&s), ["SDL4005", "SDL4005"]);
        s.meshes.clear();
        s.settings.max_recursion_depth = 1000;
        s.version = 2;
        assert_eq!(codes(&s), ["SDL4002", "SDL4005"]);
    }

    /// `Validated::new` gives `validated`'s verdict and errors, whether or not the scene
    /// has singular transforms (warnings), even when the warnings crowd errors out of the
    /// limit of reports.
    #[test]
    fn validated_new_agrees_with_validated() {
        let singular = Transform([0.0; 12]);
        let scene = |singulars: usize, bad_spans: usize| {
            let mut s = Scene::empty();
            s.materials.push(Material::default());
            for i in 0..singulars + 1 {
                s.transforms.push(if i < singulars {
                    singular
                } else {
                    Transform::IDENTITY
                });
                s.nodes.push(Node::Primitive {
                    shape: Shape::Sphere,
                    transform: Idx::new(i as u32),
                    material: Idx::new(0),
                });
                s.objects.push(Idx::new(i as u32));
                s.origins.nodes.push(crate::Origin {
                    span: if i < bad_spans { [5, 1] } else { [0, 1] },
                    line: 1,
                    column: 1,
                    expansion: Default::default(),
                });
            }
            s
        };
        for (singulars, bad_spans) in [(0, 0), (3, 0), (0, 2), (3, 2), (150, 0), (150, 2)] {
            let s = scene(singulars, bad_spans);
            let (full, diags) = validated(&s, FileId::default());
            let errors: Vec<String> = diags
                .iter()
                .filter(|d| d.is_error())
                .map(|d| format!("{d:?}"))
                .collect();
            match Validated::new(&s) {
                Ok(_) => assert!(full.is_some(), "{singulars} {bad_spans}"),
                Err(e) => {
                    assert!(full.is_none(), "{singulars} {bad_spans}");
                    let e: Vec<String> = e.iter().map(|d| format!("{d:?}")).collect();
                    assert_eq!(e, errors);
                }
            }
            // 150 warnings fill the reports before the spans are checked.
            assert_eq!(full.is_some(), bad_spans == 0 || singulars >= MAX_REPORTS);
        }
    }
}
