"""The priority controller of every paper: kinematics, solver, command integrator, joint tracking,
hold monitor, and add_priority_controller that adds the whole chain for one arm."""
