"""The binaries of every platform in the archives (fmu/build-platforms, docs/fmus.md Platforms).

For every binary of every archive: the folder and file name of its platform, at most
1 MB, no debug information, exactly the FMI functions exported, no path of the build
machine inside; for Linux, no glibc symbol version above 2.17; for Windows, only system
DLLs imported and no time stamp; for macOS, the deployment target and a relative install
name, only the system library loaded, and on arm64 an ad-hoc code signature whose hash of
every page matches. The macOS binaries cannot run here: those checks are what is verified
of them. The others run through one C master (tests/fmu/platform/master.c) that flies the
paper's closed loop (Co-Simulation and Model Exchange, FMI 2.0 and 3.0, 60 s at 1 ms) and a
misuse sequence: the Windows binary under wine, the x86_64 Linux binary under Debian 11's
glibc 2.31, the aarch64 Linux binary under qemu-user (with Debian 12's and with Debian 11's
glibc), each recording equal byte for byte to the x86_64 Linux binary's on the build machine.

These are checks of the release archives that fmu/build-platforms writes: the module is
skipped when the archives hold no Windows binary (written by the everyday `cargo run
--release -p ftc-fmu`, Linux only, whose library keeps the build's paths in panic
locations), unless FTC_REQUIRE_PLATFORMS=1: then a missing platform fails."""

import hashlib
import os
import pathlib
import re
import shutil
import struct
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
    # No FMI 2.0 folder: fmpy and the Reference-FMUs look for an aarch64 Linux binary of an
    # FMI 2.0 archive in `linux64`, the x86_64 one's (docs/fmus.md, Platforms).
    "aarch64-linux": (None, "so", None),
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
LLVM = {tool: shutil.which(tool) or shutil.which(f"{tool}-22") for tool in ("llvm-nm", "llvm-readobj", "llvm-objdump", "llvm-readelf")}
#: The oldest glibc every Linux binary loads on: fmu/build-platforms links them against its
#: symbol versions (fmu/zig-cc).
GLIBC_FLOOR = (2, 17)
#: The libraries a Linux binary may need: glibc's own.
GLIBC_LIBRARIES = {"libc.so.6", "libm.so.6", "libdl.so.2", "libpthread.so.0", "ld-linux-x86-64.so.2", "ld-linux-aarch64.so.1"}
#: The ziglang wheel fmu/build-platforms installs (fmu/cross-requirements.txt): zig cc builds
#: the masters that run under an older glibc and under qemu, for the same glibc floor.
ZIG_PYTHON = ROOT / "target" / "cross" / "tools" / "bin" / "python"
#: Debian 11's C library per Debian architecture, unpacked by platform/debian11-libc6 (glibc 2.31).
DEBIAN11 = ROOT / "target" / "debian11-libc6"
#: Debian's aarch64 C library (libc6-arm64-cross), which qemu-aarch64 takes as the sysroot.
ARM64_SYSROOT = pathlib.Path("/usr/aarch64-linux-gnu")


def llvm(tool, *args):
    if LLVM[tool] is None:
        pytest.fail(f"{tool} is missing (Debian package llvm-22; fmu/build-platforms installs it)")
    return subprocess.run([LLVM[tool], *args], check=True, capture_output=True, text=True).stdout


def archive_path(fmu_dir, version, name):
    return fmu_dir / ("" if version == 2 else "fmi3") / f"{name}.fmu"


def entry(version, platform, name):
    """The platform's binary in an archive of `version`; None where FMI 2.0 has no folder."""
    fmi2, extension, _ = PLATFORMS[platform]
    folder = fmi2 if version == 2 else platform
    return folder and f"binaries/{folder}/{name}.{extension}"


