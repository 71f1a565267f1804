//! The response map of an ensemble (docs/MODEL.md section 10): the expected value over random
//! wheels of every output, as a smooth function of the loads.
//!
//! Each wheel's l_c is z_max - z_min over a discrete set of grits, a staircase in the loads;
//! the ensemble mean of a few wheels is a finer staircase, not a smooth function. The map
//! solves the ensemble's wheels exactly at a tensor design of loads covering the envelope of
//! `ResponseParameters` (x1 = ln F_n', x2 = mu, x3 = ln a_e), takes the ensemble means and
//! standard deviations there as [`crate::model::ContactOutputs`] does, and fits each with a
//! penalised cubic spline surface (`spline`), the smoothing chosen by GCV. What it estimates is
//! what the exact mode estimates, the ensemble mean, with the staircase averaged out; its
//! derivatives are the surfaces' own, so the contact stiffness dF_n'/d(approach) is one
//! over the derivative of the mean face level, continuous.

mod bits;
pub(crate) mod cache;
pub mod spline;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::ensemble::{summarise, ContactOutputs};
use crate::error::{Error, Result};
use crate::parameters::{Loads, ModelParameters, ProcessParameters, ResponseParameters};
use crate::pipeline::{Valid, WheelModel, WheelResult, PRESSURE_PROFILE_POINTS};
use crate::process::{geometric_contact_length, LoadCase};
use spline::{Axis, Hats, Jet, Surface};

/// Design nodes along ln F_n', mu and ln a_e, and the basis functions of each axis: about
/// 1.6 nodes per basis function, so that GCV has residuals to judge the smoothing by.
const DESIGN: [(usize, usize); 3] = [(16, 10), (5, 4), (10, 7)];

/// The mapped outputs, in the order of the map's surfaces; the mean face level ([`FACE`]) and
/// the pressure profile's points ([`PRESSURE`] on) follow them.
const QUANTITIES: [Quantity; 10] = [
    Quantity::positive(|o| o.contact_length),
    Quantity::spread(|o| o.contact_length_std),
    Quantity::positive(|o| o.peak_penetration),
    Quantity::spread(|o| o.peak_penetration_std),
    Quantity::positive(|o| o.deflection_max),
    Quantity::positive(|o| o.deflection_mean),
    Quantity::positive(|o| o.contacts_mean),
    Quantity::positive(|o| o.grain_density),
    Quantity::positive(|o| o.force_mean),
    Quantity::positive(|o| o.force_max),
];
/// The surface of the level of the workpiece face (mean over the wheels): its derivative is
/// the contact stiffness.
const FACE: usize = QUANTITIES.len();
/// The first surface of the pressure profile.
const PRESSURE: usize = FACE + 1;

/// One mapped figure of the ensemble outputs.
#[derive(Clone, Copy)]
struct Quantity {
    get: fn(&ContactOutputs) -> f64,
    /// Positive by nature: fitted in logarithm when all its design values are positive.
    positive: bool,
}

impl Quantity {
    const fn positive(get: fn(&ContactOutputs) -> f64) -> Self {
        Self { get, positive: true }
    }
    const fn spread(get: fn(&ContactOutputs) -> f64) -> Self {
        Self { get, positive: false }
    }
}

/// One fitted surface and how its values are read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Fitted {
    surface: Surface,
    /// Fitted in logarithm (the value is exp of the surface).
    logarithm: bool,
}

/// Where a step's outputs came from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// Exact solves (response mode exact).
    Exact,
    /// The response map.
    Map,
    /// Exact solves, because the loads lie outside the map's envelope (which bound, why).
    OutsideEnvelope(String),
}

/// The smooth response of an ensemble over an envelope of loads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResponseMap {
    /// The envelope asked for (`ModelParameters::response`).
    pub requested: ResponseParameters,
    /// The envelope it was built over: the one asked for, or with a smaller largest F_n'.
    pub envelope: ResponseParameters,
    /// Why the envelope was narrowed, if it was.
    pub narrowed: Option<String>,
    axes: [Axis; 3],
    surfaces: Vec<Fitted>,
    /// Whether a grit went beyond its tip at each design point (axis 3 fastest).
    tip_overloaded: Vec<bool>,
    /// Largest force residual of a wheel over the design [-].
    pub residual: f64,
    /// Largest number of wheels left out (unconverged) at one design point [-].
    pub unconverged_wheels: u32,
    /// Exact ensemble solves made to build it.
    pub design_points: usize,
}

