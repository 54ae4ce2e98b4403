//! The one layout of the 47 kinematic parameters as a vector: order, names, units, and the
//! five groups with the unit each is displayed in.
//!
//! [`super::Hexapod::to_parameters`] writes it, [`super::Hexapod::from_parameters`] reads it,
//! and every other place that lists parameters (the host's tables and files, the firmware
//! parameter block) indexes it through the constants, the [`PARAMETERS`] table and the
//! [`GROUPS`] table here. What a value is ([`Quantity`]: a length or an angle) decides how it
//! is stored (mm, rad) and displayed (µm, µrad).
//!
//! | indices | parameters | unit |
//! |---|---|---|
//! | 0–17 | base joint i's x, y, z in M ([`base_joint`]) | mm |
//! | 18–35 | platform joint i's x, y, z in S ([`platform_joint`]) | mm |
//! | 36–41 | initial (home) length of strut i ([`initial_length`]) | mm |
//! | 42–44 | spindle nose x, y, z in PR ([`SPINDLE_NOSE`]) | mm |
//! | 45–46 | spindle axis direction cosines along PR's x and y ([`SPINDLE_AXIS`]) | 1 (≈ rad for a small tilt) |

use crate::hexapod::STRUTS;

/// Number of scalar kinematic parameters: 18 base-joint coordinates, 18 platform-joint
/// coordinates, 6 initial strut lengths, 3 spindle-nose coordinates and 2 spindle-axis
/// direction cosines.
pub const PARAMETER_COUNT: usize = 47;

/// Index of base joint 0's x; base joint i's coordinate k (0 = x, 1 = y, 2 = z) is at
/// `BASE_JOINTS + 3 i + k`.
pub const BASE_JOINTS: usize = 0;
/// Index of platform joint 0's x (as [`BASE_JOINTS`]).
pub const PLATFORM_JOINTS: usize = 18;
/// Index of strut 0's initial length; strut i's is at `INITIAL_LENGTHS + i`.
pub const INITIAL_LENGTHS: usize = 36;
/// Index of the spindle nose's x in PR; y and z follow.
pub const SPINDLE_NOSE: usize = 42;
/// Index of the spindle axis's direction cosine along PR's x; along PR's y follows. The
/// component along PR's z is positive and follows from the two (unit axis).
pub const SPINDLE_AXIS: usize = 45;

/// What a value is, which decides its stored and its displayed unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// A length: stored in mm, displayed in µm.
    Length,
    /// An angle (or a direction cosine, a small tilt): stored in rad, displayed in µrad.
    Angle,
}

impl Quantity {
    /// The stored unit's symbol: `mm` or `rad`.
    #[must_use]
    pub const fn symbol(self) -> &'static str {
        match self {
            Self::Length => "mm",
            Self::Angle => "rad",
        }
    }

    /// Displayed units per stored unit: 1000 µm per mm, 10⁶ µrad per rad.
    #[must_use]
    pub const fn display_scale(self) -> f64 {
        match self {
            Self::Length => 1e3,
            Self::Angle => 1e6,
        }
    }

    /// The displayed unit's symbol: `µm` or `µrad`.
    #[must_use]
    pub const fn display_symbol(self) -> &'static str {
        match self {
            Self::Length => "µm",
            Self::Angle => "µrad",
        }
    }
}

/// The unit of a parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParameterUnit {
    /// Millimetres.
    Millimetre,
    /// A direction cosine: dimensionless, the tilt in radians for a small tilt.
    DirectionCosine,
}

impl ParameterUnit {
    /// The unit's symbol as tables print it: `mm`, or `rad` for a direction cosine (a small
    /// tilt in radians).
    #[must_use]
    pub const fn symbol(self) -> &'static str {
        self.quantity().symbol()
    }

    /// What the parameter is: a length, or (a direction cosine, a small tilt) an angle.
    #[must_use]
    pub const fn quantity(self) -> Quantity {
        match self {
            Self::Millimetre => Quantity::Length,
            Self::DirectionCosine => Quantity::Angle,
        }
    }
}

