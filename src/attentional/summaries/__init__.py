"""What each run's ``summary.json`` holds, as typed data: one model per kind of run.

The models are plain data (like Ray Tune's result grid, they know nothing of
what ran): the experiments build them, :func:`~.files.write_summary` writes them,
:func:`~.files.read_summary` reads them back, and the reports, plots and ``show``
read their attributes. They sit below ``engine/``, ``experiments/`` and ``viz/``,
which all use them, and import none of them.
"""
