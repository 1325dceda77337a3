"""`robosim view --workspace ws.ply`: the workspace map of `robosim workspace -o
ws.ply` as a point cloud, each voxel centre in the colour the file gives it (its
best manipulability, dark blue for 0 to yellow for the highest), with a legend
line saying the scale and its unit."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .viewer import markdown_text

POINT_FRACTION = 0.8  # a point's size, as a fraction of the voxel's


@dataclass(frozen=True)
class Cloud:
    points: np.ndarray  # (M, 3) voxel centres, the robot's length unit
    colours: np.ndarray  # (M, 3) uint8
    manipulability: np.ndarray  # (M,) the best sampled in each voxel
    source: str

    @property
    def voxel(self) -> float:
        """The voxel's edge: the smallest non-zero step between centres along an axis."""
        steps = [np.diff(np.unique(self.points[:, k])) for k in range(3)]
        found = [float(s[s > 0].min()) for s in steps if np.any(s > 0)]
        return min(found) if found else 1.0

    def legend(self) -> str:
        top = float(self.manipulability.max()) if len(self.manipulability) else 0.0
        return (
            f"Workspace map {markdown_text(self.source)}: {len(self.points)} voxels; colour = the "
            f"voxel's best manipulability, dark blue 0 to yellow {top:.4g} (the product "
            "of the position Jacobian's singular values: m^r/rad^r for revolute joints "
            "moving the frame in r dimensions, as `robosim workspace` reports it)."
        )


@dataclass
class CloudExtension:
    """The cloud and its "Workspace" folder (a legend, a switch), on every build."""

    cloud: Cloud
    shown: bool = True

    def __call__(self, app) -> None:
        gui = app.server.gui
        folder = gui.add_folder("Workspace", order=6)
        app.widgets.append(folder)
        handle = app.server.scene.add_point_cloud(
            "/workspace",
            self.cloud.points.astype(np.float32),
            self.cloud.colours,
            point_size=POINT_FRACTION * self.cloud.voxel,
            point_shape="rounded",
            precision="float32",
            visible=self.shown,
        )
        with folder:
            gui.add_markdown(self.cloud.legend())
            switch = gui.add_checkbox("Show the workspace map", self.shown)
        switch.on_update(lambda _: self._switch(handle, switch.value))

    def _switch(self, handle, on: bool) -> None:
        self.shown = on
        handle.visible = on