impl ResponseMap {
    /// Builds the map of the ensemble `wheels` under the resolved `parameters`: every wheel at
    /// every design load (in parallel; the map does not depend on the number of threads),
    /// the ensemble outputs per load, the surfaces fitted to them.
    pub(crate) fn build(parameters: &Valid<ModelParameters>, wheels: &[WheelModel]) -> Result<Self> {
        let requested = parameters.response.clone();
        let mut envelope = requested.clone();
        let mut narrowed = None;
        // A design load beyond what the model solves (contacts past the window at the largest
        // forces) narrows the envelope's F_n' to the largest node below it, once or twice;
        // a failure at the two smallest forces is the build's error.
        let (axes, cases, results) = loop {
            let axes = axes(&envelope);
            let cases = design(&parameters.process, &envelope, &axes)?;
            let n = wheels.len();
            let results: Vec<Result<WheelResult>> = (0..cases.len() * n)
                .into_par_iter()
                .map(|i| wheels[i % n].balance(parameters, &cases[i / n]))
                .collect();
            let Some(first) = results.iter().position(|r| r.is_err()) else {
                break (axes, cases, results.into_iter().collect::<Result<Vec<_>>>()?);
            };
            let case = &cases[first / n];
            let per_force = axes[1].nodes * axes[2].nodes;
            let node = first / n / per_force;
            let why = format!(
                "at F_n' = {} N/m, mu = {}, a_e = {} m, {}",
                case.loads.normal_force,
                case.force_ratio,
                case.effective_depth,
                results[first].as_ref().err().map(|e| e.to_string()).unwrap_or_default()
            );
            if node < 2 || narrowed.is_some() {
                return Err(Error::Usage(format!(
                    "the response map's envelope reaches loads the model cannot solve: {why}; narrow the envelope (response.normal_force_max, response.effective_depth_max: FMU mapFnMax, mapAeMax)"
                )));
            }
            envelope.normal_force_max = cases[(node - 1) * per_force].loads.normal_force;
            narrowed = Some(format!("F_n' narrowed to at most {} N/m: {why}", envelope.normal_force_max));
        };
        let n = wheels.len();
        let outputs: Vec<ContactOutputs> = cases
            .iter()
            .zip(results.chunks(n))
            .map(|(case, wheels)| summarise(parameters, &case.loads, case.effective_depth, wheels))
            .collect();
        let faces: Vec<f64> = results.chunks(n).map(mean_face).collect();
        let hats = Hats::new(&axes);
        let fit = |values: Vec<f64>, positive: bool| {
            let logarithm = positive && values.iter().all(|&v| v > 0.0);
            let data: Vec<f64> = if logarithm { values.iter().map(|v| v.ln()).collect() } else { values };
            Fitted { surface: Surface::fit(&axes, &hats, &data), logarithm }
        };
        let series: Vec<(Vec<f64>, bool)> = QUANTITIES
            .iter()
            .map(|q| (outputs.iter().map(q.get).collect(), q.positive))
            .chain(std::iter::once((faces, false)))
            .chain(
                (0..PRESSURE_PROFILE_POINTS)
                    .map(|p| (outputs.iter().map(|o| o.pressure_profile[p]).collect(), false)),
            )
            .collect();
        let surfaces: Vec<Fitted> =
            series.into_par_iter().map(|(values, positive)| fit(values, positive)).collect();
        Ok(ResponseMap {
            requested,
            envelope,
            narrowed,
            axes,
            surfaces,
            tip_overloaded: outputs.iter().map(|o| o.tip_overloaded).collect(),
            residual: outputs.iter().map(|o| o.residual).fold(0.0, f64::max),
            unconverged_wheels: outputs.iter().map(|o| o.unconverged_wheels).max().unwrap_or(0),
            design_points: cases.len(),
        })
    }

    /// Whether the map's parts fit together (axes, surfaces and flags of the sizes its design
    /// gives): a map read back from the cache or from an FMU state that does not is refused,
    /// so that no evaluation indexes outside it.
    pub(crate) fn is_whole(&self) -> bool {
        let axes_ok =
            self.axes.iter().all(|a| a.nodes >= 2 && a.basis >= 4 && a.lo.is_finite() && a.hi > a.lo);
        let coefficients: usize = self.axes.iter().map(|a| a.basis).product();
        let nodes: usize = self.axes.iter().map(|a| a.nodes).product();
        axes_ok
            && self.surfaces.len() == PRESSURE + PRESSURE_PROFILE_POINTS
            && self.surfaces.iter().all(|s| s.surface.len() == coefficients)
            && self.tip_overloaded.len() == nodes
            && self.design_points == nodes
    }

