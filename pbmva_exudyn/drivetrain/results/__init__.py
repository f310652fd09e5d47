"""The result of a run as numpy arrays with its metrics, bearing forces and plots, and the drawing
of a drivetrain's topology."""
