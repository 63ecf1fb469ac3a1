# One corner of dynamics/stress.yaml alone, the rest as the model: noise on the observed state, of the order of the onboard estimate's.
defaults:
  - nominal
  - _self_
name: noisy_estimate
observation_noise: {position_m: 0.002, attitude_rad: 0.02, velocity_mps: 0.02, rates_radps: 0.02}
