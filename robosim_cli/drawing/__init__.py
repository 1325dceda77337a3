"""Stage 4 of the pipeline: geometry and pictures of a posed robot.

geometry (each link's triangles and lines in its frame, from a program's
primitives or a URDF's visuals), selection (`--part`/`--from`), scene (posing
in the world), gltf and mesh_export (files), keyframes (sweeps), figure,
render_geometry, projection, raster (a z-buffer) and render (the paper's
four-viewport PNG).
"""
