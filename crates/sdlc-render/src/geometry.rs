//! Geometry: the analytic shapes and the torus, triangle meshes (`.3vn` files, polyhedra, the
//! teapot), and the ray test of one object (primitives through their inverse transforms, CSG).

pub mod hit;
pub(crate) mod intersect;
pub mod mesh;
pub(crate) mod mesh_adapter;
pub mod shapes;
pub mod torus;
