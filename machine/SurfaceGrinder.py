"""SurfaceGrinder: a small FMI 2.0 Co-Simulation model of a reciprocating surface grinder, to
couple with GrindingContact.fmu (docs/MACHINE.md derives every relation used here).

Packed by pythonfmu (`pythonfmu build -f machine/SurfaceGrinder.py`): the class below is the
whole model; it runs in the importer's Python interpreter and imports the standard library
only, so that any host with a Python 3 shared library can run it.

Everything is per unit ground width (the paper's specific quantities) and SI:
- the wheelhead, normal to the workpiece: mass m', damping c', stiffness k_m' (Eq. 24's
  k_m = 2.2 N/(mm um)), deflection x > 0 away from the workpiece;
- the contact spring in series with it, of stiffness k_c = GrindingContact's output
  contactStiffness at the current load (input), linearised there: approach delta_c = F_n'/k_c;
- the workpiece surface left by the previous passes, on a grid along the table travel;
- the infeed program: `infeedPasses` passes each fed `infeedDepth` deeper (the first ones
  are the spark-in), then `sparkOutPasses` passes with no infeed (the spark-out);
- the force model of specific energy: F_t' = e_c a_e v_w / v_s, F_n' = F_t' / mu.
"""

import math

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real

# Units the variables declare (FMI 2.0 UnitDefinitions, the same names as GrindingContact's):
# name -> (SI base exponents, display unit name, display factor).
UNITS = {
    "m": ({"m": 1}, "um", 1e6),
    "m/s": ({"m": 1, "s": -1}, "m/min", 60.0),
    "s": ({"s": 1}, "ms", 1e3),
    "N/m": ({"kg": 1, "s": -2}, "N/mm", 1e-3),
    "N/m2": ({"kg": 1, "m": -1, "s": -2}, "N/(mm.um)", 1e-9),
    "J/m3": ({"kg": 1, "m": -1, "s": -2}, "J/mm3", 1e-9),
    "kg/m": ({"kg": 1, "m": -1}, "kg/mm", 1e-3),
    "N.s/m2": ({"kg": 1, "m": -1, "s": -1}, "N.s/(mm.um)", 1e-9),
}


class Quantity(Real):
    """A Real with a unit (and that unit's display unit), which pythonfmu's Real lacks."""

    def __init__(self, name, unit, **kwargs):
        super().__init__(name, **kwargs)
        self.unit = unit

    def to_xml(self):
        node = super().to_xml()
        real = node.find("Real")
        real.set("unit", self.unit)
        real.set("displayUnit", UNITS[self.unit][1])
        return node


