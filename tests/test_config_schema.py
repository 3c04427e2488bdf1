"""The config schema (workflow/schemas/config.schema.yaml) refuses bad values, naming the field.

Validation goes through snakemake.utils.validate, exactly as the Snakefile does it, on the
shipped configs merged the way snakemake merges them (config.yaml, then --configfile).
"""
import copy
from pathlib import Path

import pytest
import yaml
from snakemake.exceptions import WorkflowError
from snakemake.utils import update_config, validate

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = str(ROOT / "workflow" / "schemas" / "config.schema.yaml")


def load(name):
    return yaml.safe_load((ROOT / name).read_text())


def merged(*names):
    config = {}
    for name in names:
        update_config(config, load(name))
    return config


@pytest.mark.parametrize("names", [("config.yaml",), ("config.yaml", "config/paper.yaml"),
                                   ("config.yaml", "config/test.yaml")])
def test_shipped_configs_are_valid(names):
    validate(merged(*names), SCHEMA)


def test_paper_config_covers_the_vortex_window():
    # the sweep needs >= 6 sizes including the reference scene N = 400
    paper = merged("config.yaml", "config/paper.yaml")
    assert len(paper["N"]) >= 6 and 400 in paper["N"]
    assert len(paper["seeds"]) >= 2


# (field, bad value, text the error must contain besides the field name)
BAD_VALUES = [
    ("phi", 0.0, "minimum"),
    ("phi", 0.8, "maximum"),
    ("phi", "0.4", "type"),
    ("alpha", 0.0, "minimum"),
    ("alpha", 1.2, "maximum"),
    ("kappa", 0.0, "minimum"),
    ("kappa", 0.6, "maximum"),
    ("steps_per_contact", 4, "minimum"),
    ("steps_per_contact", 20.5, "type"),
    ("N", [], "non-empty"),
    ("N", [1, 100], "minimum"),
    ("N", [100.5], "type"),
    ("N", [100, 100], "unique"),
    ("seeds", [], "non-empty"),
    ("seeds", ["one"], "type"),
    ("seeds", 1, "type"),
    ("tau_end", 0, "minimum"),
    ("dump_tau", [0, 10], "minimum"),
    ("ranks", 0, "minimum"),
    ("launcher", "", "non-empty"),
    ("preset", "slow", "is not one of"),
    ("results", 3, "type"),
    ("chunk_tau", -1.0, "minimum"),
    ("theory_figures", "yes", "type"),
]


@pytest.mark.parametrize("field, value, reason", BAD_VALUES)
def test_bad_value_is_refused_naming_the_field(field, value, reason):
    config = merged("config.yaml")
    config[field] = value
    with pytest.raises(WorkflowError) as error:
        validate(config, SCHEMA)
    message = str(error.value)
    assert f"['{field}']" in message
    assert reason in message


def test_unknown_key_is_refused_naming_it():
    config = merged("config.yaml")
    config["temperature"] = 1.0
    with pytest.raises(WorkflowError, match="'temperature' was unexpected"):
        validate(config, SCHEMA)


def test_missing_required_key_is_refused_naming_it():
    config = merged("config.yaml")
    del config["alpha"]
    with pytest.raises(WorkflowError, match="'alpha' is a required property"):
        validate(config, SCHEMA)


def test_bad_preset_table_entry_is_refused():
    config = merged("config.yaml")
    config["presets"] = copy.deepcopy(config["presets"])
    config["presets"]["fast"]["steps_per_contact"] = 2
    with pytest.raises(WorkflowError) as error:
        validate(config, SCHEMA)
    assert "steps_per_contact" in str(error.value)


def test_defaults_fill_optional_keys():
    # keys left out of a config get the schema default (one place for optional defaults)
    config = merged("config.yaml")
    for key in ("preset", "chunk_tau", "figure_runs", "theory_figures", "convergence"):
        config.pop(key, None)
    validate(config, SCHEMA)
    assert config["preset"] is None and config["chunk_tau"] is None
    assert config["figure_runs"] == [] and config["theory_figures"] is True
    assert config["convergence"] == {"enabled": False, "args": []}


def test_schema_ranges_are_the_drivers():
    # the schema repeats the driver's limits (JSON cannot import them): they must agree, and
    # check_run_settings in the workflow applies the driver's rules at plan time anyway
    from driver.settings import MAX_KAPPA, MAX_PHI, MIN_STEPS_PER_CONTACT
    props = yaml.safe_load(Path(SCHEMA).read_text())["properties"]
    assert props["phi"]["maximum"] == MAX_PHI
    assert props["kappa"]["maximum"] == MAX_KAPPA
    assert props["steps_per_contact"]["minimum"] == MIN_STEPS_PER_CONTACT
    preset = props["presets"]["patternProperties"]["^(fast|balanced|precise)$"]["properties"]
    assert preset["kappa"]["maximum"] == MAX_KAPPA
    assert preset["steps_per_contact"]["minimum"] == MIN_STEPS_PER_CONTACT
