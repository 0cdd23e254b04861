"""Rigid-body dynamics written in aeroqp itself (checked against Pinocchio in the tests)."""
