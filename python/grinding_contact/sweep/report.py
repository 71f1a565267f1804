"""What a sweep shows: the summary table on stdout and the plot of l_c against F_n'."""

import io

from .study import SHORTHANDS
from .table import atomic_write, typed_value


def summary(rows, variables, limit=60):
    """A fixed-width table of the rows: the columns that vary, then the main outputs in display
    units."""
    if not rows:
        return "(no rows)"
    ins = [c for c in list(SHORTHANDS) + variables.inputs + variables.parameters
           if len({r.get(c, "") for r in rows}) > 1]
    outs = ["lc", "lcStd", "deltaMax", "Nc", "converged"]
    header, body = ["point"], []
    for c in ins + outs:
        unit = ""
        if c in variables.all:
            _, unit = variables.to_display(c, 1.0)
        header.append(f"{c} [{unit}]" if unit else c)
    header += ["step [ms]", "error"]
    for r in rows[:limit]:
        line = [r.get("point", "")]
        for c in ins + outs:
            cell = r.get(c, "")
            value = typed_value(c, cell, variables) if cell != "" else None
            if isinstance(value, float) and c in variables.all:
                shown, _ = variables.to_display(c, value)
                line.append(f"{shown:.4g}")
            else:
                line.append(cell)
        step = r.get("stepTime", "")
        line.append(f"{float(step) * 1e3:.2f}" if step else "")
        line.append(r.get("error", "")[:60])
        body.append(line)
    widths = [max(len(h), *(len(b[i]) for b in body)) for i, h in enumerate(header)]
    lines = ["  ".join(h.rjust(w) for h, w in zip(header, widths))]
    lines += ["  ".join(c.rjust(w) for c, w in zip(b, widths)) for b in body]
    if len(rows) > limit:
        lines.append(f"... {len(rows) - limit} more rows in the CSV")
    return "\n".join(lines)


def plot(rows, variables, path, title):
    """l_c against F_n' (display units), one panel per wheel, in it one series per dressing and
    every other varied parameter or input but the forces, with +-lcStd (the spread over the
    ensemble of random wheels) as error bars and band."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    good = [r for r in rows if not r.get("error") and r.get("lc")]
    if not good:
        return False
    # What a dressing shorthand stands for is not a series of its own.
    implied = {"a_d", "f_d", "u_d"} if any(r.get("dressing") for r in good) else set()
    others = [c for c in ["dressing"] + variables.parameters + variables.inputs + ["mu"]
              if c not in {"wheel", "Fn", "Ft", "mu"} | implied]
    series_keys = [c for c in dict.fromkeys(others) if len({r.get(c, "") for r in good}) > 1]
    if "dressing" not in series_keys and any(r.get("dressing") for r in good):
        series_keys.insert(0, "dressing")

    def part(name, cell):
        if name == "dressing":
            return {"C": "coarse", "M": "medium", "F": "fine"}.get(cell, cell)
        value = typed_value(name, cell, variables)
        if isinstance(value, float) and name in variables.all:
            shown, unit = variables.to_display(name, value)
            return f"{name} {shown:g} {unit}".rstrip()
        return f"{name} {cell}"

    wheels = list(dict.fromkeys(r.get("wheel", "") for r in good))
    fig, axes = plt.subplots(1, len(wheels), figsize=(6.5 * len(wheels), 5), sharey=True, squeeze=False)
    for ax, wheel in zip(axes[0], wheels):
        series = {}
        for r in good:
            if r.get("wheel", "") == wheel:
                label = ", ".join(part(k, r.get(k, "")) for k in series_keys if r.get(k, "") != "")
                series.setdefault(label, []).append(r)
        for label, members in series.items():
            pts = sorted((variables.to_display("Fn", float(r["Fn"]))[0], variables.to_display("lc", float(r["lc"]))[0],
                          variables.to_display("lcStd", float(r["lcStd"]))[0]) for r in members)
            x, y, s = ([p[i] for p in pts] for i in range(3))
            line = ax.errorbar(x, y, yerr=s, marker="o", capsize=3, label=label or "all points")
            ax.fill_between(x, [a - b for a, b in zip(y, s)], [a + b for a, b in zip(y, s)],
                            color=line[0].get_color(), alpha=0.15, linewidth=0)
        ax.set_title(wheel)
        ax.set_xlabel(f"F_n' [{variables.to_display('Fn', 1.0)[1]}]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
    axes[0][0].set_ylabel(f"l_c [{variables.to_display('lc', 1.0)[1]}], mean +- lcStd over the ensemble")
    fig.suptitle(title)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    plt.close(fig)
    atomic_write(path, buffer.getvalue())
    return True
