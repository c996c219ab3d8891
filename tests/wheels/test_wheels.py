"""The Python package's wheels for Windows and macOS (python/build-wheel, docs/python.md).

Both are cross-built here with the toolchains of fmu/build-platforms; neither platform's
Python runs on this machine (none installs from Debian or PyPI), so what is verified of each
is what makes `import ftc` work there:

- the wheel's tags (one abi3 wheel for every CPython from 3.9) and the FMU archives
  inside, the very files of target/fmu (every platform's binary);
- the extension module imports from Python nothing outside the stable ABI of 3.9 (each
  symbol is declared by the headers of this machine's CPython under `Py_LIMITED_API =
  0x03090000`; they guard most, not all, of the API by the version that added it) and
  exports `PyInit__ftc`;
- Windows: it imports only system DLLs and `python3.dll`, and Windows' loader (wine)
  loads it, resolving every import (a `python3.dll` of stubs stands in for Python's), runs
  its initialisation and finds `PyInit__ftc`;
- macOS: it loads only system libraries (libSystem, CoreFoundation, libiconv), asks for the
  oldest macOS of its architecture (11.0 arm64, 10.12 x86_64), and every symbol it needs is
  Python's (left to the interpreter that loads it) or one those libraries export (in the
  link stubs it was linked against).

Skipped when the wheels are not built (`FTC_WHEEL_TARGET=... python/build-wheel`), unless
FTC_REQUIRE_PLATFORMS=1: then a missing wheel fails."""

import os
import pathlib
import re
import shutil
import subprocess
import sysconfig
import zipfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
REQUIRED = os.environ.get("FTC_REQUIRE_PLATFORMS") == "1"
#: What a Windows extension may import besides python3.dll: the system's DLLs (as the FMUs'
#: binaries, tests/fmu/test_platforms.py).
WINDOWS_SYSTEM_DLLS = {"kernel32.dll", "ntdll.dll", "bcryptprimitives.dll", "advapi32.dll", "userenv.dll", "ws2_32.dll", "msvcrt.dll", "api-ms-win-core-synch-l1-2-0.dll"}
#: The wheels: platform tag and the extension module's path inside.
WHEELS = {
    "win_amd64": "ftc/_ftc.pyd",
    "macosx_11_0_arm64": "ftc/_ftc.abi3.so",
    "macosx_10_12_x86_64": "ftc/_ftc.abi3.so",
}
#: What a macOS extension may load, with the link stub (in the SDK python/build-wheel lays
#: out) that lists what it exports: the system library, CoreFoundation (chrono's local time
#: zone) and libiconv (which the `libc` crate links).
MACOS_LIBRARIES = {
    "/usr/lib/libSystem.B.dylib": "usr/lib/libSystem.tbd",
    "/System/Library/Frameworks/CoreFoundation.framework/Versions/A/CoreFoundation": "System/Library/Frameworks/CoreFoundation.framework/CoreFoundation.tbd",
    "/usr/lib/libiconv.2.dylib": "usr/lib/libiconv.tbd",
}
#: The binaries' folders of the FMU archives (docs/fmus.md, Platforms).
FMI2_PLATFORMS = {"linux64", "win64", "darwin64"}
FMI3_PLATFORMS = {"x86_64-linux", "aarch64-linux", "x86_64-windows", "aarch64-darwin", "x86_64-darwin"}
LLVM = {tool: shutil.which(tool) or shutil.which(f"{tool}-22") for tool in ("llvm-nm", "llvm-objdump")}


def wheel_path(tag):
    found = sorted((ROOT / "target" / "wheels").glob(f"ftc-*-cp39-abi3-{tag}.whl"))
    if not found:
        message = f"no {tag} wheel in target/wheels (FTC_WHEEL_TARGET=... python/build-wheel)"
        if REQUIRED:
            pytest.fail(message)
        pytest.skip(message)
    return found[-1]


@pytest.fixture(params=sorted(WHEELS))
def wheel(request):
    return request.param, wheel_path(request.param)


def extension(tag, wheel, out):
    """The extension module of `wheel`, extracted into `out`."""
    with zipfile.ZipFile(wheel) as archive:
        path = out / pathlib.Path(WHEELS[tag]).name
        path.write_bytes(archive.read(WHEELS[tag]))
    return path


