//! Scene preparation: from the IR to what the tracer reads per ray (inverse transforms,
//! bounds, CSG plans, the acceleration structure).

pub(crate) mod bounds;
pub(crate) mod camera;
pub(crate) mod csg;
pub(crate) mod nodes;
pub(crate) mod objects;
pub(crate) mod prepare;
pub(crate) mod transform;
