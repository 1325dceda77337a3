"""Review of issue 23's `robosim view --play`: what the start says of a motion."""

from __future__ import annotations

from pathlib import Path

from test_view_new import PAPER, scene_of


def test_a_motion_of_one_sample_is_one_sample_not_one_samples(tmp_path: Path):
    from robosim_cli.cli.view import _play_text
    from robosim_cli.cli.view_inputs import recording_reader

    one = tmp_path / "one.csv"
    head = "t [s],arm1 [deg],arm2 [deg],arm3 [deg],arm4 [deg]\n"
    one.write_text(head + "0,0,0,0,0\n")
    rec = recording_reader(one, None, check_collisions=False)(scene_of(PAPER))
    assert _play_text(rec) == "1 sample over 0 s; 0 with a collision"
    two = tmp_path / "two.csv"
    two.write_text(head + "0,0,0,0,0\n1,10,0,0,0\n")
    rec = recording_reader(two, None, check_collisions=False)(scene_of(PAPER))
    assert _play_text(rec) == "2 samples over 1 s; 0 with a collision"


def test_a_joint_column_with_a_wrong_or_no_unit_is_located_at_its_header(tmp_path: Path):
    """`arm1 [furlong]` or a bare `arm1`: the error points at that column (7, after
    `t [s],`), not at the line's start, and says which units it takes; nothing served."""
    from conftest import assert_exit, run_cli
    from test_view_new import free_port

    for head, why in (("arm1 [furlong]", "its unit is 'furlong'"), ("arm1", "it has no unit")):
        bad = tmp_path / "bad.csv"
        bad.write_text(f"t [s],{head},arm2 [deg],arm3 [deg],arm4 [deg]\n0,0,0,0,0\n")
        result = run_cli("view", PAPER, "--play", bad, "--port", free_port())
        assert_exit(result, 1)
        message = f"{bad}:1:7: error: arm1's column: {why}; write arm1 [deg], [rad] or [m]"
        assert message in result.output
        assert isinstance(result.exception, SystemExit)  # robosim's error, not a crash
