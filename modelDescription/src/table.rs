//! The one variable table of the FMU. Every variable names the library field it maps to and
//! reaches it through a getter/setter pair; its start value is the getter applied to the
//! library default.

use grinding_contact::model::{pressure_profile_positions, ContactOutputs, PRESSURE_PROFILE_POINTS};
use grinding_contact::parameters::{
    CuttingArcReading, FractureAmplitudeRule, Loads, ModelParameters, PeakDepthReading, ResponseMode,
    ShawFactorReading, SolverKind,
};

/// FMI 2.0 causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Fixed before the simulation starts.
    Parameter,
    /// A load set before every step.
    Input,
    /// A result of the balanced state.
    Output,
}

/// FMI 2.0 variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Never changes.
    Constant,
    /// Fixed after initialisation.
    Fixed,
    /// Changes at communication points only (Integer, Boolean outputs).
    Discrete,
    /// Real inputs and outputs.
    Continuous,
}

/// FMI 2.0 `initial` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    /// The start value is the value.
    Exact,
    /// Computed by the FMU (no start value).
    Calculated,
}

/// FMI 2.0 variable type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    /// fmi2Real.
    Real,
    /// fmi2Integer.
    Integer,
    /// fmi2Boolean.
    Boolean,
    /// fmi2String.
    String,
    /// An Enumeration (accessed as fmi2Integer), with its declared type.
    Enumeration(&'static EnumerationType),
}

/// A value of any variable type.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// Real value.
    Real(f64),
    /// Integer or Enumeration value.
    Integer(i32),
    /// Boolean value.
    Boolean(bool),
    /// String value.
    String(String),
}

/// A declared Enumeration type of `<TypeDefinitions>`.
#[derive(Debug, PartialEq, Eq)]
pub struct EnumerationType {
    /// Type name.
    pub name: &'static str,
    /// Its items: (name, value, description).
    pub items: &'static [(&'static str, i32, &'static str)],
}

/// Solver choice (`SolverParameters::kind`).
pub const SOLVER_TYPE: EnumerationType = EnumerationType {
    name: "Solver",
    items: &[
        ("static", 1, "sparse factorisation of the beam network and a small contact problem"),
        ("explicit", 2, "damped velocity-Verlet time stepping (the paper's way)"),
    ],
};

/// Reading of the fracture amplitude of paper Eq. 2 (`DressingParameters::fracture_rule`).
pub const FRACTURE_RULE_TYPE: EnumerationType = EnumerationType {
    name: "FractureRule",
    items: &[
        ("asPrinted", 1, "h_f = A_d u_d / (4 f_d), Eq. 2 as printed"),
        ("overlapDivides", 2, "h_f = A_d / (4 f_d u_d): more overlap, smoother surface"),
    ],
};

/// Which grits take part on the A-B side (`ContactParameters::cutting_arc`).
pub const CUTTING_ARC_TYPE: EnumerationType = EnumerationType {
    name: "CuttingArc",
    items: &[
        ("deepestTip", 1, "grits whose peak lies within a_e of the tip of the deepest grit"),
        ("workpieceFace", 2, "grits whose peak lies within a_e of the workpiece face"),
    ],
};

/// How mu enters Shaw's law, paper Eq. 21 (`ContactParameters::shaw_factor`).
pub const SHAW_FACTOR_TYPE: EnumerationType = EnumerationType {
    name: "ShawFactor",
    items: &[
        ("sineAsPrinted", 1, "f_c = 3 sigma_y pi a^2 sin(arctan mu), Eq. 21 as printed"),
        ("cosineResultant", 2, "f_c = 3 sigma_y pi a^2 cos(arctan mu): the resultant of f_n and f_t is the hardness times the area"),
    ],
};

/// Which y_p,MAX enters paper Eq. 16 (`ContactParameters::peak_depth`).
pub const PEAK_DEPTH_TYPE: EnumerationType = EnumerationType {
    name: "PeakDepth",
    items: &[
        ("deepestGrit", 1, "y_p of the deepest A'-A grit"),
        ("largestInContact", 2, "the largest y_p over the A'-A grits in contact"),
    ],
};

/// How a step's outputs are found (`ResponseParameters::mode`).
pub const RESPONSE_MODE_TYPE: EnumerationType = EnumerationType {
    name: "ResponseMode",
    items: &[
        ("exact", 1, "every step solves the ensemble's balanced state (l_c a staircase in the loads)"),
        ("map", 2, "every step evaluates the smooth response map fitted to the ensemble over the envelope"),
    ],
};

/// Every Enumeration type the table uses.
pub fn enumerations() -> [&'static EnumerationType; 6] {
    [
        &SOLVER_TYPE,
        &FRACTURE_RULE_TYPE,
        &CUTTING_ARC_TYPE,
        &SHAW_FACTOR_TYPE,
        &PEAK_DEPTH_TYPE,
        &RESPONSE_MODE_TYPE,
    ]
}

/// How a variable reaches the library value it maps to.
#[derive(Debug, Clone, Copy)]
pub enum Access {
    /// A Real field of [`ModelParameters`].
    ParameterReal { get: fn(&ModelParameters) -> f64, set: fn(&mut ModelParameters, f64) },
    /// An Integer field of [`ModelParameters`].
    ParameterInteger { get: fn(&ModelParameters) -> i32, set: fn(&mut ModelParameters, i32) },
    /// A Boolean field of [`ModelParameters`].
    ParameterBoolean { get: fn(&ModelParameters) -> bool, set: fn(&mut ModelParameters, bool) },
    /// A String field of [`ModelParameters`].
    ParameterString { get: fn(&ModelParameters) -> &str, set: fn(&mut ModelParameters, &str) },
    /// An enum field of [`ModelParameters`]; `set` returns false for a value of no item.
    ParameterEnumeration {
        /// The declared type.
        ty: &'static EnumerationType,
        /// Item value of the field.
        get: fn(&ModelParameters) -> i32,
        /// Sets the field from an item value.
        set: fn(&mut ModelParameters, i32) -> bool,
    },
    /// A field of [`Loads`].
    Input { get: fn(&Loads) -> f64, set: fn(&mut Loads, f64) },
    /// A Real field of [`ContactOutputs`].
    OutputReal(fn(&ContactOutputs) -> f64),
    /// Point `i` (0-based) of `ContactOutputs::pressure_profile`.
    OutputPressure(usize),
    /// An Integer figure of [`ContactOutputs`].
    OutputInteger(fn(&ContactOutputs) -> i32),
    /// A Boolean field of [`ContactOutputs`].
    OutputBoolean(fn(&ContactOutputs) -> bool),
    /// A constant of the library (the z positions of the pressure profile).
    ConstantReal(f64),
}

