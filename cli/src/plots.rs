//! PNG plots of the validation (paper Figs. 13-15), drawn with plotters.

use std::path::Path;

use grinding_contact::dressing::bearing_ratio;
use grinding_contact::pipeline::WheelModel;
use grinding_contact::report::CaseRow;
use grinding_contact::validation;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

/// The font every label is drawn with (DejaVu Sans, shipped in `cli/assets`).
const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// The case of the deflection plot (paper Fig. 15 text: A46I8V, a = 10 um, C dressing).
const DEFLECTION_CASE: &str = "A46I8V-C-10";

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Writes `contact_length.png`, `deflection.png` and `bearing_ratio.png` into `dir`.
pub fn write_validation_plots(dir: &Path, rows: &[CaseRow], _wheels: u32) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    register_plot_font()?;
    contact_length_plot(&dir.join("contact_length.png"), rows)?;
    deflection_plot(&dir.join("deflection.png"))?;
    bearing_ratio_plot(&dir.join("bearing_ratio.png"))?;
    Ok(())
}

/// Registers the plots' font (a second registration of the same family is harmless).
pub fn register_plot_font() -> Result<(), String> {
    register_font("sans-serif", FontStyle::Normal, FONT).map_err(|_| "cannot load the plot font".to_string())
}

/// Side of the square FMU icon, px.
const ICON_SIZE: u32 = 200;

/// The FMU icon `model.png`: a grinding wheel (bond with grains at its rim) on a workpiece,
/// seen along the wheel axis, with the contact zone marked. The picture is fixed (no random
/// numbers), so the same code writes the same bytes.
pub fn write_icon(path: &Path) -> Result<(), String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let root = BitMapBackend::new(path, (ICON_SIZE, ICON_SIZE)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let size = ICON_SIZE as i32;
    let (cx, cy, radius) = (size / 2, size / 2 - 14, 72);
    let workpiece_top = cy + radius - 2;
    // Workpiece, the wheel pressed slightly into it.
    root.draw(&Rectangle::new([(8, workpiece_top), (size - 8, size - 12)], RGBColor(120, 130, 145).filled()))
        .map_err(err)?;
    // Wheel body (vitrified bond) and hub.
    root.draw(&Circle::new((cx, cy), radius, RGBColor(196, 140, 84).filled())).map_err(err)?;
    root.draw(&Circle::new((cx, cy), radius, BLACK.stroke_width(2))).map_err(err)?;
    // Grains: three rings of dots, offset ring to ring like a packing.
    for ring in 0..3 {
        let r = f64::from(radius) - 6.0 - 9.0 * f64::from(ring);
        let count = (2.0 * std::f64::consts::PI * r / 11.0).floor() as i32;
        for k in 0..count {
            let angle =
                (f64::from(k) + 0.5 * f64::from(ring % 2)) * 2.0 * std::f64::consts::PI / f64::from(count);
            let (x, y) = (f64::from(cx) + r * angle.cos(), f64::from(cy) + r * angle.sin());
            root.draw(&Circle::new((x.round() as i32, y.round() as i32), 3, RGBColor(90, 60, 35).filled()))
                .map_err(err)?;
        }
    }
    root.draw(&Circle::new((cx, cy), 16, RGBColor(80, 80, 80).filled())).map_err(err)?;
    root.draw(&Circle::new((cx, cy), 5, WHITE.filled())).map_err(err)?;
    // Contact zone: where wheel and workpiece meet.
    root.draw(&Rectangle::new([(cx - 22, workpiece_top - 1), (cx + 22, workpiece_top + 3)], RED.filled()))
        .map_err(err)?;
    root.present().map_err(err)
}

