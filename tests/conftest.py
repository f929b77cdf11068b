"""Import sinkenv before any test imports mujoco: sinkenv picks MUJOCO_GL (egl without a
display), and MuJoCo reads that variable once, when it is first imported."""

import sinkenv  # noqa: F401
