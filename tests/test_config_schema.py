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
                                   ("config.yaml", "config/test.yaml"),
                                   ("config.yaml", "config/diagram.yaml"),
                                   ("config.yaml", "config/test.yaml", "config/test_scenes.yaml")])
def test_shipped_configs_are_valid(names):
    validate(merged(*names), SCHEMA)


def test_diagram_config_is_the_issue_16_diagram():
    # φ 0.4, α ∈ {0.5, 0.7, 0.85, 0.95}, sizes by the theory up to a few thousand
    diagram = merged("config.yaml", "config/diagram.yaml")
    assert [(s["phi"], s["alpha"]) for s in diagram["scenes"]] == [
        (0.4, 0.5), (0.4, 0.7), (0.4, 0.85), (0.4, 0.95)]
    assert diagram["N"] == "auto" and 2000 <= diagram["auto_N"]["N_max"] <= 10000
    for scene in diagram["scenes"]:     # the classifier's late dumps: 0.75 and 1 tau_end
        assert scene["dump_tau"][-2:] == [0.75 * scene["tau_end"], scene["tau_end"]]


@pytest.mark.parametrize("scene, path, reason", [
    ({"phi": 0.8, "alpha": 0.85}, "['scenes'][0]['phi']", "maximum"),
    ({"phi": 0.4, "alpha": 0.0}, "['scenes'][0]['alpha']", "minimum"),
    ({"phi": 0.4, "alpha": 1.1}, "['scenes'][0]['alpha']", "maximum"),
    ({"phi": 0.4}, "['scenes'][0]", "'alpha' is a required property"),
    ({"phi": 0.4, "alpha": 0.85, "N": [1]}, "['scenes'][0]['N'][0]", "minimum"),
    ({"phi": 0.4, "alpha": 0.85, "N": "all"}, "['scenes'][0]['N']", "does not match '^auto$'"),
    ({"phi": 0.4, "alpha": 0.85, "steps_per_contact": 3}, "['scenes'][0]['steps_per_contact']",
     "minimum"),
    ({"phi": 0.4, "alpha": 0.85, "temperature": 2}, "['scenes'][0]", "was unexpected"),
])
def test_bad_scene_is_refused_naming_the_parameter(scene, path, reason):
    config = merged("config.yaml")
    config["scenes"] = [scene]
    with pytest.raises(WorkflowError) as error:
        validate(config, SCHEMA)
    assert path in str(error.value) and reason in str(error.value)


def test_N_is_a_list_or_auto():
    config = merged("config.yaml")
    config["N"] = "auto"
    validate(config, SCHEMA)
    config["N"] = "automatic"
    with pytest.raises(WorkflowError, match=r"does not match '\^auto\$'"):
        validate(config, SCHEMA)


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
    ("accuracy", [0.01], "type"),
    ("accuracy", 0, "less than or equal to the minimum"),
    ("accuracy", 1, "greater than or equal to the maximum"),
    ("accuracy", "fastest", "does not match"),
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
    from physics.contracts import DEFAULT_DUMP_FORMAT, DUMP_FORMATS
    assert set(props["dump_format"]["enum"]) == set(DUMP_FORMATS)
    assert props["dump_format"]["default"] == DEFAULT_DUMP_FORMAT


def test_the_smallest_N_is_the_analysis_minimum():
    # every key holding a number of disks refuses what the per-run analysis cannot serve (N = 3,
    # 5, 7 used to run and analyse, then the figures crashed): one number, the shear fit's
    from analysis.fitting.shear_fits import MIN_PARTICLES
    schema = yaml.safe_load(Path(SCHEMA).read_text())
    props = schema["properties"]
    sizes = [props["N"]["items"], schema["$defs"]["scene"]["properties"]["N"]["items"],
             props["figure_runs"]["items"], props["stiff_limit"]["properties"]["N"],
             props["auto_N"]["properties"]["N_min"]]
    assert [spec["minimum"] for spec in sizes] == [MIN_PARTICLES] * len(sizes)
    config = merged("config.yaml")
    config["N"] = [MIN_PARTICLES, 100]
    validate(config, SCHEMA)
    config["N"] = [MIN_PARTICLES - 1, 100]
    with pytest.raises(WorkflowError, match="minimum"):
        validate(config, SCHEMA)


@pytest.mark.parametrize("where", ["top", "scene"])
def test_the_elastic_gas_is_refused_with_the_reason(where):
    # alpha = 1 does not cool: no Haff law, no tail fit, B_theory 0 (it printed B N^3 ~ N^3.66)
    schema = yaml.safe_load(Path(SCHEMA).read_text())
    assert "does not cool" in schema["properties"]["alpha"]["x-reason"]
    config = merged("config.yaml")
    target = config if where == "top" else {"phi": 0.4}
    if where == "scene":
        config["scenes"] = [target]
    target["alpha"] = 0.999
    validate(config, SCHEMA)
    target["alpha"] = 1.0
    with pytest.raises(WorkflowError, match="maximum of 1"):
        validate(config, SCHEMA)


def test_accuracy_takes_a_target_or_a_preset_name_of_driver_settings():
    from driver.settings import PRESET_TARGETS
    spec = yaml.safe_load(Path(SCHEMA).read_text())["properties"]["accuracy"]
    assert spec["pattern"] == "^(" + "|".join(PRESET_TARGETS) + ")$"
    for value in (0.01, 0.5, "balanced", None):
        config = merged("config.yaml")
        config["accuracy"] = value
        validate(config, SCHEMA)
