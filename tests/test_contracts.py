"""Tests of physics/contracts.py: the dump names, the JSON number encoding, the atomic writes and
the (positions, L) normaliser, and that each contract is typed there only."""

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from physics import contracts, units
from physics.contracts import (dump_name, dump_tau, encode_json, finite_or_none, json_ready,
                               number, positions_in_box, read_json, write_atomic,
                               write_json_atomic)

ROOT = Path(__file__).resolve().parents[1]


# ---------------------------------------------------------------- dump names
@pytest.mark.parametrize("tau", [0.0, 1.0, 4.0, 12.5, 200.0, 1000.0, 99999.99])
def test_dump_name_round_trip(tau):
    assert dump_tau(dump_name(tau)) == tau
    assert dump_tau(Path("dumps") / dump_name(tau)) == tau       # a path reads like its name


def test_dump_name_is_the_drivers_format():
    assert dump_name(4.0) == "tau_00004.00.dump" and dump_name(1234.5) == "tau_01234.50.dump"


def test_gz_dumps_are_named_and_read_back_by_their_suffix(tmp_path):
    name = dump_name(12.5, "gz")
    assert name == "tau_00012.50.dump.gz" and dump_tau(name) == 12.5
    with pytest.raises(ValueError, match=r"dump_format must be one of \['gz', 'text'\]"):
        dump_name(1.0, "bz2")
    text = "ITEM: TIMESTEP\n7\n"
    for fmt in contracts.DUMP_FORMATS:
        path = tmp_path / dump_name(1.0, fmt)
        with contracts.open_dump(path.with_name(path.name + ".tmp"), "wt") as f:   # as written
            f.write(text)
        path.with_name(path.name + ".tmp").rename(path)
        with contracts.open_dump(path, "rt") as f:
            assert f.read() == text
    gz = (tmp_path / dump_name(1.0, "gz")).read_bytes()
    assert gz[:2] == b"\x1f\x8b" and gz[4:8] == b"\0\0\0\0"   # gzip, mtime 0: same bytes


@pytest.mark.parametrize("name", ["tau_4.dump", "frames.csv", "tau_00004.00.dump.tmp", ""])
def test_dump_tau_refuses_other_names(name):
    with pytest.raises(ValueError, match="is not named tau_"):
        dump_tau(name)


# ---------------------------------------------------------------- JSON numbers
def test_nan_and_inf_are_null_and_null_reads_as_nan():
    data = {"a": math.nan, "b": [math.inf, -math.inf, 1.5], "c": np.float64("nan"),
            "d": np.float32(2.0), "e": np.int64(3), "f": (1, None), "g": "text", "h": True,
            "i": np.array([0.5, np.nan])}
    text = encode_json(data)
    assert "NaN" not in text and "Infinity" not in text and text.endswith("\n")
    back = json.loads(text)
    assert back == {"a": None, "b": [None, None, 1.5], "c": None, "d": 2.0, "e": 3,
                    "f": [1, None], "g": "text", "h": True, "i": [0.5, None]}
    assert type(back["e"]) is int                       # integers stay integers
    assert math.isnan(number(back["a"])) and number(back["b"][2]) == 1.5
    assert finite_or_none(None) is None and finite_or_none(np.float64(2)) == 2.0


def test_json_ready_leaves_the_original_untouched():
    data = {"x": [math.nan]}
    json_ready(data)
    assert math.isnan(data["x"][0])


def test_read_json_names_the_file(tmp_path):
    assert read_json(tmp_path / "absent.json") is None
    bad = tmp_path / "bad.json"
    bad.write_text('{"a": 1')
    with pytest.raises(ValueError, match=f"{bad} is not valid JSON"):
        read_json(bad)
    bad.write_text("[1, 2]")
    with pytest.raises(ValueError, match="holds a JSON list, not an object"):
        read_json(bad)


# ---------------------------------------------------------------- atomic writes
def test_atomic_write_round_trip(tmp_path):
    path = write_json_atomic(tmp_path / "x.json", {"b": math.nan, "a": 1}, sort_keys=True)
    assert path.read_text() == '{\n "a": 1,\n "b": null\n}\n'
    assert read_json(path) == {"a": 1, "b": None}
    assert list(tmp_path.iterdir()) == [path]           # no tmp file left behind


@pytest.mark.parametrize("failure", [OSError("No space left on device"), KeyboardInterrupt()])
def test_a_failed_write_leaves_the_old_file(tmp_path, monkeypatch, failure):
    path = tmp_path / "summary.json"
    write_json_atomic(path, {"old": 1})
    real_fsync = contracts.os.fsync

    def fail_mid_write(fd):          # the new text is in the tmp file, not yet on disk
        raise failure
    monkeypatch.setattr(contracts.os, "fsync", fail_mid_write)
    with pytest.raises(type(failure)):
        write_atomic(path, encode_json({"new": 2}))
    monkeypatch.setattr(contracts.os, "fsync", real_fsync)
    assert read_json(path) == {"old": 1}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["summary.json"]


