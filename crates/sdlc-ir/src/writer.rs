//! The IR's JSON, written by hand: byte for byte what serde_json writes for the same scene
//! (`json::write_json_serde`, the reference, with the layout of its pretty formatter), at a
//! fraction of the cost. serde_json makes a call per token through its formatter (each key
//! escaped, each comma and indent a tiny write); this writer appends to one buffer and hands
//! it to the output in large chunks.
//!
//! The bytes: numbers as serde_json writes them (an `f64` through `zmij`, the crate serde_json
//! itself formats floats with, and `null` for a non-finite one; integers through `itoa`),
//! strings with serde_json's escapes (`\"`, `\\`, `\b \f \n \r \t`, other control characters
//! as `\u00xx`), fields in declaration order, fields marked `skip_serializing_if` left out
//! under the same conditions. Every struct is destructured field by field (no `..`), so a
//! field added to the IR is a compile error here until it is written; the tests compare the
//! two writers on every scene of the repository and the corpus, and on random scenes.

use crate::{
    BoolOp, Camera, ExpansionSite, Face, Light, Material, Mesh, Needs, Node, Origin, Origins,
    Pixmap, Scene, Settings, Shape, Transform, Vec3,
};
use std::io::{self, Write};

/// Bytes gathered before they are handed to the output.
const CHUNK: usize = 1 << 16;

/// Writes `scene` as JSON to `w` (pretty or compact, as [`crate::to_json`] documents), in
/// chunks of about 64 KiB; no trailing newline (the caller adds it).
pub(crate) fn write(scene: &Scene, pretty: bool, w: &mut impl Write) -> io::Result<()> {
    if pretty {
        Out::<_, true>::new(w).scene(scene)
    } else {
        Out::<_, false>::new(w).scene(scene)
    }
}

struct Out<'w, W: ?Sized, const PRETTY: bool> {
    buf: Vec<u8>,
    w: &'w mut W,
    /// Open objects and arrays of containers (the indentation of a line is two spaces per
    /// level; arrays of scalars stay on one line and add no level).
    depth: usize,
}

impl<'w, W: Write + ?Sized, const PRETTY: bool> Out<'w, W, PRETTY> {
    fn new(w: &'w mut W) -> Self {
        Out {
            buf: Vec::with_capacity(CHUNK + 4096),
            w,
            depth: 0,
        }
    }

    /// Hands the buffer to the output once it holds a chunk (called between records).
    fn spill(&mut self) -> io::Result<()> {
        if self.buf.len() >= CHUNK {
            self.w.write_all(&self.buf)?;
            self.buf.clear();
        }
        Ok(())
    }

    fn finish(mut self) -> io::Result<()> {
        self.w.write_all(&self.buf)?;
        self.buf.clear();
        Ok(())
    }

    /// A line break and the current indentation (pretty only).
    #[inline]
    fn line(&mut self) {
        if PRETTY {
            const LINE: &[u8; 41] = b"\n                                        ";
            const SHORT: [u8; 16] = *b"\n               ";
            let n = 1 + 2 * self.depth;
            if n <= SHORT.len() {
                // The IR nests at most 7 deep: a constant 16-byte line (one store, no call),
                // cut back to the indentation.
                let len = self.buf.len();
                self.buf.extend_from_slice(&SHORT);
                self.buf.truncate(len + n);
            } else if let Some(line) = LINE.get(..n) {
                self.buf.extend_from_slice(line);
            } else {
                self.buf.push(b'\n');
                self.buf.resize(self.buf.len() + 2 * self.depth, b' ');
            }
        }
    }

    #[inline]
    fn open(&mut self) {
        self.buf.push(b'{');
        self.depth += 1;
    }

    /// Ends an object that has at least one entry (every object of the IR has).
    #[inline]
    fn close(&mut self) {
        self.depth -= 1;
        self.line();
        self.buf.push(b'}');
    }

    /// `"name": ` (`"name":` compact), after a comma unless it is the object's first key.
    /// Names are the IR's field names: ASCII without anything to escape. Always inlined, so
    /// that each name's copy has a constant size (no call).
    #[inline(always)]
    fn key(&mut self, first: bool, name: &str) {
        if !first {
            self.buf.push(b',');
        }
        self.line();
        self.buf.push(b'"');
        self.buf.extend_from_slice(name.as_bytes());
        if PRETTY {
            self.buf.extend_from_slice(b"\": ");
        } else {
            self.buf.extend_from_slice(b"\":");
        }
    }

