"""Regressions for what the hostile review of issue 9 found after its first pass:
one output plan for demo and export series, messages that start with the file's
name, mimic followers within their own limits, and the reader's odd inputs."""

from __future__ import annotations

import os

from conftest import assert_exit, run_cli

# -- one output plan ----------------------------------------------------------------


def test_demo_writes_nothing_when_one_of_its_files_cannot_be_written(tmp_path):
    out = tmp_path / "demo"
    (out / "paper_robot.png").mkdir(parents=True)  # the figure cannot be written
    result = run_cli("demo", "--out-dir", str(out))
    assert_exit(result, 1)
    assert "paper_robot.png" in result.stderr and "folder" in result.stderr
    assert sorted(p.name for p in out.iterdir()) == ["paper_robot.png"]
    assert not list(out.glob(".*.tmp"))


def test_demo_refuses_a_symlink_out_of_its_folder(tmp_path):
    out, outside = tmp_path / "demo", tmp_path / "outside.glb"
    out.mkdir()
    outside.write_bytes(b"keep")
    os.symlink(outside, out / "paper_robot.glb")
    result = run_cli("demo", "--out-dir", str(out))
    assert_exit(result, 1)
    assert "outside the output folder" in result.stderr
    assert outside.read_bytes() == b"keep"
    assert not (out / "paper_robot.urdf").exists()


def test_an_export_series_stays_in_its_folder(tmp_path):
    out, outside = tmp_path / "poses", tmp_path / "outside.stl"
    out.mkdir()
    outside.write_bytes(b"keep")
    os.symlink(outside, out / "pose_001.stl")
    result = run_cli(
        "export",
        "robots/paper_robot.lsp",
        "--sweep",
        "arm1=0:90:3",
        "-o",
        str(out / "pose_%03d.stl"),
    )
    assert_exit(result, 1)
    assert "outside the output folder" in result.stderr
    assert outside.read_bytes() == b"keep"
    assert sorted(p.name for p in out.iterdir()) == ["pose_001.stl"]
