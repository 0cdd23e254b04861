"""Plant models that close the loop in simulation."""
