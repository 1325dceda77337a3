"""Stage: simulation. A robot source as a MuJoCo model (MJCF, built with MuJoCo's own
model-editing API, `mujoco.MjSpec`) and its motion under physics.

- `mjcf.py`: bodies (one per URDF link, named after it), joints, inertials, mimics
  as joint equalities, the base fixed or free, the scene;
- `mjcf_geoms.py`: visual and collision geoms, materials, meshes (formats MuJoCo
  cannot read converted beside the output);
- `actuators.py`: the actuators of the driven joints and how their gains are chosen.

mujoco is imported inside the functions that need it.
"""

ACTUATOR_KINDS = ("position", "motor", "velocity", "none")  # MJCF's actuators of driven joints
