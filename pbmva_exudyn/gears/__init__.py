"""Gears: geometry (radii, contact ratio, blank inertia), ISO 6336-1 method B mesh stiffness and
the Cai-Hayashi time-varying stiffness ``K_m(theta)``. Pure numbers, no drivetrain.
"""
