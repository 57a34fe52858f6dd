"""Files and catalogues: DH parameters fitted to joint axes (URDF import), example-robot-data."""
