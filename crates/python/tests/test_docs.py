"""The examples in the docs run and print what they say: the crate page's, the package
page's (crates/python/README.md) and the doctests of the package's modules."""

from __future__ import annotations

import doctest
import re
import subprocess
import sys

import pytest

import texfrac
import texfrac.dask
from conftest import REPO


def python_blocks(text: str) -> list[str]:
    return re.findall(r"```python\n(.*?)```", text, re.S)


def run(code: str) -> str:
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_the_crate_pages_example_prints_what_it_says():
    page = "\n".join(
        line[4:] if line.startswith("//! ") else line[3:]
        for line in (REPO / "crates/python/src/lib.rs").read_text().splitlines()
        if line.startswith("//!")
    )
    (code,) = python_blocks(page)
    said = re.search(r"prints `(.*?)` and `(.*?)`", page.replace("\n", " "))
    assert run(code).splitlines() == [said.group(1), said.group(2)]


PACKAGE_PAGE = REPO / "crates/python/README.md"


def test_the_package_pages_python_examples_print_their_shown_output():
    section = PACKAGE_PAGE.read_text()
    blocks = python_blocks(section)
    assert blocks, "the package page has no example"
    # The first example's output is shown in the ```text block after it.
    shown = re.search(r"```python\n.*?```\n\nprints\n\n```text\n(.*?)```", section, re.S).group(1)
    assert run(blocks[0]) == shown


@pytest.mark.parametrize("module", [texfrac, texfrac.dask], ids=lambda m: m.__name__)
def test_module_doctests(module):
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0


def test_the_package_pages_dask_example_prints_what_it_says(tmp_path):
    readme = PACKAGE_PAGE.read_text()
    section = readme[readme.index("## Terrain on Dask") :]
    code = python_blocks(section)[0]
    said = re.search(r"```\n\nprints `(.*?)`\.", section).group(1)
    script = tmp_path / "example.py"
    script.write_text(code)
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == said
    assert (tmp_path / "terrain-L12.zarr").is_dir()


def test_the_package_pages_render_and_verify_example_prints_what_it_says(tmp_path):
    readme = PACKAGE_PAGE.read_text()
    section = readme[readme.index("## Rendering and verifying on Dask") :]
    code = python_blocks(section)[0]
    said = re.search(r"```\n\nprints `(.*?)`, `(.*?)` and `(.*?)`", section).groups()
    # The report folder goes to the test's own folder, not the checkout's target/.
    script = tmp_path / "example.py"
    script.write_text(code.replace('"target/dask-verify"', repr(str(tmp_path / "report"))))
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, cwd=REPO)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == list(said)
    assert (tmp_path / "report" / "000-bumps" / "report.json").is_file()
