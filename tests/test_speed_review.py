"""Hostile review of issue 24's speed work (compile reuse, start-up, fk --batch on every core).

The differential checks against the old revision (2d36dc2) all agreed byte for byte; what
is held here is what did not hold up.
"""

from __future__ import annotations

import re

from click.testing import CliRunner

from robosim_cli.cli import cli


def test_unknown_robot_suggestion_is_the_closest_listed():
    # 'did you mean X' and the list 'closest first' rank the same names; the suggestion
    # must be the list's first, or one of the two orders is wrong. For 'talos' robosim
    # suggested 'talos_full_v2' but listed 'talos_reduced' first.
    runner = CliRunner()
    for name in ("talos", "ur5", "panda_arm", "solo_12"):
        result = runner.invoke(cli, ["joints", name])
        assert isinstance(result.exception, SystemExit), result.exception
        assert result.exit_code == 1
        match = re.search(
            r"did you mean '([^']+)'\?\); valid robots, closest first: ([^,]+),", result.output
        )
        assert match, result.output
        assert match.group(1) == match.group(2), result.output
