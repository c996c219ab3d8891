"""The binaries of every platform in the archives (fmu/build-platforms, `docs/reference.md`).

For every binary of every archive: the folder and file name of its platform, at most
1 MB, no debug information, exactly the FMI functions exported, no path of the build
machine inside; for Windows, only system DLLs imported; for macOS, the deployment target
and a relative install name, and only the system library loaded. The macOS binaries
cannot run here: those checks are what is verified of them. The Windows binaries run
under wine: one C master (tests/fmu/platform/master.c), built with gcc for Linux and with
mingw for Windows, flies the paper's closed loop with the Linux and with the Windows
library (Co-Simulation and Model Exchange, FMI 2.0 and 3.0, 60 s at 1 ms) and the two
recordings must be equal byte for byte; so must the statuses of a misuse sequence.

These are checks of the release archives that fmu/build-platforms writes: the module is
skipped when the archives hold no Windows binary (written by the everyday `cargo run
--release -p ftc-fmu`, Linux only, whose library keeps the build's paths in panic
locations), unless FTC_REQUIRE_PLATFORMS=1: then a missing platform fails."""

import os
import pathlib
import re
import shutil
import subprocess
import zipfile

import pytest
from fmpy import read_model_description

ROOT = pathlib.Path(__file__).resolve().parents[2]
SOURCES = pathlib.Path(__file__).resolve().parent / "platform"
REQUIRED = os.environ.get("FTC_REQUIRE_PLATFORMS") == "1"
FMUS = ["UavPlant", "FtcController"]

#: FMI 3.0 platform tuple: (FMI 2.0 folder, file extension, Mach-O architecture).
PLATFORMS = {
    "x86_64-linux": ("linux64", "so", None),
    "x86_64-windows": ("win64", "dll", None),
    "aarch64-darwin": ("darwin64", "dylib", "arm64"),
    "x86_64-darwin": ("darwin64", "dylib", "x86_64"),
}
#: The oldest macOS each architecture's binary may ask for.
DEPLOYMENT_TARGET = {"arm64": "11.0", "x86_64": "10.12"}
#: What a Windows binary may import: the system's own DLLs (and the API set of
#: WaitOnAddress, which Rust's std uses for its locks, Windows 8 and later).
WINDOWS_SYSTEM_DLLS = {"kernel32.dll", "ntdll.dll", "bcryptprimitives.dll", "advapi32.dll", "userenv.dll", "ws2_32.dll", "msvcrt.dll", "api-ms-win-core-synch-l1-2-0.dll"}

#: LLVM's tools: Debian's llvm, or llvm-22 (which fmu/build-platforms's rustc-web brings).
LLVM = {tool: shutil.which(tool) or shutil.which(f"{tool}-22") for tool in ("llvm-nm", "llvm-readobj", "llvm-objdump")}


def llvm(tool, *args):
    if LLVM[tool] is None:
        pytest.fail(f"{tool} is missing (Debian package llvm-22; fmu/build-platforms installs it)")
    return subprocess.run([LLVM[tool], *args], check=True, capture_output=True, text=True).stdout


def archive_path(fmu_dir, version, name):
    return fmu_dir / ("" if version == 2 else "fmi3") / f"{name}.fmu"


def entry(version, platform, name):
    fmi2, extension, _ = PLATFORMS[platform]
    return f"binaries/{fmi2 if version == 2 else platform}/{name}.{extension}"


@pytest.fixture(scope="module", autouse=True)
def release_archives(fmu_dir):
    with zipfile.ZipFile(archive_path(fmu_dir, 3, "FtcController")) as z:
        if entry(3, "x86_64-windows", "FtcController") not in z.namelist() and not REQUIRED:
            pytest.skip("not the archives of fmu/build-platforms (no Windows binary)")


