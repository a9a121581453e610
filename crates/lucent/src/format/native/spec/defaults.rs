//! Defaults that several parts of a scene file share (serde's `default = "..."` names a
//! function): the z axis is "up" for cameras, skies, environments and discs, and the axis of
//! shapes.

use super::super::animation::Animated;
use super::super::values::Direction;

/// [0, 0, 1].
pub fn z_axis() -> Direction {
    Direction([0.0, 0.0, 1.0])
}

/// [0, 0, 1], as a constant track.
pub fn animated_z_axis() -> Animated<Direction> {
    z_axis().into()
}

pub fn yes() -> bool {
    true
}
