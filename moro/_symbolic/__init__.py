"""SymPy derivations: forward kinematics and Jacobians, trig polynomials, Lagrangian terms,
symbolic RNEA and the dynamic model. Pure functions of DH rows and dynamic parameters."""
