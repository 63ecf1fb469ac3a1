"""Curriculum training: stages of Stable-Baselines3 PPO, each from the last one's policy."""