    /// The separator before a scalar of a one-line array.
    #[inline]
    fn sep(&mut self, first: bool) {
        if !first {
            if PRETTY {
                self.buf.extend_from_slice(b", ");
            } else {
                self.buf.push(b',');
            }
        }
    }

    #[inline]
    fn f64(&mut self, v: f64) {
        if v.is_finite() {
            let mut b = zmij::Buffer::new();
            self.buf.extend_from_slice(b.format_finite(v).as_bytes());
        } else {
            self.buf.extend_from_slice(b"null");
        }
    }

    #[inline]
    fn int(&mut self, v: impl itoa::Integer) {
        let mut b = itoa::Buffer::new();
        self.buf.extend_from_slice(b.format(v).as_bytes());
    }

    fn bool(&mut self, v: bool) {
        self.buf
            .extend_from_slice(if v { b"true" } else { b"false" });
    }

    /// A JSON string with serde_json's escapes.
    fn str(&mut self, s: &str) {
        const HEX: &[u8; 16] = b"0123456789abcdef";
        self.buf.push(b'"');
        let bytes = s.as_bytes();
        let mut run = 0;
        for (i, &b) in bytes.iter().enumerate() {
            let escape = match b {
                b'"' => b'"',
                b'\\' => b'\\',
                0x08 => b'b',
                0x0c => b'f',
                b'\n' => b'n',
                b'\r' => b'r',
                b'\t' => b't',
                0..0x20 => b'u',
                _ => continue,
            };
            self.buf.extend_from_slice(&bytes[run..i]);
            run = i + 1;
            self.buf.push(b'\\');
            self.buf.push(escape);
            if escape == b'u' {
                self.buf.extend_from_slice(b"00");
                self.buf.push(HEX[usize::from(b >> 4)]);
                self.buf.push(HEX[usize::from(b & 0xf)]);
            }
        }
        self.buf.extend_from_slice(&bytes[run..]);
        self.buf.push(b'"');
    }

    /// A one-line array of numbers.
    fn f64s(&mut self, vs: &[f64]) {
        self.buf.push(b'[');
        for (i, &v) in vs.iter().enumerate() {
            self.sep(i == 0);
            self.f64(v);
        }
        self.buf.push(b']');
    }

    fn u32s(&mut self, vs: impl IntoIterator<Item = u32>) {
        self.buf.push(b'[');
        for (i, v) in vs.into_iter().enumerate() {
            self.sep(i == 0);
            self.int(v);
        }
        self.buf.push(b']');
    }

    /// An array of objects or arrays, one per line.
    fn records<T>(
        &mut self,
        items: impl IntoIterator<Item = T>,
        mut each: impl FnMut(&mut Self, T) -> io::Result<()>,
    ) -> io::Result<()> {
        self.buf.push(b'[');
        self.depth += 1;
        let mut any = false;
        for item in items {
            if any {
                self.buf.push(b',');
            }
            any = true;
            self.line();
            each(self, item)?;
            self.spill()?;
        }
        self.depth -= 1;
        if any {
            self.line();
        }
        self.buf.push(b']');
        Ok(())
    }

    fn scene(mut self, s: &Scene) -> io::Result<()> {
        let Scene {
            format,
            version,
            settings,
            lights,
            materials,
            transforms,
            nodes,
            objects,
            meshes,
            pixmaps,
            needs,
            origins,
        } = s;
        self.open();
        self.key(true, "format");
        self.str(format);
        self.key(false, "version");
        self.int(*version);
        self.key(false, "settings");
        self.settings(settings);
        self.key(false, "lights");
        self.records(lights, |o, l| {
            o.light(l);
            Ok(())
        })?;
        self.key(false, "materials");
        self.records(materials, |o, m| {
            o.material(m);
            Ok(())
        })?;
        self.key(false, "transforms");
        self.records(transforms, |o, Transform(t)| {
            o.f64s(t);
            Ok(())
        })?;
        self.key(false, "nodes");
        self.records(nodes, |o, n| {
            o.node(n);
            Ok(())
        })?;
        self.key(false, "objects");
        self.u32s(objects.iter().map(|i| i.raw()));
        self.key(false, "meshes");
        self.records(meshes, Self::mesh)?;
        self.key(false, "pixmaps");
        self.records(pixmaps, |o, p| {
            o.pixmap(p);
            Ok(())
        })?;
        self.key(false, "needs");
        self.needs(needs);
        if !origins.is_empty() {
            self.key(false, "origins");
            self.origins(origins)?;
        }
        self.close();
        self.finish()
    }

