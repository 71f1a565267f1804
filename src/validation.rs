//! The paper's validation cases (Tables 1 and 3) and wheels, read from the CSV files shipped
//! in `data/` (embedded at compile time), in SI units, and the model parameters of each case.
//!
//! Empty cells read as `None`. Every unit conversion goes through [`crate::units`].

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::parameters::{Loads, ModelParameters};
use crate::units::Unit;
use crate::wheel::{Designation, WheelProperties};

const VALIDATION_CASES_CSV: &str = include_str!("../data/validation_cases.csv");
const WHEELS_CSV: &str = include_str!("../data/wheels.csv");
const PROCESS_CSV: &str = include_str!("../data/process.csv");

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

/// All validation cases, in file order (paper Table 3).
pub fn validation_cases() -> Result<Vec<ValidationCase>> {
    let name = "validation_cases.csv";
    let table = Table::parse(name, VALIDATION_CASES_CSV)?;
    table.rows().map(|row| read_case(&row)).collect()
}

/// The validation case `name` (e.g. `A46I8V-M-10`).
pub fn case(name: &str) -> Result<ValidationCase> {
    let cases = validation_cases()?;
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

/// Both wheels of paper Table 1.
pub(crate) fn wheel_records() -> Result<Vec<WheelRecord>> {
    let table = Table::parse("wheels.csv", WHEELS_CSV)?;
    table.rows().map(|row| read_wheel(&row)).collect()
}

/// The wheel record of `designation`.
pub fn wheel_record(designation: &str) -> Result<WheelRecord> {
    let records = wheel_records()?;
    let names: Vec<String> = records.iter().map(|r| r.designation.clone()).collect();
    records.into_iter().find(|r| r.designation == designation).ok_or_else(|| Error::OutOfRange {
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
    let measured: Vec<f64> = validation_cases()?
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

/// The meshes the per-wheel defaults' rule covers ([`designation_defaults`]): the range the
/// model claims, mesh 36 to 120 (paper wheels: 46 and 60).
pub const DEFAULTS_MESH_RANGE: (u32, u32) = (36, 120);

/// The per-wheel parameters that a designation and a dressing imply when the user gives
/// none of them (docs/MODEL.md section 5, "A user's own wheel").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignationDefaults {
    /// Cutting-edge radius rho_s [m]: Table 1's for its wheels; for the others, the power law
    /// in d_g through the two paper wheels (log-log interpolation, extrapolated beyond them).
    pub sharpness_radius: f64,
    /// d_b [m]: for a paper wheel dressed as one of its validation cases, that case's d_b
    /// under the adopted reading ([`BondFractureReading::ADOPTED`]); otherwise d_g times the
    /// ratio d_b / d_g of the paper's cases, averaged over the wheels at each overlap u_d and
    /// interpolated linearly in ln u_d (held constant beyond the paper's 1 and 4).
    pub bond_fracture_depth: f64,
    /// L [m] of Eq. 18: for a paper wheel dressed as one of its cases, that case's
    /// ([`grit_spacing_for_case`]); otherwise d_g times L / d_g of the paper's cases,
    /// averaged and interpolated in ln u_d as d_b is.
    pub grit_spacing: f64,
    /// The validation case whose wheel and dressing these are, when there is one.
    pub case: Option<String>,
}

/// The validation case (the first of its two depths) dressed as `dressing` on `designation`,
/// if any: the same a_d, f_d and u_d (to 1e-9 relative).
fn case_of_dressing(
    designation: &str,
    dressing: &crate::parameters::DressingParameters,
) -> Result<Option<ValidationCase>> {
    let u_d = dressing.overlap.unwrap_or(dressing.width / dressing.feed);
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs();
    Ok(validation_cases()?.into_iter().find(|c| {
        c.wheel == designation
            && same(dressing.depth, c.dressing_depth)
            && same(dressing.feed, c.dressing_feed)
            && same(u_d, c.dressing_overlap)
    }))
}

/// Piecewise-linear interpolation of `points` (x ascending) at x, held constant beyond the ends.
fn interpolate(points: &[(f64, f64)], x: f64) -> f64 {
    let (first, last) = (points[0], points[points.len() - 1]);
    if x <= first.0 {
        return first.1;
    }
    if x >= last.0 {
        return last.1;
    }
    let k = points.windows(2).position(|w| x <= w[1].0).unwrap_or(0);
    let ((x0, y0), (x1, y1)) = (points[k], points[k + 1]);
    y0 + (y1 - y0) * (x - x0) / (x1 - x0)
}

/// The per-wheel defaults of `wheel`'s designation dressed as `dressing` (see
/// [`DesignationDefaults`]). A designation outside [`DEFAULTS_MESH_RANGE`] is refused naming
/// it: no rule covers it (give d_b or a measured G_dyn, rho_s and L instead).
pub fn designation_defaults(
    wheel: &crate::parameters::WheelParameters,
    dressing: &crate::parameters::DressingParameters,
) -> Result<DesignationDefaults> {
    let designation = Designation::parse(&wheel.designation)?;
    let properties = WheelProperties::from_parameters(wheel)?;
    let d_g = properties.mean_grain_diameter;
    // The canonical spelling, as the records and cases write it.
    let name = designation.to_string();
    let records = wheel_records()?;
    let record = records.iter().find(|r| r.designation == name);
    let (lo, hi) = DEFAULTS_MESH_RANGE;
    if record.is_none() && !(lo..=hi).contains(&designation.mesh) {
        return Err(Error::Designation {
            designation: wheel.designation.clone(),
            field: "mesh",
            value: designation.mesh.to_string(),
            allowed: format!(
                "{lo}..={hi} for the per-wheel defaults (docs/MODEL.md section 5): give \
                 dressing.bond_fracture_depth or dressing.measured_grain_density, \
                 contact.sharpness_radius and process.grit_spacing for another mesh"
            ),
        });
    }
    let sharpness_radius = match record {
        Some(r) => r.sharpness_radius_mean,
        None => {
            // d_g by Eq. 6 for every wheel, as the model uses it.
            let mut by_size: Vec<(f64, f64)> = records
                .iter()
                .map(|r| {
                    let mesh = Designation::parse(&r.designation)?.mesh;
                    Ok((
                        crate::wheel::properties::mean_grain_diameter(mesh).ln(),
                        r.sharpness_radius_mean.ln(),
                    ))
                })
                .collect::<Result<_>>()?;
            by_size.sort_by(|a, b| a.0.total_cmp(&b.0));
            let ((x0, y0), (x1, y1)) = (by_size[0], by_size[by_size.len() - 1]);
            (y0 + (y1 - y0) * (d_g.ln() - x0) / (x1 - x0)).exp()
        }
    };
    let case = case_of_dressing(&name, dressing)?;
    let (bond_fracture_depth, grit_spacing) = match &case {
        Some(c) => {
            (bond_fracture_depth_for_case(c, BondFractureReading::ADOPTED)?, grit_spacing_for_case(c)?)
        }
        None => {
            // d_b / d_g and L / d_g of the paper's cases per u_d: a paper wheel's own (so that
            // a dressing near one of its cases gives values near that case's), any other
            // wheel's averaged over the two paper wheels.
            let own_cases = record.is_some();
            let mut ratios: Vec<(f64, f64, f64, usize)> = Vec::new();
            for c in
                validation_cases()?.iter().filter(|c| c.set_depth < 15e-6 && (!own_cases || c.wheel == name))
            {
                let own = WheelProperties::from_parameters(&crate::parameters::WheelParameters {
                    designation: c.wheel.clone(),
                    ..Default::default()
                })?
                .mean_grain_diameter;
                let d_b = bond_fracture_depth_for_case(c, BondFractureReading::ADOPTED)? / own;
                let l = grit_spacing_for_case(c)? / own;
                let x = c.dressing_overlap.ln();
                match ratios.iter_mut().find(|r| (r.0 - x).abs() < 1e-12) {
                    Some(r) => *r = (r.0, r.1 + d_b, r.2 + l, r.3 + 1),
                    None => ratios.push((x, d_b, l, 1)),
                }
            }
            ratios.sort_by(|a, b| a.0.total_cmp(&b.0));
            let x = dressing.overlap.unwrap_or(dressing.width / dressing.feed).ln();
            let d_b: Vec<(f64, f64)> = ratios.iter().map(|r| (r.0, r.1 / r.3 as f64)).collect();
            let l: Vec<(f64, f64)> = ratios.iter().map(|r| (r.0, r.2 / r.3 as f64)).collect();
            (d_g * interpolate(&d_b, x), d_g * interpolate(&l, x))
        }
    };
    Ok(DesignationDefaults {
        sharpness_radius,
        bond_fracture_depth,
        grit_spacing,
        case: case.map(|c| c.name),
    })
}

/// The mean grit spacing L [m] that makes Eq. 18, h_cu,MAX = 2 L (v_w/v_s) sqrt(a_e/d_s),
/// give Table 1's h_cu,MAX for the cases of the same wheel and dressing (mean over them, a_e
/// from Eq. 24 with the default k_m); where the table gives none (A46I8V coarse), the mean
/// over the wheel's other cases. L is a property of the dressed wheel, h_cu,MAX one of the
/// load: so one model serves both depths of cut of a wheel and dressing.
pub(crate) fn grit_spacing_for_case(case: &ValidationCase) -> Result<f64> {
    let process = crate::parameters::ProcessParameters::default();
    let wheel = wheel_record(&case.wheel)?;
    let spacing = |c: &ValidationCase| {
        c.max_uncut_chip_thickness.map(|h| {
            let a_e = crate::process::effective_depth(c.set_depth, c.normal_force, process.machine_stiffness);
            h / (2.0 * process.work_speed / process.cutting_speed * (a_e / wheel.model_diameter).sqrt())
        })
    };
    let cases = validation_cases()?;
    let mean = |pick: &dyn Fn(&ValidationCase) -> bool| {
        let values: Vec<f64> = cases.iter().filter(|c| pick(c)).filter_map(spacing).collect();
        (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
    };
    mean(&|c| c.wheel == case.wheel && c.dressing == case.dressing)
        .or_else(|| mean(&|c| c.wheel == case.wheel))
        .ok_or_else(|| Error::Data {
            name: "validation_cases.csv",
            message: format!("no h_cu,MAX for wheel {} to derive the grit spacing L from", case.wheel),
        })
}

/// The model parameters and loads of a validation case: [`ModelParameters::default`] with the
/// case's wheel (designation, density, nu_s, slice d_s x h_s, sharpness radius rho_s),
/// dressing (a_d, f_d, u_d, d_b from [`bond_fracture_depth_for_case`] under the adopted
/// reading) and h_cu,MAX (`None` where the table gives none, so that the model computes
/// Eq. 18 from the grit spacing L); loads F_n', F_t' = mu F_n' and a.
pub fn parameters_for_case(case: &ValidationCase) -> Result<(ModelParameters, Loads)> {
    parameters_for_case_with(case, BondFractureReading::ADOPTED)
}

/// [`parameters_for_case`] with d_b under `reading`.
pub fn parameters_for_case_with(
    case: &ValidationCase,
    reading: BondFractureReading,
) -> Result<(ModelParameters, Loads)> {
    let wheel = wheel_record(&case.wheel)?;
    let mut p = ModelParameters::default();
    p.wheel.designation = case.wheel.clone();
    p.wheel.density = Some(wheel.density);
    p.wheel.poisson_ratio = wheel.poisson_ratio;
    p.geometry.wheel_diameter = wheel.model_diameter;
    // The slice width is the model's 8.0 d_g, not Table 1's b_s (`model_width`, kept in
    // data/wheels.csv for reference): docs/MODEL.md section 2.
    p.geometry.slice_width = None;
    p.geometry.slice_height = wheel.model_height;
    p.contact.sharpness_radius = Some(wheel.sharpness_radius_mean);
    p.dressing.depth = case.dressing_depth;
    p.dressing.feed = case.dressing_feed;
    p.dressing.overlap = Some(case.dressing_overlap);
    p.dressing.bond_fracture_depth = Some(bond_fracture_depth_for_case(case, reading)?);
    p.dressing.measured_grain_density = None;
    // h_cu,MAX follows the load through Eq. 18; the grit spacing L that reproduces Table 1's
    // values for this wheel and dressing is what the case carries.
    p.process.max_uncut_chip_thickness = None;
    p.process.grit_spacing = Some(grit_spacing_for_case(case)?);
    // A case is judged on the paper's l_c: exact solves at its loads, not the response map
    // (docs/MODEL.md section 10 compares the two there).
    p.response.mode = crate::parameters::ResponseMode::Exact;
    let loads = Loads {
        normal_force: case.normal_force,
        tangential_force: case.force_ratio * case.normal_force,
        set_depth: case.set_depth,
    };
    Ok((p, loads))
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

/// A comma-separated table with a header line (no quoting: the shipped files need none).
struct Table<'a> {
    name: &'static str,
    header: Vec<&'a str>,
    rows: Vec<(usize, Vec<&'a str>)>,
}

impl<'a> Table<'a> {
    fn parse(name: &'static str, text: &'a str) -> Result<Self> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
            .filter(|(_, l)| !l.trim().is_empty());
        let Some((_, header)) = lines.next() else {
            return Err(Error::Data { name, message: "empty file".into() });
        };
        let header: Vec<&str> = header.split(',').map(str::trim).collect();
        let mut rows = Vec::new();
        for (number, line) in lines {
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            if cells.len() != header.len() {
                return Err(Error::Data {
                    name,
                    message: format!("line {number}: {} cells, the header has {}", cells.len(), header.len()),
                });
            }
            rows.push((number, cells));
        }
        Ok(Self { name, header, rows })
    }

    fn rows(&self) -> impl Iterator<Item = Row<'_>> {
        self.rows.iter().map(move |(line, cells)| Row { table: self, line: *line, cells })
    }
}

struct Row<'t> {
    table: &'t Table<'t>,
    line: usize,
    cells: &'t [&'t str],
}

impl<'t> Row<'t> {
    fn error(&self, message: String) -> Error {
        Error::Data { name: self.table.name, message: format!("line {}: {message}", self.line) }
    }

    fn text(&self, column: &str) -> Result<&'t str> {
        match self.table.header.iter().position(|h| *h == column) {
            // Every row has as many cells as the header (checked in `Table::parse`).
            Some(i) => Ok(self.cells[i]),
            None => Err(Error::Data { name: self.table.name, message: format!("no column {column:?}") }),
        }
    }

    /// The cell of `column` in SI, `None` when empty.
    fn optional(&self, column: &str, unit: Unit) -> Result<Option<f64>> {
        let cell = self.text(column)?;
        if cell.is_empty() {
            return Ok(None);
        }
        match unit.parse_to_si(cell) {
            Some(v) => Ok(Some(v)),
            None => Err(self.error(format!("{column} = {cell:?} is not a number"))),
        }
    }

    /// The cell of `column` in SI, which must not be empty.
    fn number(&self, column: &str, unit: Unit) -> Result<f64> {
        self.optional(column, unit)?
            .ok_or_else(|| self.error(format!("{column} is empty: a value is required")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parameters::{ContactParameters, DressingParameters, ProcessParameters};

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn the_paper_has_twelve_cases_with_unique_names() {
        let cases = validation_cases().unwrap();
        assert_eq!(cases.len(), 12);
        let mut names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 12);
        for c in &cases {
            assert_eq!(
                c.name,
                format!("{}-{}-{}", c.wheel, c.dressing, crate::units::m_to_um(c.set_depth).round())
            );
        }
    }

    #[test]
    fn only_the_a46i8v_cases_have_measured_contact_lengths_and_paper_dem_results() {
        for c in validation_cases().unwrap() {
            let a46 = c.wheel == "A46I8V";
            assert!(c.wheel == "A46I8V" || c.wheel == "A60K7V", "{}", c.name);
            assert_eq!(c.experiment.contact_length.is_some(), a46, "{}", c.name);
            assert!(c.experiment.grain_density.is_some(), "{}: measured G_dyn", c.name);
            assert_eq!(c.paper_dem.is_some(), a46, "{}", c.name);
        }
    }

    #[test]
    fn cells_are_read_in_si_units() {
        let c = case("A46I8V-M-10").unwrap();
        assert_eq!(c.dressing, 'M');
        assert_eq!(c.dressing_depth, 20e-6);
        assert_eq!(c.dressing_feed, 0.4e-3);
        assert_eq!(c.normal_force, 9.3e3);
        assert_eq!(c.max_uncut_chip_thickness, Some(0.39e-6));
        assert_eq!(c.bond_fracture_depth, Some(243e-6));
        let e = c.experiment;
        assert!(
            rel(e.contact_length.unwrap(), 2.96e-3) < 1e-15 && rel(e.grain_density.unwrap(), 2.05e6) < 1e-15
        );
        assert_eq!(
            case("A60K7V-F-20").unwrap().experiment,
            Experiment { contact_length: None, grain_density: Some(3.23e6) }
        );
        let d = c.paper_dem.unwrap();
        assert_eq!((d.contacts, d.peak_penetration), (18.4, 4.78e-6));
        let coarse = case("A46I8V-C-10").unwrap();
        assert_eq!((coarse.max_uncut_chip_thickness, coarse.bond_fracture_depth), (None, None));
    }

    #[test]
    fn unknown_case_name_lists_the_valid_ones() {
        let message = case("A46I8V-X-10").unwrap_err().to_string();
        assert!(message.contains("A46I8V-M-10") && message.contains("A60K7V-F-20"), "{message}");
    }

    #[test]
    fn geometric_contact_length_with_machine_stiffness_matches_table_3_within_1_percent() {
        let k_m = ProcessParameters::default().machine_stiffness;
        for c in validation_cases().unwrap() {
            let d_s = wheel_record(&c.wheel).unwrap().diameter;
            let a_e = c.set_depth - c.normal_force / k_m; // Eq. 24
            let l_g = (d_s * a_e).sqrt(); // Eq. 5
            let error = rel(l_g, c.geometric_contact_length);
            assert!(error < 0.01, "{}: l_g {l_g} vs {} ({error})", c.name, c.geometric_contact_length);
        }
    }

    #[test]
    fn tabulated_effective_depth_is_l_g_squared_over_d_s() {
        for c in validation_cases().unwrap() {
            let d_s = wheel_record(&c.wheel).unwrap().diameter;
            let a_e = c.geometric_contact_length.powi(2) / d_s;
            // a_e is printed to 0.01 um.
            assert!((a_e - c.effective_depth).abs() <= 0.005e-6, "{}", c.name);
        }
    }

    #[test]
    fn coarse_a46i8v_bond_fracture_depth_from_eq_3_is_274_um() {
        let d_b = bond_fracture_depth_for_case(&case("A46I8V-C-10").unwrap(), BondFractureReading::TableOne)
            .unwrap();
        assert!((d_b - 274e-6).abs() < 0.5e-6, "d_b = {d_b}");
        let (p, _) = parameters_for_case(&case("A46I8V-C-20").unwrap()).unwrap();
        assert_eq!(p.dressing.bond_fracture_depth, Some(d_b));
        assert_eq!(p.process.max_uncut_chip_thickness, None);
        // L from the wheel's medium and fine cases: about 2.1 mm (MODEL.md section 6).
        let l = p.process.grit_spacing.unwrap();
        assert!((l - 2.08e-3).abs() < 0.01e-3, "{l}");
    }

    #[test]
    fn eq_3_with_the_measured_grain_density_reproduces_the_medium_d_b() {
        // Eq. 3 with the mean measured G_dyn of M-10 and M-20 gives Table 1's 243 um (the
        // same route for fine dressing gives 221 um against the table's 233 um, so only the
        // medium row is a check of the route).
        let c = case("A46I8V-M-10").unwrap();
        let tabulated = c.bond_fracture_depth.unwrap();
        let derived = bond_fracture_depth_for_case(&c, BondFractureReading::MeasuredDensity).unwrap();
        assert!((derived - tabulated).abs() < 1e-6, "{derived} vs {tabulated}");
    }

    #[test]
    fn eq_3_with_the_measured_grain_density_gives_d_b_per_wheel_and_dressing() {
        // d_g (1 - G_dyn / G_o) by hand: G_o = 6 V_g / (pi d_g^2), d_g = 15.2 / M mm,
        // V_g = 2 (32 - S) %, G_dyn the mean of the two depths' measured values.
        let by_hand = |mesh: f64, structure: f64, g: [f64; 2]| {
            let d_g = 15.2e-3 / mesh;
            let g_o = 6.0 * 2.0 * (32.0 - structure) / 100.0 / (std::f64::consts::PI * d_g * d_g);
            d_g * (1.0 - (g[0] + g[1]) / 2.0 * 1e6 / g_o)
        };
        let expected = [
            ("A46I8V-F-20", by_hand(46.0, 8.0, [2.62, 2.93])),
            ("A60K7V-C-10", by_hand(60.0, 7.0, [1.83, 2.38])),
            ("A60K7V-M-20", by_hand(60.0, 7.0, [2.17, 3.0])),
            ("A60K7V-F-10", by_hand(60.0, 7.0, [2.83, 3.23])),
        ];
        for (name, d_b) in expected {
            let c = case(name).unwrap();
            let derived = bond_fracture_depth_for_case(&c, BondFractureReading::MeasuredDensity).unwrap();
            assert!(rel(derived, d_b) < 1e-12, "{name}: {derived} vs {d_b}");
            let (p, _) = parameters_for_case_with(&c, BondFractureReading::MeasuredDensity).unwrap();
            assert_eq!(p.dressing.bond_fracture_depth, Some(derived));
            let (p, _) = parameters_for_case_with(&c, BondFractureReading::TableOne).unwrap();
            if let Some(table) = c.bond_fracture_depth {
                assert_eq!(p.dressing.bond_fracture_depth, Some(table));
            }
        }
        assert_eq!(BondFractureReading::from_name("measured").unwrap(), BondFractureReading::MeasuredDensity);
        let message = BondFractureReading::from_name("x").unwrap_err().to_string();
        assert!(
            message.contains("bond_fracture_reading") && message.contains("table or measured"),
            "{message}"
        );
    }

    #[test]
    fn defaults_are_the_a46i8v_m_10_case() {
        let (p, loads) = parameters_for_case(&case("A46I8V-M-10").unwrap()).unwrap();
        let mut expected = ModelParameters::default();
        expected.dressing.overlap = Some(2.0); // default None means b_d / f_d = 2
                                               // A case is solved exactly (the paper's l_c), where the default answers from the map.
        expected.response.mode = crate::parameters::ResponseMode::Exact;
        // The per-wheel defaults are None and follow the designation and the dressing.
        assert_eq!(p, expected.resolved().unwrap());
        assert_eq!(p.resolved().unwrap(), p);
        let resolved = ModelParameters::default().resolved().unwrap();
        assert_eq!(resolved.wheel.density, Some(1854.0));
        assert_eq!(resolved.contact.sharpness_radius, Some(29e-6));
        assert_eq!(resolved.process.grit_spacing, Some(2.1431644099240625e-3));
        assert_eq!(loads, Loads::default());
    }

    fn defaults_of(designation: &str, feed: f64) -> DesignationDefaults {
        let wheel =
            crate::parameters::WheelParameters { designation: designation.into(), ..Default::default() };
        let dressing = DressingParameters { feed, ..Default::default() };
        designation_defaults(&wheel, &dressing).unwrap()
    }

    #[test]
    fn a_paper_wheel_dressed_as_a_case_takes_that_cases_per_wheel_values() {
        for c in validation_cases().unwrap() {
            let d = defaults_of(&c.wheel, c.dressing_feed);
            assert_eq!(d.case.as_deref().map(|n| &n[..8]), Some(&c.name[..8]), "{}", c.name);
            assert_eq!(
                d.bond_fracture_depth,
                bond_fracture_depth_for_case(&c, BondFractureReading::ADOPTED).unwrap()
            );
            assert_eq!(d.grit_spacing, grit_spacing_for_case(&c).unwrap());
            assert_eq!(d.sharpness_radius, wheel_record(&c.wheel).unwrap().sharpness_radius_mean);
        }
        // Setting only the designation: A60K7V gets its own medium d_b, rho_s and density,
        // not A46I8V's (the defaults' dressing is medium).
        let mut p = ModelParameters::default();
        p.wheel.designation = "A60K7V".into();
        let r = p.resolved().unwrap();
        let (m, _) = parameters_for_case(&case("A60K7V-M-10").unwrap()).unwrap();
        assert_eq!(r.dressing.bond_fracture_depth, m.dressing.bond_fracture_depth);
        assert_eq!((r.contact.sharpness_radius, r.wheel.density), (Some(27e-6), Some(2096.0)));
        assert_eq!(r.process.grit_spacing, m.process.grit_spacing);
    }

    #[test]
    fn a_paper_wheels_defaults_are_continuous_around_its_cases_and_ignore_the_spelling() {
        let exact = defaults_of("A46I8V", 0.4e-3);
        let near = defaults_of("A46I8V", 0.4001e-3);
        assert_eq!(near.case, None);
        assert!(rel(near.bond_fracture_depth, exact.bond_fracture_depth) < 1e-3, "{near:?} vs {exact:?}");
        assert!(rel(near.grit_spacing, exact.grit_spacing) < 1e-3, "{near:?} vs {exact:?}");
        assert_eq!(defaults_of(" a46i8v ", 0.4e-3), exact);
        let mut p = ModelParameters::default();
        p.wheel.designation = "a46i8v".into();
        assert_eq!(p.resolved().unwrap(), ModelParameters::default().resolved().unwrap());
        // A measured G_dyn is written out as its d_b (Eq. 3).
        p.dressing.measured_grain_density = Some(2.5e6);
        let r = p.resolved().unwrap();
        let d_g = 15.2e-3 / 46.0;
        let g_o = 6.0 * 0.48 / (std::f64::consts::PI * d_g * d_g);
        assert!(rel(r.dressing.bond_fracture_depth.unwrap(), d_g * (1.0 - 2.5e6 / g_o)) < 1e-12);
    }

    #[test]
    fn another_designation_follows_the_rule_and_one_no_rule_covers_is_refused() {
        // A80K7V (d_g = 0.19 mm), medium: d_b = d_g times the paper wheels' mean d_b / d_g at
        // u_d = 2, below d_g.
        let d = defaults_of("A80K7V", 0.4e-3);
        assert_eq!(d.case, None);
        let d_g = 15.2e-3 / 80.0;
        let ratio = |name: &str| {
            let c = case(name).unwrap();
            let own = 15.2e-3 / f64::from(Designation::parse(&c.wheel).unwrap().mesh);
            bond_fracture_depth_for_case(&c, BondFractureReading::ADOPTED).unwrap() / own
        };
        let expected = d_g * (ratio("A46I8V-M-10") + ratio("A60K7V-M-10")) / 2.0;
        assert!(rel(d.bond_fracture_depth, expected) < 1e-12, "{} vs {expected}", d.bond_fracture_depth);
        assert!(d.bond_fracture_depth < d_g);
        // rho_s: the power law through (0.330 mm, 29 um) and (0.2533 mm, 27 um).
        let k = (29.0f64 / 27.0).ln() / ((15.2 / 46.0) / (15.2f64 / 60.0)).ln();
        let rho = 27e-6 * (d_g / (15.2e-3 / 60.0)).powf(k);
        assert!(rel(d.sharpness_radius, rho) < 1e-12, "{} vs {rho}", d.sharpness_radius);
        // Between the paper's overlaps, the ratio is interpolated in ln u_d; beyond, held.
        let (c, m, f) =
            (defaults_of("A70J6V", 0.8e-3), defaults_of("A70J6V", 0.4e-3), defaults_of("A70J6V", 0.2e-3));
        let mid = defaults_of("A70J6V", 0.4e-3 / 2f64.sqrt());
        assert!(rel(mid.bond_fracture_depth, (m.bond_fracture_depth + f.bond_fracture_depth) / 2.0) < 1e-12);
        assert_eq!(defaults_of("A70J6V", 0.1e-3).bond_fracture_depth, f.bond_fracture_depth);
        assert_eq!(defaults_of("A70J6V", 1.6e-3).bond_fracture_depth, c.bond_fracture_depth);
        // Mesh 150 is beyond the rule: refused naming the designation, unless the user gives
        // the per-wheel values.
        let wheel =
            crate::parameters::WheelParameters { designation: "A150K7V".into(), ..Default::default() };
        let message = designation_defaults(&wheel, &DressingParameters::default()).unwrap_err().to_string();
        assert!(
            message.contains("A150K7V") && message.contains("mesh") && message.contains("36..=120"),
            "{message}"
        );
        let mut p = ModelParameters { wheel, ..Default::default() };
        assert!(p.resolved().unwrap_err().to_string().contains("A150K7V"));
        p.dressing.measured_grain_density = Some(4e6);
        p.contact.sharpness_radius = Some(20e-6);
        p.process.grit_spacing = Some(1e-3);
        assert!(p.resolved().is_ok());
    }

    #[test]
    fn case_parameters_carry_the_case_and_its_wheel() {
        let c = case("A60K7V-F-20").unwrap();
        let (p, loads) = parameters_for_case(&c).unwrap();
        assert_eq!(p.wheel.designation, "A60K7V");
        assert_eq!(p.wheel.density, Some(2096.0));
        assert_eq!(p.geometry.slice_width, None);
        assert_eq!(p.contact.sharpness_radius, Some(27e-6));
        assert_eq!((p.dressing.feed, p.dressing.overlap), (0.2e-3, Some(4.0)));
        // d_b from the measured G_dyn (the adopted reading): 201.7 um, not Table 1's 178 um.
        let d_b = p.dressing.bond_fracture_depth.unwrap();
        assert!((d_b - 201.7e-6).abs() < 0.05e-6, "{d_b}");
        assert_eq!(
            parameters_for_case_with(&c, BondFractureReading::TableOne)
                .unwrap()
                .0
                .dressing
                .bond_fracture_depth,
            Some(178e-6)
        );
        assert_eq!(p.process.max_uncut_chip_thickness, None);
        // Eq. 18 with the group's mean L gives back Table 1's h_cu,MAX of the case within 5%:
        // the table's two fine A60K7V depths imply L = 1.61 and 1.76 mm.
        let a_e = crate::process::effective_depth(c.set_depth, c.normal_force, 2.2e9);
        let h =
            crate::process::max_uncut_chip_thickness(p.process.grit_spacing.unwrap(), 0.5, 24.0, a_e, 0.3);
        assert!(rel(h, 0.48e-6) < 0.05, "{h}");
        assert_eq!((loads.normal_force, loads.set_depth), (15.8e3, 20e-6));
        assert!(rel(loads.tangential_force, 0.49 * 15.8e3) < 1e-15);
    }

    #[test]
    fn wheel_records_agree_with_eqs_6_8_and_the_grade_table() {
        let records = wheel_records().unwrap();
        assert_eq!(records.len(), 2);
        for r in records {
            let params = crate::parameters::WheelParameters {
                designation: r.designation.clone(),
                ..Default::default()
            };
            let p = WheelProperties::from_parameters(&params).unwrap();
            // d_g is printed to 0.001 mm.
            assert!((p.mean_grain_diameter - r.mean_grain_diameter).abs() <= 0.5e-6, "{}", r.designation);
            assert!((p.volume_fraction - r.volume_fraction).abs() < 1e-15, "{}", r.designation);
            assert_eq!(p.young_modulus, r.young_modulus, "{}", r.designation);
            assert_eq!(p.poisson_ratio, r.poisson_ratio);
        }
    }

    #[test]
    fn parameter_defaults_match_process_csv() {
        let one = |symbol: &str| {
            let v = process_values(symbol).unwrap();
            assert_eq!(v.len(), 1, "{symbol}");
            v[0]
        };
        let process = ProcessParameters::default();
        let dressing = DressingParameters::default();
        let contact = ContactParameters::default();
        assert_eq!(one("v_s"), process.cutting_speed);
        assert_eq!(one("v_w"), process.work_speed);
        assert!(rel(one("k_m"), process.machine_stiffness) < 1e-15);
        assert_eq!(one("b_d"), dressing.width);
        assert_eq!(one("rho_d"), dressing.tip_radius);
        assert_eq!(one("a_d"), dressing.depth);
        assert_eq!(Some(one("sigma_y")), contact.yield_stress);
        assert!(process_values("no_such_symbol").is_err());
    }

    #[test]
    fn cases_use_the_dressing_feeds_and_overlaps_of_process_csv() {
        let feeds = process_values("f_d").unwrap();
        let overlaps = process_values("u_d").unwrap();
        for c in validation_cases().unwrap() {
            let i = "CMF".find(c.dressing).unwrap();
            assert_eq!((c.dressing_feed, c.dressing_overlap), (feeds[i], overlaps[i]), "{}", c.name);
        }
    }

    #[test]
    fn malformed_tables_are_data_errors_not_panics() {
        assert!(matches!(Table::parse("t", ""), Err(Error::Data { .. })));
        assert!(matches!(Table::parse("t", "a,b\n1\n"), Err(Error::Data { .. })));
        let table = Table::parse("t", "a,b\n1,x\n").unwrap();
        let row = table.rows().next().unwrap();
        assert!(matches!(row.number("b", Unit::Si), Err(Error::Data { .. })));
        assert!(matches!(row.number("c", Unit::Si), Err(Error::Data { .. })));
        assert_eq!(row.number("a", Unit::Si).unwrap(), 1.0);
    }
}
