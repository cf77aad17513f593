"""Figures and live views of runs."""
