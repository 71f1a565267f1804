//! The bond-fracture dimension d_b of a validation case and the readings it can come from
//! (docs/MODEL.md section 5; docs/VALIDATION.md, "The reading of d_b").

use serde::{Deserialize, Serialize};

use super::records::{cases, ValidationCase};
use crate::error::{Error, Result};
use crate::wheel::WheelProperties;

/// Where the bond-fracture dimension d_b of a validation case comes from (docs/MODEL.md
/// section 5; the choice: docs/VALIDATION.md, "The reading of d_b").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum BondFractureReading {
    /// Paper Table 1's d_b; where the table gives none (A46I8V coarse), Eq. 3 with Eq. 4's
    /// G_o and the mean measured G_dyn of the wheel and dressing.
    TableOne,
    /// d_b = d_g (1 - G_dyn / G_o) (Eq. 3 with Eq. 4's G_o) with G_dyn the mean measured
    /// dynamic density of the cases of the same wheel and dressing (both depths of cut: d_b
    /// is a property of the dressed wheel, not of the load), for every case: the paper's
    /// protocol, "d_b is defined measuring G_dyn" (Section 2.2).
    MeasuredDensity,
}

impl BondFractureReading {
    /// Every reading.
    pub const ALL: [Self; 2] = [Self::TableOne, Self::MeasuredDensity];

    /// The reading the validation cases and the per-wheel defaults use: d_b from the
    /// measured G_dyn, chosen by the criterion of docs/VALIDATION.md (seeds 1-64: score
    /// 1.44 ± 0.04 against 1.99 ± 0.07 for Table 1's d_b).
    pub const ADOPTED: Self = Self::MeasuredDensity;

    /// The name the CLI takes (`--bond-fracture`).
    pub fn name(self) -> &'static str {
        match self {
            Self::TableOne => "table",
            Self::MeasuredDensity => "measured",
        }
    }

    /// The reading named `name` ([`BondFractureReading::name`]).
    pub fn from_name(name: &str) -> Result<Self> {
        Self::ALL.into_iter().find(|r| r.name() == name).ok_or_else(|| Error::OutOfRange {
            field: "bond_fracture_reading",
            value: name.to_string(),
            allowed: "table or measured".into(),
        })
    }
}

/// The mean measured G_dyn of the cases of `case`'s wheel and dressing [1/m^2]; `None` when
/// none of them has one.
pub fn mean_measured_grain_density(case: &ValidationCase) -> Result<Option<f64>> {
    let measured: Vec<f64> = cases()?
        .iter()
        .filter(|c| c.wheel == case.wheel && c.dressing == case.dressing)
        .filter_map(|c| c.experiment.grain_density)
        .collect();
    Ok((!measured.is_empty()).then(|| measured.iter().sum::<f64>() / measured.len() as f64))
}

/// The bond-fracture dimension d_b of a case under `reading` [m]. From a measured density it
/// is Malkin's Eq. 3 solved for d_b, d_b = d_g (1 - G_dyn / G_o), with the mean measured G_dyn
/// of the cases of the same wheel and dressing and G_o = 6 V_g / (pi d_g^2) (Eq. 4), d_g from
/// Eq. 6 and V_g from Eq. 8. For A46I8V this gives 274 / 243.5 / 221 um (coarse / medium /
/// fine; Table 1: none / 243 / 233), for A60K7V 217.5 / 209.3 / 201.7 um (Table 1: 199 / 188 /
/// 178).
pub fn bond_fracture_depth_for_case(case: &ValidationCase, reading: BondFractureReading) -> Result<f64> {
    if let (BondFractureReading::TableOne, Some(d_b)) = (reading, case.bond_fracture_depth) {
        return Ok(d_b);
    }
    let Some(g_dyn) = mean_measured_grain_density(case)? else {
        return Err(Error::Data {
            name: "validation_cases.csv",
            message: format!("{}: neither d_b nor a measured G_dyn to derive it from", case.name),
        });
    };
    let wheel = crate::parameters::WheelParameters { designation: case.wheel.clone(), ..Default::default() };
    WheelProperties::from_parameters(&wheel)?.bond_fracture_depth(g_dyn)
}
