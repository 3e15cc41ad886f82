#!/usr/bin/env python3
"""Find the libclang shared library exactly as bindgen will: prints its path,
or exits 1 with the reason.

    python3 scripts/find_libclang.py           # where bindgen's libclang is
    python3 scripts/find_libclang.py --load    # ... and that it opens

bindgen (through fmi-sys's build script) loads libclang at run time with
clang-sys (feature `runtime`). This is clang-sys 1.9's search
(build/common.rs and build/dynamic.rs, which clang-sys compiles into its
`load()`), rewritten here because scripts/setup must answer before anything
is compiled, and clang-sys offers no command that answers it:

- file names `libclang.so`, `libclang-*.so`, `libclang.so.*`,
  `libclang-*.so.*`, but never one containing `-cpp.`: `libclang-cpp.so.14`
  (Debian's libclang-cpp14, the C++ library) is not libclang;
- if `LIBCLANG_PATH` is set, only there (a file or a directory);
- else, in this order: `$(llvm-config --prefix)`/bin, /lib, /lib64
  (`LLVM_CONFIG_PATH` names llvm-config), every directory of
  `LD_LIBRARY_PATH`, of `LIBRARY_PATH`, then the directories matching
  /usr/local/llvm*/lib*, /usr/local/lib*/*/*, /usr/local/lib*/*,
  /usr/local/lib*, /usr/lib*/*/*, /usr/lib*/*, /usr/lib*;
- a match counts only if it is an ELF file of this machine's word size;
- of all that count, the highest version parsed from the file name wins,
  the first found among equals.

ldconfig's cache is not consulted: clang-sys does not read it.

`--root DIR` puts DIR in front of the fixed directory patterns (for tests on
a fake tree); `--load` also opens the library (as libloading does) and looks
up `clang_createIndex`.
"""

from __future__ import annotations

import argparse
import ctypes
import glob
import os
import struct
import subprocess
import sys
from pathlib import Path

FILE_PATTERNS = ("libclang.so", "libclang-*.so", "libclang.so.*", "libclang-*.so.*")
LINUX_DIRECTORIES = (
    "/usr/local/llvm*/lib*",
    "/usr/local/lib*/*/*",
    "/usr/local/lib*/*",
    "/usr/local/lib*",
    "/usr/lib*/*/*",
    "/usr/lib*/*",
    "/usr/lib*",
)


def elf_class_ok(path: Path) -> str | None:
    """None if `path` is an ELF file of this machine's word size, else why not."""
    try:
        with open(path, "rb") as f:
            head = f.read(5)
    except OSError as e:
        return str(e)
    if len(head) < 5 or head[:4] != b"\x7fELF":
        return "invalid ELF header"
    want = 2 if struct.calcsize("P") == 8 else 1
    if head[4] != want:
        return "invalid ELF class (%d-bit)" % (64 if head[4] == 2 else 32)
    return None


def parse_version(filename: str) -> list[int]:
    """clang-sys's parse_version, including its quirk for `libclang-N.so.M`
    (it cuts three characters off the end of the name)."""
    if filename.startswith("libclang.so."):
        version = filename[len("libclang.so.") :]
    elif filename.startswith("libclang-"):
        version = filename[9 : len(filename) - 3]
    else:
        return []
    out = []
    for part in version.split("."):
        out.append(int(part) if part.isdigit() else 0)
    return out


def search_directory(directory: Path) -> list[Path]:
    found = []
    escaped = glob.escape(str(directory))
    for pattern in FILE_PATTERNS:
        for p in sorted(glob.glob(os.path.join(escaped, pattern))):
            if "-cpp." not in os.path.basename(p):
                found.append(Path(p))
    return found


def llvm_config_prefix(env) -> Path | None:
    exe = env.get("LLVM_CONFIG_PATH", "llvm-config")
    try:
        out = subprocess.run([exe, "--prefix"], capture_output=True, text=True, env=dict(env), check=True)
    except (OSError, subprocess.CalledProcessError):
        return None
    lines = out.stdout.splitlines()
    return Path(lines[0]) if lines else None


def candidates(env, root: str = "") -> list[Path]:
    """Every file clang-sys would consider, in its order of preference."""
    if env.get("LIBCLANG_PATH") is not None:
        path = Path(env["LIBCLANG_PATH"])
        if path in search_directory(path.parent):
            return [path]
        return search_directory(path)
    found = []
    prefix = llvm_config_prefix(env)
    if prefix is not None:
        for sub in ("bin", "lib", "lib64"):
            found += search_directory(prefix / sub)
    for var in ("LD_LIBRARY_PATH", "LIBRARY_PATH"):
        if var not in env:
            continue
        for d in env[var].split(os.pathsep):
            # Rust's split_paths keeps an empty entry, which names the
            # current directory.
            found += search_directory(Path(d))
    for pattern in LINUX_DIRECTORIES:
        for d in sorted(glob.glob(root + pattern)):
            if os.path.isdir(d):
                found += search_directory(Path(d))
    return found


def find(env=None, root: str = "") -> tuple[Path | None, list[str]]:
    """(the library bindgen loads or None, the matches refused and why)."""
    env = os.environ if env is None else env
    valid, invalid = [], []
    for path in candidates(env, root):
        why = elf_class_ok(path)
        if why is None:
            valid.append(path)
        else:
            invalid.append(f"{path}: {why}")
    if not valid:
        return None, invalid
    best = max(range(len(valid)), key=lambda i: (parse_version(valid[i].name), -i))
    return valid[best], invalid


def load_error(path: Path) -> str | None:
    try:
        lib = ctypes.CDLL(str(path))
        lib.clang_createIndex  # noqa: B018 (the lookup is the check)
    except (OSError, AttributeError) as e:
        return str(e)
    return None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--root", default="", help="prefix for the fixed directory patterns (tests)")
    ap.add_argument("--load", action="store_true", help="also open the library and look up clang_createIndex")
    args = ap.parse_args(argv)
    path, invalid = find(root=args.root.rstrip("/"))
    if path is None:
        print(
            "find_libclang: no libclang that bindgen would load (looked for %s%s)"
            % (", ".join(FILE_PATTERNS), "; refused: " + "; ".join(invalid) if invalid else ""),
            file=sys.stderr,
        )
        return 1
    if args.load:
        why = load_error(path)
        if why is not None:
            print(f"find_libclang: {path} cannot be opened: {why}", file=sys.stderr)
            return 1
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
