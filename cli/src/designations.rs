//! `grindcontact designations`: the model over the designations it claims (mesh, grade and
//! structure swept one at a time around A60K7V), each with the per-wheel defaults of its
//! designation and the defaults' medium dressing, at one normal force and two depths of cut:
//! the trends of docs/VALIDATION.md ("Beyond two wheels").

use std::path::Path;

use grinding_contact::model::{ContactModel, ContactOutputs};
use grinding_contact::parameters::{Loads, ModelParameters};
use grinding_contact::wheel::Designation;
use plotters::prelude::*;
use serde::Serialize;

/// The sweeps: (what varies, designations in order).
pub const SWEEPS: [(&str, &[&str]); 3] = [
    ("mesh", &["A36K7V", "A46K7V", "A60K7V", "A80K7V", "A100K7V", "A120K7V"]),
    ("grade", &["A60G7V", "A60I7V", "A60K7V", "A60M7V", "A60P7V"]),
    ("structure", &["A60K4V", "A60K6V", "A60K8V", "A60K10V", "A60K12V"]),
];

/// The two set depths of cut [m] at the defaults' force.
const DEPTHS: [f64; 2] = [10e-6, 20e-6];

/// One designation's answers at the two depths.
#[derive(Debug, Clone, Serialize)]
pub struct DesignationRow {
    /// The designation.
    pub designation: String,
    /// Mesh.
    pub mesh: u32,
    /// Grade letter.
    pub grade: char,
    /// Structure number.
    pub structure: u32,
    /// d_b the designation's defaults gave [um].
    pub d_b_um: f64,
    /// rho_s [um].
    pub rho_s_um: f64,
    /// L [mm].
    pub grit_spacing_mm: f64,
    /// The outputs at each depth of [`DEPTHS`].
    pub outputs: Vec<ContactOutputs>,
    /// Build time [s].
    pub build_s: f64,
}

/// Builds and solves every designation of [`SWEEPS`] with `wheels` wheels (each designation
/// once, in the order first met), telling `progress` of each.
pub fn run(wheels: u32, progress: &dyn Fn(&str)) -> Result<Vec<DesignationRow>, String> {
    let mut rows: Vec<DesignationRow> = Vec::new();
    for (_, list) in SWEEPS {
        for designation in list {
            if rows.iter().any(|r| r.designation == *designation) {
                continue;
            }
            let mut p = ModelParameters::default();
            p.wheel.designation = designation.to_string();
            p.ensemble.wheels = wheels;
            let resolved = p.resolved().map_err(|e| format!("{designation}: {e}"))?;
            let start = std::time::Instant::now();
            let mut model = ContactModel::build(&p).map_err(|e| format!("{designation}: {e}"))?;
            let build_s = start.elapsed().as_secs_f64();
            let outputs = DEPTHS
                .iter()
                .map(|&a| {
                    let loads = Loads { set_depth: a, ..Loads::default() };
                    model.solve(&loads).map_err(|e| format!("{designation}: {e}"))
                })
                .collect::<Result<Vec<_>, String>>()?;
            let d = Designation::parse(designation).map_err(|e| e.to_string())?;
            progress(designation);
            rows.push(DesignationRow {
                designation: designation.to_string(),
                mesh: d.mesh,
                grade: d.grade,
                structure: d.structure,
                d_b_um: resolved.dressing.bond_fracture_depth.unwrap_or(0.0) * 1e6,
                rho_s_um: resolved.contact.sharpness_radius.unwrap_or(0.0) * 1e6,
                grit_spacing_mm: resolved.process.grit_spacing.unwrap_or(0.0) * 1e3,
                outputs,
                build_s,
            });
        }
    }
    Ok(rows)
}

