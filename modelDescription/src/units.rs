//! The units of the FMU variables (SI) with the display units of the paper (mm, um, N/mm, GPa,
//! MPa): the one place where the FMU converts between them.

/// Exponents of the SI base units of a unit, as in FMI 2.0 `<BaseUnit>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BaseUnit {
    /// Exponent of kg.
    pub kg: i32,
    /// Exponent of m.
    pub m: i32,
    /// Exponent of s.
    pub s: i32,
    /// Exponent of K.
    pub k: i32,
}

/// A display unit: `value_display = factor * value + offset` (FMI 2.0, section 2.2.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisplayUnit {
    /// Name, e.g. `mm`.
    pub name: &'static str,
    /// Factor from the unit to the display unit.
    pub factor: f64,
}

/// One unit of `<UnitDefinitions>`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    /// Name, as used in the `unit` attribute of the variables.
    pub name: &'static str,
    /// The SI base-unit exponents.
    pub base: BaseUnit,
    /// The display units declared for it.
    pub display_units: &'static [DisplayUnit],
}

const fn base(kg: i32, m: i32, s: i32, k: i32) -> BaseUnit {
    BaseUnit { kg, m, s, k }
}

/// Every unit the variables use.
pub const UNITS: &[Unit] = &[
    Unit {
        name: "m",
        base: base(0, 1, 0, 0),
        display_units: &[DisplayUnit { name: "mm", factor: 1e3 }, DisplayUnit { name: "um", factor: 1e6 }],
    },
    Unit {
        name: "m/s",
        base: base(0, 1, -1, 0),
        display_units: &[DisplayUnit { name: "m/min", factor: 60.0 }],
    },
    Unit { name: "N", base: base(1, 1, -2, 0), display_units: &[] },
    Unit {
        name: "N/m",
        base: base(1, 0, -2, 0),
        display_units: &[DisplayUnit { name: "N/mm", factor: 1e-3 }],
    },
    Unit {
        // Force per unit width per unit depth (k_m, contact stiffness).
        name: "N/m2",
        base: base(1, -1, -2, 0),
        display_units: &[
            DisplayUnit { name: "N/(mm.um)", factor: 1e-9 },
            DisplayUnit { name: "N/mm2", factor: 1e-6 },
        ],
    },
    Unit {
        name: "Pa",
        base: base(1, -1, -2, 0),
        display_units: &[
            DisplayUnit { name: "MPa", factor: 1e-6 },
            DisplayUnit { name: "GPa", factor: 1e-9 },
        ],
    },
    Unit {
        name: "1/m2",
        base: base(0, -2, 0, 0),
        display_units: &[DisplayUnit { name: "1/mm2", factor: 1e-6 }],
    },
    Unit {
        name: "kg/m3",
        base: base(1, -3, 0, 0),
        display_units: &[DisplayUnit { name: "g/cm3", factor: 1e-3 }],
    },
    Unit { name: "1/s", base: base(0, 0, -1, 0), display_units: &[] },
    Unit { name: "K", base: base(0, 0, 0, 1), display_units: &[] },
    Unit { name: "s", base: base(0, 0, 1, 0), display_units: &[] },
];

/// The unit called `name`, if declared.
pub fn unit(name: &str) -> Option<&'static Unit> {
    UNITS.iter().find(|u| u.name == name)
}

/// Converts `value` in `unit` to its display unit `display` (None if either is unknown).
pub fn to_display(value: f64, unit_name: &str, display: &str) -> Option<f64> {
    let u = unit(unit_name)?;
    u.display_units.iter().find(|d| d.name == display).map(|d| d.factor * value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_units_convert_the_papers_figures() {
        // 9.3 N/mm = 9300 N/m; 2.2 N/(mm um) = 2.2e9 N/m^2; 810 MPa.
        assert!((to_display(9.3e3, "N/m", "N/mm").unwrap() - 9.3).abs() < 1e-12);
        assert!((to_display(2.2e9, "N/m2", "N/(mm.um)").unwrap() - 2.2).abs() < 1e-12);
        assert!((to_display(810e6, "Pa", "MPa").unwrap() - 810.0).abs() < 1e-9);
        assert!((to_display(10e-6, "m", "um").unwrap() - 10.0).abs() < 1e-12);
    }

    #[test]
    fn unit_names_are_unique() {
        for (i, a) in UNITS.iter().enumerate() {
            assert!(UNITS[i + 1..].iter().all(|b| b.name != a.name), "{}", a.name);
        }
    }
}
