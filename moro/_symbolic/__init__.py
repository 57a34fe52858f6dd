"""SymPy derivations: forward kinematics and Jacobians, trig polynomials, Lagrangian terms,
symbolic RNEA and the dynamic model. Pure kernels over DH rows and dynamic parameters, and the two
objects a ``Robot`` owns: :class:`~moro._symbolic.robot_kinematics.RobotKinematics` and
:class:`~moro._symbolic.dynamics.SymbolicDynamics`."""
