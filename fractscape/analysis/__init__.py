"""Metrics built on kernel outputs (plain NumPy, serial, deterministic)."""
