"""Inverse kinematics: the solver settings, tasks, iterative solvers, restart policy and results."""
