"""modelDescription.xml and the Rust code cannot drift apart: a copy of the
crate with a variable added to the XML, or removed from it, does not build
(issue 2). Each case runs `cargo check` on a copy in a temporary directory
(sharing one target directory, so only the crate itself is rebuilt)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TARGET = ROOT / "target" / "drift-check"


@pytest.fixture()
def crate(tmp_path):
    """A copy of the workspace's sources (no target, no venv), with fresh
    modification times: the target directory is shared between runs, and a
    copy carrying the originals' older times could be mistaken by cargo for
    an earlier copy's unchanged sources (build.rs reruns on a changed
    modelDescription.xml by time)."""
    dst = tmp_path / "crate"
    dst.mkdir()
    for name in ("Cargo.toml", "Cargo.lock", "build.rs", "modelDescription.xml", "README.md"):
        if (ROOT / name).exists():
            shutil.copy(ROOT / name, dst / name)
    for d in ("src", "fmu-pack", "benches", "tests"):
        if (ROOT / d).exists():
            shutil.copytree(
                ROOT / d,
                dst / d,
                ignore=shutil.ignore_patterns("__pycache__", "target"),
                copy_function=shutil.copy,
            )
    return dst


def check(crate: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, CARGO_TARGET_DIR=str(TARGET))
    return subprocess.run(
        ["cargo", "check", "-q", "-p", "ankle-fmu", "--lib"],
        cwd=crate, env=env, capture_output=True, text=True, timeout=900,
    )


def set_guid_the_build_asks_for(crate: Path, result: subprocess.CompletedProcess) -> None:
    m = re.search(r'set guid="(\{[0-9a-f-]+\})"', result.stderr)
    assert m, "the build did not say which GUID to write:\n" + result.stderr[-3000:]
    xml = crate / "modelDescription.xml"
    text = re.sub(r'guid="\{[0-9a-f-]+\}"', f'guid="{m.group(1)}"', xml.read_text(), count=1)
    xml.write_text(text)


def test_the_unchanged_copy_builds(crate):
    r = check(crate)
    assert r.returncode == 0, r.stderr[-3000:]


def test_a_variable_added_to_the_xml_and_not_handled_fails_the_build(crate):
    xml = crate / "modelDescription.xml"
    extra = (
        '    <ScalarVariable name="foot.extraMass" valueReference="29" causality="parameter" '
        'variability="fixed" initial="exact">\n      <Real unit="1" start="0"/>\n    </ScalarVariable>\n'
    )
    xml.write_text(xml.read_text().replace("  </ModelVariables>", extra + "  </ModelVariables>"))
    r = check(crate)
    assert r.returncode != 0
    assert "the variable list changed" in r.stderr  # the GUID follows the variables
    set_guid_the_build_asks_for(crate, r)
    r = check(crate)
    assert r.returncode != 0
    assert "FootExtraMass" in r.stderr and "non-exhaustive" in r.stderr, r.stderr[-3000:]


def test_a_variable_handled_in_rust_and_removed_from_the_xml_fails_the_build(crate):
    xml = crate / "modelDescription.xml"
    text = xml.read_text()
    # Remove ankle.moment (an output) and its ModelStructure entries.
    names = re.findall(r'<ScalarVariable name="([^"]+)"', text)
    index = names.index("ankle.moment") + 1
    text = re.sub(r'    <ScalarVariable name="ankle.moment".*?</ScalarVariable>\n', "", text, flags=re.S)

    def shift(i):
        return i - 1 if i > index else i

    def renumber(m):
        i = int(m.group(1))
        return "" if i == index else f'      <Unknown index="{shift(i)}"/>\n'

    text = re.sub(r'      <Unknown index="(\d+)"/>\n', renumber, text)
    # The indices in derivative= and in the Derivatives' Unknowns and
    # dependencies (none of which is the removed output) shift too.
    text = re.sub(r'derivative="(\d+)"', lambda m: f'derivative="{shift(int(m.group(1)))}"', text)
    text = re.sub(
        r'<Unknown index="(\d+)" dependencies="([\d ]*)"/>',
        lambda m: '<Unknown index="{}" dependencies="{}"/>'.format(
            shift(int(m.group(1))), " ".join(str(shift(int(d))) for d in m.group(2).split())
        ),
        text,
    )
    xml.write_text(text)
    r = check(crate)
    assert r.returncode != 0 and "the variable list changed" in r.stderr, r.stderr[-3000:]
    set_guid_the_build_asks_for(crate, r)
    r = check(crate)
    assert r.returncode != 0
    assert "AnkleMoment" in r.stderr, r.stderr[-3000:]
