"""Stage 6 of the pipeline: the workspace of a frame.

sampling (the spec of a run from the user's request: joints, ranges, voxel),
spec (what a chunk task carries, and its samples), chain (the frame's positions
and Jacobians for many samples at once, manipulability), voxels (a chunk's
samples reduced to a voxel map, maps combined in a fixed tree, the run in this
process), measures (the cell estimators of volume, area and length), summary
(the figures of a run), engine (a local Dask cluster or a scheduler's).
"""
