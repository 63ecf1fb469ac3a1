# The reference controller's LQR on the vehicle's model alone, not told each trial's truth
# (quadcurr/controllers/reference.py): a deployable model-based controller. A stronger integral
# over a wider zone than the reference's, since the offsets are its to find (the best of eight
# settings on the realistic set, docs/notes/crazyflie-2026-12-20.md).
defaults:
  - reference
  - _self_
name: lqr
integral_m_s: 0.05
integral_zone_m: 0.3
