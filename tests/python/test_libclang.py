"""scripts/find_libclang.py finds exactly the libclang that bindgen's
clang-sys loads (issue 11): on fake trees, so that each rule is checked
whatever this machine has installed."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))

import find_libclang  # noqa: E402  (scripts/find_libclang.py)

ELF64 = b"\x7fELF\x02\x01\x01" + bytes(57)
ELF32 = b"\x7fELF\x01\x01\x01" + bytes(45)

# No llvm-config, no library path variables: only the fake tree is searched.
ENV = {"LLVM_CONFIG_PATH": "/nonexistent/llvm-config"}


def put(root: Path, rel: str, data: bytes = ELF64) -> Path:
    path = root / rel
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)
    return path


def find(root: Path, env=None):
    return find_libclang.find(env=dict(ENV, **(env or {})), root=str(root))[0]


def test_libclang_cpp_alone_is_not_libclang(tmp_path):
    # What this machine kind's image has: libclang-cpp14 without libclang1-14.
    put(tmp_path, "usr/lib/x86_64-linux-gnu/libclang-cpp.so.14")
    put(tmp_path, "usr/lib/llvm-14/lib/libclang-cpp.so.14")
    put(tmp_path, "usr/lib/llvm-14/lib/libclang-cpp.so")
    assert find(tmp_path) is None
    out = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "find_libclang.py"), "--root", str(tmp_path)],
        capture_output=True,
        text=True,
        env=ENV,
    )
    assert out.returncode == 1
    assert "no libclang that bindgen would load" in out.stderr


def test_debians_libclang_is_found_and_the_highest_version_wins(tmp_path):
    put(tmp_path, "usr/lib/x86_64-linux-gnu/libclang-cpp.so.14")
    # libclang1-14 and libclang-14-dev (the names Debian 12 installs).
    so14 = put(tmp_path, "usr/lib/x86_64-linux-gnu/libclang-14.so.14")
    put(tmp_path, "usr/lib/llvm-14/lib/libclang.so.1")
    assert find(tmp_path) == so14
    so15 = put(tmp_path, "usr/lib/llvm-15/lib/libclang-15.so.1")
    assert find(tmp_path) == so15


def test_a_file_that_cannot_be_loaded_does_not_count(tmp_path):
    put(tmp_path, "usr/lib/libclang.so", b"INPUT(libclang.so.1)\n")  # a linker script
    put(tmp_path, "usr/lib32/libclang.so.1", ELF32)
    (tmp_path / "usr/lib/x86_64-linux-gnu").mkdir(parents=True)
    (tmp_path / "usr/lib/x86_64-linux-gnu/libclang.so.1").symlink_to("gone.so.1")
    path, refused = find_libclang.find(env=ENV, root=str(tmp_path))
    assert path is None
    assert len(refused) == 3, refused
    good = put(tmp_path, "usr/local/lib/libclang.so.13")
    assert find(tmp_path) == good


def test_libclang_path_is_the_only_place_searched(tmp_path):
    put(tmp_path, "usr/lib/llvm-14/lib/libclang-14.so.1")
    elsewhere = put(tmp_path, "opt/clang/libclang.so")
    assert find(tmp_path, {"LIBCLANG_PATH": str(elsewhere.parent)}) == elsewhere
    assert find(tmp_path, {"LIBCLANG_PATH": str(elsewhere)}) == elsewhere
    assert find(tmp_path, {"LIBCLANG_PATH": str(tmp_path / "empty")}) is None


def test_library_path_variables_come_before_the_fixed_directories(tmp_path):
    fixed = put(tmp_path, "usr/lib/libclang.so")
    mine = put(tmp_path, "home/me/llvm/libclang.so")
    assert find(tmp_path) == fixed
    # Equal versions (none): the first found wins, and LD_LIBRARY_PATH is first.
    assert find(tmp_path, {"LD_LIBRARY_PATH": str(mine.parent)}) == mine
    assert find(tmp_path, {"LIBRARY_PATH": str(mine.parent)}) == mine


@pytest.mark.parametrize(
    "name, version",
    [
        ("libclang.so", []),
        ("libclang.so.1", [1]),
        ("libclang.so.14.0.6", [14, 0, 6]),
        # clang-sys cuts three characters off the end: "14.so" -> [14, 0].
        ("libclang-14.so.14", [14, 0]),
        ("libclang-14.so", [14]),
    ],
)
def test_version_parsing_follows_clang_sys(name, version):
    assert find_libclang.parse_version(name) == version


def test_this_machine_agrees_with_the_loader():
    """On this machine the answer is a library that opens, or none at all."""
    path, _ = find_libclang.find()
    if path is not None:
        assert find_libclang.load_error(path) is None
