"""Training and evaluation of agents on morph_env (needs the ``rl`` extra)."""
