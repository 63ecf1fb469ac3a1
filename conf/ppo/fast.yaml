# The old name of ppo=tuned: warns, goes in the next release.
defaults:
  - tuned
  - _self_
_renamed_: ppo=fast is now ppo=tuned (the same settings)