def test_data_json_cannot_hold_leaves_no_file(tmp_path):
    with pytest.raises(TypeError):
        write_json_atomic(tmp_path / "x.json", {"a": object()})
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- (positions, L)
def test_positions_in_box_wraps_and_casts():
    positions, L = positions_in_box([[-1e-17, 3.0], [7.0, -2.0], [15.5, 1]], np.float32(7.0))
    assert positions.dtype == np.float64 and type(L) is float and L == 7.0
    assert np.all((positions >= 0) & (positions < L))   # np.mod(-1e-17, 7) alone rounds to 7
    np.testing.assert_array_equal(positions[1:], [[0.0, 5.0], [1.5, 1.0]])


@pytest.mark.parametrize("positions, L, n_min, message", [
    (np.zeros((3,)), 5.0, 1, r"positions must have shape \(N >= 1, 2\), got \(3,\)"),
    (np.zeros((4, 3)), 5.0, 1, r"positions must have shape \(N >= 1, 2\), got \(4, 3\)"),
    (np.zeros((1, 2)), 5.0, 2, r"positions must have shape \(N >= 2, 2\), got \(1, 2\)"),
    (np.zeros((2, 2)), 0.0, 1, r"L \(box length\) must be a finite number > 0, got 0.0"),
    (np.zeros((2, 2)), math.inf, 1, r"L \(box length\) must be a finite number > 0, got inf"),
    (np.zeros((2, 2)), [5.0], 1, r"L \(box length\) must be a finite number > 0"),
    (np.zeros((2, 2)), None, 1, r"L \(box length\) must be a finite number > 0, got None"),
    (np.array([[0.0, math.nan]]), 5.0, 1, "positions must be finite"),
])
def test_positions_in_box_refusals(positions, L, n_min, message):
    with pytest.raises(ValueError, match=message) as refused:
        positions_in_box(positions, L, n_min=n_min)
    assert "\n" not in str(refused.value)


def test_units_are_physics_units():
    assert (contracts.MASS, contracts.T0, contracts.DIMENSION, contracts.DIAMETER) == \
        (units.MASS, units.T0, units.DIMENSION, units.DIAMETER)


# ---------------------------------------------------------------- one place each
def _project_lines(pattern):
    regex = re.compile(pattern)
    return [f"{p.relative_to(ROOT)}:{n}"
            for folder in ("driver", "analysis", "physics", "tests", "workflow", "scripts")
            for p in sorted((ROOT / folder).rglob("*.py"))
            if p.name not in ("contracts.py", "units.py", "test_contracts.py")
            for n, line in enumerate(p.read_text().splitlines(), 1) if regex.search(line)]


# a file where a pattern may stay, and why
GOLDEN_DUMP = {"tests/test_reading.py"}     # a dump as literal bytes: the reader's fixed input


@pytest.mark.parametrize("pattern, allowed", [
    (r"tau_\{[^}]*08\.2f", set()),                                    # the dump name
    (r"\"file\", \"step\", \"tau\"|file,step,tau,t", set()),          # frames.csv's columns
    (r"\"t_sim\", \"t\"|step,t_sim,t,", set()),                        # timeseries.csv's columns
    (r"id type x y z vx|\"id\", \"type\", \"x\"", GOLDEN_DUMP),        # a dump's atom columns
    (r"^\s*(MASS|T0|DIMENSION|D|DEFAULT_MASS) = [0-9]", set()),       # units (physics/units.py)
])
def test_each_contract_is_typed_once(pattern, allowed):
    assert [hit for hit in _project_lines(pattern) if hit.split(":")[0] not in allowed] == []


# ---------------------------------------------------------------- the computed-result guard
def test_a_result_read_before_compute_names_the_class_and_the_property():
    class Measure:
        def compute(self):
            self._computed = True
            return self

        @property
        @contracts.requires_compute
        def value(self):
            return 42

    with pytest.raises(RuntimeError, match=r"^Measure\.value is read before compute\(\): "
                                           r"call Measure\.compute\(\.\.\.\) first$"):
        Measure().value
    assert Measure().compute().value == 42


@pytest.mark.parametrize("make, read", [
    ("analysis.measure.fields:CoarseGrainedFields()", "T_bar"),
    ("analysis.measure.fourier:GridFFT(8)", "spectrum"),
    ("analysis.models.rheology:UniformShearRheology(0.85, 0.4)", "reduced_viscosity"),
    ("analysis.stages.viscosity:ShearViscosity()", "windows"),
    ("analysis.stages.sweep:SizeSweep()", "summary"),
])
def test_every_computed_class_uses_the_one_guard(make, read):
    import importlib
    module, expression = make.split(":")
    instance = eval(expression, vars(importlib.import_module(module)))
    with pytest.raises(RuntimeError, match=rf"^{type(instance).__name__}\.{read} is read before"):
        getattr(instance, read)
