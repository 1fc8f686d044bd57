//! Textures: solid (checkerboard, wood, marble) and image textures (being written).
