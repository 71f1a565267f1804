"""The coupled grinding pass of scripts/example-machine: lays out the system, runs it with
libcosim and with the fmpy master, writes the CSV, the plots and a per-pass summary."""

import argparse
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import analysis  # noqa: E402
import cosim  # noqa: E402

# Recorded besides the exchanged variables (cosim.recorded adds those).
EXTRA = ("machine.machineDeflection", "machine.contactApproach", "machine.setDepth", "machine.tablePosition",
         "machine.passNumber", "contact.lc", "contact.deltaMax", "contact.converged")

# (variable, display factor, axis label, file)
PLOTS = (
    ("machine.Fn", 1e-3, "specific normal force F_n' [N/mm]", "normal_force"),
    ("machine.ae", 1e6, "actual depth of cut a_e [um]", "depth_of_cut"),
    ("contact.lc", 1e3, "contact length l_c [mm]", "contact_length"),
    ("contact.deltaMax", 1e6, "max. grit penetration delta_MAX [um]", "max_penetration"),
    ("machine.machineDeflection", 1e6, "machine deflection x [um]", "machine_deflection"),
    ("contact.contactStiffness", 1e-9, "contact stiffness k_c [N/(mm um)]", "contact_stiffness"),
)


def plot(series, out, spark_out_start, master="libcosim"):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def draw(ax, name, factor, label):
        y = series[name] * factor
        force = series["machine.Fn"]
        if name.startswith("contact."):
            # The contact's outputs at step k answer the loads the machine gave at step k - 1.
            force = np.concatenate([[0.0], force[:-1]])
        if name != "machine.machineDeflection":
            y = np.where(force > 0, y, np.nan)
        ax.plot(series.time, y, lw=0.6, color="C0")
        ax.axvspan(spark_out_start, series.time[-1], color="0.9", zorder=0)
        ax.set_ylabel(label, fontsize=8)
        ax.set_xlabel("time [s]   (grey: spark-out passes; gaps: the wheel off the workpiece)", fontsize=8)
        ax.tick_params(labelsize=8)
        ax.grid(alpha=0.3)

    for name, factor, label, file in PLOTS:
        fig, ax = plt.subplots(figsize=(7, 3.2), dpi=120)
        draw(ax, name, factor, label)
        fig.tight_layout()
        fig.savefig(out / f"{file}.png")
        plt.close(fig)
    fig, axes = plt.subplots(3, 2, figsize=(11, 8), dpi=100, sharex=True)
    for ax, (name, factor, label, _) in zip(axes.flat, PLOTS):
        draw(ax, name, factor, label)
    fig.suptitle(f"SurfaceGrinder + GrindingContact ({master}): 14 passes fed 10 um each, 6 spark-out passes", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "overview.png")
    plt.close(fig)


