//! The derivative calls of an instance: fmi2GetDirectionalDerivative,
//! fmi2SetRealInputDerivatives and fmi2GetRealOutputDerivatives (docs/FMU.md, "Exact or mapped
//! answers, and derivatives").

use grinding_contact::model::ContactOutputs;
use grinding_contact::parameters::Loads;
use model_description::{Access, Causality, Value, VarType, Variable};

use super::{status, variable_of, Instance, ZERO_LOADS};

impl Instance {
    /// The derivative of every Real output along `direction` of the inputs at `loads`
    /// (`ContactModel::tangent`: the map's, or a difference quotient of exact solves).
    pub(super) fn tangent(&mut self, loads: Loads, direction: Loads) -> Result<ContactOutputs, String> {
        self.ensure_model()?;
        let model = self.model.as_mut().ok_or_else(|| "no model built (internal)".to_string())?;
        let (tangent, _) = self.workers.install(|| model.tangent(&loads, &direction))?.map_err(|e| {
            format!(
                "no derivative at Fn = {} N/m, Ft = {} N/m, a = {} m: {e}{}",
                loads.normal_force,
                loads.tangential_force,
                loads.set_depth,
                variable_of(&self.variables, &e)
            )
        })?;
        Ok(tangent)
    }

    /// fmi2GetDirectionalDerivative: d(unknowns) = J d(knowns) at the current inputs, the
    /// knowns inputs, the unknowns Real outputs.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> i32 {
        const F: &str = "fmi2GetDirectionalDerivative";
        let mut direction = ZERO_LOADS;
        for (&vr, &dv) in knowns.iter().zip(seed) {
            match self.variable(vr) {
                Ok(Variable { access: Access::Input { set, get }, .. }) => {
                    if !dv.is_finite() {
                        let name = self.variable(vr).map(|v| v.name.clone()).unwrap_or_default();
                        return self
                            .fail(&format!("{F}: dvKnown of {name} = {dv} (allowed: a finite value)"));
                    }
                    let sum = get(&direction) + dv;
                    set(&mut direction, sum);
                }
                Ok(v) => {
                    let name = v.name.clone();
                    return self.fail(&format!(
                        "{F}: vKnown_ref {vr} ({name}) is not an input (allowed: the inputs Fn, Ft, a)"
                    ));
                }
                Err((_, m)) => return self.fail(&format!("{F}: vKnown_ref: {m}")),
            }
        }
        for &vr in unknowns {
            match self.variable(vr) {
                Ok(v) if v.causality() == Causality::Output && v.var_type() == VarType::Real => {}
                Ok(v) => {
                    let name = v.name.clone();
                    return self.fail(&format!("{F}: vUnknown_ref {vr} ({name}) is not a Real output"));
                }
                Err((_, m)) => return self.fail(&format!("{F}: vUnknown_ref: {m}")),
            }
        }
        let tangent = match self.tangent(self.loads, direction) {
            Ok(t) => t,
            Err(e) => return self.fail(&format!("{F}: {e}")),
        };
        self.write_tangent(unknowns, &tangent, out);
        status::OK
    }

    /// Writes the Real outputs `vrs` of `tangent` (checked Real outputs) into `out`.
    fn write_tangent(&self, vrs: &[u32], tangent: &ContactOutputs, out: &mut [f64]) {
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            *slot = match self.variable(vr) {
                Ok(v) if matches!(v.access, Access::ConstantReal(_)) => 0.0,
                Ok(v) => match v.value(&self.parameters, &self.loads, Some(tangent)) {
                    Some(Value::Real(x)) => x,
                    _ => 0.0,
                },
                Err(_) => 0.0,
            };
        }
    }

    /// fmi2SetRealInputDerivatives: first derivatives of inputs for the next step.
    pub fn set_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> i32 {
        const F: &str = "fmi2SetRealInputDerivatives";
        let mut derivatives = self.input_derivatives;
        for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
            let v = match self.variable(vr) {
                Ok(v) => v.clone(),
                Err((_, m)) => return self.fail(&format!("{F}: {m}")),
            };
            let Access::Input { set, .. } = v.access else {
                return self.fail(&format!(
                    "{F}: vr {vr} ({}) is not an input (allowed: the inputs Fn, Ft, a)",
                    v.name
                ));
            };
            if order != 1 {
                return self.fail(&format!(
                    "{F}: order = {order} for {} (allowed: 1; the inputs are interpolated linearly)",
                    v.name
                ));
            }
            if !value.is_finite() {
                return self.fail(&format!("{F}: d{}/dt = {value} (allowed: a finite value)", v.name));
            }
            set(&mut derivatives, value);
        }
        self.input_derivatives = derivatives;
        status::OK
    }

    /// fmi2GetRealOutputDerivatives: first derivatives of Real outputs at the current time.
    pub fn get_output_derivatives(&mut self, vrs: &[u32], orders: &[i32], out: &mut [f64]) -> i32 {
        const F: &str = "fmi2GetRealOutputDerivatives";
        for (&vr, &order) in vrs.iter().zip(orders) {
            match self.variable(vr) {
                Ok(v) if v.causality() == Causality::Output && v.var_type() == VarType::Real => {
                    if order != 1 {
                        let name = v.name.clone();
                        return self.fail(&format!(
                            "{F}: order = {order} for {name} (allowed: 1 = maxOutputDerivativeOrder)"
                        ));
                    }
                }
                Ok(v) => {
                    let name = v.name.clone();
                    return self.fail(&format!("{F}: vr {vr} ({name}) is not a Real output"));
                }
                Err((_, m)) => return self.fail(&format!("{F}: {m}")),
            }
        }
        match self.output_derivatives.clone() {
            Some(tangent) => self.write_tangent(vrs, &tangent, out),
            None => out.iter_mut().for_each(|x| *x = 0.0),
        }
        status::OK
    }
}
