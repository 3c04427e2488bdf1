"""driver/scene.py's command builder: the one text of the LAMMPS scene (box, pair style,
integrator), the same as lammps_inputs/in.cooling_gas runs for the driver (pure text, no LAMMPS)."""
import re

from driver import scene
from driver.settings import RunSettings


def _script_lines(variables: dict) -> set[str]:
    """in.cooling_gas's lines with the driver's -var values put in: the quotes and `&` of its
    if/else blocks dropped, runs of spaces made one (LAMMPS reads words)."""
    text = scene.SCRIPT.read_text()
    text = re.sub(r"\$\{(\w+)\}", lambda m: variables[m.group(1)], text)
    lines = set()
    for line in text.splitlines():
        line = line.split("#")[0].strip().rstrip("&").strip().strip('"')
        for word in ("if ", "elif ", "else"):
            if line.startswith(word):
                line = ""
        if line:
            lines.add(" ".join(line.split()))
    return lines


def test_the_driver_script_runs_the_builders_commands():
    # not the defaults (alpha, calibrate, skin): every value must reach the script's lines
    settings = RunSettings(N=100, alpha=0.7, calibrate=False, skin=0.3)
    variables = scene.script_variables(settings, scene.SCRIPT)   # any path: only its text
    script = _script_lines(variables)
    # the disks' box (start python), pair style, integrator: every line as the script has it
    built = (scene.box_commands(settings.box_length) + scene.interaction_commands(settings))
    assert [line for line in built if line not in script] == []
    assert "pair_style ihs/disk calibrate no" in built


def test_a_run_json_without_calibrate_or_skin_gets_runsettings_defaults():
    # one default: RunSettings' (the viscosity rebuild once took calibrate True on its own)
    values = {"alpha": 0.85, "contact_time": 0.02, "diameter": 1.0, "dt": 0.002}
    lines = scene.interaction_commands(values)
    defaults = RunSettings()
    assert f"pair_style ihs/disk calibrate {'yes' if defaults.calibrate else 'no'}" in lines
    assert f"neighbor {defaults.skin!r} bin" in lines
    assert scene.interaction_commands({**values, "calibrate": False})[1] == \
        "pair_style ihs/disk calibrate no"


def test_numbers_are_written_to_read_back_to_the_same_double():
    alpha = 0.1 + 0.2        # 0.30000000000000004: %g would round it
    line = scene.pair_commands(alpha, contact_time=1.0, diameter=1.0, calibrate=False)[2]
    assert line == "pair_coeff * * restitution 0.30000000000000004 contact_time 1.0 diameter 1.0"
