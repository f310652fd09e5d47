"""The exudyn system made from a resolved plant: the torsional builder, the 6-DOF level on top of
it and the user functions (symbolic in C++, or plain Python as a cross-check) that they compose."""