def test_the_wheel_is_abi3_with_every_fmu_archive_inside(wheel):
    tag, path = wheel
    with zipfile.ZipFile(path) as archive:
        names = archive.namelist()
        metadata = next(n for n in names if n.endswith(".dist-info/WHEEL"))
        assert f"Tag: cp39-abi3-{tag}" in archive.read(metadata).decode()
        assert WHEELS[tag] in names
        shipped = {n: archive.read(n) for n in names if n.startswith("ftc/fmus/") and n.endswith((".fmu", ".ssp"))}
    built = {f"ftc/fmus/fmi2/{p.name}": p for p in (ROOT / "target" / "fmu").glob("*.fmu")}
    built |= {f"ftc/fmus/fmi3/{p.name}": p for p in (ROOT / "target" / "fmu" / "fmi3").glob("*.fmu")}
    assert sorted(shipped) == sorted(built)
    for name, data in shipped.items():
        assert data == built[name].read_bytes(), f"{name} is not target/fmu's"
        with zipfile.ZipFile(built[name]) as fmu:
            folders = {n.split("/")[1] for n in fmu.namelist() if n.startswith("binaries/") and not n.endswith("/")}
        assert folders == (FMI3_PLATFORMS if "/fmi3/" in name else FMI2_PLATFORMS), f"{name}: {sorted(folders)}"


def limited_api_missing(symbols, tmp_path):
    """The names among `symbols` that CPython's headers do not declare under the stable ABI of 3.9."""
    include = sysconfig.get_paths()["include"]
    if not (pathlib.Path(include) / "Python.h").exists():
        pytest.fail(f"no Python.h in {include}: the stable ABI cannot be checked")
    missing = []
    for name in sorted(symbols):
        source = tmp_path / "symbol.c"
        source.write_text(f"#define Py_LIMITED_API 0x03090000\n#include <Python.h>\nvoid *ftc_reference = (void *)&{name};\n")
        compiled = subprocess.run(["gcc", "-fsyntax-only", "-Werror", f"-I{include}", str(source)], capture_output=True, text=True)
        if compiled.returncode != 0:
            missing.append(name)
    return missing


def windows_tables(module):
    """({DLL (lower case): [symbols]}, {exported names}) of a PE file: objdump's import and
    export tables."""
    dump = subprocess.run(["x86_64-w64-mingw32-objdump", "-p", str(module)], capture_output=True, text=True, check=True).stdout
    import_tables = dump.split("The Import Tables", 1)[-1].split("The Export Tables", 1)[0]
    imports, dll = {}, None
    for line in import_tables.splitlines():
        if m := re.match(r"\s*DLL Name: (\S+)", line):
            dll = m.group(1).lower()
            imports[dll] = []
        elif dll and (m := re.match(r"\s+[0-9a-f]+\s+\d+\s+([A-Za-z_][A-Za-z0-9_]*)$", line)):
            imports[dll].append(m.group(1))
    export_names = dump.split("[Ordinal/Name Pointer] Table", 1)[1] if "[Ordinal/Name Pointer] Table" in dump else ""
    return imports, set(re.findall(r"\]\s+(\S+)", export_names))


