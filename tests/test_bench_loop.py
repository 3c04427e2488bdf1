"""benchmarks/bench_loop.py: each variant changes exactly its line of the scene's input script,
and a run's end is read from the line LAMMPS prints, not from the echoed command."""

from __future__ import annotations

import pytest


@pytest.mark.parametrize("name", ["every5", "sort1000", "comm2"])
def test_variant_script_replaces_its_line_of_the_scene(tmp_path, name):
    from benchmarks.bench_loop import SCRIPT, VARIANTS, variant_script
    (old, new), = VARIANTS[name][1]
    text = variant_script(name, tmp_path).read_text()
    assert text.count(new) == 1
    assert text.replace(new, old) == SCRIPT.read_text()


def test_variant_naming_a_line_the_scene_lacks_is_refused(tmp_path, monkeypatch):
    from benchmarks import bench_loop
    monkeypatch.setitem(bench_loop.VARIANTS, "bogus", ({}, [("no such line", "x")]))
    with pytest.raises(SystemExit, match="variant bogus: line 'no such line' not in"):
        bench_loop.variant_script("bogus", tmp_path)


def test_scene_end_is_the_printed_line_not_the_echoed_command(tmp_path):
    from benchmarks.bench_loop import physics
    log = tmp_path / "log"
    log.write_text('print "cooling gas: finished (reason $(f_rescale[11])) at tau $(f_rescale[1])"\n'
                   "cooling gas: finished (reason 1) at tau 600 t 8.4e5 E_real 3.6e-09\n")
    assert physics("yes", log) == "tau 600 t 8.4e5 E_real 3.6e-09"


def test_bare_end_is_the_last_thermo_row(tmp_path):
    from benchmarks.bench_loop import physics
    log = tmp_path / "log"
    log.write_text("   Step   KinEng\n         0   0.9975   0   0   0   0\n"
                   "    300000   0.9975   0   157.1475   14.93   0\nLoop time of 1.5\n")
    assert physics("bare", log).endswith("300000 0.9975 0 157.1475 14.93 0")
