"""Designs against an uncertain or measured damping: sensitivity, robust design, identification from a run-up."""
