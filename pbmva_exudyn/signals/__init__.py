"""Signal processing in the angle domain: resampling by shaft angle, order amplitudes and spectra,
order and frequency maps of run-ups (waterfalls). Pure numpy, no drivetrain.
"""
