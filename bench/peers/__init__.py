"""Side-by-side benchmark of aeroqp against Pink, mink, PlaCo, DAQP's hierarchical mode and EmbodiK.

Run with ``make bench-peers`` (its own venv) or ``PYTHONPATH=bench python -m peers``; see README.md.
"""
