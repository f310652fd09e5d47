"""`pbmva reproduce`: the paper study and its extensions as report sections (Table 3, comparisons, sweeps,
helical, NREL 5 MW, 6-DOF), and the report they write."""
