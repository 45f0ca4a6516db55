"""Metrics built on kernel outputs (plain NumPy, serial, deterministic)."""

__all__ = ["dimension", "hurst", "slope_stats", "utilisation", "vegetation"]
