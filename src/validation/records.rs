//! The records of the paper's validation cases (Table 3), wheels (Table 1) and process
//! quantities, read from the CSV files shipped in `data/` (embedded at compile time), in SI
//! units. Empty cells read as `None`.

use std::sync::OnceLock;

use serde::{Deserialize, Serialize};

use super::csv::{Row, Table};
use crate::error::{Error, Result};
use crate::units::Unit;
use crate::wheel::Designation;

const VALIDATION_CASES_CSV: &str = include_str!("../../data/validation_cases.csv");
const WHEELS_CSV: &str = include_str!("../../data/wheels.csv");
const PROCESS_CSV: &str = include_str!("../../data/process.csv");

/// Measured results of one case (paper Table 3, APS method). The A60K7V cases carry the
/// measured G_dyn (the input of the paper's protocol for d_b, Section 2.2) but not their
/// contact lengths, which stay withheld.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Experiment {
    /// Measured contact length l_c [m], where the data hold it.
    pub contact_length: Option<f64>,
    /// Measured dynamic grain density G_dyn [1/m^2], where the data hold it.
    pub grain_density: Option<f64>,
}

/// The paper's own DEM results for one case (paper Table 3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PaperDem {
    /// Simulated contact length l_c [m].
    pub contact_length: f64,
    /// Maximum grit penetration delta_MAX [m].
    pub peak_penetration: f64,
    /// Grits in contact N_c (mean of the paper's four wheels) [-].
    pub contacts: f64,
    /// Simulated dynamic grain density G_dyn [1/m^2].
    pub grain_density: f64,
}

/// One validation case: a wheel, a dressing and a grinding condition (paper Tables 1, 3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ValidationCase {
    /// Case name, e.g. `A46I8V-M-10`.
    pub name: String,
    /// Wheel designation, a key of [`wheel_records`].
    pub wheel: String,
    /// Dressing condition: `C` coarse, `M` medium, `F` fine.
    pub dressing: char,
    /// Dressing depth of cut a_d [m].
    pub dressing_depth: f64,
    /// Dressing feed f_d [m per revolution].
    pub dressing_feed: f64,
    /// Dressing overlap u_d [-].
    pub dressing_overlap: f64,
    /// Set depth of cut a [m].
    pub set_depth: f64,
    /// Specific normal force F_n' [N/m].
    pub normal_force: f64,
    /// Force ratio mu = F_t' / F_n' [-].
    pub force_ratio: f64,
    /// Geometric contact length l_g (Eq. 5) as tabulated [m].
    pub geometric_contact_length: f64,
    /// Effective depth of cut a_e as tabulated (l_g^2 / d_s) [m].
    pub effective_depth: f64,
    /// Maximum uncut chip thickness h_cu,MAX (Table 1) [m]; `None` where the paper gives none.
    pub max_uncut_chip_thickness: Option<f64>,
    /// Bond-fracture dimension d_b (Table 1) [m]; `None` where the paper gives none.
    pub bond_fracture_depth: Option<f64>,
    /// Measured results (l_c for A46I8V only; G_dyn for every case).
    pub experiment: Experiment,
    /// The paper's DEM results, where it gives them (A46I8V only).
    pub paper_dem: Option<PaperDem>,
}

/// One wheel of paper Table 1 and Table 2.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WheelRecord {
    /// Designation, e.g. `A46I8V`.
    pub designation: String,
    /// Wheel diameter d_s [m].
    pub diameter: f64,
    /// Wheel width [m].
    pub width: f64,
    /// Bore diameter [m].
    pub bore: f64,
    /// Volume fraction of abrasive V_g [-].
    pub volume_fraction: f64,
    /// Mean grain diameter d_g as printed [m].
    pub mean_grain_diameter: f64,
    /// Young's modulus E_s [Pa].
    pub young_modulus: f64,
    /// Poisson's ratio nu_s [-].
    pub poisson_ratio: f64,
    /// Bulk density [kg/m^3].
    pub density: f64,
    /// Diameter d_s of the paper's DEM model [m].
    pub model_diameter: f64,
    /// Width b_s of the paper's DEM slice as Table 1 states it [m] (not used by the model:
    /// [`parameters_for_case`]).
    pub model_width: f64,
    /// Height h_s of the paper's DEM slice [m].
    pub model_height: f64,
    /// Number of elements N_DE of the paper's DEM model [-].
    pub model_elements: f64,
    /// Mean cutting-edge sharpness radius rho_s [m].
    pub sharpness_radius_mean: f64,
    /// Standard deviation of rho_s [m].
    pub sharpness_radius_std: f64,
    /// Beam Poisson's ratio nu_mu (Table 2) [-].
    pub beam_poisson_ratio: f64,
    /// Beam radius ratio r_mu (Table 2) [-].
    pub beam_radius_ratio: f64,
    /// Beam Young's modulus E_mu (Table 2) [Pa].
    pub beam_young_modulus: f64,
}

