# The old name of controller=pid_observers: warns, goes in the next release.
defaults:
  - pid_observers
  - _self_
_renamed_: controller=pid_robust is now controller=pid_observers (the same gains and observers)