@pytest.fixture(scope="session")
def binaries(fmu_dir, tmp_path_factory):
    """FMI 3.0 platform -> the controller's binary from the FMI 3.0 archive, extracted;
    a platform the archives lack is skipped (or fails with FTC_REQUIRE_PLATFORMS=1)."""
    out = tmp_path_factory.mktemp("binaries")
    found = {}
    with zipfile.ZipFile(archive_path(fmu_dir, 3, "FtcController")) as z:
        names = set(z.namelist())
        for platform in PLATFORMS:
            name = entry(3, platform, "FtcController")
            if name in names:
                found[platform] = out / platform / pathlib.PurePosixPath(name).name
                found[platform].parent.mkdir()
                found[platform].write_bytes(z.read(name))
    return found


def binary(binaries, platform):
    if platform not in binaries:
        message = f"the archives hold no {platform} binary: build them with fmu/build-platforms"
        if REQUIRED:
            pytest.fail(message)
        pytest.skip(message)
    return binaries[platform]


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name", FMUS)
def test_every_archive_holds_the_same_library_for_every_platform(fmu_dir, binaries, version, name):
    with zipfile.ZipFile(archive_path(fmu_dir, version, name)) as z:
        held = {n for n in z.namelist() if n.startswith("binaries/")}
        for platform in PLATFORMS:
            path = binary(binaries, platform)
            assert entry(version, platform, name) in held, sorted(held)
            contents = z.read(entry(version, platform, name))
            if version == 3 or PLATFORMS[platform][2] is None:
                assert contents == path.read_bytes(), f"{name} {platform}"
            else:
                assert path.read_bytes() in contents, "the universal darwin64 binary holds each macOS build"
        assert held == {entry(version, p, name) for p in PLATFORMS}, "nothing else under binaries/"


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name", FMUS)
def test_every_binary_at_most_one_megabyte(fmu_dir, binaries, version, name):
    """Every binary of every archive, FMI 2.0's universal darwin64 file (both macOS builds
    in one) included; fmu/build-platforms links them with fat LTO (docs/fmus.md, "Platforms")."""
    for platform in PLATFORMS:
        binary(binaries, platform)
    with zipfile.ZipFile(archive_path(fmu_dir, version, name)) as z:
        sizes = {i.filename: i.file_size for i in z.infolist() if i.filename.startswith("binaries/")}
    assert len(sizes) == (3 if version == 2 else 4), sizes
    assert all(size <= 1_000_000 for size in sizes.values()), sizes


@pytest.mark.parametrize("platform", PLATFORMS)
def test_no_debug_information(binaries, platform):
    path = binary(binaries, platform)
    sections = llvm("llvm-objdump", "--section-headers", str(path))
    assert not re.search(r"\.debug_|__debug_|__DWARF|\.stab", sections), sections
    if PLATFORMS[platform][2]:
        # ld64 keeps debug information out of the binary but points to the objects
        # (N_OSO stabs) when they had any: none may be left.
        assert " OSO " not in llvm("llvm-nm", "--debug-syms", str(path))


def exported(path, platform):
    if platform.endswith("windows"):
        text = llvm("llvm-readobj", "--coff-exports", str(path))
        return set(re.findall(r"^\s*Name: (\S+)$", text, re.M))
    if platform.endswith("darwin"):
        text = llvm("llvm-nm", "--extern-only", "--defined-only", "--format=just-symbols", str(path))
        return {s.removeprefix("_") for s in text.split()}
    return set(llvm("llvm-nm", "--dynamic", "--extern-only", "--defined-only", "--format=just-symbols", str(path)).split())


@pytest.mark.parametrize("platform", PLATFORMS)
def test_exports_exactly_the_fmi_functions(binaries, platform):
    names = exported(binary(binaries, platform), platform)
    assert all(re.fullmatch(r"fmi[23][A-Z][A-Za-z0-9]+", n) for n in names), sorted(n for n in names if not n.startswith("fmi"))
    # FMI 2.0: 44 functions (ME and CS); FMI 3.0: 75.
    assert (sum(n.startswith("fmi2") for n in names), sum(n.startswith("fmi3") for n in names)) == (44, 75)
    if "x86_64-linux" in binaries:
        assert names == exported(binaries["x86_64-linux"], "x86_64-linux")


