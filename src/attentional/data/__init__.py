"""Data shipped with the package: maps, scenarios and the goals tree."""
