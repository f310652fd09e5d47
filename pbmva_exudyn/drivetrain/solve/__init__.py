"""Runs over a built system: the scenarios (nominal point, run-up), their start state, window
and the check of the time step."""