def step_change(series, this):
    """The median relative change of F_n' from one step to the next over the central half of
    pass `this` (what chatter in the loop shows as)."""
    force = series["machine.Fn"][this.steps]
    return float(np.median(np.abs(np.diff(force)) / force[:-1]))


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--grinding-contact", required=True, help="GrindingContact.fmu")
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--wheels", type=int, help="nWheels of the contact (the structure file's: 1)")
    parser.add_argument("--response-mode", choices=["exact", "map"],
                        help="responseMode of the contact (the FMU's default: map)")
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    start = time.perf_counter()
    path = cosim.lay_out(out / "system", args.grinding_contact)
    if args.wheels is not None:
        text = path.read_text()
        old = '<InitialValue variable="nWheels"><Integer value="1"/></InitialValue>'
        if old not in text or args.wheels < 1:
            raise SystemExit(f"--wheels {args.wheels}: must be >= 1, and {path} must set nWheels to 1 as shipped")
        path.write_text(text.replace(old, old.replace('"1"', f'"{args.wheels}"')))
    structure = cosim.read_structure(path)
    # libcosim (libcosimpy 0.0.6) lists no Enumeration variable, so a structure file cannot set
    # responseMode: an exact run goes through the fmpy master alone (the map is the default).
    libcosim = args.response_mode != "exact"
    if args.response_mode is not None:
        structure.simulators["contact"].initial_values["responseMode"] = ("Integer", {"exact": 1, "map": 2}[args.response_mode])
    variables = cosim.check_structure(structure)
    stop = cosim.program_duration(structure, variables)
    t0 = time.perf_counter()
    series = cosim.run_libcosim(structure, stop, EXTRA) if libcosim else None
    t_libcosim = time.perf_counter() - t0
    t0 = time.perf_counter()
    check = cosim.run_fmpy(structure, stop, EXTRA)
    t_fmpy = time.perf_counter() - t0
    series = check if series is None else series
    series.write_csv(out / "machine.csv")
    differences = {n: float(np.max(np.abs(series[n] - check[n]))) for n in series.values} if libcosim else {}

    value = lambda name: cosim.parameter(structure, variables, "machine", name)
    force = analysis.ForceModel(value("specificEnergy"), value("frictionCoefficient"), value("cuttingSpeed"),
                                value("workSpeed"))
    k_m, k_g = value("machineStiffness"), force.grinding_stiffness
    pass_time = (value("workpieceLength") + 2 * value("overrun")) / value("workSpeed")
    spark_out = value("infeedPasses")
    plot(series, out, spark_out * pass_time, "libcosim" if libcosim else "fmpy master")

    lines = [
        f"SurfaceGrinder + GrindingContact, {structure.path}",
        f"k_m = {k_m * 1e-9:.3f} N/(mm um), K_g = dF_n'/da_e = {k_g * 1e-9:.4f} N/(mm um), "
        f"infeed {value('infeedDepth') * 1e6:g} um x {spark_out} passes, {value('sparkOutPasses')} spark-out passes, "
        f"{pass_time * 1e3:g} ms per pass",
        "",
        "pass  F_n' [N/mm]  a_e [um]  x [um]  k_c,eff [N/(mm um)]  median |dF_n'|/F_n' per step  measured F(n)/F(n-1)  analytic (M6)  error   constant k_c (M7)",
    ]
    rows = analysis.passes(series, value("workpieceLength"))
    for previous, this in zip([None] + rows, rows):
        line = (f"{this.number:4d}  {this.normal_force * 1e-3:11.3f}  {this.depth * 1e6:8.3f}  {this.deflection * 1e6:6.3f}"
                f"  {1e-9 / this.contact_compliance:19.3f}  {100 * step_change(series, this):27.2f}%")
        if previous is not None and this.number >= spark_out:
            measured = this.normal_force / previous.normal_force
            predicted = analysis.spark_out_ratio(previous, this, k_m, k_g)
            constant = analysis.spark_out_ratio_constant(
                2 / (previous.contact_compliance + this.contact_compliance), k_m, k_g)
            line += f"  {measured:20.4f}  {predicted:13.4f}  {(measured / predicted - 1) * 100:+5.2f}%  {constant:17.4f}"
        lines.append(line)
    unconverged = int(np.sum(series["contact.converged"] == 0))
    lines += [
        "",
        (f"libcosim {t_libcosim:.1f} s, fmpy master {t_fmpy:.1f} s, {len(series.time)} steps of {structure.step_size} s; "
         f"largest |libcosim - fmpy| over all {len(differences)} recorded variables: {max(differences.values()):.3g}")
        if libcosim else
        (f"fmpy master {t_fmpy:.1f} s, {len(series.time)} steps of {structure.step_size} s; libcosim not run "
         "(it lists no Enumeration variable: responseMode cannot be set in its structure file)"),
        f"steps whose contact equilibrium missed its tolerance (converged = false): {unconverged}; "
        f"FMU log messages in the fmpy run: {len(check.log)}",
        f"total {time.perf_counter() - start:.1f} s",
    ]
    (out / "summary.txt").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"wrote {out}/machine.csv, {out}/*.png, {out}/summary.txt")


if __name__ == "__main__":
    main()
