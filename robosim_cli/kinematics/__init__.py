"""Stage 4 of the pipeline: kinematics and dynamics over Pinocchio.

layer (the typed `Kinematics` over pin.Model: joints with units and limits,
poses, Jacobians), mimic (mimic chains, walked in one place), transforms (one
quaternion convention), fk (pose reports), joint_list, batches, dyn.
"""