def test_windows_imports_only_the_system_and_the_stable_abi_and_loads(tmp_path):
    for tool in ("x86_64-w64-mingw32-gcc", "x86_64-w64-mingw32-objdump", "wine", "gcc"):
        if shutil.which(tool) is None:
            pytest.fail(f"{tool} is missing (tests/run-all installs gcc-mingw-w64-x86-64 and wine64)")
    module = extension("win_amd64", wheel_path("win_amd64"), tmp_path)
    imports, exports = windows_tables(module)
    assert set(imports) - {"python3.dll"} <= WINDOWS_SYSTEM_DLLS, sorted(imports)
    python = imports.get("python3.dll", [])
    assert len(python) > 50, f"python3.dll imports: {python}"
    assert limited_api_missing(python, tmp_path) == []
    assert "PyInit__ftc" in exports

    # Windows' loader: a python3.dll of stubs with the imported names, and a program that
    # loads the module and looks its entry point up; beside them the ProcessPrng that wine
    # 8.0 lacks (tests/fmu/platform/processprng.c, as for the FMUs' binary).
    shim = ROOT / "tests" / "fmu" / "platform" / "processprng.c"
    subprocess.run(["x86_64-w64-mingw32-gcc", "-O2", "-shared", "-o", str(tmp_path / "bcryptprimitives.dll"), str(shim), "-ladvapi32"], check=True)
    stubs = tmp_path / "python3.c"
    stubs.write_text("".join(f"__declspec(dllexport) void {name}(void) {{}}\n" for name in python))
    subprocess.run(["x86_64-w64-mingw32-gcc", "-shared", "-o", str(tmp_path / "python3.dll"), str(stubs)], check=True)
    loader = tmp_path / "load.c"
    loader.write_text(
        "#include <windows.h>\n#include <stdio.h>\n"
        "int main(void) {\n"
        '  HMODULE m = LoadLibraryA("_ftc.pyd");\n'
        '  if (!m) { printf("LoadLibrary failed: %lu\\n", GetLastError()); return 1; }\n'
        '  printf("%s\\n", GetProcAddress(m, "PyInit__ftc") ? "PyInit__ftc found" : "no PyInit__ftc");\n'
        "  return 0;\n}\n"
    )
    subprocess.run(["x86_64-w64-mingw32-gcc", "-o", str(tmp_path / "load.exe"), str(loader)], check=True)
    env = dict(os.environ, WINEPREFIX=str(tmp_path / "wineprefix"), WINEDEBUG="-all", WINEDLLOVERRIDES="mscoree=;mshtml=;bcryptprimitives=n,b")
    subprocess.run(["wineboot", "--init"], env=env, check=True, capture_output=True, timeout=300)
    ran = subprocess.run(["wine", "load.exe"], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert (ran.returncode, ran.stdout.strip()) == (0, "PyInit__ftc found"), ran.stderr[-2000:]


@pytest.mark.parametrize("tag,arch,minimum", [("macosx_11_0_arm64", "arm64", "11.0"), ("macosx_10_12_x86_64", "x86_64", "10.12")], ids=["arm64", "x86_64"])
def test_macos_needs_only_the_system_and_the_stable_abi(tag, arch, minimum, tmp_path):
    if None in LLVM.values():
        pytest.fail("llvm-nm and llvm-objdump are missing (fmu/build-platforms installs llvm-22)")
    module = extension(tag, wheel_path(tag), tmp_path)
    headers = subprocess.run([LLVM["llvm-objdump"], "--macho", "--private-headers", "--dylibs-used", str(module)], capture_output=True, text=True, check=True).stdout
    dylibs = {line.split()[0] for line in headers.splitlines() if line.startswith("\t/")}
    assert "/usr/lib/libSystem.B.dylib" in dylibs and dylibs <= set(MACOS_LIBRARIES), dylibs
    # LC_BUILD_VERSION's `minos`, or before macOS 10.14 LC_VERSION_MIN_MACOSX's `version`.
    assert re.search(rf"(minos|cmd LC_VERSION_MIN_MACOSX\n\s+cmdsize \d+\n\s+version) {re.escape(minimum)}\b", headers), f"not macOS {minimum}"
    assert re.search(r"MH_MAGIC_64\s+(\S+)", headers).group(1) == arch.upper(), "not the wheel's architecture"
    defined = subprocess.run([LLVM["llvm-nm"], "--defined-only", "--extern-only", str(module)], capture_output=True, text=True, check=True).stdout
    assert re.search(r"\b_PyInit__ftc$", defined, re.M), "PyInit__ftc is not exported"
    undefined = subprocess.run([LLVM["llvm-nm"], "--undefined-only", str(module)], capture_output=True, text=True, check=True).stdout.split()
    names = [u[1:] for u in undefined if u.startswith("_")]
    python = [n for n in names if n.startswith(("Py", "_Py"))]
    system = set(n for n in names if n not in python)
    assert len(python) > 50, python
    assert limited_api_missing(python, tmp_path) == []
    sdk = ROOT / "target" / "cross-python" / "MacOSX.sdk"
    exported = set()
    for stub in MACOS_LIBRARIES.values():
        exported |= set(re.findall(r"'?_([A-Za-z0-9_$.]+)'?", (sdk / stub).read_text()))
    assert sorted(system - exported) == [], "symbols no system library exports"
