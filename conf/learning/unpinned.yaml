# The learning settings before the hover pin (the defaults until 17 December), for the curriculum
# measured with them (sim2real: docs/notes/robustness-2026-12-17.md): the unpinned actor, the
# 0.3 m position clip, the paper's PPO step (learning rate 3e-4, clip 0.2, no entropy bonus) and
# rollouts of 256 drones × 64 steps, where today's defaults pin the hover, clip at 1 m, take a
# searched step and roll out 512 × 32 (docs/notes/hover-pin-2026-12-18.md,
# docs/notes/searched-step-2026-12-18.md, docs/notes/wide-rollouts-2026-12-18.md). Whether it
# gains from today's is not measured.
ppo: {pin_hover: false, learning_rate: 3.0e-4, clip_range: 0.2, ent_coef: 0.0, n_envs: 256, n_steps: 64}
task: {observation: {clip_position: 0.3}}
