"""One session end to end: its config, the simulation, its trace and what is measured of it.

:mod:`.config` is the typed config of a run (world, agent, training and experiment
settings), :mod:`.simulation` builds the world, the value maps and the agent and runs
them, :mod:`.session` one session's loop, :mod:`.trace` what a session records step
by step, :mod:`.metrics` what is measured of it. Nothing here knows of the engine
that runs many sessions or of the experiments made of them.
"""