/// Paper Fig. 14: contact length per case, model (mean ± std) against the experiment.
fn contact_length_plot(path: &Path, rows: &[CaseRow]) -> Result<(), String> {
    let root = BitMapBackend::new(path, (1100, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let top = rows.iter().map(|r| r.l_c_mm + r.l_c_std_mm).fold(5.0, f64::max) * 1.1;
    let mut chart = ChartBuilder::on(&root)
        .caption("Contact length per case (paper Fig. 14)", ("sans-serif", 24))
        .margin(15)
        .x_label_area_size(70)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.5f64..rows.len() as f64 - 0.5, 0f64..top)
        .map_err(err)?;
    let names: Vec<String> = rows.iter().map(|r| r.case.clone()).collect();
    chart
        .configure_mesh()
        .x_labels(rows.len())
        .x_label_formatter(&|x| {
            let i = x.round() as usize;
            if (x - x.round()).abs() < 1e-6 {
                names.get(i).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        })
        .y_desc("l_c [mm]")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(err)?;
    let x = |i: usize| i as f64;
    chart
        .draw_series(rows.iter().enumerate().map(|(i, r)| {
            ErrorBar::new_vertical(
                x(i),
                r.l_c_mm - r.l_c_std_mm,
                r.l_c_mm,
                r.l_c_mm + r.l_c_std_mm,
                BLUE.filled(),
                8,
            )
        }))
        .map_err(err)?
        .label("this model (mean ± std)")
        .legend(|(x, y)| Circle::new((x, y), 4, BLUE.filled()));
    chart
        .draw_series(rows.iter().enumerate().filter_map(|(i, r)| {
            Some(Rectangle::new(
                [(x(i) - 0.12, r.exp_l_c_mm? - 0.03), (x(i) + 0.12, r.exp_l_c_mm? + 0.03)],
                BLACK.filled(),
            ))
        }))
        .map_err(err)?
        .label("experiment (APS)")
        .legend(|(x, y)| Rectangle::new([(x - 5, y - 3), (x + 5, y + 3)], BLACK.filled()));
    chart
        .draw_series(rows.iter().enumerate().filter_map(|(i, r)| {
            Some(TriangleMarker::new((x(i) + 0.25, r.paper_dem_l_c_mm?), 6, RGBColor(150, 150, 150).filled()))
        }))
        .map_err(err)?
        .label("paper DEM")
        .legend(|(x, y)| TriangleMarker::new((x, y), 6, RGBColor(150, 150, 150).filled()));
    chart
        .draw_series(rows.iter().enumerate().map(|(i, r)| Cross::new((x(i) - 0.25, r.l_g_mm), 5, RED)))
        .map_err(err)?
        .label("l_g (Eq. 5)")
        .legend(|(x, y)| Cross::new((x, y), 5, RED));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    root.present().map_err(err)
}

/// Paper Fig. 15: surface peaks unloaded (spun) and loaded, and the workpiece line.
fn deflection_plot(path: &Path) -> Result<(), String> {
    let case = validation::case(DEFLECTION_CASE).map_err(err)?;
    let (mut parameters, loads) = validation::parameters_for_case(&case).map_err(err)?;
    parameters.ensemble.wheels = 1;
    let mut wheel = WheelModel::build(&parameters, parameters.packing.seed).map_err(err)?;
    let result = wheel.solve(&parameters, &loads).map_err(err)?;
    let eq = &result.equilibrium;
    // Heights above the workpiece face, positive towards the wheel, in um; z in mm.
    let unloaded: Vec<(f64, f64)> =
        wheel.candidates.iter().map(|c| (c.peak.z * 1e3, (eq.face - c.peak.y) * 1e6)).collect();
    let loaded: Vec<(f64, f64)> = wheel
        .candidates
        .iter()
        .zip(&eq.displacement)
        .map(|(c, d)| ((c.peak.z + d.z) * 1e3, (eq.face - c.peak.y - d.y) * 1e6))
        .collect();
    let in_contact: Vec<(f64, f64)> = eq.contacts.iter().map(|c| loaded[c.candidate]).collect();
    let root = BitMapBackend::new(path, (1100, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("Surface peaks unloaded and loaded, {DEFLECTION_CASE}, wheel 1 (paper Fig. 15)"),
            ("sans-serif", 22),
        )
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(-5f64..5f64, -25f64..60f64)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("z [mm] (A'-A side < 0 < A-B side)")
        .y_desc("height above the finished surface [um]")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(err)?;
    let a_e = wheel.contact_settings(&parameters, &loads).map_err(err)?.effective_depth * 1e6;
    chart
        .draw_series(LineSeries::new(vec![(-5.0, 0.0), (0.0, 0.0)], BLACK.stroke_width(2)))
        .map_err(err)?
        .label("workpiece (finished surface, uncut surface a_e above)")
        .legend(|(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], BLACK.stroke_width(2)));
    let l_g = (2.0 * wheel.slice.radius * a_e * 1e-6).sqrt() * 1e3;
    chart
        .draw_series(LineSeries::new(
            (0..=50)
                .map(|k| {
                    let z = l_g * k as f64 / 50.0;
                    (z, (a_e * (z / l_g).powi(2)).min(a_e))
                })
                .chain([(5.0, a_e)]),
            BLACK.stroke_width(1),
        ))
        .map_err(err)?;
    chart
        .draw_series(
            unloaded.iter().filter(|p| p.0.abs() < 5.0).map(|&p| Circle::new(p, 3, RGBColor(160, 160, 160))),
        )
        .map_err(err)?
        .label("peaks, unloaded (spun)")
        .legend(|(x, y)| Circle::new((x, y), 3, RGBColor(160, 160, 160)));
    chart
        .draw_series(loaded.iter().filter(|p| p.0.abs() < 5.0).map(|&p| Circle::new(p, 3, BLUE.filled())))
        .map_err(err)?
        .label("peaks, loaded")
        .legend(|(x, y)| Circle::new((x, y), 3, BLUE.filled()));
    chart
        .draw_series(in_contact.iter().map(|&p| Circle::new(p, 5, RED.stroke_width(2))))
        .map_err(err)?
        .label("in contact")
        .legend(|(x, y)| Circle::new((x, y), 5, RED.stroke_width(2)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    root.present().map_err(err)
}

/// Paper Fig. 13: bearing-ratio curves of the built surfaces, per wheel and dressing.
fn bearing_ratio_plot(path: &Path) -> Result<(), String> {
    let depths: Vec<f64> = (0..=60).map(|k| k as f64 * 0.5e-6).collect();
    let cases = validation::validation_cases().map_err(err)?;
    let mut curves = Vec::new();
    for case in cases.iter().filter(|c| c.set_depth < 15e-6) {
        let (parameters, _) = validation::parameters_for_case(case).map_err(err)?;
        let wheel = WheelModel::build(&parameters, parameters.packing.seed).map_err(err)?;
        let grits: Vec<_> = wheel.window.iter().map(|&g| wheel.dressing.grits[g]).collect();
        curves.push((format!("{}-{}", case.wheel, case.dressing), bearing_ratio(&grits, &depths)));
    }
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption("Bearing ratio of the dressed surfaces (paper Fig. 13)", ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(0f64..30f64, 0f64..100f64)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("depth below the outermost peak [um]")
        .y_desc("grits with a peak within that depth [%]")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(err)?;
    for (k, (name, curve)) in curves.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        let dash = if name.starts_with("A60") { 2 } else { 1 };
        chart
            .draw_series(LineSeries::new(
                depths.iter().zip(curve).map(|(d, r)| (d * 1e6, 100.0 * r)),
                color.stroke_width(dash + 1),
            ))
            .map_err(err)?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], color.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    root.present().map_err(err)
}
