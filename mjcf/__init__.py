"""MJCF files of the gripper, installed as ``sinkenv.mjcf`` (see README.md here)."""
