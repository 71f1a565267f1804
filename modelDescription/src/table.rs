//! The one variable table of the FMU. Every variable names the library field it maps to and
//! reaches it through a getter/setter pair; its start value is the getter applied to the
//! library default. The parameters and inputs are the library's declarations
//! (`grinding_contact::parameters::declaration`): their names, value references, units,
//! ranges and descriptions are written there, once; the outputs are listed here.

use grinding_contact::model::{pressure_profile_positions, ContactOutputs, PRESSURE_PROFILE_POINTS};
pub use grinding_contact::parameters::declaration::EnumerationType;
use grinding_contact::parameters::declaration::{self, Enumeration, Parameter};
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

/// Every Enumeration type the table uses, in the order of `<TypeDefinitions>`.
pub fn enumerations() -> [&'static EnumerationType; 6] {
    [
        SolverKind::TYPE,
        FractureAmplitudeRule::TYPE,
        CuttingArcReading::TYPE,
        ShawFactorReading::TYPE,
        PeakDepthReading::TYPE,
        ResponseMode::TYPE,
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

/// The row of a declared parameter or load, with its access in the table's terms.
fn declared<R>(p: &Parameter<R>, access: impl Fn(declaration::Access<R>) -> Access) -> Option<Variable> {
    let d = p.variable.as_ref()?;
    Some(Variable {
        name: d.name.to_string(),
        value_reference: d.value_reference,
        description: d.description.to_string(),
        unit: d.unit,
        display_unit: d.display_unit,
        min: d.min,
        max: d.max,
        field: p.field.path.to_string(),
        access: access(d.access),
    })
}

/// The table's access to a declared parameter.
fn parameter_access(access: declaration::Access<ModelParameters>) -> Access {
    use declaration::Access as A;
    match access {
        A::Real { get, set } => Access::ParameterReal { get, set },
        A::Integer { get, set } => Access::ParameterInteger { get, set },
        A::Boolean { get, set } => Access::ParameterBoolean { get, set },
        A::String { get, set } => Access::ParameterString { get, set },
        A::Enumeration { ty, get, set } => Access::ParameterEnumeration { ty, get, set },
    }
}

/// The table's access to a declared load: an input.
fn input_access(access: declaration::Access<Loads>) -> Access {
    match access {
        declaration::Access::Real { get, set } => Access::Input { get, set },
        other => unreachable!("the loads are Reals, not {other:?}"),
    }
}

/// Value references: inputs 1..3, outputs 10..26, pressure[i] 100+i, pressureZ[i] 200+i,
/// parameters from 1000 on. Stable once released.
pub fn variables() -> Vec<Variable> {
    use Access::*;
    let mut v: Vec<Variable> = grinding_contact::parameters::declared_loads()
        .iter()
        .filter_map(|p| declared(p, input_access))
        .collect();
    v.extend([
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
    ]);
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
    v.extend(grinding_contact::parameters::declared().iter().filter_map(|p| declared(p, parameter_access)));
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

    /// The defaults with every parameter in use: the check skips a value that an explicit
    /// alternative overrides (Johnson-Cook's state under a given sigma_y, G_dyn under a given
    /// d_b, the explicit solver's settings with the static one).
    fn every_value_used() -> ModelParameters {
        let mut p = ModelParameters::default();
        p.contact.yield_stress = None;
        p.dressing.bond_fracture_depth = None;
        p.solver.kind = grinding_contact::parameters::SolverKind::Explicit;
        assert!(p.check().is_ok());
        p
    }

    /// The error of a bad value set through variable `v`: `ModelParameters::check`'s for a
    /// parameter, `Loads::check`'s for an input.
    fn error_of(v: &Variable, bad: f64) -> Option<grinding_contact::Error> {
        let (mut p, mut l) = (every_value_used(), Loads::default());
        match v.access {
            Access::ParameterReal { set, .. } => set(&mut p, bad),
            Access::ParameterInteger { set, .. } => set(&mut p, bad as i32),
            Access::Input { set, .. } => set(&mut l, bad),
            _ => return None,
        }
        p.check().and_then(|()| l.check()).err()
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
        assert!(ModelParameters::default().check().is_ok() && Loads::default().check().is_ok());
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
