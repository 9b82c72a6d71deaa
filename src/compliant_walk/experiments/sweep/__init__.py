"""``compliant-walk sweep``: many runs of one scenario over grids and random draws of its keys.

``config`` reads SWEEP.toml, ``plan`` lists the runs, ``executor`` runs them on a local
process pool or Ray, ``results`` appends results.csv, ``report`` writes sweep.md and plots.
"""
