"""pbmva identify: the mesh damping ratio fitted to a measured run-up order curve."""

import dataclasses
import json

import numpy as np
import pytest

from pbmva_exudyn.absorbers.damping.identify import read_order_curve
from pbmva_exudyn.analysis.runup import runup_analysis
from pbmva_exudyn.drivetrain.description import components as c
from pbmva_exudyn.cli import main
from pbmva_exudyn.drivetrain.files.model_file import load_model

# a PI-controlled run-up through the wind turbine's order-25 mesh resonance (836 rpm) in 2 s: 52 order
# blocks, about 0.6 s CPU a run-up; the teeth stay in contact below a damping ratio of about 0.3
SHORT_RUNUP = "[runup]\nstart_speed_rpm = 700.0\nend_speed_rpm = 950.0\nramp_time_s = 2.0\n"


@pytest.fixture(scope="module")
def short_model(tmp_path_factory):
    text = open("models/wind_turbine.toml").read()
    start, end = text.index("[runup]"), text.index("[absorber]")
    path = tmp_path_factory.mktemp("identify") / "wind_short_runup.toml"
    path.write_text(text[:start] + SHORT_RUNUP + "\n" + text[end:])
    return path


def test_identification_recovers_0_35_within_5_percent_from_a_curve_with_3_percent_noise(short_model, tmp_path):
    """Measurement: the run-up simulated at zeta = 0.35, 3 % multiplicative noise; the fit starts from the
    model's own 0.707."""
    model = load_model(short_model)
    # the measurement is simulated apart from the fit's own path: the mesh's ratio set to 0.35 by hand
    plant = dataclasses.replace(model.drivetrain, elements=tuple(dataclasses.replace(e, damping_ratio=0.35)
                                                    if isinstance(e, c.GearMesh) else e
                                                    for e in model.drivetrain.elements))
    measured = runup_analysis("measured", plant, model.operating_point, model.runup, model.controller)
    speeds, amplitudes = measured.order_map.speed_rpm, measured.order_map.slice(25)
    noisy = amplitudes * (1.0 + 0.03 * np.random.default_rng(7).standard_normal(amplitudes.size))
    csv = tmp_path / "measured.csv"
    csv.write_text("speed_rpm,amplitude_N\n" + "".join(f"{s:.6f},{a:.6f}\n" for s, a in zip(speeds, noisy)))
    out = tmp_path / "fit.json"
    assert main(["identify", str(short_model), "--measured", str(csv), "--order", "25", "--controlled",
                 "--json", str(out)]) == 0
    fit = json.loads(out.read_text())
    print(fit)
    assert fit["model_damping_ratio"] == pytest.approx(0.707)
    assert fit["damping_ratio"] == pytest.approx(0.35, rel=0.05)
    # the linearised uncertainty is of the size of the noise's effect, and holds the true value
    assert 0.0005 < fit["damping_ratio_std"] < 0.02
    low, high = fit["interval_95"]
    assert low - 2 * fit["damping_ratio_std"] < 0.35 < high + 2 * fit["damping_ratio_std"]
    assert fit["rms_log_residual"] == pytest.approx(0.03, rel=0.3)
    assert fit["runups"] <= 20


@pytest.mark.parametrize("text, message", [
    ("speed_rpm,amplitude\n700,1\n", "amplitude_N: missing column"),
    ("speed_rpm,amplitude_N\n700,1\n800,nan\n900,3\n", "line 3: amplitude_N = 'nan': must be a finite number >= 0"),
    ("speed_rpm,amplitude_N\n700,1\n650,1\n900,3\n", "line 3: speed_rpm = 650.0: speeds must rise"),
    ("speed_rpm,amplitude_N\n700,1\n", "needs at least 3 rows"),
])
def test_a_bad_measurement_file_is_one_line_naming_file_key_and_value(tmp_path, capsys, text, message):
    csv = tmp_path / "m.csv"
    csv.write_text(text)
    with pytest.raises(ValueError, match=message):
        read_order_curve(csv)
    assert main(["identify", "models/wind_turbine.toml", "--measured", str(csv), "--order", "25"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and str(csv) in err and message.split(":")[0] in err