/// One row of `process.csv` as written (value and unit as text).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProcessQuantity {
    /// What it is, in words.
    pub quantity: String,
    /// Paper symbol (empty for descriptive rows).
    pub symbol: String,
    /// Value as printed; `a/b/c` for coarse/medium/fine.
    pub value: String,
    /// Unit as printed.
    pub unit: String,
    /// Where in the paper.
    pub source: String,
}

/// The rows of a shipped table, parsed at the first call of the process.
fn parsed<T>(cell: &'static OnceLock<Result<Vec<T>>>, parse: fn() -> Result<Vec<T>>) -> Result<&'static [T]> {
    cell.get_or_init(parse).as_deref().map_err(Clone::clone)
}

/// The validation cases, parsed once.
pub(crate) fn cases() -> Result<&'static [ValidationCase]> {
    static CASES: OnceLock<Result<Vec<ValidationCase>>> = OnceLock::new();
    parsed(&CASES, || {
        let table = Table::parse("validation_cases.csv", VALIDATION_CASES_CSV)?;
        table.rows().map(|row| read_case(&row)).collect()
    })
}

/// All validation cases, in file order (paper Table 3).
pub fn validation_cases() -> Result<Vec<ValidationCase>> {
    cases().map(<[ValidationCase]>::to_vec)
}

/// The validation case `name` (e.g. `A46I8V-M-10`).
pub fn case(name: &str) -> Result<ValidationCase> {
    let cases = cases()?;
    if let Some(found) = cases.iter().find(|c| c.name == name) {
        return Ok(found.clone());
    }
    let names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
    Err(Error::OutOfRange {
        field: "validation_case",
        value: name.to_string(),
        allowed: format!("one of {}", names.join(", ")),
    })
}

/// Both wheels of paper Table 1, parsed once.
pub(crate) fn wheel_records() -> Result<&'static [WheelRecord]> {
    static RECORDS: OnceLock<Result<Vec<WheelRecord>>> = OnceLock::new();
    parsed(&RECORDS, || {
        let table = Table::parse("wheels.csv", WHEELS_CSV)?;
        table.rows().map(|row| read_wheel(&row)).collect()
    })
}

/// The wheel record of `designation`.
pub fn wheel_record(designation: &str) -> Result<WheelRecord> {
    let records = wheel_records()?;
    let names: Vec<String> = records.iter().map(|r| r.designation.clone()).collect();
    records.iter().find(|r| r.designation == designation).cloned().ok_or_else(|| Error::OutOfRange {
        field: "wheel",
        value: designation.to_string(),
        allowed: format!("one of {}", names.join(", ")),
    })
}

/// Every row of `process.csv`.
pub fn process_quantities() -> Result<Vec<ProcessQuantity>> {
    let table = Table::parse("process.csv", PROCESS_CSV)?;
    table
        .rows()
        .map(|row| {
            Ok(ProcessQuantity {
                quantity: row.text("quantity")?.to_string(),
                symbol: row.text("symbol")?.to_string(),
                value: row.text("value")?.to_string(),
                unit: row.text("unit")?.to_string(),
                source: row.text("source")?.to_string(),
            })
        })
        .collect()
}

/// The value(s) of the process quantity with paper symbol `symbol`, in SI: one value, or
/// three for coarse/medium/fine (written `a/b/c`).
pub fn process_values(symbol: &str) -> Result<Vec<f64>> {
    let name = "process.csv";
    let quantities = process_quantities()?;
    let Some(q) = quantities.iter().find(|q| q.symbol == symbol) else {
        let symbols: Vec<&str> =
            quantities.iter().map(|q| q.symbol.as_str()).filter(|s| !s.is_empty()).collect();
        return Err(Error::OutOfRange {
            field: "process_symbol",
            value: symbol.to_string(),
            allowed: format!("one of {}", symbols.join(", ")),
        });
    };
    let unit = match q.unit.as_str() {
        "m/s" | "-" => Unit::Si,
        "mm" | "mm/rev" => Unit::Millimetre,
        "um" => Unit::Micrometre,
        "MPa" => Unit::Megapascal,
        "N/(mm*um)" => Unit::NewtonPerMillimetreMicrometre,
        other => return Err(Error::Data { name, message: format!("{symbol}: unknown unit {other:?}") }),
    };
    q.value
        .split('/')
        .map(|v| {
            unit.parse_to_si(v).ok_or_else(|| Error::Data {
                name,
                message: format!("{symbol}: {:?} is not a number", q.value),
            })
        })
        .collect()
}

