"""The robot description: parsed DH rows, dynamic parameters, parameter values, argument checks and
the resolution of a robot into an engine-neutral chain."""