    /// Why `case` lies outside the envelope, if it does.
    pub(crate) fn outside(&self, case: &LoadCase) -> Option<String> {
        let e = &self.envelope;
        let f = case.loads.normal_force;
        let check = |name: &str, value: f64, min: f64, max: f64| {
            // The design's own end loads round-trip through ln and exp: a relative slack of
            // 1e-9 keeps them inside.
            let slack = 1e-9 * max.abs();
            (value < min - slack || value > max + slack)
                .then(|| format!("{name} = {value} outside the map's envelope [{min}, {max}]"))
        };
        check("F_n' [N/m]", f, e.normal_force_min, e.normal_force_max)
            .or_else(|| check("mu = F_t'/F_n'", case.force_ratio, e.force_ratio_min, e.force_ratio_max))
            .or_else(|| check("a_e [m]", case.effective_depth, e.effective_depth_min, e.effective_depth_max))
    }

    /// The jets of every surface at `case` (inside the envelope).
    fn jets(&self, case: &LoadCase) -> Vec<Jet> {
        let x = coordinates(case);
        self.surfaces.iter().map(|s| s.surface.jet(&self.axes, x)).collect()
    }

    /// The outputs at `case`, which lies inside the envelope.
    pub(crate) fn evaluate(&self, parameters: &ModelParameters, case: &LoadCase) -> ContactOutputs {
        let jets = self.jets(case);
        let value = |q: usize| self.value(q, &jets[q]);
        let contact_length = value(0);
        let f = case.loads.normal_force;
        ContactOutputs {
            contact_length,
            contact_length_std: value(1),
            geometric_contact_length: geometric_contact_length(
                parameters.geometry.wheel_diameter,
                case.effective_depth,
            ),
            effective_depth: case.effective_depth,
            peak_penetration: value(2),
            peak_penetration_std: value(3),
            deflection_max: value(4),
            deflection_mean: value(5),
            contacts_mean: value(6),
            grain_density: value(7),
            force_mean: value(8),
            force_max: value(9),
            apparent_pressure: if contact_length > 0.0 { f / contact_length } else { 0.0 },
            contact_stiffness: stiffness(f, &jets[FACE]),
            residual: self.residual,
            converged: self.unconverged_wheels == 0,
            unconverged_wheels: self.unconverged_wheels,
            tip_overloaded: self.tip_overloaded_near(case),
            pressure_profile: std::array::from_fn(|p| value(PRESSURE + p)),
        }
    }

    /// The derivative of every Real output at `case` along the loads' direction `direction`
    /// (dF_n', dF_t', da): a [`ContactOutputs`] whose Real fields hold d(output), its flags
    /// false and counts 0. From the surfaces' analytic derivatives and the chain rule through
    /// x1 = ln F_n', x2 = F_t'/F_n', x3 = ln a_e, a_e = a - F_n'/k_m (Eq. 24).
    pub(crate) fn tangent(
        &self,
        parameters: &ModelParameters,
        case: &LoadCase,
        direction: &Loads,
    ) -> ContactOutputs {
        let jets = self.jets(case);
        let p = &parameters.process;
        let f = case.loads.normal_force;
        let a_e = case.effective_depth;
        let d_ae = if p.use_machine_stiffness {
            direction.set_depth - direction.normal_force / p.machine_stiffness
        } else {
            direction.set_depth
        };
        let dx = [
            direction.normal_force / f,
            (direction.tangential_force - case.force_ratio * direction.normal_force) / f,
            d_ae / a_e,
        ];
        let dot = |g: &[f64; 3]| g[0] * dx[0] + g[1] * dx[1] + g[2] * dx[2];
        let d = |q: usize| {
            let jet = &jets[q];
            let y = self.value(q, jet);
            if self.surfaces[q].logarithm {
                y * dot(&jet.gradient)
            } else if y > 0.0 || q == FACE {
                dot(&jet.gradient)
            } else {
                0.0 // clamped at zero
            }
        };
        let contact_length = self.value(0, &jets[0]);
        let d_lc = d(0);
        let lg = geometric_contact_length(parameters.geometry.wheel_diameter, a_e);
        let face = &jets[FACE];
        let g = face.gradient[0];
        ContactOutputs {
            contact_length: d_lc,
            contact_length_std: d(1),
            geometric_contact_length: if a_e > 0.0 { lg / (2.0 * a_e) * d_ae } else { 0.0 },
            effective_depth: d_ae,
            peak_penetration: d(2),
            peak_penetration_std: d(3),
            deflection_max: d(4),
            deflection_mean: d(5),
            contacts_mean: d(6),
            grain_density: d(7),
            force_mean: d(8),
            force_max: d(9),
            apparent_pressure: if contact_length > 0.0 {
                direction.normal_force / contact_length - f * d_lc / (contact_length * contact_length)
            } else {
                0.0
            },
            // k = -F_n' / g, g = d(face)/d(ln F_n'): dk = -dF_n'/g + F_n' dg / g^2.
            contact_stiffness: -direction.normal_force / g + f * dot(&face.hessian_row1) / (g * g),
            residual: 0.0,
            converged: false,
            unconverged_wheels: 0,
            tip_overloaded: false,
            pressure_profile: std::array::from_fn(|i| d(PRESSURE + i)),
        }
    }

