# quadcurr bench: simulator throughput of both backends and their agreement, as JSON.
defaults:
  - vehicle: cf2x
  - sim: default
  - task: paper
  - domain: omega3
  - ppo@ppo_presets.paper: paper   # training throughput of both PPO presets
  - ppo@ppo_presets.tuned: tuned
  - _self_
  - override hydra/job_logging: disabled
  - override hydra/hydra_logging: disabled

out: null                 # also write the JSON here
seed: 0
min_seconds: 1.0          # time each measurement at least this long
vector_n_envs: [1, 64, 256, 1024, 4096, 8192]
agreement_horizon_s: 1.0
ppo_rollouts: 8           # timed PPO rollouts + updates per preset, each followed by a timed ceiling update (medians)

hydra:
  output_subdir: null
  run:
    dir: .
