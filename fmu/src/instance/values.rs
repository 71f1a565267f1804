//! Variable access of an instance: fmi2Get* and fmi2Set* through the variable table, with
//! the phase and range checks.

use std::ffi::c_char;
use std::ffi::CString;

use model_description::{Access, Causality, Value, VarType, Variable};

use super::{error, status, Instance, Outcome};
use crate::phase::Phase;

impl Instance {
    pub(super) fn variable(&self, vr: u32) -> Outcome<&Variable> {
        match self.variables.iter().find(|v| v.value_reference == vr) {
            Some(v) => Ok(v),
            None => error(format!("unknown value reference {vr}")),
        }
    }

    /// Reads variable `vr` (building and solving first when an output is asked for in
    /// initialisation mode).
    fn get(&mut self, vr: u32, wanted: &str) -> Outcome<Value> {
        let v = self.variable(vr)?.clone();
        let type_ok = matches!(
            (v.var_type(), wanted),
            (VarType::Real, "Real")
                | (VarType::Boolean, "Boolean")
                | (VarType::String, "String")
                | (VarType::Integer | VarType::Enumeration(_), "Integer")
        );
        if !type_ok {
            return error(format!("variable {} (vr {vr}) is not of type {wanted}", v.name));
        }
        let computed = v.causality() == Causality::Output && !matches!(v.access, Access::ConstantReal(_));
        if computed && self.phase == Phase::InitializationMode {
            if let Err(e) = self.ensure_solved() {
                return error(format!("{} cannot be computed in initialization mode: {e}", v.name));
            }
        }
        match v.value(&self.parameters, &self.loads, self.outputs.as_ref()) {
            Some(value) => Ok(value),
            None => error(format!("{} has no value yet (no balanced state solved)", v.name)),
        }
    }

    /// Checks that `v` may be set now.
    fn settable(&self, v: &Variable) -> Outcome<()> {
        match v.causality() {
            Causality::Output => error(format!("{} is an output and cannot be set", v.name)),
            Causality::Parameter if !matches!(self.phase, Phase::Instantiated | Phase::InitializationMode) => error(format!(
                "{} is a fixed parameter: it can be set only before fmi2ExitInitializationMode (phase is {:?})",
                v.name, self.phase
            )),
            _ => Ok(()),
        }
    }

    fn out_of_range<T>(v: &Variable, value: impl std::fmt::Display) -> Outcome<T> {
        let unit = v.unit.map(|u| format!(" {u}")).unwrap_or_default();
        error(format!(
            "{} = {value}{unit} is out of range (allowed: {}{unit}; {})",
            v.name,
            v.range_text(),
            v.description
        ))
    }

    fn set(&mut self, vr: u32, value: Value) -> Outcome<()> {
        let v = self.variable(vr)?.clone();
        self.settable(&v)?;
        match (v.access, value) {
            (Access::ParameterReal { set, .. }, Value::Real(x)) => {
                if !v.in_range(x) {
                    return Self::out_of_range(&v, x);
                }
                set(&mut self.parameters, x);
            }
            (Access::Input { set, .. }, Value::Real(x)) => {
                if !v.in_range(x) {
                    return Self::out_of_range(&v, x);
                }
                set(&mut self.loads, x);
            }
            (Access::ParameterInteger { set, .. }, Value::Integer(i)) => {
                if !v.in_range(f64::from(i)) {
                    return Self::out_of_range(&v, i);
                }
                set(&mut self.parameters, i);
            }
            (Access::ParameterEnumeration { ty, set, .. }, Value::Integer(i)) => {
                if !set(&mut self.parameters, i) {
                    let items: Vec<String> = ty.items.iter().map(|(n, x, _)| format!("{x} ({n})")).collect();
                    return error(format!(
                        "{} = {i} is no item of {} (allowed: {})",
                        v.name,
                        ty.name,
                        items.join(", ")
                    ));
                }
            }
            (Access::ParameterBoolean { set, .. }, Value::Boolean(b)) => set(&mut self.parameters, b),
            (Access::ParameterString { set, .. }, Value::String(s)) => set(&mut self.parameters, &s),
            (_, value) => {
                return error(format!("variable {} (vr {vr}) is not of the type of {value:?}", v.name));
            }
        }
        self.dirty = true;
        Ok(())
    }

    /// fmi2GetReal / Integer / Boolean / String: `write` receives each value with its index.
    pub fn get_values(
        &mut self,
        function: &str,
        wanted: &str,
        vrs: &[u32],
        mut write: impl FnMut(usize, Value),
    ) -> i32 {
        if wanted == "String" {
            self.strings.clear();
        }
        for (i, &vr) in vrs.iter().enumerate() {
            match self.get(vr, wanted) {
                Ok(value) => write(i, value),
                Err((s, m)) => return self.report(s, &format!("{function}: {m}")),
            }
        }
        status::OK
    }

    /// Keeps `s` alive until the next fmi2GetString and returns its pointer.
    pub fn keep_string(&mut self, s: String) -> *const c_char {
        // Strings of the table never contain NUL; one that did is cut at the NUL.
        let c = CString::new(s).unwrap_or_else(|e| {
            let n = e.nul_position();
            let mut bytes = e.into_vec();
            bytes.truncate(n);
            CString::new(bytes).unwrap_or_default()
        });
        let ptr = c.as_ptr();
        self.strings.push(c);
        ptr
    }

    /// fmi2SetReal / Integer / Boolean / String. Stops at the first refused value; values set
    /// before it stay set.
    pub fn set_values(&mut self, function: &str, values: impl IntoIterator<Item = (u32, Value)>) -> i32 {
        for (vr, value) in values {
            if let Err((s, m)) = self.set(vr, value) {
                return self.report(s, &format!("{function}: {m}"));
            }
        }
        status::OK
    }
}
