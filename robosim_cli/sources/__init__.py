"""Stage 3 of the pipeline: every way a robot comes in.

robot_source (a frame program, a URDF file, an example-robot-data name, the
current folder's program -> `RobotSource`: URDF text plus where its paths
resolve), packages (package:// and file:// names, --package-dir,
ROS_PACKAGE_PATH), meshes (finding mesh files, where robosim looked, the files a
source reads), urdf_model (URDF text -> pin.Model, urdfdom's messages located),
urdf_diagnostics, urdf_xml (element positions), urdf_tree (edges, mimics,
leaves of a URDF), catalog (`robosim robots`).
"""