/// One row of the variable table.
#[derive(Debug, Clone)]
pub struct Variable {
    /// FMI name (structured naming convention).
    pub name: String,
    /// Value reference, unique over all variables.
    pub value_reference: u32,
    /// One-line description (with the meaning of the value 0 for optional fields).
    pub description: String,
    /// Unit name of [`crate::UNITS`] (SI), or None for dimensionless/non-Real.
    pub unit: Option<&'static str>,
    /// Display unit, declared under the unit.
    pub display_unit: Option<&'static str>,
    /// Declared minimum (inclusive), also enforced by the FMI layer.
    pub min: Option<f64>,
    /// Declared maximum (inclusive), also enforced by the FMI layer.
    pub max: Option<f64>,
    /// The library field, as a path (e.g. `ModelParameters.process.cutting_speed`).
    pub field: String,
    /// Getter/setter of that field.
    pub access: Access,
}

impl Variable {
    fn new(vr: u32, name: &str, field: &str, access: Access, description: &str) -> Self {
        Self {
            name: name.to_string(),
            value_reference: vr,
            description: description.to_string(),
            unit: None,
            display_unit: None,
            min: None,
            max: None,
            field: field.to_string(),
            access,
        }
    }

    fn unit(mut self, unit: &'static str, display: Option<&'static str>) -> Self {
        self.unit = Some(unit);
        self.display_unit = display;
        self
    }

    fn range(mut self, min: Option<f64>, max: Option<f64>) -> Self {
        self.min = min;
        self.max = max;
        self
    }

    /// FMI causality.
    pub fn causality(&self) -> Causality {
        match self.access {
            Access::ParameterReal { .. }
            | Access::ParameterInteger { .. }
            | Access::ParameterBoolean { .. }
            | Access::ParameterString { .. }
            | Access::ParameterEnumeration { .. } => Causality::Parameter,
            Access::Input { .. } => Causality::Input,
            Access::OutputReal(_)
            | Access::OutputPressure(_)
            | Access::OutputInteger(_)
            | Access::OutputBoolean(_)
            | Access::ConstantReal(_) => Causality::Output,
        }
    }

    /// FMI variability.
    pub fn variability(&self) -> Variability {
        match self.access {
            Access::ConstantReal(_) => Variability::Constant,
            Access::Input { .. } | Access::OutputReal(_) | Access::OutputPressure(_) => {
                Variability::Continuous
            }
            Access::OutputInteger(_) | Access::OutputBoolean(_) => Variability::Discrete,
            _ => Variability::Fixed,
        }
    }

    /// FMI `initial` (None for inputs, which take no `initial` attribute).
    pub fn initial(&self) -> Option<Initial> {
        match self.causality() {
            Causality::Parameter => Some(Initial::Exact),
            Causality::Input => None,
            Causality::Output if matches!(self.access, Access::ConstantReal(_)) => Some(Initial::Exact),
            Causality::Output => Some(Initial::Calculated),
        }
    }

    /// FMI type.
    pub fn var_type(&self) -> VarType {
        match self.access {
            Access::ParameterReal { .. }
            | Access::Input { .. }
            | Access::OutputReal(_)
            | Access::OutputPressure(_)
            | Access::ConstantReal(_) => VarType::Real,
            Access::ParameterInteger { .. } | Access::OutputInteger(_) => VarType::Integer,
            Access::ParameterBoolean { .. } | Access::OutputBoolean(_) => VarType::Boolean,
            Access::ParameterString { .. } => VarType::String,
            Access::ParameterEnumeration { ty, .. } => VarType::Enumeration(ty),
        }
    }

    /// The value of the variable in the given library values (None for outputs before any
    /// outputs exist).
    pub fn value(
        &self,
        parameters: &ModelParameters,
        loads: &Loads,
        outputs: Option<&ContactOutputs>,
    ) -> Option<Value> {
        Some(match self.access {
            Access::ParameterReal { get, .. } => Value::Real(get(parameters)),
            Access::ParameterInteger { get, .. } => Value::Integer(get(parameters)),
            Access::ParameterBoolean { get, .. } => Value::Boolean(get(parameters)),
            Access::ParameterString { get, .. } => Value::String(get(parameters).to_string()),
            Access::ParameterEnumeration { get, .. } => Value::Integer(get(parameters)),
            Access::Input { get, .. } => Value::Real(get(loads)),
            Access::OutputReal(get) => Value::Real(get(outputs?)),
            Access::OutputPressure(i) => Value::Real(outputs?.pressure_profile[i]),
            Access::OutputInteger(get) => Value::Integer(get(outputs?)),
            Access::OutputBoolean(get) => Value::Boolean(get(outputs?)),
            Access::ConstantReal(v) => Value::Real(v),
        })
    }

    /// The start value: the getter applied to `ModelParameters::default()` / `Loads::default()`
    /// (None for calculated outputs).
    pub fn start(&self) -> Option<Value> {
        match self.initial() {
            Some(Initial::Calculated) => None,
            _ => self.value(&ModelParameters::default(), &Loads::default(), None),
        }
    }