    fn vec3(&mut self, v: &Vec3) {
        self.f64s(v);
    }

    fn settings(&mut self, s: &Settings) {
        let Settings {
            background,
            global_ambient,
            min_reflectivity,
            min_transparency,
            max_recursion_depth,
            camera,
            background_image,
        } = s;
        self.open();
        self.key(true, "background");
        self.vec3(background);
        self.key(false, "global_ambient");
        self.vec3(global_ambient);
        self.key(false, "min_reflectivity");
        self.f64(*min_reflectivity);
        self.key(false, "min_transparency");
        self.f64(*min_transparency);
        self.key(false, "max_recursion_depth");
        self.int(*max_recursion_depth);
        self.key(false, "camera");
        let Camera {
            eye,
            look,
            up,
            view_angle,
        } = camera;
        self.open();
        self.key(true, "eye");
        self.vec3(eye);
        self.key(false, "look");
        self.vec3(look);
        self.key(false, "up");
        self.vec3(up);
        self.key(false, "view_angle");
        self.f64(*view_angle);
        self.close();
        if let Some(image) = background_image {
            self.key(false, "background_image");
            self.str(image);
        }
        self.close();
    }

    fn light(&mut self, l: &Light) {
        let Light { position, color } = l;
        self.open();
        self.key(true, "position");
        self.vec3(position);
        self.key(false, "color");
        self.vec3(color);
        self.close();
    }

    fn material(&mut self, m: &Material) {
        let Material {
            ambient,
            diffuse,
            specular,
            emissive,
            specular_exponent,
            specular_fraction,
            surface_roughness,
            speed_of_light,
            transparency,
            reflectivity,
            texture,
            parameters,
        } = m;
        self.open();
        self.key(true, "ambient");
        self.vec3(ambient);
        self.key(false, "diffuse");
        self.vec3(diffuse);
        self.key(false, "specular");
        self.vec3(specular);
        self.key(false, "emissive");
        self.vec3(emissive);
        for (name, v) in [
            ("specular_exponent", specular_exponent),
            ("specular_fraction", specular_fraction),
            ("surface_roughness", surface_roughness),
            ("speed_of_light", speed_of_light),
            ("transparency", transparency),
            ("reflectivity", reflectivity),
        ] {
            self.key(false, name);
            self.f64(*v);
        }
        self.key(false, "texture");
        self.int(*texture);
        self.key(false, "parameters");
        self.f64s(parameters);
        self.close();
    }

    fn node(&mut self, n: &Node) {
        self.open();
        match n {
            Node::Primitive {
                shape,
                transform,
                material,
            } => {
                self.key(true, "primitive");
                self.open();
                self.key(true, "shape");
                self.shape(shape);
                self.key(false, "transform");
                self.int(transform.raw());
                self.key(false, "material");
                self.int(material.raw());
                self.close();
            }
            Node::Boolean { op, left, right } => {
                self.key(true, "boolean");
                self.open();
                self.key(true, "op");
                self.buf.extend_from_slice(match op {
                    BoolOp::Union => b"\"union\"",
                    BoolOp::Intersection => b"\"intersection\"",
                    BoolOp::Difference => b"\"difference\"",
                });
                self.key(false, "left");
                self.int(left.raw());
                self.key(false, "right");
                self.int(right.raw());
                self.close();
            }
        }
        self.close();
    }

