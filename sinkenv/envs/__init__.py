"""Gymnasium environments of :mod:`sinkenv` (registered when :mod:`sinkenv` is imported).

``GripperSinkage-v0``: :class:`~sinkenv.envs.gripper_sinkage.GripperSinkageEnv`.
"""

from sinkenv.envs.gripper_sinkage import GripperSinkageEnv

__all__ = ["GripperSinkageEnv"]
