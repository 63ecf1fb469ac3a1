"""The stabilization task as an MDP: domains, reward, observation, actions, batched episodes."""
