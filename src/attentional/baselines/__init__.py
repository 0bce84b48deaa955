"""Deep-RL points of reference (SPEC 5, optional): policies trained on the Gymnasium env itself.

:mod:`.policy` holds what acting needs and nothing more (numpy): the
network's input made from the env's observation, and a trained PPO
policy's weights read from a plain ``.npz`` and run forward. :mod:`.agent`
puts such a policy in the place of an arbitration rule, so that a session
runs and is traced like every other. :mod:`.ppo` trains one with
Stable-Baselines3 (the extra ``baselines``: ``pip install -e '.[baselines]'``),
the only module here that imports it or torch.
"""
