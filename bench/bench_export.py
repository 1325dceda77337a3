"""Benchmark: exporting and rendering a posed Talos (whole processes, start-up included).

    python bench/bench_export.py [--runs 3]

1. `robosim export talos_full_v2 -o talos.glb` against a plain yourdfpy script
   that loads the same URDF with its meshes and exports its scene to GLB
   (target: robosim under 3 s).
2. `robosim render talos_full_v2 -o talos.png`: four viewports (target: under 8 s).
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

YOURDFPY_SCRIPT = """
import sys
import yourdfpy
from robosim_cli.sources import bundled_robots, package_dirs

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


def tool(name: str) -> list[str]:
    beside = Path(sys.executable).with_name(name)
    if beside.exists():
        return [str(beside)]
    found = shutil.which(name)
    if found:
        return [found]
    return [sys.executable, "-m", "robosim_cli.cli"]


def timed(cmd: list[str], runs: int) -> tuple[float, float]:
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True)
        times.append(time.perf_counter() - t)
        if proc.returncode != 0:
            print(f"FAILED: {' '.join(cmd)}\n{proc.stderr}{proc.stdout}")
            sys.exit(2)
    return min(times), statistics.median(times)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    robosim = tool("robosim")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        script = tmp / "yourdfpy_export.py"
        script.write_text(YOURDFPY_SCRIPT)
        print(f"timing: whole processes, start-up included; best of {args.runs} (median)")
        best, med = timed(
            [*robosim, "export", "talos_full_v2", "-o", str(tmp / "r.glb")], args.runs
        )
        print(
            f"robosim export talos_full_v2 -> GLB: best {best:.3f} s, median {med:.3f} s, "
            f"{(tmp / 'r.glb').stat().st_size / 1e6:.1f} MB"
        )
        rows.append(("robosim export talos_full_v2 GLB", f"{best:.2f} s", "< 3 s", best < 3))
        ybest, ymed = timed([sys.executable, str(script), str(tmp / "y.glb")], args.runs)
        print(
            f"yourdfpy load + scene export -> GLB: best {ybest:.3f} s, median {ymed:.3f} s, "
            f"{(tmp / 'y.glb').stat().st_size / 1e6:.1f} MB"
        )
        rows.append(("yourdfpy scene export, same pose", f"{ybest:.2f} s", "-", None))
        rbest, rmed = timed(
            [*robosim, "render", "talos_full_v2", "-o", str(tmp / "t.png")], args.runs
        )
        print(
            f"robosim render talos_full_v2 (4 viewports): best {rbest:.3f} s, median {rmed:.3f} s"
        )
        rows.append(
            ("robosim render talos_full_v2, 4 viewports", f"{rbest:.2f} s", "< 8 s", rbest < 8)
        )
    print("\nfigure                                      measured  target  result")
    for name, value, target, ok in rows:
        verdict = "-" if ok is None else "PASS" if ok else "FAIL"
        print(f"{name:<43} {value:>8}  {target:>6}  {verdict}")
    failed = [r for r in rows if r[3] is False]
    print("\nALL TARGETS MET" if not failed else f"\n{len(failed)} TARGET(S) MISSED")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
