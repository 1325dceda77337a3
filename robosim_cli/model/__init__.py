"""Stage 2 of the pipeline: the robot model the compiler produces.

structure (tree edges, root, cycles, order) and slots (typed slot reads) feed
joints and links (with physics: inertials, collisions; inertia: unions of
overlapping primitives; mesh_files: mesh loading) into robot.RobotSpec; urdf
writes it; compile.compile_file chains the language and these.
"""
