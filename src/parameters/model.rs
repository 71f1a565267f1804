//! All parameters of one model, group by group.

use serde::{Deserialize, Serialize};

use super::{
    BaselineParameters, ContactParameters, DressingParameters, EnsembleParameters, GeometryParameters,
    PackingParameters, ProcessParameters, ResponseParameters, SolverParameters, WheelParameters,
};

parameter_group! {
    /// All parameters of one model (one wheel, its dressing, the process and the solver).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct ModelParameters in (ModelParameters) {
        /// The wheel: designation and bulk-property overrides.
        pub wheel: WheelParameters = WheelParameters::default(), nested;
        /// The modelled slice of the wheel.
        pub geometry: GeometryParameters = GeometryParameters::default(), nested;
        /// The numerical sintering that builds the wheel body.
        pub packing: PackingParameters = PackingParameters::default(), nested;
        /// The single-point dressing that makes the surface.
        pub dressing: DressingParameters = DressingParameters::default(), nested;
        /// Process kinematics and machine.
        pub process: ProcessParameters = ProcessParameters::default(), nested;
        /// The grit-workpiece contact law.
        pub contact: ContactParameters = ContactParameters::default(), nested;
        /// The equilibrium solver.
        pub solver: SolverParameters = SolverParameters::default(), nested;
        /// The ensemble of random wheels.
        pub ensemble: EnsembleParameters = EnsembleParameters::default(), nested;
        /// The analytic contact-length baselines reported beside the model.
        pub baseline: BaselineParameters = BaselineParameters::default(), nested;
        /// How a step's outputs are answered: exact solves or the response map of the ensemble.
        #[serde(default)]
        pub response: ResponseParameters = ResponseParameters::default(), nested;
    }
}
