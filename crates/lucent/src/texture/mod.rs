//! Textures: values that vary over a surface. So far the noise shared by textures and procedural
//! objects.

pub mod noise;