    /// Whether `value` lies within the declared [min, max] (and is finite).
    pub fn in_range(&self, value: f64) -> bool {
        value.is_finite() && self.min.is_none_or(|m| value >= m) && self.max.is_none_or(|m| value <= m)
    }

    /// The declared range in words, for error messages.
    pub fn range_text(&self) -> String {
        match (self.min, self.max) {
            (Some(a), Some(b)) => format!("{a} <= value <= {b}"),
            (Some(a), None) => format!("{a} <= value (finite)"),
            (None, Some(b)) => format!("value <= {b} (finite)"),
            (None, None) => "a finite value".to_string(),
        }
    }
}

/// 0 stands for `None` in the optional fields ("from the designation" / "derived").
fn optional(value: f64) -> Option<f64> {
    if value == 0.0 {
        None
    } else {
        Some(value)
    }
}

/// Saturating conversion of the unsigned library integers to fmi2Integer; the declared max of
/// those variables is i32::MAX, so a value set through the FMU never saturates.
fn to_i32(value: u64) -> i32 {
    i32::try_from(value).unwrap_or(i32::MAX)
}

/// Value references: inputs 1..3, outputs 10..26, pressure[i] 100+i, pressureZ[i] 200+i,
/// parameters from 1000 on. Stable once released.
pub fn variables() -> Vec<Variable> {
    use Access::*;
    const NONNEG: (Option<f64>, Option<f64>) = (Some(0.0), None);
    const I32_MAX: f64 = i32::MAX as f64;
    let mut v = vec![
        // Inputs: the loads of the step.
        Variable::new(
            1,
            "Fn",
            "Loads.normal_force",
            Input { get: |l| l.normal_force, set: |l, x| l.normal_force = x },
            "specific normal force F_n' (0: no contact)",
        )
        .unit("N/m", Some("N/mm"))
        .range(NONNEG.0, NONNEG.1),
        Variable::new(
            2,
            "Ft",
            "Loads.tangential_force",
            Input { get: |l| l.tangential_force, set: |l, x| l.tangential_force = x },
            "specific tangential force F_t'; mu = Ft / Fn",
        )
        .unit("N/m", Some("N/mm"))
        .range(NONNEG.0, NONNEG.1),
        Variable::new(
            3,
            "a",
            "Loads.set_depth",
            Input { get: |l| l.set_depth, set: |l, x| l.set_depth = x },
            "set depth of cut a; a_e = a - Fn / k_m when useMachineStiffness (Eq. 24)",
        )
        .unit("m", Some("um"))
        .range(NONNEG.0, NONNEG.1),
        // Outputs: the balanced state.
        Variable::new(
            10,
            "lc",
            "ContactOutputs.contact_length",
            OutputReal(|o| o.contact_length),
            "contact length l_c, largest distance between grits in contact, ensemble mean",
        )
        .unit("m", Some("mm")),
        Variable::new(
            11,
            "lg",
            "ContactOutputs.geometric_contact_length",
            OutputReal(|o| o.geometric_contact_length),
            "geometric contact length l_g = sqrt(d_s a_e) (Eq. 5)",
        )
        .unit("m", Some("mm")),
        Variable::new(
            12,
            "ae",
            "ContactOutputs.effective_depth",
            OutputReal(|o| o.effective_depth),
            "effective depth of cut a_e (Eq. 24)",
        )
        .unit("m", Some("um")),
        Variable::new(
            13,
            "deltaMax",
            "ContactOutputs.peak_penetration",
            OutputReal(|o| o.peak_penetration),
            "maximum grit penetration delta_MAX, ensemble mean",
        )
        .unit("m", Some("um")),
        Variable::new(
            14,
            "deflectionMax",
            "ContactOutputs.deflection_max",
            OutputReal(|o| o.deflection_max),
            "largest displacement of a surface grit from the unloaded, spun state (ensemble mean)",
        )
        .unit("m", Some("um")),
        Variable::new(
            15,
            "deflectionMean",
            "ContactOutputs.deflection_mean",
            OutputReal(|o| o.deflection_mean),
            "mean displacement of the grits in contact from the unloaded, spun state",
        )
        .unit("m", Some("um")),
        Variable::new(
            16,
            "Nc",
            "ContactOutputs.contacts_mean",
            OutputInteger(|o| o.contacts_mean.round() as i32),
            "grits in contact N_c, ensemble mean rounded to the nearest integer",
        ),
        Variable::new(
            17,
            "NcMean",
            "ContactOutputs.contacts_mean",
            OutputReal(|o| o.contacts_mean),
            "grits in contact N_c, ensemble mean",
        ),
        Variable::new(
            18,
            "Gdyn",
            "ContactOutputs.grain_density",
            OutputReal(|o| o.grain_density),
            "dynamic grain density G_dyn = N_c / (l_c b_s) (Eq. 26)",
        )
        .unit("1/m2", Some("1/mm2")),
        Variable::new(
            19,
            "fGritMean",
            "ContactOutputs.force_mean",
            OutputReal(|o| o.force_mean),
            "mean normal force per grit in contact",
        )
        .unit("N", None),
        Variable::new(
            20,
            "fGritMax",
            "ContactOutputs.force_max",
            OutputReal(|o| o.force_max),
            "largest normal force on one grit",
        )
        .unit("N", None),
        Variable::new(
            21,
            "pApparent",
            "ContactOutputs.apparent_pressure",
            OutputReal(|o| o.apparent_pressure),
            "apparent contact pressure F_n' / l_c",
        )
        .unit("Pa", Some("MPa")),
        Variable::new(
            22,
            "contactStiffness",
            "ContactOutputs.contact_stiffness",
            OutputReal(|o| o.contact_stiffness),
            "contact stiffness dF_n' / d(approach) per unit width",
        )
        .unit("N/m2", Some("N/(mm.um)")),
        Variable::new(
            23,
            "lcStd",
            "ContactOutputs.contact_length_std",
            OutputReal(|o| o.contact_length_std),
            "standard deviation of l_c over the ensemble of random wheels",
        )
        .unit("m", Some("mm")),
        Variable::new(
            24,
            "deltaMaxStd",
            "ContactOutputs.peak_penetration_std",
            OutputReal(|o| o.peak_penetration_std),
            "standard deviation of delta_MAX over the ensemble",
        )
        .unit("m", Some("um")),
        Variable::new(
            25,
            "forceResidual",
            "ContactOutputs.residual",
            OutputReal(|o| o.residual),
            "relative force residual |F - sum f_n| / F of the worst wheel",
        ),
        Variable::new(
            26,
            "converged",
            "ContactOutputs.converged",
            OutputBoolean(|o| o.converged),
            "whether every wheel of the ensemble reached the tolerance",
        ),
        Variable::new(
            27,
            "nUnconverged",
            "ContactOutputs.unconverged_wheels",
            OutputInteger(|o| o.unconverged_wheels as i32),
            "wheels of the ensemble that did not reach the tolerance; they are left out of every mean (all are used only if none converged)",
        ),
    ];
    let z = pressure_profile_positions();
    for i in 0..PRESSURE_PROFILE_POINTS {
        v.push(
            Variable::new(
                101 + i as u32,
                &format!("pressure[{}]", i + 1),
                &format!("ContactOutputs.pressure_profile[{i}]"),
                OutputPressure(i),
                &format!("normal contact pressure at z = pressureZ[{}]", i + 1),
            )
            .unit("Pa", Some("MPa")),
        );
    }
    for (i, &zi) in z.iter().enumerate() {
        v.push(
            Variable::new(
                201 + i as u32,
                &format!("pressureZ[{}]", i + 1),
                &format!("model::pressure_profile_positions()[{i}]"),
                ConstantReal(zi),
                &format!("z position of the centre of bin {} of the pressure profile (A at z = 0)", i + 1),
            )
            .unit("m", Some("mm")),
        );
    }
    v.extend([
        // The wheel.
        Variable::new(1000, "wheel", "ModelParameters.wheel.designation", ParameterString {
            get: |p| &p.wheel.designation, set: |p, s| p.wheel.designation = s.to_string(),
        }, "ISO 525 wheel designation (abrasive, mesh, grade, structure, bond), e.g. A46I8V"),
        Variable::new(1001, "E_s", "ModelParameters.wheel.young_modulus", ParameterReal {
            get: |p| p.wheel.young_modulus.unwrap_or(0.0), set: |p, x| p.wheel.young_modulus = optional(x),
        }, "Young's modulus E_s of the wheel; 0: from the grade of the designation (Table 1)")
        .unit("Pa", Some("GPa")).range(NONNEG.0, NONNEG.1),
        Variable::new(1002, "nu_s", "ModelParameters.wheel.poisson_ratio", ParameterReal {
            get: |p| p.wheel.poisson_ratio, set: |p, x| p.wheel.poisson_ratio = x,
        }, "Poisson's ratio nu_s of the wheel")
        .range(Some(0.0), Some(0.5)),
        Variable::new(1003, "rho_wheel", "ModelParameters.wheel.density", ParameterReal {
            get: |p| p.wheel.density.unwrap_or(0.0), set: |p, x| p.wheel.density = optional(x),
        }, "bulk density of the wheel; 0: from the designation (Table 1 for its wheels, else estimated from the grain volume fraction V_g)")
        .unit("kg/m3", Some("g/cm3")).range(NONNEG.0, NONNEG.1),
        Variable::new(1004, "mu_g", "ModelParameters.wheel.grain_size_half_range", ParameterReal {
            get: |p| p.wheel.grain_size_half_range.unwrap_or(0.0),
            set: |p, x| p.wheel.grain_size_half_range = optional(x),
        }, "half-range mu_g of the uniform grain-size distribution; 0: Eq. 7 with the neighbouring FEPA grits")
        .unit("m", Some("um")).range(NONNEG.0, NONNEG.1),
        // The modelled slice.
        Variable::new(1010, "d_s", "ModelParameters.geometry.wheel_diameter", ParameterReal {
            get: |p| p.geometry.wheel_diameter, set: |p, x| p.geometry.wheel_diameter = x,
        }, "wheel diameter d_s after dressing")
        .unit("m", Some("mm")).range(NONNEG.0, NONNEG.1),
        Variable::new(1011, "b_s", "ModelParameters.geometry.slice_width", ParameterReal {
            get: |p| p.geometry.slice_width.unwrap_or(0.0), set: |p, x| p.geometry.slice_width = optional(x),
        }, "axial width b_s of the modelled slice; 0: derived as 8.0 mean grain diameters")
        .unit("m", Some("mm")).range(NONNEG.0, NONNEG.1),
        Variable::new(1012, "h_s", "ModelParameters.geometry.slice_height", ParameterReal {
            get: |p| p.geometry.slice_height, set: |p, x| p.geometry.slice_height = x,
        }, "height h_s of the cutting plane above the bottom point A")
        .unit("m", Some("mm")).range(NONNEG.0, NONNEG.1),
        Variable::new(1013, "l_s", "ModelParameters.geometry.slice_length", ParameterReal {
            get: |p| p.geometry.slice_length.unwrap_or(0.0), set: |p, x| p.geometry.slice_length = optional(x),
        }, "length along z of the modelled part of the slice, centred on A (free ends); 0: the whole chord, as the paper")
        .unit("m", Some("mm")).range(NONNEG.0, NONNEG.1),
        // Numerical sintering.
        Variable::new(1020, "seed", "ModelParameters.packing.seed", ParameterInteger {
            get: |p| to_i32(p.packing.seed), set: |p, x| p.packing.seed = x as u64,
        }, "seed of the random wheels (packing, bond-fracture release, fracture term)")
        .range(Some(0.0), Some(I32_MAX)),
        Variable::new(1023, "packingCache", "ModelParameters.packing.cache", ParameterString {
            get: |p| &p.packing.cache, set: |p, s| p.packing.cache = s.to_string(),
        }, "where packed and built wheels are cached on disk (a re-instantiation of the same wheels reads them instead of building them): empty for $GRINDING_CONTACT_CACHE or else $XDG_CACHE_HOME/grinding-contact/packings (~/.cache/...), off for none, or an absolute directory; it changes the build time, never the wheel"),
        Variable::new(1021, "packingMargin", "ModelParameters.packing.margin_in_grains", ParameterReal {
            get: |p| p.packing.margin_in_grains, set: |p, x| p.packing.margin_in_grains = x,
        }, "radial margin packed beyond the model and cut away, in mean grain diameters")
        .range(NONNEG.0, NONNEG.1),
        Variable::new(1022, "bondTolerance", "ModelParameters.packing.bond_tolerance", ParameterReal {
            get: |p| p.packing.bond_tolerance, set: |p, x| p.packing.bond_tolerance = x,
        }, "two elements are bonded when their gap is below this fraction of the sum of their radii")
        .range(NONNEG.0, NONNEG.1),
        // Dressing.
        Variable::new(1030, "a_d", "ModelParameters.dressing.depth", ParameterReal {
            get: |p| p.dressing.depth, set: |p, x| p.dressing.depth = x,
        }, "dressing depth of cut a_d")
        .unit("m", Some("um")).range(NONNEG.0, NONNEG.1),
        Variable::new(1031, "f_d", "ModelParameters.dressing.feed", ParameterReal {
            get: |p| p.dressing.feed, set: |p, x| p.dressing.feed = x,
        }, "dressing feed f_d per wheel revolution")
        .unit("m", Some("mm")).range(NONNEG.0, NONNEG.1),
        Variable::new(1032, "u_d", "ModelParameters.dressing.overlap", ParameterReal {
            get: |p| p.dressing.overlap.unwrap_or(0.0), set: |p, x| p.dressing.overlap = optional(x),
        }, "dressing overlap u_d; 0: derived as b_d / f_d")
        .range(NONNEG.0, NONNEG.1),
        Variable::new(1033, "rho_d", "ModelParameters.dressing.tip_radius", ParameterReal {
            get: |p| p.dressing.tip_radius, set: |p, x| p.dressing.tip_radius = x,
        }, "dresser tip radius rho_d")
        .unit("m", Some("mm")).range(NONNEG.0, NONNEG.1),
        Variable::new(1034, "b_d", "ModelParameters.dressing.width", ParameterReal {
            get: |p| p.dressing.width, set: |p, x| p.dressing.width = x,
        }, "dresser width b_d")
        .unit("m", Some("mm")).range(NONNEG.0, NONNEG.1),
        Variable::new(1035, "d_b", "ModelParameters.dressing.bond_fracture_depth", ParameterReal {
            get: |p| p.dressing.bond_fracture_depth.unwrap_or(0.0),
            set: |p, x| p.dressing.bond_fracture_depth = optional(x),
        }, "mean grain dimension d_b removed by bond fracture (Eq. 3); 0: derived from GdynMeasured by Eq. 3, or, when that is 0 too, from the designation and the dressing (docs/MODEL.md section 5); a d_b below d_g/2 releases no grain")
        .unit("m", Some("um")).range(NONNEG.0, NONNEG.1),
        Variable::new(1036, "GdynMeasured", "ModelParameters.dressing.measured_grain_density", ParameterReal {
            get: |p| p.dressing.measured_grain_density.unwrap_or(0.0),
            set: |p, x| p.dressing.measured_grain_density = optional(x),
        }, "measured dynamic grain density G_dyn of the dressed wheel: d_b follows from it by Eq. 3 (the paper's way in) when d_b is 0; 0: none")
        .unit("1/m2", Some("1/mm2")).range(NONNEG.0, NONNEG.1),
        Variable::new(1037, "helixShift", "ModelParameters.dressing.helix_shift", ParameterBoolean {
            get: |p| p.dressing.helix_shift, set: |p, x| p.dressing.helix_shift = x,
        }, "keep the helix shift of the dresser path (the paper ignores it)"),
        Variable::new(1038, "fractureRule", "ModelParameters.dressing.fracture_rule", ParameterEnumeration {
            ty: &FRACTURE_RULE_TYPE,
            get: |p| match p.dressing.fracture_rule {
                FractureAmplitudeRule::AsPrinted => 1,
                FractureAmplitudeRule::OverlapDivides => 2,
            },
            set: |p, x| {
                p.dressing.fracture_rule = match x {
                    1 => FractureAmplitudeRule::AsPrinted,
                    2 => FractureAmplitudeRule::OverlapDivides,
                    _ => return false,
                };
                true
            },
        }, "reading of the fracture amplitude of Eq. 2"),
        // Process and machine.
        Variable::new(1040, "v_s", "ModelParameters.process.cutting_speed", ParameterReal {
            get: |p| p.process.cutting_speed, set: |p, x| p.process.cutting_speed = x,
        }, "cutting speed v_s")
        .unit("m/s", None).range(NONNEG.0, NONNEG.1),
        Variable::new(1041, "v_w", "ModelParameters.process.work_speed", ParameterReal {
            get: |p| p.process.work_speed, set: |p, x| p.process.work_speed = x,
        }, "work speed v_w")
        .unit("m/s", Some("m/min")).range(NONNEG.0, NONNEG.1),
        Variable::new(1042, "k_m", "ModelParameters.process.machine_stiffness", ParameterReal {
            get: |p| p.process.machine_stiffness, set: |p, x| p.process.machine_stiffness = x,
        }, "machine-wheel-workpiece stiffness per unit width k_m (Eq. 24)")
        .unit("N/m2", Some("N/(mm.um)")).range(NONNEG.0, NONNEG.1),
        Variable::new(1043, "useMachineStiffness", "ModelParameters.process.use_machine_stiffness",
            ParameterBoolean {
                get: |p| p.process.use_machine_stiffness, set: |p, x| p.process.use_machine_stiffness = x,
            }, "a_e = a - Fn / k_m (Eq. 24) when true, else a_e = a"),
        Variable::new(1044, "hcuMax", "ModelParameters.process.max_uncut_chip_thickness", ParameterReal {
            get: |p| p.process.max_uncut_chip_thickness.unwrap_or(0.0),
            set: |p, x| p.process.max_uncut_chip_thickness = optional(x),
        }, "maximum uncut chip thickness h_cu,MAX; 0: computed by Eq. 18 from L")
        .unit("m", Some("um")).range(NONNEG.0, NONNEG.1),
        Variable::new(1045, "L", "ModelParameters.process.grit_spacing", ParameterReal {
            get: |p| p.process.grit_spacing.unwrap_or(0.0), set: |p, x| p.process.grit_spacing = optional(x),
        }, "mean distance L between surface grits along the cutting direction, for Eq. 18; 0: from the designation and the dressing")
        .unit("m", Some("mm")).range(NONNEG.0, NONNEG.1),
        // Contact law.
        Variable::new(1050, "rho_s", "ModelParameters.contact.sharpness_radius", ParameterReal {
            get: |p| p.contact.sharpness_radius.unwrap_or(0.0), set: |p, x| p.contact.sharpness_radius = optional(x),
        }, "cutting-edge sharpness radius rho_s; 0: from the designation (Table 1 for its wheels)")
        .unit("m", Some("um")).range(NONNEG.0, NONNEG.1),
        Variable::new(1051, "rho_sStd", "ModelParameters.contact.sharpness_std", ParameterReal {
            get: |p| p.contact.sharpness_std, set: |p, x| p.contact.sharpness_std = x,
        }, "standard deviation of rho_s from grit to grit (0: every grit rho_s)")
        .unit("m", Some("um")).range(NONNEG.0, NONNEG.1),
        Variable::new(1052, "sigma_y", "ModelParameters.contact.yield_stress", ParameterReal {
            get: |p| p.contact.yield_stress.unwrap_or(0.0), set: |p, x| p.contact.yield_stress = optional(x),
        }, "effective yield stress sigma_y of the workpiece; 0: Johnson-Cook (Eq. 27) from the jc* parameters")
        .unit("Pa", Some("MPa")).range(NONNEG.0, NONNEG.1),
        Variable::new(1053, "jcStrain", "ModelParameters.contact.johnson_cook.plastic_strain", ParameterReal {
            get: |p| p.contact.johnson_cook.plastic_strain, set: |p, x| p.contact.johnson_cook.plastic_strain = x,
        }, "Johnson-Cook plastic strain (used when sigma_y is 0)")
        .range(NONNEG.0, NONNEG.1),
        Variable::new(1054, "jcStrainRate", "ModelParameters.contact.johnson_cook.strain_rate", ParameterReal {
            get: |p| p.contact.johnson_cook.strain_rate, set: |p, x| p.contact.johnson_cook.strain_rate = x,
        }, "Johnson-Cook plastic strain rate (used when sigma_y is 0)")
        .unit("1/s", None).range(NONNEG.0, NONNEG.1),
        Variable::new(1055, "jcReferenceStrainRate", "ModelParameters.contact.johnson_cook.reference_strain_rate",
            ParameterReal {
                get: |p| p.contact.johnson_cook.reference_strain_rate,
                set: |p, x| p.contact.johnson_cook.reference_strain_rate = x,
            }, "Johnson-Cook reference strain rate (used when sigma_y is 0)")
        .unit("1/s", None).range(NONNEG.0, NONNEG.1),
        Variable::new(1056, "jcTemperature", "ModelParameters.contact.johnson_cook.temperature", ParameterReal {
            get: |p| p.contact.johnson_cook.temperature, set: |p, x| p.contact.johnson_cook.temperature = x,
        }, "Johnson-Cook temperature T (used when sigma_y is 0)")
        .unit("K", None).range(NONNEG.0, NONNEG.1),
        Variable::new(1057, "cuttingArc", "ModelParameters.contact.cutting_arc", ParameterEnumeration {
            ty: &CUTTING_ARC_TYPE,
            get: |p| match p.contact.cutting_arc {
                CuttingArcReading::DeepestTip => 1,
                CuttingArcReading::WorkpieceFace => 2,
            },
            set: |p, x| {
                p.contact.cutting_arc = match x {
                    1 => CuttingArcReading::DeepestTip,
                    2 => CuttingArcReading::WorkpieceFace,
                    _ => return false,
                };
                true
            },
        }, "which grits take part on the A-B side"),
        Variable::new(1059, "shawFactor", "ModelParameters.contact.shaw_factor", ParameterEnumeration {
            ty: &SHAW_FACTOR_TYPE,
            get: |p| match p.contact.shaw_factor {
                ShawFactorReading::SineAsPrinted => 1,
                ShawFactorReading::CosineResultant => 2,
            },
            set: |p, x| {
                p.contact.shaw_factor = match x {
                    1 => ShawFactorReading::SineAsPrinted,
                    2 => ShawFactorReading::CosineResultant,
                    _ => return false,
                };
                true
            },
        }, "how mu enters Shaw's law (Eq. 21)"),
        Variable::new(1065, "peakDepth", "ModelParameters.contact.peak_depth", ParameterEnumeration {
            ty: &PEAK_DEPTH_TYPE,
            get: |p| match p.contact.peak_depth {
                PeakDepthReading::DeepestGrit => 1,
                PeakDepthReading::LargestInContact => 2,
            },
            set: |p, x| {
                p.contact.peak_depth = match x {
                    1 => PeakDepthReading::DeepestGrit,
                    2 => PeakDepthReading::LargestInContact,
                    _ => return false,
                };
                true
            },
        }, "which y_p,MAX enters Eq. 16"),
        Variable::new(1058, "contactDamping", "ModelParameters.contact.damping", ParameterReal {
            get: |p| p.contact.damping, set: |p, x| p.contact.damping = x,
        }, "damping coefficient c of the contact (Eq. 22); explicit solver only")
        .range(NONNEG.0, NONNEG.1),
        // Solver.
        Variable::new(1060, "solver", "ModelParameters.solver.kind", ParameterEnumeration {
            ty: &SOLVER_TYPE,
            get: |p| match p.solver.kind {
                SolverKind::Static => 1,
                SolverKind::Explicit => 2,
            },
            set: |p, x| {
                p.solver.kind = match x {
                    1 => SolverKind::Static,
                    2 => SolverKind::Explicit,
                    _ => return false,
                };
                true
            },
        }, "equilibrium solver"),
        Variable::new(1061, "tolerance", "ModelParameters.solver.tolerance", ParameterReal {
            get: |p| p.solver.tolerance, set: |p, x| p.solver.tolerance = x,
        }, "relative force residual at which the state counts as balanced")
        .range(Some(0.0), Some(1.0)),
        Variable::new(1062, "maxSteps", "ModelParameters.solver.max_steps", ParameterInteger {
            get: |p| to_i32(p.solver.max_steps), set: |p, x| p.solver.max_steps = x as u64,
        }, "explicit solver: largest number of time steps")
        .range(Some(1.0), Some(I32_MAX)),
        Variable::new(1063, "timeStepFraction", "ModelParameters.solver.time_step_fraction", ParameterReal {
            get: |p| p.solver.time_step_fraction, set: |p, x| p.solver.time_step_fraction = x,
        }, "explicit solver: fraction of the critical time step used")
        .range(Some(0.0), Some(1.0)),
        Variable::new(1064, "dampingRatio", "ModelParameters.solver.damping_ratio", ParameterReal {
            get: |p| p.solver.damping_ratio, set: |p, x| p.solver.damping_ratio = x,
        }, "explicit solver: global damping ratio of the lowest modes")
        .range(NONNEG.0, NONNEG.1),
        // Ensemble.
        Variable::new(1070, "nWheels", "ModelParameters.ensemble.wheels", ParameterInteger {
            get: |p| to_i32(u64::from(p.ensemble.wheels)), set: |p, x| p.ensemble.wheels = x as u32,
        }, "number of random wheels every result is averaged over")
        .range(Some(1.0), Some(f64::from(grinding_contact::parameters::MAX_WHEELS))),
        // The response map.
        Variable::new(1080, "responseMode", "ModelParameters.response.mode", ParameterEnumeration {
            ty: &RESPONSE_MODE_TYPE,
            get: |p| match p.response.mode {
                ResponseMode::Exact => 1,
                ResponseMode::Map => 2,
            },
            set: |p, x| {
                p.response.mode = match x {
                    1 => ResponseMode::Exact,
                    2 => ResponseMode::Map,
                    _ => return false,
                };
                true
            },
        }, "exact solves at every step, or the smooth response map over the envelope (loads outside it solved exactly, with a warning)"),
        Variable::new(1081, "mapFnMin", "ModelParameters.response.normal_force_min", ParameterReal {
            get: |p| p.response.normal_force_min, set: |p, x| p.response.normal_force_min = x,
        }, "response map: smallest specific normal force F_n' of the envelope")
        .unit("N/m", Some("N/mm")).range(NONNEG.0, NONNEG.1),
        Variable::new(1082, "mapFnMax", "ModelParameters.response.normal_force_max", ParameterReal {
            get: |p| p.response.normal_force_max, set: |p, x| p.response.normal_force_max = x,
        }, "response map: largest specific normal force F_n' of the envelope")
        .unit("N/m", Some("N/mm")).range(NONNEG.0, NONNEG.1),
        Variable::new(1083, "mapMuMin", "ModelParameters.response.force_ratio_min", ParameterReal {
            get: |p| p.response.force_ratio_min, set: |p, x| p.response.force_ratio_min = x,
        }, "response map: smallest force ratio mu = Ft / Fn of the envelope")
        .range(NONNEG.0, NONNEG.1),
        Variable::new(1084, "mapMuMax", "ModelParameters.response.force_ratio_max", ParameterReal {
            get: |p| p.response.force_ratio_max, set: |p, x| p.response.force_ratio_max = x,
        }, "response map: largest force ratio mu = Ft / Fn of the envelope")
        .range(NONNEG.0, NONNEG.1),
        Variable::new(1085, "mapAeMin", "ModelParameters.response.effective_depth_min", ParameterReal {
            get: |p| p.response.effective_depth_min, set: |p, x| p.response.effective_depth_min = x,
        }, "response map: smallest effective depth of cut a_e (Eq. 24) of the envelope")
        .unit("m", Some("um")).range(NONNEG.0, NONNEG.1),
        Variable::new(1086, "mapAeMax", "ModelParameters.response.effective_depth_max", ParameterReal {
            get: |p| p.response.effective_depth_max, set: |p, x| p.response.effective_depth_max = x,
        }, "response map: largest effective depth of cut a_e of the envelope")
        .unit("m", Some("um")).range(NONNEG.0, NONNEG.1),
    ]);
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_references_and_names_are_unique() {
        let vars = variables();
        for (i, a) in vars.iter().enumerate() {
            for b in &vars[i + 1..] {
                assert_ne!(a.value_reference, b.value_reference, "{} / {}", a.name, b.name);
                assert_ne!(a.name, b.name);
            }
        }
    }

    /// The defaults with every parameter in use: validate skips a value that an explicit
    /// alternative overrides (Johnson-Cook's state under a given sigma_y, G_dyn under a given
    /// d_b, the explicit solver's settings with the static one).
    fn every_value_used() -> ModelParameters {
        let mut p = ModelParameters::default();
        p.contact.yield_stress = None;
        p.dressing.bond_fracture_depth = None;
        p.solver.kind = grinding_contact::parameters::SolverKind::Explicit;
        assert!(p.validate().is_ok());
        p
    }

    /// The error of a bad value set through variable `v`: validate's for a parameter, the
    /// loads' check for an input.
    fn error_of(v: &Variable, bad: f64) -> Option<grinding_contact::Error> {
        let (mut p, mut l) = (every_value_used(), Loads::default());
        match v.access {
            Access::ParameterReal { set, .. } => set(&mut p, bad),
            Access::ParameterInteger { set, .. } => set(&mut p, bad as i32),
            Access::Input { set, .. } => set(&mut l, bad),
            _ => return None,
        }
        p.validate().and_then(|()| l.check()).err()
    }

    #[test]
    fn a_bad_value_of_every_real_parameter_and_input_is_refused_naming_its_variables_field() {
        use grinding_contact::Error;
        // NaN for Reals (0 means "none" for optional ones, so NaN is the value no check may
        // let through); 0 for the Integers that have a lower bound.
        let mut checked = 0;
        for v in variables() {
            let bad = match v.access {
                Access::ParameterReal { .. } | Access::Input { .. } => f64::NAN,
                Access::ParameterInteger { .. } if v.name != "seed" => 0.0,
                _ => continue,
            };
            match error_of(&v, bad) {
                Some(Error::Parameter { path, .. }) => assert_eq!(path, v.field, "{}", v.name),
                other => panic!("{} = {bad}: {other:?}", v.name),
            }
            checked += 1;
        }
        assert!(checked >= 30, "only {checked} variables checked");
        assert!(ModelParameters::default().validate().is_ok() && Loads::default().check().is_ok());
    }

    #[test]
    fn a_declared_bound_the_library_refuses_is_refused_naming_its_variables_field() {
        use grinding_contact::Error;
        // The FMU lets every value within the declared [min, max] through to the build; where
        // the library's range is narrower, the error must still name the variable.
        let mut refused = Vec::new();
        for v in variables() {
            for bound in [v.min, v.max].into_iter().flatten().filter(|b| b.is_finite()) {
                match error_of(&v, bound) {
                    None => {}
                    Some(Error::Parameter { path, .. }) => {
                        assert_eq!(path, v.field, "{} = {bound}", v.name);
                        refused.push(format!("{} = {bound}", v.name));
                    }
                    Some(other) => panic!("{} = {bound}: {other:?}", v.name),
                }
            }
        }
        // Some bounds are refused (e.g. nu_s = 0.5, h_s = 0, d_s = 0).
        assert!(refused.len() >= 10, "{refused:?}");
    }

    #[test]
    fn every_start_value_lies_in_its_declared_range() {
        for v in variables() {
            match v.start() {
                Some(Value::Real(x)) => assert!(v.in_range(x), "{} = {x}", v.name),
                Some(Value::Integer(x)) => assert!(v.in_range(f64::from(x)), "{} = {x}", v.name),
                _ => {}
            }
        }
    }

    #[test]
    fn every_setter_writes_the_field_its_getter_reads() {
        // A value different from the default, set through the setter, reads back through the
        // getter, and changes the library struct (so the pair really reaches a field).
        let loads0 = Loads::default();
        for v in variables() {
            let mut p = ModelParameters::default();
            let mut l = loads0;
            match v.access {
                Access::ParameterReal { get, set } => {
                    let x = get(&p) * 1.5 + 0.25;
                    set(&mut p, x);
                    assert_eq!(get(&p), x, "{}", v.name);
                }
                Access::ParameterInteger { get, set } => {
                    let x = get(&p) + 1;
                    set(&mut p, x);
                    assert_eq!(get(&p), x, "{}", v.name);
                }
                Access::ParameterBoolean { get, set } => {
                    let x = !get(&p);
                    set(&mut p, x);
                    assert_eq!(get(&p), x, "{}", v.name);
                }
                Access::ParameterString { get, set } => {
                    set(&mut p, "B91K7V");
                    assert_eq!(get(&p), "B91K7V", "{}", v.name);
                }
                Access::ParameterEnumeration { ty, get, set } => {
                    let other = ty.items.iter().map(|i| i.1).find(|&x| x != get(&p)).unwrap_or(0);
                    assert!(set(&mut p, other), "{}", v.name);
                    assert_eq!(get(&p), other, "{}", v.name);
                    assert!(!set(&mut p, 99), "{}: 99 is no item", v.name);
                }
                Access::Input { get, set } => {
                    let x = get(&l) * 0.5 + 1.0;
                    set(&mut l, x);
                    assert_eq!(get(&l), x, "{}", v.name);
                    assert_ne!(l, loads0, "{}", v.name);
                    continue;
                }
                _ => continue,
            }
            assert_ne!(p, ModelParameters::default(), "{} changes no field", v.name);
        }
    }

    #[test]
    fn zero_selects_the_derived_value_of_optional_fields() {
        let vars = variables();
        let set = |name: &str, p: &mut ModelParameters, x: f64| {
            let v = vars.iter().find(|v| v.name == name).expect("declared");
            if let Access::ParameterReal { set, .. } = v.access {
                set(p, x);
            }
        };
        let mut p = ModelParameters::default();
        set("E_s", &mut p, 0.0);
        set("rho_wheel", &mut p, 0.0);
        set("sigma_y", &mut p, 0.0);
        set("hcuMax", &mut p, 0.0);
        set("d_b", &mut p, 0.0);
        assert_eq!(p.wheel.young_modulus, None);
        assert_eq!(p.wheel.density, None);
        assert_eq!(p.contact.yield_stress, None);
        assert_eq!(p.process.max_uncut_chip_thickness, None);
        assert_eq!(p.dressing.bond_fracture_depth, None);
    }
}
