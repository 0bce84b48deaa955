"""The engine: runs sessions and keeps their results, knowing nothing of any experiment.

:mod:`.grid` reads and checks a sweep's ``[sweep]`` table and lists its
simulations, :mod:`.tasks` is what workers do, :mod:`.backends` where they run
(a local pool, or Ray through :mod:`.ray_backend`), :mod:`.sweep` records and
resumes, :mod:`.table` writes the tidy table and the summary per grid point,
:mod:`.run` is the skeleton every experiment runs on. Results folders, their lock
and their records are :mod:`.folder`, :mod:`.lock`, :mod:`.record` and
:mod:`.records`; :mod:`.provenance` says what made them.
"""
