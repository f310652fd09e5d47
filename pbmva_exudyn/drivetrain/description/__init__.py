"""What the user describes: shafts and their elements (inertias, gears, meshes, planetary stages,
bearings, drives, loads, absorbers) and the settings of a run. Plain dataclasses, no exudyn."""