def entries(version, name):
    return {e for p in PLATFORMS if (e := entry(version, p, name))}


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
            if entry(version, platform, name) is None:
                continue
            assert entry(version, platform, name) in held, sorted(held)
            contents = z.read(entry(version, platform, name))
            if version == 3 or PLATFORMS[platform][2] is None:
                assert contents == path.read_bytes(), f"{name} {platform}"
            else:
                assert path.read_bytes() in contents, "the universal darwin64 binary holds each macOS build"
        assert held == entries(version, name), "nothing else under binaries/"


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name", FMUS)
def test_every_binary_at_most_one_megabyte(fmu_dir, binaries, version, name):
    """Every binary of every archive, FMI 2.0's universal darwin64 file (both macOS builds
    in one) included; fmu/build-platforms links them with fat LTO (README: platforms)."""
    for platform in PLATFORMS:
        binary(binaries, platform)
    with zipfile.ZipFile(archive_path(fmu_dir, version, name)) as z:
        sizes = {i.filename: i.file_size for i in z.infolist() if i.filename.startswith("binaries/")}
    assert len(sizes) == len(entries(version, name)) == (3 if version == 2 else 5), sizes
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


def glibc_version(name):
    return tuple(int(part) for part in name.removeprefix("GLIBC_").split("."))


@pytest.mark.parametrize("platform", [p for p in PLATFORMS if p.endswith("-linux")])
def test_linux_binary_asks_for_no_glibc_above_the_floor(binaries, platform):
    """Every version the binary needs (its .gnu.version_r) and every versioned symbol it
    imports is at most GLIBC_2.17; it needs no library but glibc's (no libgcc_s: zig links
    LLVM's libunwind in, its symbols local)."""
    path = str(binary(binaries, platform))
    needs = llvm("llvm-readelf", "--version-info", path).split("Version needs section", 1)[1]
    versions = set(re.findall(r"Name: (GLIBC_[\d.]+)", needs))
    assert versions and all(glibc_version(v) <= GLIBC_FLOOR for v in versions), sorted(versions, key=glibc_version)
    symbols = re.findall(r"\sUND (\S+)@(\S+)", llvm("llvm-readelf", "--dyn-syms", "--wide", path))
    above = sorted(f"{s}@{v}" for s, v in symbols if not v.startswith("GLIBC_") or glibc_version(v) > GLIBC_FLOOR)
    assert symbols and not above, above
    needed = set(re.findall(r"\(NEEDED\)\s+Shared library: \[(\S+)\]", llvm("llvm-readelf", "--dynamic", path)))
    assert needed and needed <= GLIBC_LIBRARIES, sorted(needed - GLIBC_LIBRARIES)


def test_windows_imports_only_system_dlls(binaries):
    text = llvm("llvm-readobj", "--coff-imports", str(binary(binaries, "x86_64-windows")))
    dlls = {d.lower() for d in re.findall(r"^\s*Name: (\S+\.dll)$", text, re.M | re.I)}
    assert dlls and dlls <= WINDOWS_SYSTEM_DLLS, sorted(dlls - WINDOWS_SYSTEM_DLLS)


def pe_time_stamps(dll):
    """The PE file's time stamps: the COFF header's, the export directory's, and the debug
    directory's size (its entries carry time stamps too)."""
    (pe,) = struct.unpack_from("<I", dll, 0x3C)
    assert dll[pe : pe + 4] == b"PE\0\0"
    _, sections, header_stamp, _, _, optional_size, _ = struct.unpack_from("<HHIIIHH", dll, pe + 4)
    optional = pe + 24
    assert struct.unpack_from("<H", dll, optional)[0] == 0x20B, "PE32+"
    (export_rva, _), (_, debug_size) = (struct.unpack_from("<II", dll, optional + 112 + 8 * i) for i in (0, 6))
    for i in range(sections):
        _, address, raw_size, raw_offset = struct.unpack_from("<IIII", dll, optional + optional_size + 40 * i + 8)
        if address <= export_rva < address + raw_size:
            (export_stamp,) = struct.unpack_from("<I", dll, export_rva - address + raw_offset + 4)
    return header_stamp, export_stamp, debug_size


def test_windows_binary_carries_no_time_stamp(binaries):
    """GNU ld writes the time of the link into the PE header and the export directory unless
    told not to (fmu/build-platforms: --no-insert-timestamp): the same sources would give
    other bytes at every build."""
    assert pe_time_stamps(binary(binaries, "x86_64-windows").read_bytes()) == (0, 0, 0)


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


# ---- macOS arm64: the ad-hoc code signature, checked page by page ----

FAT_MAGIC, MH_MAGIC_64 = 0xCAFEBABE, 0xFEEDFACF
CPU_TYPE_ARM64 = 0x0100000C
LC_CODE_SIGNATURE = 0x1D
CSMAGIC_EMBEDDED_SIGNATURE, CSMAGIC_CODEDIRECTORY = 0xFADE0CC0, 0xFADE0C02
CS_HASHTYPE_SHA256, CS_ADHOC = 2, 0x2


