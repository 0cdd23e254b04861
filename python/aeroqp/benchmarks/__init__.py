"""Closed-loop benchmarks of aeroqp's control step, alone or side by side with Pink, mink, PlaCo, DAQP's
hierarchical mode and EmbodiK, on the same robots, tasks, limits and moving target.

``aeroqp bench`` times aeroqp on the three robots (GIRONA500, ARCAS, the seed 001 octocopter) in free space
and with active joint limits; ``aeroqp bench --peers`` adds every peer whose library imports here (``pip
install aeroqp[peers]``, or ``make bench-peers`` for its own venv). Modules: :mod:`.problem` (robots as peer
models, tasks, target, limits), :mod:`.harness` (the timed closed loop and its metrics), :mod:`.robots`,
:mod:`.solvers` (one adapter per library) and :mod:`.run` (runs, tables, JSON). Problems and results:
bench/peers/README.md in the source tree.
"""
