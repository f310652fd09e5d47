"""Drivetrains: the plain description (elements on named shafts, model files, settings), its
resolution into the numbers the solvers need (meshes, statics, linear modes), the exudyn builder,
the scenarios (nominal point, run-up) and the result object of numpy arrays with its metrics and
plots.
"""
