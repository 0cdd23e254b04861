"""Contact force control (seed 002 section III): adaptive admittance and the feed-forward thrust wrench."""

from aeroqp.force.admittance import N_AXES, AdmittanceModel, AdmittanceParams
from aeroqp.force.feedforward import feedforward_wrench

__all__ = ["N_AXES", "AdmittanceModel", "AdmittanceParams", "feedforward_wrench"]
