"""Analyses over many runs: steady-state sweeps over speed and torque, run-ups with their order
analysis, the comparison of several absorber systems and its figures.
"""
