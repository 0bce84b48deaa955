"""Sweeps: a grid over any config fields crossed with seeds, on a local pool or Ray.

:mod:`.grid` reads and checks the ``[sweep]`` table, :mod:`.tasks` is what
workers do, :mod:`.backends` where they run, :mod:`.engine` records and resumes,
:mod:`.table` writes the tidy table and the summary per grid point.
"""
