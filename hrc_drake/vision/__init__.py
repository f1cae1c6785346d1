"""Pure helpers of the camera network and the workpiece pose estimator (000 §1.3.2, §2.1, §5.1).

numpy + open3d only (no pydrake): pinhole geometry of the depth cameras, the point-cloud value
carried between the two vision systems, the workpiece model used for registration (visible
surface, closest-point lookup grid, FPFH features), point-to-plane ICP, global registration and
the tracking logic, the depth noise model and OBJ text of meshes. The Drake systems live in
hrc_drake/perception/{camera_network,workpiece_pose_estimator,depth_noise}.py.
"""