def macho_slices(data):
    """[(CPU type, the Mach-O file)] of a thin or a universal ("fat") file."""
    if struct.unpack_from(">I", data)[0] == FAT_MAGIC:
        (count,) = struct.unpack_from(">I", data, 4)
        arches = [struct.unpack_from(">iiIII", data, 8 + 20 * i) for i in range(count)]
        return [(cpu, data[offset : offset + size]) for cpu, _, offset, size, _ in arches]
    assert struct.unpack_from("<I", data)[0] == MH_MAGIC_64
    return [(struct.unpack_from("<i", data, 4)[0], data)]


def verify_code_signature(macho):
    """Checks the embedded signature (LC_CODE_SIGNATURE) of one arm64 Mach-O the way the
    kernel does when it maps a page: the CodeDirectory's hash of every page of the file up
    to the signature (codeLimit) and of every special slot's blob. Answers the number of
    pages checked."""
    (ncmds,) = struct.unpack_from("<I", macho, 16)
    offset, signature = 32, None
    for _ in range(ncmds):
        cmd, size = struct.unpack_from("<II", macho, offset)
        if cmd == LC_CODE_SIGNATURE:
            signature = struct.unpack_from("<II", macho, offset + 8)
        offset += size
    assert signature, "no LC_CODE_SIGNATURE: macOS kills unsigned arm64 code"
    data_offset, data_size = signature
    blob = macho[data_offset : data_offset + data_size]
    magic, _, count = struct.unpack_from(">III", blob)
    assert magic == CSMAGIC_EMBEDDED_SIGNATURE, hex(magic)
    index = dict(struct.unpack_from(">II", blob, 12 + 8 * i) for i in range(count))
    cd = blob[index[0] :]
    magic, _, _, flags, hash_offset, _, n_special, n_code, code_limit, hash_size, hash_type, _, page_shift, _ = struct.unpack_from(">9I4BI", cd)
    assert magic == CSMAGIC_CODEDIRECTORY and flags & CS_ADHOC, (hex(magic), hex(flags))
    assert (hash_type, hash_size) == (CS_HASHTYPE_SHA256, 32), (hash_type, hash_size)
    page = 1 << page_shift
    assert code_limit == data_offset and n_code == -(-code_limit // page), (code_limit, data_offset, n_code, page)
    slot = lambda i: cd[hash_offset + i * hash_size : hash_offset + (i + 1) * hash_size]
    for i in range(n_code):
        assert slot(i) == hashlib.sha256(macho[i * page : min((i + 1) * page, code_limit)]).digest(), f"page {i} of {n_code} ({page} B)"
    for special in range(1, n_special + 1):
        if special in index:
            (blob_length,) = struct.unpack_from(">I", blob, index[special] + 4)
            expected = hashlib.sha256(blob[index[special] : index[special] + blob_length]).digest()
        else:
            expected = bytes(hash_size)
        assert slot(-special) == expected, f"special slot {special}"
    return n_code


@pytest.mark.parametrize("version", [2, 3])
def test_macos_arm64_code_signature_matches_every_page(fmu_dir, binaries, version):
    """After the linker's ad-hoc signature, llvm-strip (which re-signs) and the packager's
    merge into the universal darwin64 file, every arm64 slice's page hashes still match:
    the thin aarch64-darwin file (FMI 3.0) and the arm64 slice of darwin64 (FMI 2.0)."""
    binary(binaries, "aarch64-darwin")
    with zipfile.ZipFile(archive_path(fmu_dir, version, "FtcController")) as z:
        data = z.read(entry(version, "aarch64-darwin", "FtcController"))
    arm64 = [macho for cpu, macho in macho_slices(data) if cpu == CPU_TYPE_ARM64]
    assert len(arm64) == 1 and len(macho_slices(data)) == (2 if version == 2 else 1)
    assert verify_code_signature(arm64[0]) >= 100
    assert arm64[0] == binaries["aarch64-darwin"].read_bytes()


# ---- the Windows binary under wine, against the Linux binary, through one C master ----


#: How every build of master.c is compiled. Its Model Exchange RK4 is C arithmetic: no
#: contraction of a * b + c into one fused multiply-add, which C compilers do by default where
#: the machine has one (aarch64: the recordings then part at the fourth grid point).
MASTER_FLAGS = ["-std=c99", "-O2", "-ffp-contract=off", "-Wall", "-Wextra", "-Werror"]


@pytest.fixture(scope="session")
def masters(tmp_path_factory):
    """(Linux master, Windows master folder with master.exe and the ProcessPrng shim)."""
    for tool in ("gcc", "x86_64-w64-mingw32-gcc", "wine"):
        if shutil.which(tool) is None:
            pytest.fail(f"{tool} is missing (tests/run-all installs gcc, gcc-mingw-w64-x86-64 and wine64)")
    out = tmp_path_factory.mktemp("masters")
    flags = MASTER_FLAGS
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


#: The misuse sequence's statuses (master.c): a wrong instantiation token (no instance: -1);
#: six wrong calls (a step before initialization, an unknown value reference, outputs set, a
#: negative step, a step from the wrong time; FMI 2.0: a second EnterInitializationMode, FMI
#: 3.0: too few values): Error (3); a NaN input: Discard (2); the step and Terminate that
#: follow are right: OK (0); a step after Terminate and a Co-Simulation call on a Model
#: Exchange instance: Error.
MISUSE_STATUSES = (-1.0, *[3.0] * 6, 2.0, 0.0, 0.0, 3.0, 3.0)


def assert_same_closed_loop(reference, other):
    """Two recordings of master.c's 60 s at 1 ms, equal byte for byte."""
    assert len(reference) == 60_001 * 7 * 8, len(reference)
    first_difference = next((i // 8 for i in range(0, len(reference), 8) if reference[i : i + 8] != other[i : i + 8]), None)
    assert reference == other, f"the recordings part at double {first_difference} (grid point {first_difference // 7 if first_difference is not None else None})"


def assert_same_misuse_statuses(reference, other):
    statuses = struct.unpack(f"<{len(reference) // 8}d", reference)
    assert statuses == MISUSE_STATUSES, statuses
    assert other == reference, (statuses, struct.unpack(f"<{len(other) // 8}d", other))


def check_against_linux(mode, linux, other):
    (assert_same_misuse_statuses if mode.startswith("misuse") else assert_same_closed_loop)(linux, other)


MODES = ["cs2", "cs3", "me2", "me3", "misuse2", "misuse3"]


@pytest.mark.parametrize("mode", MODES)
def test_windows_equals_linux_bit_for_bit(fmu_dir, binaries, masters, wine_env, windows_library, tmp_path, mode):
    """Both archives' closed loop as Co-Simulation and both units as Model Exchange, and the
    misuse statuses."""
    linux = fly([str(masters[0])], binary(binaries, "x86_64-linux"), mode, fmu_dir, tmp_path / "linux.bin")
    windows = fly(["wine", str(masters[1] / "master.exe")], "ftc_fmu.dll", mode, fmu_dir, tmp_path / "windows.bin", env=wine_env | {"WINEPATH": str(masters[1])})
    check_against_linux(mode, linux, windows)


# ---- the Linux binaries at the glibc floor: under Debian 11's glibc, and aarch64 under qemu ----


def zig_cc(target, *args):
    if not ZIG_PYTHON.is_file():
        pytest.fail("the ziglang wheel is missing: fmu/build-platforms installs it into target/cross/tools")
    cache = str(ROOT / "target" / "cross" / "zig-cache")
    env = dict(os.environ, ZIG_GLOBAL_CACHE_DIR=cache, ZIG_LOCAL_CACHE_DIR=cache)
    subprocess.run([str(ZIG_PYTHON), "-m", "ziglang", "cc", "-target", target, *args], check=True, env=env)


@pytest.fixture(scope="session")
def floor_masters(tmp_path_factory):
    """Architecture -> master.c linked by zig against glibc 2.17's symbol versions, as the
    FMUs' binaries are, so that it runs on any glibc since."""
    out = tmp_path_factory.mktemp("floor-masters")
    for arch in ("x86_64", "aarch64"):
        target = f"{arch}-linux-gnu.{GLIBC_FLOOR[0]}.{GLIBC_FLOOR[1]}"
        zig_cc(target, *MASTER_FLAGS, "-o", str(out / arch), str(SOURCES / "master.c"), "-ldl")
    return {arch: out / arch for arch in ("x86_64", "aarch64")}


def debian11(arch):
    """Debian 11's libc6 for the Debian architecture `arch`, unpacked (fetched once)."""
    root = DEBIAN11 / arch
    if not (root / "lib").is_dir():
        subprocess.run([str(SOURCES / "debian11-libc6"), str(root), arch], check=True, timeout=600)
    return root


@pytest.fixture(scope="session")
def debian11_loader(masters):
    """Debian 11's ld.so with its own libraries first: a command prefix that runs a program
    under glibc 2.31, older than the build machine's (platform/debian11-libc6 fetches it)."""
    lib = debian11("amd64") / "lib" / "x86_64-linux-gnu"
    (loader,) = lib.glob("ld-2.*.so")
    command = [str(loader), "--library-path", str(lib)]
    version = subprocess.run([*command, str(lib / "libc.so.6")], capture_output=True, text=True).stdout
    assert "release version 2.31" in version, version
    assert glibc_version(os.confstr("CS_GNU_LIBC_VERSION").replace("glibc ", "GLIBC_")) > (2, 31), "the build machine's glibc is not newer"
    # The runtime is really the old one: the build machine's gcc master (dlopen from glibc
    # 2.34's libc) does not start under it.
    refused = subprocess.run([*command, str(masters[0])], capture_output=True, text=True)
    assert refused.returncode != 0 and "GLIBC_2.34' not found" in refused.stderr, refused.stderr
    return command


@pytest.mark.parametrize("mode", MODES)
def test_linux_binary_under_debian11_glibc_equals_the_build_machine(fmu_dir, binaries, masters, floor_masters, debian11_loader, tmp_path, mode):
    """The x86_64 binary loaded by glibc 2.31 (Debian 11, Ubuntu 20.04's 2.31, RHEL 8's 2.28
    are below the 2.33 it needed before the floor): the closed loops and the misuse statuses
    as on the build machine's glibc, byte for byte."""
    library = binary(binaries, "x86_64-linux")
    here = fly([str(masters[0])], library, mode, fmu_dir, tmp_path / "here.bin")
    old = fly([*debian11_loader, str(floor_masters["x86_64"])], library, mode, fmu_dir, tmp_path / "debian11.bin")
    check_against_linux(mode, here, old)


@pytest.fixture(scope="session", params=["bookworm", "bullseye"])
def qemu(request):
    """qemu-aarch64 with an aarch64 sysroot: Debian 12's glibc 2.36 (libc6-arm64-cross) or
    Debian 11's 2.31 (its libc.so.6, run, names its release)."""
    if shutil.which("qemu-aarch64") is None or not (ARM64_SYSROOT / "lib" / "ld-linux-aarch64.so.1").exists():
        pytest.fail("qemu-aarch64 or the aarch64 C library is missing (tests/run-all installs qemu-user and libc6-arm64-cross)")
    if request.param == "bookworm":
        return ["qemu-aarch64", "-L", str(ARM64_SYSROOT)]
    command = ["qemu-aarch64", "-L", str(debian11("arm64"))]
    version = subprocess.run([*command, str(debian11("arm64") / "lib" / "aarch64-linux-gnu" / "libc.so.6")], capture_output=True, text=True).stdout
    assert "release version 2.31" in version, version
    return command


@pytest.mark.parametrize("mode", MODES)
def test_aarch64_linux_equals_x86_64_bit_for_bit(fmu_dir, binaries, masters, floor_masters, qemu, tmp_path, mode):
    """The aarch64 binary under qemu-user (Debian 12's and Debian 11's aarch64 glibc), through
    the same master built for aarch64: the closed loops and the misuse statuses equal the
    x86_64 binary's."""
    x86_64 = fly([str(masters[0])], binary(binaries, "x86_64-linux"), mode, fmu_dir, tmp_path / "x86_64.bin")
    aarch64 = fly([*qemu, str(floor_masters["aarch64"])], binary(binaries, "aarch64-linux"), mode, fmu_dir, tmp_path / "aarch64.bin")
    check_against_linux(mode, x86_64, aarch64)
