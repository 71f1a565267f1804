"""FMU state: get/set and serialise/deserialise round trips, continuation in a second
process, and refusal of truncated, corrupt, foreign or other-version bytes."""

import json
import struct
import subprocess
import sys

import pytest
from fmpy.fmi1 import FMICallException

from conftest import FMI_ERROR, LOADS_M10, LOADS_M20, Log

HERE = __file__.rsplit("/", 1)[0]


@pytest.fixture(scope="module")
def stepped(model):
    """One instance after initialisation and one step (M-20 loads), with a logger."""
    log = Log()
    slave = model.new("state", log=log)
    model.initialise(slave)
    model.set(slave, LOADS_M20)
    slave.doStep(0.0, 1.0)
    yield slave, log
    slave.freeInstance()


def test_restored_state_continues_exactly_as_the_original(model, reference, stepped):
    slave, _ = stepped
    state = slave.getFMUstate()
    at_state = model.get(slave)
    t_state = slave.getRealStatus(2)
    model.set(slave, LOADS_M10)
    slave.doStep(t_state, 0.5)
    continued = model.get(slave)
    assert continued == reference["M10"]
    slave.setFMUstate(state)
    assert slave.getRealStatus(2) == t_state
    assert model.get(slave) == at_state == reference["M20"]
    assert model.get(slave, ["Fn", "Ft", "a"]) == LOADS_M20  # the inputs are part of the state
    model.set(slave, LOADS_M10)
    slave.doStep(t_state, 0.5)
    assert model.get(slave) == continued
    slave.freeFMUstate(state)


def test_serialised_state_round_trips_in_the_same_process(model, stepped):
    slave, _ = stepped
    state = slave.getFMUstate()
    before = model.get(slave)
    t = slave.getRealStatus(2)
    data = slave.serializeFMUstate(state)
    assert data[:7] == b"GCFMUST"
    model.set(slave, {"Fn": 0.0})
    slave.doStep(t, 1.0)
    restored = slave.deSerializeFMUstate(data)
    slave.setFMUstate(restored)
    assert model.get(slave) == before and slave.getRealStatus(2) == t
    assert slave.serializeFMUstate(restored) == data
    slave.freeFMUstate(restored)
    slave.freeFMUstate(state)


def test_state_serialised_in_one_process_continues_identically_in_another(model, stepped, tmp_path):
    slave, _ = stepped
    state = slave.getFMUstate()
    t = slave.getRealStatus(2)
    path = tmp_path / "state.bin"
    path.write_bytes(slave.serializeFMUstate(state))
    model.set(slave, LOADS_M10)
    slave.doStep(t, 2.0)
    here = model.get(slave)
    here["time"] = slave.getRealStatus(2)
    slave.setFMUstate(state)
    slave.freeFMUstate(state)
    run = subprocess.run(
        [sys.executable, f"{HERE}/continue_from_state.py", str(model.path), str(path),
         json.dumps(LOADS_M10), repr(t), "2.0"],
        capture_output=True, text=True, cwd=HERE, timeout=300,
    )
    assert run.returncode == 0, run.stderr
    there = json.loads(run.stdout.strip().splitlines()[-1])
    assert there == {k: v.hex() if isinstance(v, float) else v for k, v in here.items()}


def corruptions(data):
    length = struct.unpack_from("<Q", data, 12)[0]
    other_version = bytearray(data)
    other_version[8:12] = struct.pack("<I", 99)
    return {
        "empty": b"",
        "truncated header": data[:10],
        "truncated payload": data[:-20],
        "one byte missing": data[:-1],
        "one byte added": data + b"\0",
        "payload bit flipped": bytes(data[:40]) + bytes([data[40] ^ 0x04]) + data[41:],
        "checksum bit flipped": data[:-1] + bytes([data[-1] ^ 0x80]),
        "length field wrong": data[:12] + struct.pack("<Q", length + 1) + data[20:],
        "other version": bytes(other_version),
        "foreign bytes": b"PK\x03\x04 this is not a GrindingContact state at all",
    }


@pytest.mark.parametrize("kind", list(corruptions(b"GCFMUST\0" + bytes(12) + bytes(40)).keys()))
def test_corrupt_or_foreign_serialised_states_are_refused_with_a_message(model, stepped, kind):
    slave, log = stepped
    state = slave.getFMUstate()
    data = slave.serializeFMUstate(state)
    slave.freeFMUstate(state)
    before = model.get(slave)
    log.clear()
    with pytest.raises(FMICallException) as e:
        slave.deSerializeFMUstate(corruptions(data)[kind])
    assert e.value.status == FMI_ERROR
    assert "fmi2DeSerializeFMUstate" in log.text() and "serialised FMU state" in log.text()
    # The instance is untouched and usable.
    assert model.get(slave) == before
