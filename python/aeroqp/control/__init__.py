"""Low-level control building blocks: joint PIDs, signal filters and derivative estimators."""
