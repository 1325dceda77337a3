"""The documentation: README.md is the front door (at most 400 lines, a table of the
commands linking to their pages), docs/ is a MkDocs site with a page per command, and
`mkdocs build --strict` builds it offline without a warning. (Every example of the
README and of docs/ is run by tests/test_readme.py.)"""

from __future__ import annotations

import os
import re
import subprocess
import sys

from click.testing import CliRunner
from conftest import ROOT

from robosim_cli.cli import cli

README = ROOT / "README.md"
DOCS = ROOT / "docs"
MKDOCS = ROOT / "mkdocs.yml"
BUILD_CEILING = 600.0  # s: a hang fails here


def commands_of_help() -> list[str]:
    """The command names `robosim --help` lists under "Commands:"."""
    result = CliRunner().invoke(cli, ["--help"])
    assert result.exception is None, result.output
    assert result.exit_code == 0
    section = result.output.split("\nCommands:\n", 1)[1].split("\n\n", 1)[0]
    names = [m.group(1) for m in re.finditer(r"^  (\S+)\s", section, re.M)]
    assert names, result.output
    return names


def test_mkdocs_builds_strictly_offline_without_a_warning(tmp_path):
    site = tmp_path / "site"
    env = dict(os.environ)
    # Offline: any request would go to a port where nothing listens, and fail.
    for name in ("http_proxy", "https_proxy", "HTTP_PROXY", "HTTPS_PROXY"):
        env[name] = "http://127.0.0.1:9"
    env.pop("NO_PROXY", None)
    env.pop("no_proxy", None)
    env["NO_MKDOCS_2_WARNING"] = "1"  # the theme's notice about MkDocs 2.0: not a warning
    before = repository_site()
    proc = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict"]
        + ["--config-file", str(MKDOCS), "--site-dir", str(site)],
        cwd=tmp_path,
        env=env,
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        timeout=BUILD_CEILING,
    )
    output = proc.stdout + proc.stderr
    assert proc.returncode == 0, output
    assert "WARNING" not in output, output
    # every page of docs/ became a page of the site, images beside them
    for page in DOCS.rglob("*.md"):
        rel = page.relative_to(DOCS).with_suffix("")
        built = site / ("index.html" if rel.name == "index" else rel / "index.html")
        assert built.is_file(), f"{page} was not built"
    for image in DOCS.glob("*.png"):
        assert (site / image.name).read_bytes() == image.read_bytes()
    assert repository_site() == before, "the build wrote into the repository's site/"


def repository_site() -> int | None:
    """When the repository's own site/ (a local `mkdocs build`) last changed, if any."""
    site = ROOT / "site"
    return site.stat().st_mtime_ns if site.exists() else None


def test_the_readme_is_a_front_door_of_at_most_400_lines():
    lines = README.read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 400, f"README.md has {len(lines)} lines"


def test_every_command_has_a_page_linked_from_the_readme_and_the_site():
    commands = commands_of_help()
    assert {"fk", "ik", "workspace", "import"} <= set(commands)  # the parse found them
    readme = README.read_text(encoding="utf-8")
    nav = MKDOCS.read_text(encoding="utf-8")
    pages = {p.stem for p in (DOCS / "commands").glob("*.md")}
    assert pages == set(commands), "a page per command, and no page for another"
    for name in commands:
        page = DOCS / "commands" / f"{name}.md"
        # a row of the README's table: `name` | what it answers | [link](docs/commands/name.md)
        row = re.compile(
            rf"^\| `{re.escape(name)}` \|.*\]\(docs/commands/{re.escape(name)}\.md\) \|$", re.M
        )
        assert row.search(readme), f"no row for {name} in the README's table of commands"
        assert f": commands/{name}.md\n" in nav, f"{page} is not in mkdocs.yml's nav"
        first = page.read_text(encoding="utf-8").splitlines()[0]
        assert first.startswith(f"# robosim {name}"), f"{page} starts with {first!r}"


def test_the_readmes_links_lead_to_files_of_the_repository():
    """Relative links, so that they work on GitHub too: each names a file that exists."""
    readme = README.read_text(encoding="utf-8")
    links = re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", readme)
    local = [link for link in links if not re.match(r"[a-z]+://", link)]
    assert len(local) >= 15, links
    missing = [link for link in local if not (ROOT / link).is_file()]
    assert not missing, missing
