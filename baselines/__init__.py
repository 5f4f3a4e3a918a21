"""Analytic baseline controllers: runs, metrics, tables and plots."""
