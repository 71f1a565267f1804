#!/usr/bin/env python3
"""Steps GrindingContact.fmu with fmpy through the validation cases and writes the outputs per
case to target/validation/fmu_outputs.json (the input of `grindcontact validate --from`); the
work is grinding_contact.validation's (python/).

Run by scripts/validate; alone: .venv/bin/python scripts/validate_fmu.py [--wheels N]
[--cases GLOB] (case-values and the FMU must be built).
"""

import sys

from grinding_contact.validation import main

if __name__ == "__main__":
    sys.exit(main())
