"""Absorbers on a drivetrain: magnetic springs and the PBMVA design (hot starts, evaluation log,
optimizer backends, the design study's optimizer), the Den Hartog TMD, and the named systems of
the comparison. The optimizer only changes the description and reads a result's metrics.
"""