@pytest.mark.parametrize("platform", PLATFORMS)
def test_no_path_of_the_build_machine_inside(binaries, platform):
    data = binary(binaries, platform).read_bytes()
    home = pathlib.Path.home()
    cargo_home = pathlib.Path(os.environ.get("CARGO_HOME", home / ".cargo"))
    for path in {ROOT, ROOT / "target", home, cargo_home, pathlib.Path("/tmp"), pathlib.Path("/home")}:
        assert f"{path}/".encode() not in data, path
    assert b"registry/src/" not in data and b"/target/" not in data


def test_windows_imports_only_system_dlls(binaries):
    text = llvm("llvm-readobj", "--coff-imports", str(binary(binaries, "x86_64-windows")))
    dlls = {d.lower() for d in re.findall(r"^\s*Name: (\S+\.dll)$", text, re.M | re.I)}
    assert dlls and dlls <= WINDOWS_SYSTEM_DLLS, sorted(dlls - WINDOWS_SYSTEM_DLLS)


@pytest.mark.parametrize("platform", ["aarch64-darwin", "x86_64-darwin"])
def test_macos_deployment_target_install_name_and_system_library_only(binaries, platform):
    arch = PLATFORMS[platform][2]
    headers = llvm("llvm-objdump", "--macho", "--private-headers", str(binary(binaries, platform)))
    commands = [c for c in re.split(r"\nLoad command \d+\n", headers)[1:]]
    cmd = lambda c: re.search(r"^\s*cmd (\S+)", c, re.M).group(1)
    versions = [re.search(r"^\s*(?:minos|version) (\S+)", c, re.M).group(1) for c in commands if cmd(c) in ("LC_BUILD_VERSION", "LC_VERSION_MIN_MACOSX")]
    assert versions == [DEPLOYMENT_TARGET[arch]], headers
    (own,) = [re.search(r"^\s*name (\S+)", c, re.M).group(1) for c in commands if cmd(c) == "LC_ID_DYLIB"]
    assert own.startswith("@rpath/") or "/" not in own, own
    loaded = [re.search(r"^\s*name (\S+)", c, re.M).group(1) for c in commands if cmd(c) == "LC_LOAD_DYLIB"]
    assert loaded and all(p.startswith("/usr/lib/") for p in loaded), loaded
    header = llvm("llvm-objdump", "--macho", "--private-header", str(binary(binaries, platform)))
    assert re.search(rf"MH_MAGIC_64\s+{'ARM64' if arch == 'arm64' else 'X86_64'}\s", header), header


# ---- the Windows binary under wine, against the Linux binary, through one C master ----


@pytest.fixture(scope="session")
def masters(tmp_path_factory):
    """(Linux master, Windows master folder with master.exe and the ProcessPrng shim)."""
    for tool in ("gcc", "x86_64-w64-mingw32-gcc", "wine"):
        if shutil.which(tool) is None:
            pytest.fail(f"{tool} is missing (tests/run-all installs gcc, gcc-mingw-w64-x86-64 and wine64)")
    out = tmp_path_factory.mktemp("masters")
    flags = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror"]
    subprocess.run(["gcc", *flags, "-o", str(out / "master"), str(SOURCES / "master.c"), "-ldl"], check=True)
    windows = out / "windows"
    windows.mkdir()
    subprocess.run(["x86_64-w64-mingw32-gcc", *flags, "-o", str(windows / "master.exe"), str(SOURCES / "master.c")], check=True)
    subprocess.run(["x86_64-w64-mingw32-gcc", "-O2", "-Wall", "-Werror", "-shared", "-o", str(windows / "bcryptprimitives.dll"), str(SOURCES / "processprng.c"), "-ladvapi32"], check=True)
    return out / "master", windows