/// The table as text.
pub fn format_table(rows: &[DesignationRow]) -> String {
    let mut out = format!(
        "F_n' = {:.1} N/mm, mu = {:.2}, medium dressing; l_c and G_dyn at a = 10 / 20 um\n",
        Loads::default().normal_force * 1e-3,
        Loads::default().tangential_force / Loads::default().normal_force
    );
    out.push_str(&format!(
        "{:<9} {:>6} {:>6} {:>6} {:>13} {:>9} {:>13} {:>11} {:>13} {:>6} {:>5}\n",
        "wheel",
        "d_b um",
        "rho_s",
        "L mm",
        "l_c mm",
        "l_g mm",
        "G_dyn 1/mm2",
        "N_c",
        "dMAX um",
        "unconv",
        "s"
    ));
    for r in rows {
        let (a, b) = (&r.outputs[0], &r.outputs[1]);
        out.push_str(&format!(
            "{:<9} {:>6.1} {:>6.1} {:>6.2} {:>6.2} {:>6.2} {:>4.2} {:>4.2} {:>6.2} {:>6.2} {:>5.1} {:>5.1} {:>6.2} {:>6.2} {:>6} {:>5.0}\n",
            r.designation,
            r.d_b_um,
            r.rho_s_um,
            r.grit_spacing_mm,
            a.contact_length * 1e3,
            b.contact_length * 1e3,
            a.geometric_contact_length * 1e3,
            b.geometric_contact_length * 1e3,
            a.grain_density * 1e-6,
            b.grain_density * 1e-6,
            a.contacts_mean,
            b.contacts_mean,
            a.peak_penetration * 1e6,
            b.peak_penetration * 1e6,
            a.unconverged_wheels + b.unconverged_wheels,
            r.build_s
        ));
    }
    out
}

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Writes `designations.png`: l_c and G_dyn at both depths against mesh, grade and structure,
/// one column per sweep.
pub fn write_plots(dir: &Path, rows: &[DesignationRow]) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    crate::plots::register_plot_font()?;
    let path = dir.join("designations.png");
    let root = BitMapBackend::new(&path, (1500, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let panels = root.split_evenly((2, 3));
    for (column, (what, list)) in SWEEPS.iter().enumerate() {
        let sweep: Vec<&DesignationRow> =
            list.iter().filter_map(|d| rows.iter().find(|r| r.designation == *d)).collect();
        let x = |r: &DesignationRow| match *what {
            "mesh" => f64::from(r.mesh),
            "grade" => f64::from(r.grade as u8 - b'A'),
            _ => f64::from(r.structure),
        };
        let xs: Vec<f64> = sweep.iter().map(|r| x(r)).collect();
        let (lo, hi) =
            (xs.iter().cloned().fold(f64::INFINITY, f64::min), xs.iter().cloned().fold(0.0, f64::max));
        let pad = 0.05 * (hi - lo).max(1.0);
        for (row, quantity) in ["l_c [mm]", "G_dyn [1/mm^2]"].iter().enumerate() {
            let value = |r: &DesignationRow, k: usize| {
                if row == 0 {
                    r.outputs[k].contact_length * 1e3
                } else {
                    r.outputs[k].grain_density * 1e-6
                }
            };
            let top = sweep.iter().map(|r| value(r, 0).max(value(r, 1))).fold(0.0, f64::max) * 1.15;
            let mut chart = ChartBuilder::on(&panels[row * 3 + column])
                .caption(format!("{quantity} against {what}"), ("sans-serif", 20))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(55)
                .build_cartesian_2d(lo - pad..hi + pad, 0f64..top.max(1e-9))
                .map_err(err)?;
            let grade_label = |v: &f64| {
                if *what == "grade" {
                    char::from(b'A' + v.round() as u8).to_string()
                } else {
                    format!("{v:.0}")
                }
            };
            chart
                .configure_mesh()
                .x_desc(*what)
                .y_desc(*quantity)
                .x_label_formatter(&grade_label)
                .label_style(("sans-serif", 13))
                .draw()
                .map_err(err)?;
            for (k, colour) in [(0, BLUE), (1, RED)] {
                let points: Vec<(f64, f64)> = sweep.iter().map(|r| (x(r), value(r, k))).collect();
                chart
                    .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))
                    .map_err(err)?
                    .label(format!("a = {:.0} um", DEPTHS[k] * 1e6))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 15, y)], colour.stroke_width(2))
                    });
                chart.draw_series(points.iter().map(|p| Circle::new(*p, 4, colour.filled()))).map_err(err)?;
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .background_style(WHITE.mix(0.9))
                .border_style(BLACK)
                .label_font(("sans-serif", 13))
                .draw()
                .map_err(err)?;
        }
    }
    root.present().map_err(err)
}
