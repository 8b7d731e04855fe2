"""Provenance (issue 15, item 6): summary.json and the manifest record every setting
and input (files with their SHA-256), the softsoil version and the full command
line; plot titles name a model and a closure that are not the defaults."""
import hashlib
import json

import terrain
from scenarios import cli
from scenarios.io import output
from scenarios.tow_test import TowTestSettings, variant_label

#: a short tow test (it ends before the standstill: an invalid test, exit 4, but written)
SHORT = ["--max-time", "4", "--brake-distance", "5.5", "--no-progress"]


def test_summary_and_manifest_record_every_setting_and_input(tmp_path, capsys):
    soil_file = tmp_path / "soils.toml"
    soil_file.write_text("[soil.wet]\nk = 2.0e6\nn = 0.8\nc = 9000.0\nphi = 0.4\n"
                         "K = 0.02\n")
    out = tmp_path / "run"
    args = ["tow-test", "--soil", "wet", "--soil-file", str(soil_file), "--pressure", "2.5",
            "--model", "extended", "--closure", "stiffness", "--fresh-start",
            "--step", "0.004", "--brake-rate", "3000", "--out", str(out), *SHORT]
    assert cli.main(args) in (0, 4)
    s = json.loads((out / "summary.json").read_text())
    settings = s["settings"]
    assert settings["model"] == "extended" and settings["closure"] == "stiffness"
    assert settings["time_step_s"] == 0.004 and settings["fresh_start"] is True
    assert settings["brake"]["force_rate_N_s"] == 3000.0
    assert settings["brake"]["start_distance_m"] == 5.5 and settings["max_time_s"] == 4.0
    assert settings["inflation_Pa"] == 2.5e5
    assert settings["soil"]["k"] == 2.0e6 and settings["soil"]["c"] == 9000.0
    assert settings["tires"][0]["diameter"] > 0 and settings["tires"][0]["name"]
    assert settings["truck"] == s["truck"]
    digest = hashlib.sha256(soil_file.read_bytes()).hexdigest()
    prov = s["provenance"]
    assert prov["softsoil"] == output.softsoil_version()
    assert prov["inputs"]["--soil-file"] == {"path": str(soil_file.resolve()), "sha256": digest}
    assert prov["command"].startswith("softsoil tow-test --soil wet --soil-file ")
    assert prov["command"].endswith("--no-progress")
    manifest = output.read_manifest(out)
    assert manifest["command"] == prov["command"] and manifest["subcommand"] == "tow-test"
    assert manifest["inputs"]["--soil-file"]["sha256"] == digest


def test_a_model_with_options_is_recorded_by_its_switches(tmp_path):
    """--multipass and --bulldozing make the model a terrain.models.ModelOptions; the
    summary records its switches (it ended in a traceback: not JSON serialisable)."""
    out = tmp_path / "run"
    args = ["tow-test", "--model", "extended", "--bulldozing", "bekker", "--multipass",
            "--out", str(out), *SHORT]
    assert cli.main(args) in (0, 4)
    model = json.loads((out / "summary.json").read_text())["settings"]["model"]
    assert model["multipass"] is True and model["bulldozing_form"] == "bekker"
    assert model["bulldozing"] is True and model["slip_sinkage"] is True


def test_plot_titles_name_a_model_and_closure_that_are_not_the_defaults():
    loam = terrain.SOILS["loam"]
    assert variant_label(TowTestSettings(soil=loam, inflation=2.5e5)) == ""
    assert variant_label(TowTestSettings(soil=loam, inflation=2.5e5, model="extended")) == \
        " (extended model)"
    both = variant_label(TowTestSettings(soil=loam, inflation=2.5e5, model="extended",
                                         closure="stiffness"))
    assert both == " (extended model, stiffness closure)"
