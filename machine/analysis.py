"""The relations of docs/MACHINE.md: the force model from the paper's cases, and the per-pass
reading of a coupled run against the springs-in-series spark-out."""

import csv
import dataclasses
import pathlib

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
CASES = ROOT / "data" / "validation_cases.csv"


@dataclasses.dataclass
class ForceModel:
    """F_t' = e_c a_e v_w / v_s, F_n' = F_t' / mu (docs/MACHINE.md section 2)."""

    specific_energy: float  # e_c [J/m^3]
    friction_coefficient: float  # mu [-]
    cutting_speed: float  # v_s [m/s]
    work_speed: float  # v_w [m/s]

    @property
    def grinding_stiffness(self):
        """K_g = dF_n'/da_e = e_c v_w / (mu v_s) [N/m^2]."""
        return self.specific_energy * self.work_speed / (self.friction_coefficient * self.cutting_speed)


def force_model_from_cases(wheel="A46I8V", dressing="M", cutting_speed=24.0, work_speed=0.5, path=CASES):
    """e_c by least squares of F_t' = e_c a_e v_w / v_s through the paper's cases of one wheel and
    dressing (Table 3: F_n', mu; a_e of Eq. 24), mu their mean; v_s, v_w of Table 1."""
    forces, depths, mus = [], [], []
    with open(path) as f:
        for row in csv.DictReader(f):
            if row["wheel"] == wheel and row["dressing"] == dressing:
                fn = float(row["Fn_N_per_mm"]) * 1e3
                mus.append(float(row["mu"]))
                forces.append(mus[-1] * fn)
                depths.append(float(row["a_e_um"]) * 1e-6)
    if not forces:
        raise ValueError(f"wheel = {wheel!r}, dressing = {dressing!r}: no such case in {path}")
    forces, depths = np.array(forces), np.array(depths)
    specific_energy = cutting_speed / work_speed * float(forces @ depths / (depths @ depths))
    return ForceModel(specific_energy, float(np.mean(mus)), cutting_speed, work_speed)


@dataclasses.dataclass
class Pass:
    """Means over the central half of one pass (the wheelhead settled, the workpiece ends
    away): F_n', a_e, the machine deflection and the contact compliance delta_c / F_n'."""

    number: int
    normal_force: float  # [N/m]
    depth: float  # a_e [m]
    deflection: float  # [m]
    contact_compliance: float  # mean(F_n'/k_c) / mean(F_n') [m^2/N]
    steps: np.ndarray  # indices of the samples


def passes(series, workpiece_length):
    """One `Pass` per pass of a coupled run. The stiffness the machine used at step k is the
    contact's output at step k - 1 (each master carries outputs to inputs after a step)."""
    number = series["machine.passNumber"]
    position = series["machine.tablePosition"]
    force = series["machine.Fn"]
    stiffness_used = np.concatenate([[0.0], series["contact.contactStiffness"][:-1]])
    out = []
    for p in range(int(number.max()) + 1):
        k = np.where((number == p) & (position > workpiece_length / 4) & (position < 3 * workpiece_length / 4))[0]
        if len(k) == 0 or np.any(stiffness_used[k] <= 0) or np.any(force[k] <= 0):
            continue
        out.append(Pass(p, float(force[k].mean()), float(series["machine.ae"][k].mean()),
                        float(series["machine.machineDeflection"][k].mean()),
                        float(np.mean(force[k] / stiffness_used[k]) / force[k].mean()), k))
    return out


def spark_out_ratio(previous, this, machine_stiffness, grinding_stiffness):
    """F_n'(n+1) / F_n'(n) of two spark-out passes, springs in series (docs/MACHINE.md eq. M6):
    (1/k_m + C_n) / (1/K_g + 1/k_m + C_n+1), C the contact compliance of each pass."""
    return (1 / machine_stiffness + previous.contact_compliance) / (
        1 / grinding_stiffness + 1 / machine_stiffness + this.contact_compliance)


def spark_out_ratio_constant(contact_stiffness, machine_stiffness, grinding_stiffness):
    """The same with one contact stiffness k_c: K_g / (K_g + k_e), 1/k_e = 1/k_m + 1/k_c (M7)."""
    k_e = 1 / (1 / machine_stiffness + 1 / contact_stiffness)
    return grinding_stiffness / (grinding_stiffness + k_e)
