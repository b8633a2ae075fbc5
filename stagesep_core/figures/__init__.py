"""Figures and tables for the notebooks and the report (no physics)."""
