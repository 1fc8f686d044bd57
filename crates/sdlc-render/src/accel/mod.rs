//! Acceleration: the scene BVH and its queries (closest hit, shadow feelers and their cache,
//! the flat box lists of small scenes), and the BVH builder shared with meshes.

pub(crate) mod bvh_build;
pub(crate) mod cones;
pub(crate) mod flat;
pub(crate) mod hot;
pub(crate) mod query;