/// One group of parameters of one kind, as tables and plan targets name it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParameterGroup {
    /// The name a plan target gives it: `base_joints`, `spindle_axis` (`u.base_joints<=…`).
    pub key: &'static str,
    /// The name tables print: `base joints`, `spindle axis`.
    pub title: &'static str,
    /// Index of its first parameter.
    pub start: usize,
    /// Index one past its last parameter.
    pub end: usize,
    /// The unit of every parameter in it.
    pub unit: ParameterUnit,
}

impl ParameterGroup {
    /// Its parameters' indices.
    #[must_use]
    pub const fn range(&self) -> core::ops::Range<usize> {
        self.start..self.end
    }

    /// What its parameters are (a length or an angle), for their display unit and scale.
    #[must_use]
    pub const fn quantity(&self) -> Quantity {
        self.unit.quantity()
    }
}

/// The five parameter groups, in layout order; together they hold every parameter once.
pub const GROUPS: [ParameterGroup; 5] = [
    ParameterGroup {
        key: "base_joints",
        title: "base joints",
        start: BASE_JOINTS,
        end: PLATFORM_JOINTS,
        unit: ParameterUnit::Millimetre,
    },
    ParameterGroup {
        key: "platform_joints",
        title: "platform joints",
        start: PLATFORM_JOINTS,
        end: INITIAL_LENGTHS,
        unit: ParameterUnit::Millimetre,
    },
    ParameterGroup {
        key: "initial_lengths",
        title: "initial lengths",
        start: INITIAL_LENGTHS,
        end: SPINDLE_NOSE,
        unit: ParameterUnit::Millimetre,
    },
    ParameterGroup {
        key: "spindle_nose",
        title: "spindle nose",
        start: SPINDLE_NOSE,
        end: SPINDLE_AXIS,
        unit: ParameterUnit::Millimetre,
    },
    ParameterGroup {
        key: "spindle_axis",
        title: "spindle axis",
        start: SPINDLE_AXIS,
        end: PARAMETER_COUNT,
        unit: ParameterUnit::DirectionCosine,
    },
];

/// The group a plan target names by `key` (`base_joints` …), or `None`.
#[must_use]
pub fn group(key: &str) -> Option<&'static ParameterGroup> {
    GROUPS.iter().find(|g| g.key == key)
}

/// Name and unit of one parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParameterInfo {
    /// Short name: `base3.y`, `platform0.z`, `L0_5`, `nose.x`, `axis.y`.
    pub name: &'static str,
    /// Its unit.
    pub unit: ParameterUnit,
}

const fn mm(name: &'static str) -> ParameterInfo {
    ParameterInfo { name, unit: ParameterUnit::Millimetre }
}

/// Every parameter's name and unit, in layout order.
pub const PARAMETERS: [ParameterInfo; PARAMETER_COUNT] = [
    mm("base0.x"),
    mm("base0.y"),
    mm("base0.z"),
    mm("base1.x"),
    mm("base1.y"),
    mm("base1.z"),
    mm("base2.x"),
    mm("base2.y"),
    mm("base2.z"),
    mm("base3.x"),
    mm("base3.y"),
    mm("base3.z"),
    mm("base4.x"),
    mm("base4.y"),
    mm("base4.z"),
    mm("base5.x"),
    mm("base5.y"),
    mm("base5.z"),
    mm("platform0.x"),
    mm("platform0.y"),
    mm("platform0.z"),
    mm("platform1.x"),
    mm("platform1.y"),
    mm("platform1.z"),
    mm("platform2.x"),
    mm("platform2.y"),
    mm("platform2.z"),
    mm("platform3.x"),
    mm("platform3.y"),
    mm("platform3.z"),
    mm("platform4.x"),
    mm("platform4.y"),
    mm("platform4.z"),
    mm("platform5.x"),
    mm("platform5.y"),
    mm("platform5.z"),
    mm("L0_0"),
    mm("L0_1"),
    mm("L0_2"),
    mm("L0_3"),
    mm("L0_4"),
    mm("L0_5"),
    mm("nose.x"),
    mm("nose.y"),
    mm("nose.z"),
    ParameterInfo { name: "axis.x", unit: ParameterUnit::DirectionCosine },
    ParameterInfo { name: "axis.y", unit: ParameterUnit::DirectionCosine },
];

