"""Drivetrains, one sub-package per concern, each importing only those listed before it:
``description`` (what the user describes), ``plant`` (the description resolved once, and its
linear analyses), ``build`` (the exudyn system) and ``files`` (model files, saved results),
``results`` (the result object, its metrics and plots), ``solve`` (the scenarios).
"""
