"""quadcurr: curriculum reinforcement learning of Crazyflie stabilization.

``load_policy(path=None)`` turns a trained policy into a plain callable
``policy(state12, target=(x, y, z, yaw)) -> rpm4`` on raw SI states.
"""

from __future__ import annotations

from quadcurr.controllers.loading import load_policy

__all__ = ["load_policy"]
