"""Adapters: the only code that imports third-party engines (Pinocchio, yourdfpy, meshcat).

Installed as ``moro.adapters``. Adapters receive and return engine-neutral chains and NumPy
arrays; they never import the SymPy facade.
"""
