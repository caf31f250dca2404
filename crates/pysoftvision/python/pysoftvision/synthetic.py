"""Deterministic synthetic scenes for the paper's experiments (same seed, same pixels)."""

__all__: list = []
