"""The README's one test command runs the whole suite, validator included, and
`.ci/run` runs exactly that command."""

from __future__ import annotations

import json
import os
import re

from conftest import ROOT

README = ROOT / "README.md"
CI_RUN = ROOT / ".ci" / "run"
JS = ROOT / "tests" / "js"


def readme_test_command() -> str:
    """The line of the README's set-up block (its first sh block) that runs pytest."""
    block = README.read_text(encoding="utf-8").split("```sh\n", 1)[1].split("```", 1)[0]
    lines = [ln for ln in block.splitlines() if "pytest" in ln]
    assert len(lines) == 1, f"the README should give one test command, not {lines}"
    return lines[0]


def test_ci_runs_the_readme_test_command_verbatim():
    command = readme_test_command()
    text = CI_RUN.read_text(encoding="utf-8")
    lines = text.splitlines()
    assert lines[0] == "#!/usr/bin/env bash"
    assert command in lines, f"{CI_RUN} does not run the README's test command:\n{command}"
    code = [ln.strip() for ln in lines if ln.strip() and not ln.lstrip().startswith("#")]
    assert code[0] == "set -euo pipefail"  # any failing step fails CI
    assert code[-1] == command  # nothing after it can turn a red suite green
    assert not [ln for ln in code if "pytest" in ln and ln != command]
    assert os.access(CI_RUN, os.X_OK)  # a clean clone checks it out executable


def test_the_test_command_installs_the_validator_and_runs_the_whole_suite():
    steps = [s.strip() for s in readme_test_command().split("&&")]
    assert steps == [
        "npm ci --prefix tests/js",  # the Khronos glTF Validator, from the lock file
        "python -m pip install -e '.[test]'",
        "python -m pytest -q",  # every test: no path, -k, -m or --ignore
    ]
    # npm ci installs exactly the lock file, which must lock what package.json asks.
    wanted = json.loads((JS / "package.json").read_text())["dependencies"]
    lock = json.loads((JS / "package-lock.json").read_text())
    locked = {k.removeprefix("node_modules/"): v for k, v in lock["packages"].items() if k}
    for name, version in wanted.items():
        assert locked[name]["version"] == version, name
    assert (JS / "validate.js").is_file()


def test_no_test_is_skipped_or_expected_to_fail():
    """The suite runs in full everywhere: a missing tool is a failure, not a skip."""
    words = re.compile(r"pytest\.(skip|xfail|importorskip)\b|mark\.(skip|skipif|xfail)\b")
    found = [
        f"{path.name}:{n}: {line.strip()}"
        for path in sorted((ROOT / "tests").glob("*.py"))
        if path.name != "test_ci_command.py"
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        if words.search(line)
    ]
    assert not found, found
