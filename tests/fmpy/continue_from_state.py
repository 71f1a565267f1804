"""Second process of the cross-process state test: restores a serialised FMU state in a
fresh instance (no initialisation), applies loads, steps, and prints the outputs as JSON
(floats as hex, exact). Usage: continue_from_state.py FMU STATE_FILE LOADS_JSON T H"""

import json
import sys

from conftest import Model


def main():
    fmu, state_file, loads, t, h = sys.argv[1:6]
    model = Model(fmu)
    slave = model.new("second-process")
    with open(state_file, "rb") as f:
        state = slave.deSerializeFMUstate(f.read())
    slave.setFMUstate(state)
    slave.freeFMUstate(state)
    model.set(slave, json.loads(loads))
    slave.doStep(float(t), float(h))
    out = model.get(slave)
    out["time"] = slave.getRealStatus(2)
    print(json.dumps({k: v.hex() if isinstance(v, float) else v for k, v in out.items()}))
    slave.freeInstance()


if __name__ == "__main__":
    main()
