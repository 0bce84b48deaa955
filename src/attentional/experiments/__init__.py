"""The experiments: each a grid of cases run on the engine, with its summary and report."""
