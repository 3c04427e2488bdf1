"""driver/rescaling.py: the settings -> fix ihs/rescale variables, and the rules' names.

The rescaling math itself is the plugin's (plugins/rescale_kernels.h): tests/test_fix_rescale.py."""

import math
import re
from pathlib import Path

import pytest

from driver.rescaling import (FIX_COLUMNS, FIX_VECTOR, RESCALE_RULES, STALL_RATIO,
                              fix_variables)
from driver.settings import RunSettings

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = (ROOT / "lammps_inputs" / "in.cooling_gas").read_text()
HEADER = (ROOT / "plugins" / "fix_ihs_rescale.h").read_text()


def test_every_fix_variable_of_the_script_is_set_and_no_other():
    fix_line = next(line for line in SCRIPT.splitlines() if "ihs/rescale rule" in line)
    used = set(re.findall(r"\$\{(\w+)\}", fix_line)) - {"tc"}      # tc: the pair's variable
    assert used == set(fix_variables(RunSettings()))


def test_values_read_back_to_the_settings():
    s = RunSettings(dump_tau=(0.0, 1.5, 10.0), tau_end=None, t_end=3.25, rescale="energy")
    v = fix_variables(s)
    assert v["rule"] == "energy" and v["tau_end"] == "none" and float(v["t_end"]) == 3.25
    assert v["E_end"] == "none"
    assert float(v["omega_ref"]) == s.omega_ref and float(v["record_spacing"]) == s.chunk_tau
    assert float(v["rate0"]) == s.omega0 / math.sqrt(s.T0)
    assert float(v["stall_ratio"]) == STALL_RATIO
    assert v["dump_tau"].split() == ["3", "0.0", "1.5", "10.0"]
    assert fix_variables(RunSettings(dump_tau=()))["dump_tau"] == "0"


def test_the_names_are_the_fixs_own_in_its_order():
    # the enums of fix_ihs_rescale.h: V_TAU .. V_RECORD_INDEX, R_STEP .. R_DISSIPATED
    vector = re.search(r"enum \{\s*(V_TAU.*?)NVECTOR", HEADER, re.S).group(1)
    columns = re.search(r"enum \{ (R_STEP.*?)NCOLS", HEADER, re.S).group(1)
    assert len(re.findall(r"V_\w+", vector)) == len(FIX_VECTOR)
    assert len(re.findall(r"R_\w+", columns)) == len(FIX_COLUMNS)
    spelled = {"time": "t", "energy": "E"}
    names = [w.lower() for w in re.findall(r"R_(\w+)", columns)]
    assert [spelled.get(w, w) for w in names] == list(FIX_COLUMNS)


@pytest.mark.parametrize("rule", RESCALE_RULES)
def test_the_rules_are_the_fixs(rule):
    assert f'value == "{rule}"' in (ROOT / "plugins" / "fix_ihs_rescale.cpp").read_text()
