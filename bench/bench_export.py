"""Benchmark: exporting and rendering a posed Talos (whole processes, start-up included).

    python bench/bench_export.py [--runs 3]

1. `robosim export talos_full_v2 -o talos.glb` against a plain yourdfpy script
   that loads the same URDF with its meshes and exports its scene to GLB
   (target: robosim under 3 s).
2. `robosim render talos_full_v2 -o talos.png`: four viewports (target: under 8 s).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

# The shared helpers are bench/common.py, beside this file (see its docstring for why the
# folder is put on sys.path here too).
sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import RunFailed, robosim_command, row, time_runs

YOURDFPY_SCRIPT = """
import sys
import yourdfpy
from robosim_cli.sources.robot_source import bundled_robots, package_dirs

share = str(package_dirs()[0])

def handler(fname):
    if fname.startswith("package://"):  # example-robot-data writes package:///...
        return share + "/" + fname[len("package://"):].lstrip("/")
    return fname

urdf = yourdfpy.URDF.load(str(bundled_robots()["talos_full_v2"]), filename_handler=handler,
                          load_meshes=True, build_scene_graph=True)
urdf.update_cfg(urdf.zero_cfg)
urdf.scene.export(sys.argv[1])
"""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    robosim = robosim_command()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        script = tmp / "yourdfpy_export.py"
        script.write_text(YOURDFPY_SCRIPT)
        print(f"timing: whole processes, start-up included; best of {args.runs} (median)")
        try:
            t_export = time_runs(
                [*robosim, "export", "talos_full_v2", "-o", str(tmp / "r.glb")], args.runs
            )
            print(
                f"robosim export talos_full_v2 -> GLB: best {t_export.best:.3f} s, "
                f"median {t_export.median:.3f} s, {(tmp / 'r.glb').stat().st_size / 1e6:.1f} MB"
            )
            rows.append(
                row(
                    "robosim export talos_full_v2 GLB",
                    f"{t_export.best:.2f} s",
                    "< 3 s",
                    t_export.best < 3,
                )
            )
            t_yourdfpy = time_runs([sys.executable, str(script), str(tmp / "y.glb")], args.runs)
            print(
                f"yourdfpy load + scene export -> GLB: best {t_yourdfpy.best:.3f} s, "
                f"median {t_yourdfpy.median:.3f} s, {(tmp / 'y.glb').stat().st_size / 1e6:.1f} MB"
            )
            rows.append(row("yourdfpy scene export, same pose", f"{t_yourdfpy.best:.2f} s"))
            t_render = time_runs(
                [*robosim, "render", "talos_full_v2", "-o", str(tmp / "t.png")], args.runs
            )
            print(
                f"robosim render talos_full_v2 (4 viewports): best {t_render.best:.3f} s, "
                f"median {t_render.median:.3f} s"
            )
            rows.append(
                row(
                    "robosim render talos_full_v2, 4 viewports",
                    f"{t_render.best:.2f} s",
                    "< 8 s",
                    t_render.best < 8,
                )
            )
        except RunFailed as exc:
            # This script's failure report: on stdout, the command's stderr then its stdout.
            print(f"FAILED: {' '.join(exc.cmd)}\n{exc.proc.stderr}{exc.proc.stdout}")
            return 2
    # This table keeps its own fixed-width layout (not common.print_summary's), so that the
    # output stays what it was.
    print("\nfigure                                      measured  target  result")
    for name, value, target, verdict in rows:
        print(f"{name:<43} {value:>8}  {target:>6}  {verdict}")
    failed = [r for r in rows if r[3] == "FAIL"]
    print("\nALL TARGETS MET" if not failed else f"\n{len(failed)} TARGET(S) MISSED")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
