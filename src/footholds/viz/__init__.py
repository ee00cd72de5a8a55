"""Figures (matplotlib, imported lazily): nothing in the math core plots."""