@pytest.fixture(scope="session")
def wine_env(tmp_path_factory):
    env = dict(os.environ)
    env.update(
        WINEPREFIX=str(tmp_path_factory.mktemp("wineprefix")),
        WINEDEBUG="-all",
        # No Mono or Gecko download dialogs; the shim beside the master before wine's own DLL.
        WINEDLLOVERRIDES="mscoree=;mshtml=;bcryptprimitives=n,b",
    )
    subprocess.run(["wineboot", "--init"], env=env, check=True, capture_output=True, timeout=300)
    return env


def value_references(fmu_dir):
    vrs = []
    for name, names in (("UavPlant", ["V", "gamma", "chi", "T", "n", "mu"]), ("FtcController", ["V", "gamma", "chi", "T", "n", "mu"])):
        md = read_model_description(str(fmu_dir / f"{name}.fmu"))
        by_name = {v.name: v.valueReference for v in md.modelVariables}
        vrs += [str(by_name[n]) for n in names]
    tokens = [read_model_description(str(fmu_dir / f"{name}.fmu")).guid for name in FMUS]
    return tokens, vrs


def fly(command, library, mode, fmu_dir, out, env=None):
    tokens, vrs = value_references(fmu_dir)
    run = subprocess.run([*command, mode, str(library), *tokens, *vrs, str(out)], env=env, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    return out.read_bytes()


@pytest.fixture(scope="session")
def windows_library(binaries, masters):
    """The Windows binary beside master.exe (found by LoadLibrary next to the program)."""
    dll = masters[1] / "ftc_fmu.dll"
    shutil.copyfile(binary(binaries, "x86_64-windows"), dll)
    return dll


@pytest.mark.parametrize("mode", ["cs2", "cs3", "me2", "me3"])
def test_windows_closed_loop_equals_linux_bit_for_bit(fmu_dir, binaries, masters, wine_env, windows_library, tmp_path, mode):
    linux = fly([str(masters[0])], binary(binaries, "x86_64-linux"), mode, fmu_dir, tmp_path / "linux.bin")
    windows = fly(["wine", str(masters[1] / "master.exe")], "ftc_fmu.dll", mode, fmu_dir, tmp_path / "windows.bin", env=wine_env | {"WINEPATH": str(masters[1])})
    assert len(linux) == 60_001 * 7 * 8, len(linux)
    first_difference = next((i // 8 for i in range(0, len(linux), 8) if linux[i : i + 8] != windows[i : i + 8]), None)
    assert linux == windows, f"the recordings part at double {first_difference} (grid point {first_difference // 7 if first_difference is not None else None})"


@pytest.mark.parametrize("mode", ["misuse2", "misuse3"])
def test_windows_misuse_statuses_equal_linux(fmu_dir, binaries, masters, wine_env, windows_library, tmp_path, mode):
    import struct

    linux = fly([str(masters[0])], binary(binaries, "x86_64-linux"), mode, fmu_dir, tmp_path / "linux.bin")
    windows = fly(["wine", str(masters[1] / "master.exe")], "ftc_fmu.dll", mode, fmu_dir, tmp_path / "windows.bin", env=wine_env | {"WINEPATH": str(masters[1])})
    statuses = struct.unpack(f"<{len(linux) // 8}d", linux)
    # master.c's sequence: a wrong instantiation token (no instance: -1); six wrong calls
    # (a step before initialization, an unknown value reference, outputs set, a negative
    # step, a step from the wrong time; FMI 2.0: a second EnterInitializationMode, FMI 3.0:
    # too few values): Error (3); a NaN input: Discard (2); the
    # step and Terminate that follow are right: OK (0); a step after Terminate and a
    # Co-Simulation call on a Model Exchange instance: Error.
    assert statuses == (-1.0, *[3.0] * 6, 2.0, 0.0, 0.0, 3.0, 3.0), statuses
    assert windows == linux, (statuses, struct.unpack(f"<{len(windows) // 8}d", windows))
