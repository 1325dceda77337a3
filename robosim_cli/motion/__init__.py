"""Stage 5 of the pipeline: motion.

ik (joint values that put a frame at a target), paths (joint and Cartesian
paths through waypoints), collision (coal scenes and distances), sweep (the
first contact between samples, by conservative advancement), solids (closed
meshes as solids), freedom_text (what a frame can and cannot do, in words).
"""
