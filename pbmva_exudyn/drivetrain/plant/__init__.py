"""The description resolved once into the numbers the solvers need (the plant: inertias, meshes,
ratios), and the linear analyses over it: statics, torsional and lateral modes, the mode table."""