    fn shape(&mut self, s: &Shape) {
        let name: &[u8] = match s {
            Shape::Sphere => b"\"sphere\"",
            Shape::Cube => b"\"cube\"",
            Shape::Cylinder => b"\"cylinder\"",
            Shape::Cone => b"\"cone\"",
            Shape::Torus => b"\"torus\"",
            Shape::Plane => b"\"plane\"",
            Shape::Square => b"\"square\"",
            Shape::Tetrahedron => b"\"tetrahedron\"",
            Shape::Octahedron => b"\"octahedron\"",
            Shape::Dodecahedron => b"\"dodecahedron\"",
            Shape::Icosahedron => b"\"icosahedron\"",
            Shape::Buckyball => b"\"buckyball\"",
            Shape::Diamond => b"\"diamond\"",
            Shape::Teapot => b"\"teapot\"",
            // Newtype variants: an object of one entry.
            Shape::TaperedCylinder(s) => {
                self.open();
                self.key(true, "tapered_cylinder");
                self.f64(*s);
                self.close();
                return;
            }
            Shape::Mesh(m) => {
                self.open();
                self.key(true, "mesh");
                self.int(m.raw());
                self.close();
                return;
            }
        };
        self.buf.extend_from_slice(name);
    }

    fn mesh(&mut self, m: &Mesh) -> io::Result<()> {
        let Mesh {
            path,
            vertices,
            normals,
            faces,
        } = m;
        self.open();
        self.key(true, "path");
        self.str(path);
        self.key(false, "vertices");
        self.records(vertices, |o, v| {
            o.vec3(v);
            Ok(())
        })?;
        self.key(false, "normals");
        self.records(normals, |o, v| {
            o.vec3(v);
            Ok(())
        })?;
        self.key(false, "faces");
        self.records(faces, |o, f| {
            let Face { vertices, normals } = f;
            o.open();
            o.key(true, "vertices");
            o.u32s(vertices.iter().copied());
            o.key(false, "normals");
            o.u32s(normals.iter().copied());
            o.close();
            Ok(())
        })?;
        self.close();
        Ok(())
    }

    fn pixmap(&mut self, p: &Pixmap) {
        let Pixmap {
            slot,
            path,
            missing,
        } = p;
        self.open();
        self.key(true, "slot");
        self.int(*slot);
        self.key(false, "path");
        self.str(path);
        if *missing {
            self.key(false, "missing");
            self.bool(true);
        }
        self.close();
    }

    fn needs(&mut self, n: &Needs) {
        let Needs {
            shadows,
            reflection,
            refraction,
            textures,
            csg,
            meshes,
        } = n;
        self.open();
        for (i, (name, v)) in [
            ("shadows", shadows),
            ("reflection", reflection),
            ("refraction", refraction),
            ("textures", textures),
            ("csg", csg),
            ("meshes", meshes),
        ]
        .into_iter()
        .enumerate()
        {
            self.key(i == 0, name);
            self.bool(*v);
        }
        self.close();
    }

    fn origins(&mut self, o: &Origins) -> io::Result<()> {
        let Origins {
            file,
            nodes,
            lights,
            materials,
        } = o;
        self.open();
        self.key(true, "file");
        self.str(file);
        for (name, list) in [
            ("nodes", nodes),
            ("lights", lights),
            ("materials", materials),
        ] {
            self.key(false, name);
            self.records(list, Self::origin)?;
        }
        self.close();
        Ok(())
    }

    fn origin(&mut self, o: &Origin) -> io::Result<()> {
        let Origin {
            span,
            line,
            column,
            expansion,
        } = o;
        self.open();
        self.key(true, "span");
        self.u32s(*span);
        self.key(false, "line");
        self.int(*line);
        self.key(false, "column");
        self.int(*column);
        if !expansion.is_empty() {
            self.key(false, "expansion");
            self.records(expansion, |o, site| {
                o.site(site);
                Ok(())
            })?;
        }
        self.close();
        Ok(())
    }

    fn site(&mut self, s: &ExpansionSite) {
        let ExpansionSite {
            name,
            span,
            line,
            column,
        } = s;
        self.open();
        self.key(true, "name");
        self.str(name);
        self.key(false, "span");
        self.u32s(*span);
        self.key(false, "line");
        self.int(*line);
        self.key(false, "column");
        self.int(*column);
        self.close();
    }
}
