//! Triangle meshes: `.3vn` meshes, the built-in polyhedra and the teapot (being written).
