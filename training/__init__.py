"""The baseline PPO agent for GripperSinkage-v0: training, evaluation, reference planners."""
