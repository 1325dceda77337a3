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
