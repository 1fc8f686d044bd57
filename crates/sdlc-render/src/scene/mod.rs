//! Scene preparation: from the IR to what the tracer reads per ray (inverse transforms,
//! bounds, CSG plans, the acceleration structure).

pub(crate) mod prepare;
