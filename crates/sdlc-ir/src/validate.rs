//! Validation: after it passes, back ends may index the arenas without checks.
//!
//! Checks, each with its own code: references in range and booleans pointing backwards
//! (SDL4003), finite numbers (SDL4004), and values in their meaningful ranges (SDL4005). The
//! IR has no source positions of its own, so every diagnostic sits at offset 0 of the IR file
//! and names the offending field by its JSON path.

use crate::{FORMAT, MAX_RECURSION_DEPTH, Node, Scene, Shape, VERSION, Vec3};
use sdlc_diag::{Code, Diagnostic, registry};
use sdlc_span::{FileId, Span};

/// Stop after this many problems: a broken file needs no more to be understood.
const MAX_REPORTS: usize = 100;

/// Validates a scene (diagnostics in file 0).
pub fn validate(scene: &Scene) -> Vec<Diagnostic> {
    validate_in(scene, FileId::default())
}

/// Validates a scene, with diagnostics at the start of `file`.
pub fn validate_in(scene: &Scene, file: FileId) -> Vec<Diagnostic> {
    let mut v = Validator {
        span: Span::new(file, 0, 0),
        diags: Vec::new(),
    };
    v.scene(scene);
    v.diags
}

struct Validator {
    span: Span,
    diags: Vec<Diagnostic>,
}

impl Validator {
    fn report(&mut self, code: Code, msg: String) {
        if self.diags.len() < MAX_REPORTS {
            self.diags.push(Diagnostic::new(code, self.span, msg));
        }
    }

    fn finite(&mut self, path: &dyn Fn() -> String, v: f64) {
        if !v.is_finite() {
            self.report(registry::IR_NON_FINITE, format!("`{}` is {v}", path()));
        }
    }

    fn vec3(&mut self, path: &dyn Fn() -> String, v: &Vec3) {
        for (i, c) in v.iter().enumerate() {
            self.finite(&|| format!("{}[{i}]", path()), *c);
        }
    }

    fn non_negative(&mut self, path: &dyn Fn() -> String, v: &Vec3) {
        if v.iter().any(|c| *c < 0.0) {
            self.report(
                registry::IR_INVALID_VALUE,
                format!("`{}` has a negative component", path()),
            );
        }
    }

    fn index(&mut self, path: &dyn Fn() -> String, idx: usize, len: usize, what: &str) {
        if idx >= len {
            self.report(
                registry::IR_BAD_REFERENCE,
                format!("`{}` is {idx}, but there are {len} {what}", path()),
            );
        }
    }

    fn scene(&mut self, s: &Scene) {
        if s.format != FORMAT || s.version != VERSION {
            self.report(
                registry::IR_VERSION,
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
        for (i, m) in s.materials.iter().enumerate() {
            let p = |f: &str| format!("materials[{i}].{f}");
            for (name, c) in [
                ("ambient", &m.ambient),
                ("diffuse", &m.diffuse),
                ("specular", &m.specular),
                ("emissive", &m.emissive),
            ] {
                self.vec3(&|| p(name), c);
                self.non_negative(&|| p(name), c);
            }
            for (name, v) in [
                ("specular_exponent", m.specular_exponent),
                ("specular_fraction", m.specular_fraction),
                ("surface_roughness", m.surface_roughness),
                ("speed_of_light", m.speed_of_light),
                ("transparency", m.transparency),
                ("reflectivity", m.reflectivity),
            ] {
                self.finite(&|| p(name), v);
            }
            for (k, v) in m.parameters.iter().enumerate() {
                self.finite(&|| format!("materials[{i}].parameters[{k}]"), *v);
            }
            if m.speed_of_light <= 0.0 {
                self.report(
                    registry::IR_INVALID_VALUE,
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
                    format!("`{}` is negative", p("specular_exponent")),
                );
            }
            if m.texture > 0 && !s.pixmaps.iter().any(|px| px.slot == m.texture as u32) {
                self.report(
                    registry::IR_BAD_REFERENCE,
                    format!(
                        "`{}` is {}, but no pixmap has that slot",
                        p("texture"),
                        m.texture
                    ),
                );
            }
        }
        for (i, t) in s.transforms.iter().enumerate() {
            for (k, v) in t.0.iter().enumerate() {
                self.finite(&|| format!("transforms[{i}][{k}]"), *v);
            }
        }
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
                        _ => {}
                    }
                }
                Node::Boolean { left, right, .. } => {
                    for (side, idx) in [("left", left), ("right", right)] {
                        if idx.index() >= i {
                            self.report(
                                registry::IR_BAD_REFERENCE,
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
                        format!("`{p}` has {} vertices, a face needs 3", face.vertices.len()),
                    );
                }
                if face.normals.len() != face.vertices.len() {
                    self.report(
                        registry::IR_INVALID_VALUE,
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
                    format!("`pixmaps[{i}].slot` is 0; slots start at 1"),
                );
            }
        }
        let o = &s.origins;
        for (name, got, want) in [
            ("nodes", o.nodes.len(), s.nodes.len()),
            ("lights", o.lights.len(), s.lights.len()),
            ("materials", o.materials.len(), s.materials.len()),
        ] {
            if got != 0 && got != want {
                self.report(
                    registry::IR_BAD_REFERENCE,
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
}
