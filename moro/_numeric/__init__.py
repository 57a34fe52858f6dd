"""Numbers only: vectorised batch kernels and the resolver that turns a robot (or a robot-like
object) plus ``parameters`` into the numeric model the solvers use."""
