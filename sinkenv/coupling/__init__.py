"""MuJoCo <-> DEM coupling: exact sphere-geom contact geometry and the force exchange."""
