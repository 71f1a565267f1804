//! Unit conversions between the paper's units (mm, um, N/mm, GPa, MPa, grits/mm^2,
//! N/(mm um)) and SI, the one place where they happen.
//!
//! Conversions divide by an exact power of ten where the factor is below one and multiply by
//! one otherwise, so that a paper decimal lands on (or within one ulp of) the SI literal:
//! `mm_to_m(0.33)` is `0.33e-3`.

/// Millimetres per metre.
pub(crate) const MM_PER_M: f64 = 1e3;
/// Micrometres per metre.
pub(crate) const UM_PER_M: f64 = 1e6;
/// Pascal per gigapascal.
pub(crate) const PA_PER_GPA: f64 = 1e9;
/// Pascal per megapascal.
pub const PA_PER_MPA: f64 = 1e6;
/// Square millimetres per square metre.
pub const MM2_PER_M2: f64 = 1e6;
/// N/m^2 per N/(mm um): 1 N / (1e-3 m * 1e-6 m).
pub const N_PER_M2_PER_N_PER_MM_UM: f64 = 1e9;

/// Length: millimetres to metres.
pub fn mm_to_m(mm: f64) -> f64 {
    mm / MM_PER_M
}

/// Length: metres to millimetres.
pub fn m_to_mm(m: f64) -> f64 {
    m * MM_PER_M
}

/// Length: micrometres to metres.
pub fn um_to_m(um: f64) -> f64 {
    um / UM_PER_M
}

/// Length: metres to micrometres.
pub fn m_to_um(m: f64) -> f64 {
    m * UM_PER_M
}

/// Specific force (force per unit width): N/mm to N/m.
pub fn n_per_mm_to_n_per_m(n_per_mm: f64) -> f64 {
    n_per_mm * MM_PER_M
}

/// Specific force (force per unit width): N/m to N/mm.
pub fn n_per_m_to_n_per_mm(n_per_m: f64) -> f64 {
    n_per_m / MM_PER_M
}

/// Stress, modulus: GPa to Pa.
pub(crate) fn gpa_to_pa(gpa: f64) -> f64 {
    gpa * PA_PER_GPA
}

/// Stress, modulus: Pa to GPa.
pub fn pa_to_gpa(pa: f64) -> f64 {
    pa / PA_PER_GPA
}

/// Stress: MPa to Pa.
pub fn mpa_to_pa(mpa: f64) -> f64 {
    mpa * PA_PER_MPA
}

/// Stress: Pa to MPa.
pub fn pa_to_mpa(pa: f64) -> f64 {
    pa / PA_PER_MPA
}

/// Areal density (grain density): grits/mm^2 to 1/m^2.
pub fn per_mm2_to_per_m2(per_mm2: f64) -> f64 {
    per_mm2 * MM2_PER_M2
}

/// Areal density (grain density): 1/m^2 to grits/mm^2.
pub fn per_m2_to_per_mm2(per_m2: f64) -> f64 {
    per_m2 / MM2_PER_M2
}

/// Stiffness per unit width (k_m, Eq. 24): N/(mm um) to N/m^2.
pub fn n_per_mm_um_to_n_per_m2(n_per_mm_um: f64) -> f64 {
    n_per_mm_um * N_PER_M2_PER_N_PER_MM_UM
}

/// Stiffness per unit width (k_m, Eq. 24): N/m^2 to N/(mm um).
pub fn n_per_m2_to_n_per_mm_um(n_per_m2: f64) -> f64 {
    n_per_m2 / N_PER_M2_PER_N_PER_MM_UM
}

/// A unit of the shipped data files, for reading a decimal cell straight into SI.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// Already SI, or dimensionless.
    Si,
    /// Percent, read as a fraction.
    Percent,
    /// mm.
    Millimetre,
    /// um.
    Micrometre,
    /// N/mm (specific force).
    NewtonPerMillimetre,
    /// GPa.
    Gigapascal,
    /// MPa.
    Megapascal,
    /// grits/mm^2.
    PerSquareMillimetre,
    /// N/(mm um) (stiffness per unit width).
    NewtonPerMillimetreMicrometre,
}

