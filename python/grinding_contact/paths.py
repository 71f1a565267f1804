"""Where the repository keeps what the Python reads: the package is installed editable from
python/ (scripts/fmpy-env), so the repository root is two folders up."""

import os
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU_DEFAULT = ROOT / "target" / "fmu" / "GrindingContact.fmu"
VALIDATION_CASES = ROOT / "data" / "validation_cases.csv"


def target_dir():
    """Cargo's target directory: $CARGO_TARGET_DIR (relative to the working directory, as
    cargo reads it) or target/ at the repository root."""
    env = os.environ.get("CARGO_TARGET_DIR")
    return pathlib.Path(env).resolve() if env else ROOT / "target"
