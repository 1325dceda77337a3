"""What viser's own URDF example (examples/04_demos/02_urdf_visualizer.py) does, for
bench/bench_view.py's side-by-side figures, offline: the example loads its robot
through robot_descriptions (a download); this loads a local URDF with yourdfpy as
the example's loader does, shows it through viser.extras.ViserUrdf, a slider per
actuated joint and a ground grid under the robot, as the example does.

    python bench/viser_urdf_example.py ROBOT.urdf --port 8081 [--package-dir DIR ...]

Prints "served" on stderr once the robot is added to the scene.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path


def filename_handler(package_dirs: list[Path], urdf_dir: Path):
    """package://NAME/REST as DIR/NAME/REST under the first DIR that has it; other
    names relative to the URDF's folder (yourdfpy's own handlers do either, not both)."""

    def handler(fname: str) -> str:
        if fname.startswith("package://"):
            rest = fname[len("package://") :].lstrip("/")
            for d in package_dirs:
                if (d / rest).is_file():
                    return str(d / rest)
            return rest
        if fname.startswith("file://"):
            return fname[len("file://") :]
        return str(urdf_dir / fname)

    return handler


def load(urdf: Path, package_dirs: list[Path]):
    import yourdfpy

    return yourdfpy.URDF.load(
        str(urdf),
        build_scene_graph=True,
        load_meshes=True,
        build_collision_scene_graph=False,
        load_collision_meshes=False,
        filename_handler=filename_handler(package_dirs, urdf.parent),
    )


def serve(server, robot) -> tuple[object, list]:
    """The robot, its sliders and the grid on `server`, as the example adds them."""
    import numpy as np
    from viser.extras import ViserUrdf

    viser_urdf = ViserUrdf(server, urdf_or_path=robot, load_meshes=True)
    sliders = []
    with server.gui.add_folder("Joint position control"):
        for name, (lower, upper) in viser_urdf.get_actuated_joint_limits().items():
            lower = lower if lower is not None else -np.pi
            upper = upper if upper is not None else np.pi
            initial = 0.0 if lower < -0.1 and upper > 0.1 else (lower + upper) / 2.0
            slider = server.gui.add_slider(
                label=name, min=lower, max=upper, step=1e-3, initial_value=initial
            )
            slider.on_update(lambda _: viser_urdf.update_cfg(np.array([s.value for s in sliders])))
            sliders.append(slider)
    viser_urdf.update_cfg(np.array([s.value for s in sliders]))
    trimesh_scene = viser_urdf._urdf.scene or viser_urdf._urdf.collision_scene
    server.scene.add_grid(
        "/grid",
        width=2,
        height=2,
        position=(0.0, 0.0, trimesh_scene.bounds[0, 2] if trimesh_scene is not None else 0.0),
    )
    return viser_urdf, sliders


def update_latency(urdf: Path, packages: list[Path], moves: int, port: int) -> list[float]:
    """Seconds per update of the robot for one slider's new value (ViserUrdf.update_cfg,
    what the example's slider callback runs), over `moves` random values."""
    import numpy as np
    import viser

    server = viser.ViserServer(host="127.0.0.1", port=port, verbose=False)
    try:
        viser_urdf, sliders = serve(server, load(urdf, packages))
        rng = np.random.default_rng(0)
        cfg = np.array([s.value for s in sliders])
        times = []
        for _ in range(moves):
            k = int(rng.integers(len(sliders)))
            cfg[k] = rng.uniform(sliders[k].min, sliders[k].max)
            t0 = time.perf_counter()
            viser_urdf.update_cfg(cfg)
            times.append(time.perf_counter() - t0)
        return times
    finally:
        server.stop()


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("urdf", type=Path)
    ap.add_argument("--port", type=int, default=8081)
    ap.add_argument("--package-dir", type=Path, action="append", default=[])
    args = ap.parse_args()
    import viser

    server = viser.ViserServer(host="127.0.0.1", port=args.port, verbose=False)
    serve(server, load(args.urdf, args.package_dir))
    print("served", file=sys.stderr, flush=True)
    while True:
        time.sleep(1.0)


if __name__ == "__main__":
    raise SystemExit(main())
