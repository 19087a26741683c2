"""Gymnasium-style environments: NavigationEnv (one simulation) and VectorEnv (n in C++ threads).

Registered with gymnasium as 'mcrsim/Navigate-v0' when gymnasium is importable; the module works without it,
with minimal compatible spaces (mcrsim.envs.spaces).
"""
from .navigation import DISCRETE_ACTIONS, NavigationEnv
from .spaces import HAVE_GYMNASIUM, Box, Dict, Discrete
from .vector import VectorEnv

__all__ = ["NavigationEnv", "VectorEnv", "DISCRETE_ACTIONS", "Box", "Dict", "Discrete", "HAVE_GYMNASIUM"]

if HAVE_GYMNASIUM:  # pragma: no cover - depends on the machine
    import gymnasium

    if "mcrsim/Navigate-v0" not in gymnasium.registry:
        gymnasium.register(id="mcrsim/Navigate-v0", entry_point="mcrsim.envs:NavigationEnv")