fn read_case(row: &Row<'_>) -> Result<ValidationCase> {
    let dressing = match row.text("dressing")? {
        "C" => 'C',
        "M" => 'M',
        "F" => 'F',
        other => return Err(row.error(format!("dressing {other:?}: allowed C, M or F"))),
    };
    let experiment = Experiment {
        contact_length: row.optional("exp_l_c_mm", Unit::Millimetre)?,
        grain_density: row.optional("exp_G_dyn_per_mm2", Unit::PerSquareMillimetre)?,
    };
    let dem = [
        row.optional("paper_dem_l_c_mm", Unit::Millimetre)?,
        row.optional("paper_dem_delta_max_um", Unit::Micrometre)?,
        row.optional("paper_dem_N_c", Unit::Si)?,
        row.optional("paper_dem_G_dyn_per_mm2", Unit::PerSquareMillimetre)?,
    ];
    let paper_dem = match dem {
        [None, None, None, None] => None,
        [Some(contact_length), Some(peak_penetration), Some(contacts), Some(grain_density)] => {
            Some(PaperDem { contact_length, peak_penetration, contacts, grain_density })
        }
        _ => return Err(row.error("paper DEM: give all four results or none".into())),
    };
    Ok(ValidationCase {
        name: row.text("case")?.to_string(),
        wheel: row.text("wheel")?.to_string(),
        dressing,
        dressing_depth: row.number("a_d_um", Unit::Micrometre)?,
        dressing_feed: row.number("f_d_mm_per_rev", Unit::Millimetre)?,
        dressing_overlap: row.number("u_d", Unit::Si)?,
        set_depth: row.number("a_set_um", Unit::Micrometre)?,
        normal_force: row.number("Fn_N_per_mm", Unit::NewtonPerMillimetre)?,
        force_ratio: row.number("mu", Unit::Si)?,
        geometric_contact_length: row.number("l_g_mm", Unit::Millimetre)?,
        effective_depth: row.number("a_e_um", Unit::Micrometre)?,
        max_uncut_chip_thickness: row.optional("h_cu_max_um", Unit::Micrometre)?,
        bond_fracture_depth: row.optional("d_b_um", Unit::Micrometre)?,
        experiment,
        paper_dem,
    })
}

fn read_wheel(row: &Row<'_>) -> Result<WheelRecord> {
    let designation = row.text("wheel")?.to_string();
    let parsed = Designation::parse(&designation)?;
    let mut from_columns = String::new();
    for column in ["abrasive", "mesh", "grade", "structure", "bond"] {
        from_columns.push_str(row.text(column)?);
    }
    if from_columns != parsed.to_string() || designation != from_columns {
        return Err(row.error(format!(
            "wheel {designation:?} disagrees with its abrasive..bond columns {from_columns:?}"
        )));
    }
    Ok(WheelRecord {
        designation,
        diameter: row.number("d_s_mm", Unit::Millimetre)?,
        width: row.number("width_mm", Unit::Millimetre)?,
        bore: row.number("bore_mm", Unit::Millimetre)?,
        volume_fraction: row.number("V_g_percent", Unit::Percent)?,
        mean_grain_diameter: row.number("d_g_mm", Unit::Millimetre)?,
        young_modulus: row.number("E_s_GPa", Unit::Gigapascal)?,
        poisson_ratio: row.number("nu_s", Unit::Si)?,
        density: row.number("density_kg_per_m3", Unit::Si)?,
        model_diameter: row.number("model_d_s_mm", Unit::Millimetre)?,
        model_width: row.number("model_b_s_mm", Unit::Millimetre)?,
        model_height: row.number("model_h_s_mm", Unit::Millimetre)?,
        model_elements: row.number("model_N_DE", Unit::Si)?,
        sharpness_radius_mean: row.number("rho_s_mean_um", Unit::Micrometre)?,
        sharpness_radius_std: row.number("rho_s_std_um", Unit::Micrometre)?,
        beam_poisson_ratio: row.number("beam_nu_mu", Unit::Si)?,
        beam_radius_ratio: row.number("beam_r_mu", Unit::Si)?,
        beam_young_modulus: row.number("beam_E_mu_GPa", Unit::Gigapascal)?,
    })
}
