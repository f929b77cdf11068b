"""sinkenv: sinkage of the SCAR-E soft gripper foot in granular soil.

MuJoCo model of the 41-body gripper, the study's load law and bench protocols, a numba DEM
sand bed, cheaper sinkage models and a Gymnasium environment.
"""

__version__ = "0.1.0"
