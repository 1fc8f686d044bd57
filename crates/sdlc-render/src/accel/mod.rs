//! Acceleration: the scene BVH and its queries (closest hit, shadow feelers and their cache,
//! cones of directions for small scenes), and the BVH builder shared with meshes.

pub(crate) mod bvh_build;
pub(crate) mod query;
