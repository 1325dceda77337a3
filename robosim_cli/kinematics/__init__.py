"""Stage 3 of the pipeline: kinematics and dynamics over Pinocchio.

sources (a program, a URDF file or an example-robot-data name -> URDF text),
catalog (`robosim robots`), urdf_tree (edges, mimics, leaves of a URDF), layer
(the typed `Kinematics` over pin.Model: joints with units and limits, poses,
Jacobians), transforms (one quaternion convention), fk (pose reports),
joint_list, batches, dyn.
"""
