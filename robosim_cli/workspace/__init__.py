"""Stage 6 of the pipeline: the workspace of a frame.

voxels (sampling a frame's positions into a voxel map), measures (the cell
estimators of volume, area and length), engine (in-process, local cluster or a
Dask scheduler).
"""
