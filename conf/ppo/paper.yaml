# The paper's Table I: MlpPolicy, separate 64×64 tanh actor and critic, lr 3e-4, 10 epochs,
# γ 0.99, batch 128, 4 parallel environments on one CPU. n_steps is SB3's default (the paper
# does not say).
n_envs: 4
n_steps: 2048
batch_size: 128
n_epochs: 10
learning_rate: 3.0e-4
gamma: 0.99
gae_lambda: 0.95
clip_range: 0.2
ent_coef: 0.0
vf_coef: 0.5
max_grad_norm: 0.5
target_kl: null          # SB3's default: no KL early stop
actor: [64, 64]
critic: [64, 64]
activation: tanh
log_std_init: 0.0
bounded_mean: false     # SB3's stock MlpPolicy, as the paper used
pin_hover: false        # ours: true makes the actor command exactly hover at rest at the target
torch_threads: 1
