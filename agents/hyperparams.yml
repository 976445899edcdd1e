# Hyperparameters keyed by env id; `default` fills what an env leaves out.
# Used by `python -m agents.train`; the run directory keeps a copy of what was used.
default:
  n_envs: 4
  sac:
    learning_rate: 0.0003
    buffer_size: 200000
    batch_size: 256
    learning_starts: 1000
    gamma: 0.98
    tau: 0.02
    train_freq: 1
    gradient_steps: 1
    policy_kwargs: {net_arch: [256, 256]}
  ppo:
    n_steps: 512
    batch_size: 256
    learning_rate: 0.0003
    gamma: 0.98
    gae_lambda: 0.95
    ent_coef: 0.0
    policy_kwargs: {net_arch: [256, 256]}
  td3:
    learning_rate: 0.0003
    buffer_size: 200000
    batch_size: 256
    learning_starts: 1000
    gamma: 0.98
morph_env/Bend-v0:
  n_envs: 4
morph_env/Curl-v0:
  n_envs: 4
morph_env/Grasp-v0:
  n_envs: 4
  sac:
    gamma: 0.99