class SurfaceGrinder(Fmi2Slave):
    author = "GrindingContact"
    description = (
        "Reciprocating surface grinder per unit width: compliant wheelhead (k_m, mass, damping) "
        "in series with the wheel-workpiece contact (stiffness input), infeed program "
        "(spark-in, passes, spark-out), specific-energy force model; docs/MACHINE.md"
    )

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # Parameters; docs/MACHINE.md gives the source of every default.
        self.machineStiffness = 2.2e9
        self.wheelheadMass = 2476.74
        self.wheelheadDamping = 9.337e5
        self.specificEnergy = 3.3286e10
        self.frictionCoefficient = 0.525
        self.cuttingSpeed = 24.0
        self.workSpeed = 0.5
        self.workpieceLength = 0.03
        self.overrun = 0.005
        self.infeedDepth = 10e-6
        self.infeedPasses = 14
        self.sparkOutPasses = 6
        self.internalStep = 5e-5
        # Input.
        self.contactStiffness = 0.0
        # Outputs.
        self.Fn = 0.0
        self.Ft = 0.0
        self.ae = 0.0
        self.machineDeflection = 0.0
        self.contactApproach = 0.0
        self.setDepth = 0.0
        self.tablePosition = -self.overrun
        self.passNumber = 0
        self.sparkingOut = False
        self.grindingStiffness = 0.0

        fixed = dict(causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed)
        for name, unit, what in (
            ("machineStiffness", "N/m2", "wheelhead normal stiffness per unit width k_m (paper Eq. 24: 2.2 N/(mm um))"),
            ("wheelheadMass", "kg/m", "wheelhead modal mass per unit width m' (assumed: 150 Hz with k_m)"),
            ("wheelheadDamping", "N.s/m2", "wheelhead damping per unit width c' (assumed: damping ratio 0.2)"),
            ("specificEnergy", "J/m3", "specific grinding energy e_c of F_t' = e_c a_e v_w / v_s (fit to paper Table 3, A46I8V M)"),
            ("cuttingSpeed", "m/s", "cutting speed v_s (paper Table 1)"),
            ("workSpeed", "m/s", "work (table) speed v_w (paper Table 1)"),
            ("workpieceLength", "m", "workpiece length along the table travel"),
            ("overrun", "m", "table travel past each workpiece end, out of contact"),
            ("infeedDepth", "m", "infeed per pass a (the set depth of cut of one pass)"),
            ("internalStep", "s", "time step of the wheelhead integration and of the workpiece grid (v_w times it)"),
        ):
            self.register_variable(Quantity(name, unit, description=what, **fixed))
        self.register_variable(
            Real("frictionCoefficient", description="grinding force ratio mu = F_t'/F_n' (paper Table 3, A46I8V M)", **fixed)
        )
        self.register_variable(Integer("infeedPasses", description="passes fed infeedDepth deeper each (spark-in, then steady)", **fixed))
        self.register_variable(Integer("sparkOutPasses", description="passes with no infeed after them", **fixed))
        self.register_variable(
            Quantity(
                "contactStiffness",
                "N/m2",
                causality=Fmi2Causality.input,
                variability=Fmi2Variability.continuous,
                description="contact stiffness dF_n'/d(approach) at the current load (GrindingContact's contactStiffness); 0: unloaded",
            )
        )
        out = dict(causality=Fmi2Causality.output, variability=Fmi2Variability.continuous)
        for name, unit, what in (
            ("Fn", "N/m", "specific normal grinding force F_n' = F_t' / mu"),
            ("Ft", "N/m", "specific tangential grinding force F_t' = e_c a_e v_w / v_s"),
            ("ae", "m", "actual depth of cut a_e under the wheel"),
            ("machineDeflection", "m", "wheelhead deflection away from the workpiece x = F/k_m at rest"),
            ("contactApproach", "m", "contact approach delta_c = F_n' / k_c"),
            ("setDepth", "m", "programmed wheelhead position: total infeed so far"),
            ("tablePosition", "m", "wheel position along the workpiece (0 and workpieceLength: its ends)"),
            ("grindingStiffness", "N/m2", "dF_n'/da_e = e_c v_w / (mu v_s)"),
        ):
            self.register_variable(Quantity(name, unit, description=what, **out))
        discrete = dict(causality=Fmi2Causality.output, variability=Fmi2Variability.discrete)
        self.register_variable(Integer("passNumber", description="current pass, 0 first", **discrete))
        self.register_variable(Boolean("sparkingOut", description="true in the spark-out passes", **discrete))

    def to_xml(self, model_options=dict()):
        """pythonfmu's model description with the UnitDefinitions the Quantity variables use."""
        root = super().to_xml(model_options)
        units = root.makeelement("UnitDefinitions", {})
        for name, (base, display, factor) in UNITS.items():
            unit = units.makeelement("Unit", {"name": name})
            unit.append(unit.makeelement("BaseUnit", {k: str(v) for k, v in base.items()}))
            unit.append(unit.makeelement("DisplayUnit", {"name": display, "factor": repr(factor)}))
            units.append(unit)
        position = [child.tag for child in root].index("CoSimulation") + 1
        root.insert(position, units)
        return root

    # --- the model ---------------------------------------------------------------------

    def _check(self):
        """Every parameter in its range; the error names the parameter, value and range."""
        positive = ("machineStiffness", "wheelheadMass", "specificEnergy", "frictionCoefficient", "cuttingSpeed",
                    "workSpeed", "workpieceLength", "internalStep")
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value}: must be finite and > 0")
        for name in ("wheelheadDamping", "overrun", "infeedDepth"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} = {value}: must be finite and >= 0")
        for name in ("infeedPasses", "sparkOutPasses"):
            value = getattr(self, name)
            if not (0 <= value <= 100000):
                raise ValueError(f"{name} = {value}: must be in [0, 100000]")
        omega = math.sqrt((self.machineStiffness + self.grindingStiffness) / self.wheelheadMass)
        if omega * self.internalStep > 0.2:
            raise ValueError(
                f"internalStep = {self.internalStep} s: must be <= 0.2 / omega = {0.2 / omega} s "
                f"(omega = sqrt((k_m + dF_n'/da_e) / m') = {omega} rad/s) for the wheelhead integration"
            )

    def exit_initialization_mode(self):
        self.grindingStiffness = self.specificEnergy * self.workSpeed / (self.frictionCoefficient * self.cuttingSpeed)
        self._check()
        self._cell = self.workSpeed * self.internalStep  # workpiece grid spacing [m]
        self._cells = max(1, round(self.workpieceLength / self._cell))
        self._overrun_cells = round(self.overrun / self._cell)
        self._pass_steps = self._cells + 2 * self._overrun_cells  # internal steps per pass
        self._removed = [0.0] * self._cells  # depth removed so far at each grid point [m]
        self._velocity = 0.0
        self._steps = 0  # internal steps done
        self._stiffness = 0.0  # last positive contact stiffness received [N/m^2]
        self._update_program()

    def _update_program(self):
        """Pass number, direction, set depth and table position after self._steps steps."""
        self.passNumber, within = divmod(self._steps, self._pass_steps)
        self.sparkingOut = self.passNumber >= self.infeedPasses
        self.setDepth = min(self.passNumber + 1, self.infeedPasses) * self.infeedDepth
        index = within - self._overrun_cells  # grid index under the wheel, forward pass
        if self.passNumber % 2 == 1:
            index = self._cells - 1 - index  # the table runs back on odd passes
        self._index = index
        self.tablePosition = (index + 0.5) * self._cell

    def _advance(self):
        """One internal step: the cut at the current grid point, then the wheelhead motion
        under that force (semi-implicit Euler)."""
        k_g = self.grindingStiffness
        fn = 0.0
        a_e = 0.0
        if 0 <= self._index < self._cells:
            # Stock under the wheel: set depth minus what is removed there already.
            stock = self.setDepth - self._removed[self._index] - self.machineDeflection
            if stock > 0.0:
                # a_e = stock - delta_c, delta_c = F_n'/k_c, F_n' = k_g a_e (docs/MACHINE.md).
                compliance = 1.0 / self._stiffness if self._stiffness > 0.0 else 0.0
                a_e = stock / (1.0 + k_g * compliance)
                fn = k_g * a_e
                self._removed[self._index] += a_e
        self.ae = a_e
        self.Fn = fn
        self.Ft = self.frictionCoefficient * fn
        self.contactApproach = fn / self._stiffness if self._stiffness > 0.0 else 0.0
        dt = self.internalStep
        acceleration = (fn - self.machineStiffness * self.machineDeflection - self.wheelheadDamping * self._velocity) / self.wheelheadMass
        self._velocity += dt * acceleration
        self.machineDeflection += dt * self._velocity
        self._steps += 1
        self._update_program()

    def do_step(self, current_time, step_size):
        steps = step_size / self.internalStep
        if abs(steps - round(steps)) > 1e-6 * max(1.0, steps) or round(steps) < 1:
            self.log(
                f"step size {step_size} s: must be a whole multiple (>= 1) of internalStep = {self.internalStep} s",
            )
            return False
        if self.contactStiffness > 0.0:
            self._stiffness = self.contactStiffness
        elif not (self.contactStiffness == 0.0):
            self.log(f"contactStiffness = {self.contactStiffness} N/m2: must be >= 0 (0: unloaded)")
            return False
        for _ in range(round(steps)):
            self._advance()
        return True
