"""Stage 4 of the pipeline: kinematics and dynamics over Pinocchio.

layer (the typed `Kinematics` over pin.Model: joints with units and limits,
poses, Jacobians), mimic (mimic chains, walked in one place), transforms (one
quaternion convention), fk (pose reports as data), joint_list (the joints as
rows), dyn (mass, gravity torques, mass matrix). What a command prints of
these is in cli/ (fk_report, dyn_report, joints, fk_batch).
"""