    /// The value of surface `q` from its jet: exp for a logarithm, else clamped at zero (a
    /// spread, a pressure), the face level as it is.
    fn value(&self, q: usize, jet: &Jet) -> f64 {
        if self.surfaces[q].logarithm {
            jet.value.exp()
        } else if q == FACE {
            jet.value
        } else {
            jet.value.max(0.0)
        }
    }

    /// Whether a grit went beyond its tip at a corner of the design cell that holds `case`.
    fn tip_overloaded_near(&self, case: &LoadCase) -> bool {
        let x = coordinates(case);
        let cell = |a: usize| {
            let axis = &self.axes[a];
            let t = ((x[a] - axis.lo) / (axis.hi - axis.lo)).clamp(0.0, 1.0) * (axis.nodes - 1) as f64;
            let i = (t.floor() as usize).min(axis.nodes.saturating_sub(2));
            [i, (i + 1).min(axis.nodes - 1)]
        };
        let (c0, c1, c2) = (cell(0), cell(1), cell(2));
        let (n1, n2) = (self.axes[1].nodes, self.axes[2].nodes);
        c0.iter().any(|&i| c1.iter().any(|&j| c2.iter().any(|&k| self.tip_overloaded[(i * n1 + j) * n2 + k])))
    }

    /// The smoothing GCV chose for l_c, per axis (ln F_n', mu, ln a_e).
    pub fn contact_length_smoothing(&self) -> [f64; 3] {
        self.surfaces[0].surface.lambdas
    }
}

/// The contact stiffness dF_n'/d(approach) = -F_n' / (d face / d ln F_n') [N/m^2]: the
/// approach is the fall of the face level, at the same mu and a_e as the exact mode's
/// difference quotient.
fn stiffness(normal_force: f64, face: &Jet) -> f64 {
    -normal_force / face.gradient[0]
}

/// The face level of the ensemble: the mean over its converged wheels (all if none), as
/// [`summarise`] takes the means.
fn mean_face(wheels: &[WheelResult]) -> f64 {
    let good: Vec<&WheelResult> = wheels.iter().filter(|r| r.equilibrium.converged).collect();
    let used: Vec<&WheelResult> = if good.is_empty() { wheels.iter().collect() } else { good };
    used.iter().map(|r| r.equilibrium.face).sum::<f64>() / used.len() as f64
}

/// The axes of the envelope: ln F_n', mu, ln a_e.
fn axes(e: &ResponseParameters) -> [Axis; 3] {
    let axis = |(lo, hi): (f64, f64), (nodes, basis): (usize, usize)| Axis { lo, hi, nodes, basis };
    [
        axis((e.normal_force_min.ln(), e.normal_force_max.ln()), DESIGN[0]),
        axis((e.force_ratio_min, e.force_ratio_max), DESIGN[1]),
        axis((e.effective_depth_min.ln(), e.effective_depth_max.ln()), DESIGN[2]),
    ]
}

/// The map's coordinates of a load case.
fn coordinates(case: &LoadCase) -> [f64; 3] {
    [case.loads.normal_force.ln(), case.force_ratio, case.effective_depth.ln()]
}

/// The loads of a design point x = (ln F_n', mu, ln a_e): a = a_e + F_n'/k_m (Eq. 24).
/// The design loads of `envelope` on `axes`, axis 3 fastest.
fn design(p: &ProcessParameters, envelope: &ResponseParameters, axes: &[Axis; 3]) -> Result<Vec<LoadCase>> {
    let mut cases = Vec::with_capacity(axes.iter().map(|a| a.nodes).product());
    for i in 0..axes[0].nodes {
        for j in 0..axes[1].nodes {
            for k in 0..axes[2].nodes {
                cases.push(design_case(p, envelope, [axes[0].node(i), axes[1].node(j), axes[2].node(k)])?);
            }
        }
    }
    Ok(cases)
}

/// The envelope's ends are its bounds exactly, not their round trip through ln and exp.
fn design_case(p: &ProcessParameters, e: &ResponseParameters, x: [f64; 3]) -> Result<LoadCase> {
    let normal_force = x[0].exp().clamp(e.normal_force_min, e.normal_force_max);
    let a_e = x[2].exp().clamp(e.effective_depth_min, e.effective_depth_max);
    let set_depth = if p.use_machine_stiffness { a_e + normal_force / p.machine_stiffness } else { a_e };
    let loads = Loads { normal_force, tangential_force: x[1] * normal_force, set_depth };
    let case = loads.resolve(p)?;
    // The case as designed: mu and a_e exactly the node's, not their round trip.
    Ok(LoadCase { effective_depth: a_e, force_ratio: x[1], ..case })
}
