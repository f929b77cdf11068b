"""sinkenv: sinkage of the SCAR-E soft gripper foot in granular soil.

MuJoCo model of the 41-body gripper, the study's load law and bench protocols, a numba DEM
sand bed, cheaper sinkage models and a Gymnasium environment.
"""

import os as _os

# Headless by default: MuJoCo picks its OpenGL backend when it is first imported, so choose
# the offscreen EGL backend before that unless the user chose one or has a display.
if "MUJOCO_GL" not in _os.environ and not _os.environ.get("DISPLAY"):
    _os.environ["MUJOCO_GL"] = "egl"

# numba's OpenMP layer is the fastest here and exits promptly (TBB could stall exit under
# load); numba reads this when it is imported, so set it first. Users may override it.
_os.environ.setdefault("NUMBA_THREADING_LAYER_PRIORITY", "omp tbb workqueue")

__version__ = "0.1.0"


def _register_envs() -> None:
    """Register the Gymnasium environments (Gymnasium 1.x has no entry-point plugins)."""
    import gymnasium

    for env_id in ("GripperSinkage-v0", "sinkenv:GripperSinkage-v0"):
        # the second id only lets tools that check the registry before calling gym.make
        # (rl-zoo3's train) accept the "sinkenv:" form; gym.make itself strips the module.
        # No max_episode_steps: the env truncates itself at its ``max_steps`` argument.
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id,
                               entry_point="sinkenv.envs.gripper_sinkage:GripperSinkageEnv")


_register_envs()
