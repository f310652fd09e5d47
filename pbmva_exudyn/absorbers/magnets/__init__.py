"""Magnetic springs: the torque of one spring, its sizes and inertia, and the space they must fit."""
