"""Figures of run directories (matplotlib, SI units)."""
