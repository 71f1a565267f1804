"""The packaged library loads on any x86_64 Linux with glibc >= 2.17 (manylinux2014) and
computes what the native build computes.

The library of the FMU is built by scripts/build-fmu-library (cargo-zigbuild, target
x86_64-unknown-linux-gnu.2.17). What it needs is read with readelf: the libraries (DT_NEEDED)
must be among those manylinux2014 allows, every symbol version it asks for no newer than that
policy's (GLIBC 2.17, GCC 4.8.0 for libgcc_s, GLIBCXX 3.4.19 and CXXABI 1.3.7 for
libstdc++), and a symbol without a version must be weak (the library runs without it: Rust's
std looks such functions up and falls back). The native build of the same sources
(target/release, linked against this machine's glibc) must fail the same check, and must give
the same outputs bit for bit.
"""

import os
import pathlib
import re
import shutil
import subprocess

import pytest

from conftest import TEST_PARAMETERS, Model, m10_then_m20, target_dir

# manylinux2014 (PEP 599): the libraries a wheel may need from the system, and the newest
# symbol version of each family.
ALLOWED_LIBRARIES = {
    "libc.so.6", "libm.so.6", "libdl.so.2", "librt.so.1", "libpthread.so.0", "ld-linux-x86-64.so.2",
    "libgcc_s.so.1", "libstdc++.so.6",
}
NEWEST = {"GLIBC": (2, 17), "GCC": (4, 8, 0), "GLIBCXX": (3, 4, 19), "CXXABI": (1, 3, 7)}
VERSION = re.compile(r"^([A-Z]+)_(\d+(?:\.\d+)*)$")


def readelf(*args):
    tool = shutil.which("readelf")
    if tool is None:
        pytest.fail("readelf (binutils) is needed to read the library's symbol versions")
    return subprocess.run([tool, "-W", *args], capture_output=True, text=True, check=True).stdout


def needed_libraries(path):
    return re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", readelf("-d", str(path)))


def version_needs(path):
    """(library, version name) of every entry of .gnu.version_r."""
    out, library = [], None
    for line in readelf("-V", str(path)).splitlines():
        if m := re.search(r"File: (\S+)", line):
            library = m.group(1)
        elif (m := re.search(r"Name: (\S+)\s+Flags", line)) and library:
            out.append((library, m.group(1)))
    return out


def undefined_symbols(path):
    """(name, binding) of every undefined dynamic symbol; the name keeps its @VERSION."""
    out = []
    for line in readelf("--dyn-syms", str(path)).splitlines():
        fields = line.split()
        if len(fields) >= 8 and fields[6] == "UND" and fields[7:]:
            out.append((fields[7], fields[4]))
    return out


def portability_problems(path):
    """Everything that keeps the library from loading on glibc 2.17, one line each."""
    problems = [f"needs {lib}, which manylinux2014 does not allow"
                for lib in needed_libraries(path) if lib not in ALLOWED_LIBRARIES]
    for library, name in version_needs(path):
        m = VERSION.match(name)
        if not m or m.group(1) not in NEWEST:
            problems.append(f"{library}: version {name} is none of {sorted(NEWEST)}")
            continue
        family, number = m.group(1), tuple(int(x) for x in m.group(2).split("."))
        if number > NEWEST[family]:
            newest = ".".join(map(str, NEWEST[family]))
            users = sorted(s for s, _ in undefined_symbols(path) if s.endswith(f"@{name}"))
            problems.append(f"{library}: {name} > {family}_{newest} (symbols of that version: {', '.join(users)})")
    problems += [f"{name} has no version and is not weak ({binding})"
                 for name, binding in undefined_symbols(path) if "@" not in name and binding != "WEAK"]
    return problems


def packaged_library(model):
    return pathlib.Path(model.unzipdir) / "binaries" / "linux64" / "GrindingContact.so"


@pytest.fixture(scope="module")
def native():
    """The native build's library (cargo build --release, linked by the system's cc)."""
    path = target_dir() / "release" / "libGrindingContact.so"
    if not path.is_file():
        pytest.fail(f"{path} not found: scripts/test-fmu builds the workspace first")
    return path


def test_packaged_library_needs_nothing_newer_than_glibc_2_17(model):
    path = packaged_library(model)
    assert portability_problems(path) == []
    # What it does need, so that a change shows: glibc's libraries only (zig links its own
    # unwinder, so no libgcc_s), GLIBC_2.17 the newest version.
    assert set(needed_libraries(path)) <= {"libc.so.6", "libm.so.6", "libdl.so.2", "libpthread.so.0",
                                           "librt.so.1", "ld-linux-x86-64.so.2"}
    assert max(tuple(map(int, VERSION.match(n).group(2).split("."))) for _, n in version_needs(path)) == (2, 17)


def test_the_check_rejects_the_native_build_linked_against_this_glibc(native):
    # This machine's glibc is newer than 2.17 (Debian 12: 2.36): the native library asks for
    # hypot@GLIBC_2.35 and pthread_*@GLIBC_2.34 and needs libgcc_s's unwinder.
    problems = portability_problems(native)
    assert any("GLIBC_2.3" in p and "hypot" in p for p in problems), problems


def test_the_portable_library_computes_the_native_librarys_outputs_bit_for_bit(model, reference, native, tmp_path):
    # The extracted FMU with the native library in place of the packaged one, stepped through
    # the reference run (A46I8V-M-10 at the start, one step to A46I8V-M-20).
    unzipped = tmp_path / "native"
    shutil.copytree(model.unzipdir, unzipped)
    library = unzipped / "binaries" / "linux64" / "GrindingContact.so"
    shutil.copyfile(native, library)
    other = Model(model.path, unzipdir=str(unzipped))
    slave = other.new("native")
    # Neither library has a DT_SONAME, so the loader maps this one beside the packaged one
    # instead of handing back the packaged one.
    with open(f"/proc/{os.getpid()}/maps") as maps:
        assert str(library) in maps.read()
    # Its own, empty cache: the native library packs and factors the wheel itself instead of
    # reading what the packaged one wrote.
    got_all = m10_then_m20(other, slave, dict(TEST_PARAMETERS, packingCache=str(tmp_path / "cache")))
    for name in ("M10", "M20"):
        got, expected = got_all[name], reference[name]
        assert set(got) == set(expected)
        differing = {k: (got[k], expected[k]) for k in expected
                     if got[k] != expected[k] or type(got[k]) is not type(expected[k])}
        assert differing == {}, name
