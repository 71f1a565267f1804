//! Young's modulus E_s of a vitrified wheel from its grade letter.
//!
//! The paper's Fig. 12 maps grades G..T to E_s but prints numbers only for I -> 32 GPa and
//! K -> 43 GPa (Table 1). This table is the straight line through those two points, one grade
//! step = 5.5 GPa: G 21 ... T 92.5 GPa. It is an interpolation, not a measurement: when a sonic
//! E_s of the wheel is known, give it (`WheelParameters::young_modulus`) and this table is not
//! used.

use crate::error::{Error, Result};
use crate::units::gpa_to_pa;
use crate::wheel::designation::{HARDEST_GRADE, SOFTEST_GRADE};

/// E_s of grade I [GPa] (paper Table 1, A46I8V).
const GRADE_I_YOUNG_MODULUS_GPA: f64 = 32.0;
/// E_s of grade K [GPa] (paper Table 1, A60K7V).
const GRADE_K_YOUNG_MODULUS_GPA: f64 = 43.0;
/// E_s increase per grade letter [GPa]: (43 - 32) / 2.
pub(crate) const YOUNG_MODULUS_STEP_GPA: f64 = (GRADE_K_YOUNG_MODULUS_GPA - GRADE_I_YOUNG_MODULUS_GPA) / 2.0;

/// Young's modulus E_s [Pa] of grade `grade` (`G`..=`T`), by the interpolation above.
pub fn young_modulus(grade: char) -> Result<f64> {
    let grade = grade.to_ascii_uppercase();
    if !(SOFTEST_GRADE..=HARDEST_GRADE).contains(&grade) {
        return Err(Error::OutOfRange {
            field: "grade",
            value: grade.to_string(),
            allowed: format!("{SOFTEST_GRADE}..{HARDEST_GRADE}"),
        });
    }
    let steps_from_i = f64::from(grade as u8) - f64::from(b'I');
    Ok(gpa_to_pa(GRADE_I_YOUNG_MODULUS_GPA + YOUNG_MODULUS_STEP_GPA * steps_from_i))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grade_table_passes_through_the_two_table_1_wheels() {
        assert_eq!(young_modulus('I').unwrap(), 32e9);
        assert_eq!(young_modulus('K').unwrap(), 43e9);
    }

    #[test]
    fn grade_table_spans_21_to_92_5_gpa_and_rises_with_grade() {
        assert_eq!(young_modulus('G').unwrap(), 21e9);
        assert_eq!(young_modulus('T').unwrap(), 92.5e9);
        let values: Vec<f64> = ('G'..='T').map(|g| young_modulus(g).unwrap()).collect();
        assert_eq!(values.len(), 14);
        assert!(values.windows(2).all(|w| (w[1] - w[0] - 5.5e9).abs() < 1e-3));
    }

    #[test]
    fn grades_outside_g_to_t_are_errors_naming_the_range() {
        for g in ['A', 'F', 'U', 'Z', '3', '\u{e9}'] {
            let e = young_modulus(g).unwrap_err();
            assert!(e.to_string().contains("G..T"), "{e}");
        }
    }
}
