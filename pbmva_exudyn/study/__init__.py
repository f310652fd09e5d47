"""Studies with files and reports: ``pbmva reproduce`` (the paper study and its sections), the
Table 3 design study, the run-up and sweep commands, and the report renderer.
"""
