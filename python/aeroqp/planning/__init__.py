"""Trajectory and path planning."""