impl Unit {
    /// Power of ten from this unit to SI: value_SI = value * 10^exponent.
    pub(crate) fn decimal_exponent(self) -> i32 {
        match self {
            Unit::Si => 0,
            Unit::Percent => -2,
            Unit::Millimetre => -3,
            Unit::Micrometre => -6,
            Unit::NewtonPerMillimetre => 3,
            Unit::Gigapascal => 9,
            Unit::Megapascal => 6,
            Unit::PerSquareMillimetre => 6,
            Unit::NewtonPerMillimetreMicrometre => 9,
        }
    }

    /// Reads a decimal number written in this unit and returns it in SI, correctly rounded:
    /// the power of ten is moved into the decimal exponent before the one conversion to binary,
    /// so `"2.24"` in mm gives exactly the literal `2.24e-3` (dividing the double 2.24 by 1000
    /// would not). `None` if `text` is not a finite number.
    pub(crate) fn parse_to_si(self, text: &str) -> Option<f64> {
        let text = text.trim();
        if !text.parse::<f64>().ok()?.is_finite() {
            return None;
        }
        let (mantissa, exponent) = match text.find(['e', 'E']) {
            Some(i) => (&text[..i], text[i + 1..].parse::<i32>().ok()?),
            None => (text, 0),
        };
        let shifted = format!("{mantissa}e{}", exponent.checked_add(self.decimal_exponent())?);
        shifted.parse::<f64>().ok().filter(|v| v.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_decimals_convert_to_the_nearest_si_double() {
        assert_eq!(mm_to_m(0.33), 0.33e-3);
        assert_eq!(um_to_m(243.0), 243e-6);
        assert_eq!(um_to_m(0.39), 0.39e-6);
        assert_eq!(gpa_to_pa(32.0), 32e9);
        assert_eq!(mpa_to_pa(810.0), 810e6);
        assert_eq!(n_per_mm_to_n_per_m(9.3), 9.3e3);
        assert_eq!(per_mm2_to_per_m2(2.0), 2e6);
        assert_eq!(n_per_mm_um_to_n_per_m2(2.0), 2e9);
    }

    #[test]
    fn conversions_round_trip_within_one_ulp() {
        type Conversion = fn(f64) -> f64;
        let pairs: [(Conversion, Conversion); 7] = [
            (mm_to_m, m_to_mm),
            (um_to_m, m_to_um),
            (n_per_mm_to_n_per_m, n_per_m_to_n_per_mm),
            (gpa_to_pa, pa_to_gpa),
            (mpa_to_pa, pa_to_mpa),
            (per_mm2_to_per_m2, per_m2_to_per_mm2),
            (n_per_mm_um_to_n_per_m2, n_per_m2_to_n_per_mm_um),
        ];
        for (to, back) in pairs {
            for x in [0.253, 1.7, 2.2, 29.0, 4.06, 1854.0] {
                let y = back(to(x));
                assert!((y - x).abs() <= 2.0 * f64::EPSILON * x, "{x} -> {y}");
            }
        }
    }

    #[test]
    fn decimal_cells_read_into_si_exactly_as_the_si_literal() {
        assert_eq!(Unit::Millimetre.parse_to_si("2.24"), Some(2.24e-3));
        assert_eq!(Unit::Millimetre.parse_to_si("5.1"), Some(5.1e-3));
        assert_eq!(Unit::Millimetre.parse_to_si("4.06"), Some(4.06e-3));
        assert_eq!(Unit::Micrometre.parse_to_si("0.39"), Some(0.39e-6));
        assert_eq!(Unit::Percent.parse_to_si("48"), Some(0.48));
        assert_eq!(Unit::NewtonPerMillimetreMicrometre.parse_to_si("2.2"), Some(2.2e9));
        assert_eq!(Unit::Gigapascal.parse_to_si(" 1.75E2 "), Some(175e9));
        assert_eq!(Unit::Si.parse_to_si("-0.5"), Some(-0.5));
        for bad in ["", "x", "1.2.3", "inf", "NaN", "1e", "1e99999999999", "e5", "1e400"] {
            assert_eq!(Unit::Millimetre.parse_to_si(bad), None, "{bad:?}");
        }
    }

    #[test]
    fn machine_stiffness_of_table_3_is_2_2e9_newton_per_square_metre() {
        let k = n_per_mm_um_to_n_per_m2(2.2);
        assert!((k - 2.2e9).abs() <= 1e-15 * 2.2e9);
    }
}