/// What parameter `index` is (a length or an angle), or `None` past the last.
#[must_use]
pub fn quantity(index: usize) -> Option<Quantity> {
    PARAMETERS.get(index).map(|p| p.unit.quantity())
}

/// Index of coordinate `axis` (0 = x, 1 = y, 2 = z) of base joint `joint`, or `None` out of
/// range.
#[must_use]
pub const fn base_joint(joint: usize, axis: usize) -> Option<usize> {
    joint_index(BASE_JOINTS, joint, axis)
}

/// Index of coordinate `axis` (0 = x, 1 = y, 2 = z) of platform joint `joint`, or `None`
/// out of range.
#[must_use]
pub const fn platform_joint(joint: usize, axis: usize) -> Option<usize> {
    joint_index(PLATFORM_JOINTS, joint, axis)
}

/// Index of strut `strut`'s initial length, or `None` out of range.
#[must_use]
pub const fn initial_length(strut: usize) -> Option<usize> {
    if strut < STRUTS { Some(INITIAL_LENGTHS + strut) } else { None }
}

const fn joint_index(start: usize, joint: usize, axis: usize) -> Option<usize> {
    if joint < STRUTS && axis < 3 { Some(start + 3 * joint + axis) } else { None }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::format;

    #[test]
    fn names_follow_the_index_constants() {
        for joint in 0..STRUTS {
            for (axis, c) in ["x", "y", "z"].iter().enumerate() {
                let b = base_joint(joint, axis).unwrap();
                let p = platform_joint(joint, axis).unwrap();
                assert_eq!(PARAMETERS[b].name, format!("base{joint}.{c}"));
                assert_eq!(PARAMETERS[p].name, format!("platform{joint}.{c}"));
            }
            assert_eq!(PARAMETERS[initial_length(joint).unwrap()].name, format!("L0_{joint}"));
        }
        assert_eq!(PARAMETERS[SPINDLE_NOSE + 2].name, "nose.z");
        assert_eq!(PARAMETERS[SPINDLE_AXIS + 1].name, "axis.y");
        assert_eq!(SPINDLE_AXIS + 2, PARAMETER_COUNT);
        assert_eq!(base_joint(6, 0), None);
        assert_eq!(platform_joint(0, 3), None);
        assert_eq!(initial_length(6), None);
        let direction_cosines = PARAMETERS.iter().filter(|p| p.unit == ParameterUnit::DirectionCosine).count();
        assert_eq!(direction_cosines, 2);
    }

    #[test]
    fn the_groups_cover_every_parameter_once_with_its_unit() {
        let mut next = 0;
        for g in &GROUPS {
            assert_eq!(g.start, next, "{}", g.key);
            assert!(g.end > g.start);
            for k in g.range() {
                assert_eq!(PARAMETERS[k].unit, g.unit, "{}", PARAMETERS[k].name);
                assert_eq!(quantity(k), Some(g.quantity()));
            }
            assert_eq!(g.title.replace(' ', "_"), g.key);
            next = g.end;
        }
        assert_eq!(next, PARAMETER_COUNT);
        assert_eq!(quantity(PARAMETER_COUNT), None);
        assert_eq!(group("spindle_axis").map(|g| (g.range(), g.quantity())), Some((45..47, Quantity::Angle)));
        assert_eq!(group("platform_joints").map(ParameterGroup::range), Some(18..36));
        assert_eq!(group("struts"), None);
        let angle = Quantity::Angle;
        assert_eq!((angle.symbol(), angle.display_scale(), angle.display_symbol()), ("rad", 1e6, "µrad"));
        let length = Quantity::Length;
        assert_eq!((length.symbol(), length.display_scale(), length.display_symbol()), ("mm", 1e3, "µm"));
        assert_eq!(ParameterUnit::DirectionCosine.symbol(), "rad");
    }
}
