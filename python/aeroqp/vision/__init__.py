"""Vision-based trajectory compensation of seed 001: camera model, visual tracking, compensation, following."""
