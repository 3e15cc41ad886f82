#!/usr/bin/env python3
"""Structural checks of every binary in an extracted FMU's binaries/ folder,
for the platforms that cannot all be run here (scripts/platform-check):

- the file's format and machine match its folder (ELF x86-64 in linux64,
  ELF AArch64 in aarch64-linux, PE x86-64 in win64, Mach-O in darwin*);
- every binary exports the same fmi2* functions (those of linux64, the one
  the C-ABI tests cover most);
- Linux: the libraries it needs (only glibc's and libgcc_s, which every
  glibc distribution has) and the highest GLIBC_x.y symbol version it needs,
  at most --glibc (default 2.17);
- Windows: the DLLs of its import table, each one Windows 10 ships.

    python3 scripts/check_binaries.py DIR [--glibc 2.17]

Reads the tables with binutils' objdump for each target (Debian's binutils,
binutils-aarch64-linux-gnu and binutils-mingw-w64-x86-64, which the cross
compilers bring): they decode ELF and PE export and import tables, which is
all that is needed here.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
from pathlib import Path

# (ELF e_machine or PE machine, objdump) per folder.
FOLDERS = {
    "linux64": ("ELF", 0x3E, "objdump"),
    "aarch64-linux": ("ELF", 0xB7, "aarch64-linux-gnu-objdump"),
    "win64": ("PE", 0x8664, "x86_64-w64-mingw32-objdump"),
}

# Libraries a Linux binary may need: glibc's own and libgcc_s.
LINUX_LIBS = re.compile(r"^(libc|libm|libdl|libpthread|librt|libutil|libgcc_s|ld-linux[-\w]*)\.so[.\d]*$")

# DLLs of Windows 10's System32 that MinGW-w64 and Rust's std import
# (api-ms-win-core-* are API sets, resolved by the loader since Windows 8).
WINDOWS_DLLS = {
    "kernel32.dll",
    "ntdll.dll",
    "msvcrt.dll",
    "advapi32.dll",
    "userenv.dll",
    "ws2_32.dll",
    "bcrypt.dll",
    "bcryptprimitives.dll",
    "shell32.dll",
    "ole32.dll",
}


def machine(path: Path) -> tuple[str, int]:
    data = path.read_bytes()[:4096]
    if data[:4] == b"\x7fELF":
        return "ELF", int.from_bytes(data[18:20], "little" if data[5] == 1 else "big")
    if data[:2] == b"MZ":
        pe = int.from_bytes(data[0x3C:0x40], "little")
        if data[pe : pe + 4] == b"PE\0\0":
            return "PE", int.from_bytes(data[pe + 4 : pe + 6], "little")
    if data[:4] in (b"\xcf\xfa\xed\xfe", b"\xca\xfe\xba\xbe"):
        return "Mach-O", int.from_bytes(data[4:8], "little")
    return "unknown", 0


def objdump(tool: str, flag: str, path: Path) -> str:
    return subprocess.run([tool, flag, str(path)], check=True, capture_output=True, text=True).stdout


def elf_exports(tool: str, path: Path) -> set[str]:
    out = set()
    for line in objdump(tool, "-T", path).splitlines():
        words = line.split()
        # defined (not *UND*) function symbols in .text
        if len(words) >= 7 and ".text" in words and words[-1].startswith("fmi2"):
            out.add(words[-1])
    return out


def pe_exports(tool: str, path: Path) -> set[str]:
    text = objdump(tool, "-p", path)
    part = text.split("[Ordinal/Name Pointer] Table", 1)[-1]
    return set(re.findall(r"\]\s+(fmi2\w+)", part))


def check(folder: str, path: Path, glibc_max: tuple[int, ...]) -> tuple[set[str], list[str]]:
    """(the fmi2 exports, the problems found), and prints what it saw."""
    kind, want, tool = FOLDERS[folder]
    problems = []
    got_kind, got = machine(path)
    print(f"{folder}/{path.name}: {got_kind}, machine 0x{got:04x}, {path.stat().st_size} bytes")
    if (got_kind, got) != (kind, want):
        problems.append(f"{folder}/{path.name} is {got_kind} 0x{got:x}, not {kind} 0x{want:x}")
        return set(), problems
    if kind == "ELF":
        exports = elf_exports(tool, path)
        private = objdump(tool, "-p", path)
        needed = re.findall(r"NEEDED\s+(\S+)", private)
        print(f"  needs: {', '.join(needed)}")
        for lib in needed:
            if not LINUX_LIBS.match(lib):
                problems.append(f"{folder}: needs {lib}, which is not part of glibc")
        versions = sorted(
            {tuple(int(x) for x in v.split(".")) for v in re.findall(r"GLIBC_(\d+(?:\.\d+)+)", objdump(tool, "-T", path))}
        )
        highest = ".".join(map(str, versions[-1])) if versions else "none"
        print(f"  highest GLIBC symbol version: GLIBC_{highest}")
        if versions and versions[-1] > glibc_max:
            problems.append(f"{folder}: needs GLIBC_{highest} > {'.'.join(map(str, glibc_max))}")
    else:
        exports = pe_exports(tool, path)
        imports = re.findall(r"DLL Name:\s*(\S+)", objdump(tool, "-p", path))
        print(f"  imports: {', '.join(imports)}")
        for dll in imports:
            low = dll.lower()
            if low not in WINDOWS_DLLS and not low.startswith("api-ms-win-core-"):
                problems.append(f"{folder}: imports {dll}, which Windows 10 does not ship")
    print(f"  exports {len(exports)} fmi2 functions")
    return exports, problems


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dir", type=Path, help="an extracted FMU")
    ap.add_argument("--glibc", default="2.17", help="highest GLIBC symbol version allowed (default 2.17)")
    args = ap.parse_args(argv)
    glibc_max = tuple(int(x) for x in args.glibc.split("."))
    problems, exports = [], {}
    binaries = sorted((args.dir / "binaries").glob("*/*"))
    if not binaries:
        problems.append(f"no binaries under {args.dir / 'binaries'}")
    for path in binaries:
        folder = path.parent.name
        if folder not in FOLDERS:
            problems.append(f"unexpected folder binaries/{folder}")
            continue
        exports[folder], found = check(folder, path, glibc_max)
        problems += found
    reference = exports.get("linux64", set())
    if not {"fmi2Instantiate", "fmi2DoStep", "fmi2FreeInstance"} <= reference:
        problems.append("linux64 does not export fmi2Instantiate, fmi2DoStep and fmi2FreeInstance")
    for folder, names in exports.items():
        if names != reference:
            problems.append(f"{folder} exports differ from linux64's: {sorted(names ^ reference)}")
    for p in problems:
        print(f"check_binaries: {p}", file=sys.stderr)
    print("check_binaries: " + ("FAILED" if problems else f"{len(binaries)} binaries ok"))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
