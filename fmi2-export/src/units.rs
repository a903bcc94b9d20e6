//! The units the FMUs of this workspace use, as exponents of the SI base units for
//! `<UnitDefinitions>`.

/// Exponents of the SI base units (and `rad`) and the factor to them, as in `<BaseUnit>`.
#[derive(Clone, Copy, Debug, PartialEq)]
///
/// A value `v` in the unit is `factor * v` in `kg^kg * m^m * s^s * A^a * K^k * mol^mol * cd^cd
/// * rad^rad` (the `offset` attribute is 0 for every unit here, so it is not kept).
pub struct BaseUnit {
    /// Exponent of the kilogram (`kg` attribute).
    pub kg: i32,
    /// Exponent of the metre (`m` attribute).
    pub m: i32,
    /// Exponent of the second (`s` attribute).
    pub s: i32,
    /// Exponent of the ampere (`A` attribute).
    pub a: i32,
    /// Exponent of the kelvin (`K` attribute).
    pub k: i32,
    /// Exponent of the mole (`mol` attribute).
    pub mol: i32,
    /// Exponent of the candela (`cd` attribute).
    pub cd: i32,
    /// Exponent of the radian (`rad` attribute).
    pub rad: i32,
    /// The `factor` attribute: the value in SI base units per value in this unit
    /// (for example pi/180 for `deg`).
    pub factor: f64,
}

const fn unit(kg: i32, m: i32, s: i32, a: i32, rad: i32, factor: f64) -> BaseUnit {
    BaseUnit {
        kg,
        m,
        s,
        a,
        k: 0,
        mol: 0,
        cd: 0,
        rad,
        factor,
    }
}

/// `(name, base unit)` of every known unit, names as written in the model description.
pub const KNOWN_UNITS: &[(&str, BaseUnit)] = &[
    ("1", unit(0, 0, 0, 0, 0, 1.0)),
    ("rad", unit(0, 0, 0, 0, 1, 1.0)),
    ("deg", unit(0, 0, 0, 0, 1, std::f64::consts::PI / 180.0)),
    ("rad/s", unit(0, 0, -1, 0, 1, 1.0)),
    ("rad/s2", unit(0, 0, -2, 0, 1, 1.0)),
    ("s", unit(0, 0, 1, 0, 0, 1.0)),
    ("1/s", unit(0, 0, -1, 0, 0, 1.0)),
    ("Hz", unit(0, 0, -1, 0, 0, 1.0)),
    ("1/s2", unit(0, 0, -2, 0, 0, 1.0)),
    ("m", unit(0, 1, 0, 0, 0, 1.0)),
    ("m/s", unit(0, 1, -1, 0, 0, 1.0)),
    ("m/s2", unit(0, 1, -2, 0, 0, 1.0)),
    ("m/rad", unit(0, 1, 0, 0, -1, 1.0)),
    ("rad/m", unit(0, -1, 0, 0, 1, 1.0)),
    ("kg", unit(1, 0, 0, 0, 0, 1.0)),
    ("kg/m", unit(1, -1, 0, 0, 0, 1.0)),
    ("kg/m3", unit(1, -3, 0, 0, 0, 1.0)),
    ("kg.m", unit(1, 1, 0, 0, 0, 1.0)),
    ("kg.m2", unit(1, 2, 0, 0, 0, 1.0)),
    ("kg.m2/s", unit(1, 2, -1, 0, 0, 1.0)),
    ("N", unit(1, 1, -2, 0, 0, 1.0)),
    ("N/m", unit(1, 0, -2, 0, 0, 1.0)),
    ("N.s/m", unit(1, 0, -1, 0, 0, 1.0)),
    ("N.m", unit(1, 2, -2, 0, 0, 1.0)),
    ("N.m.s", unit(1, 2, -1, 0, 0, 1.0)),
    ("N.m/rad", unit(1, 2, -2, 0, -1, 1.0)),
    ("N.m.s/rad", unit(1, 2, -1, 0, -1, 1.0)),
    ("N.m2", unit(1, 3, -2, 0, 0, 1.0)),
    ("Pa", unit(1, -1, -2, 0, 0, 1.0)),
    ("J", unit(1, 2, -2, 0, 0, 1.0)),
    ("W", unit(1, 2, -3, 0, 0, 1.0)),
    ("A", unit(0, 0, 0, 1, 0, 1.0)),
    ("V", unit(1, 2, -3, -1, 0, 1.0)),
    ("Ohm", unit(1, 2, -3, -2, 0, 1.0)),
    ("H", unit(1, 2, -2, -2, 0, 1.0)),
    ("V.s/rad", unit(1, 2, -2, -1, -1, 1.0)),
    ("N.m/A", unit(1, 2, -2, -1, 0, 1.0)),
];

/// The base unit of `name`, if the table knows it.
pub fn base_unit(name: &str) -> Option<BaseUnit> {
    KNOWN_UNITS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, b)| *b)
}

#[cfg(test)]
mod tests {
    use super::{base_unit, KNOWN_UNITS};

    #[test]
    fn names_are_unique_and_found() {
        for (i, (name, _)) in KNOWN_UNITS.iter().enumerate() {
            assert!(
                KNOWN_UNITS[..i].iter().all(|(n, _)| n != name),
                "{name} twice"
            );
            assert!(base_unit(name).is_some());
        }
        assert!(base_unit("furlong/fortnight").is_none());
    }

    #[test]
    fn derived_units_agree() {
        assert_eq!(base_unit("J"), base_unit("N.m"));
        let torque = base_unit("N.m").map(|u| (u.kg, u.m, u.s));
        assert_eq!(torque, Some((1, 2, -2)));
    }
}
