"""driver/lammps_instance.py: LAMMPS instances with the plugin, and MPI's start where SLURM's PMI
variables outlived their socket (snakemake's job step closes inherited descriptors)."""
import os
import subprocess
import sys
from pathlib import Path

from driver.lammps_instance import PMI_VARIABLES, forget_lost_pmi

ROOT = Path(__file__).resolve().parents[1]


def closed_descriptor() -> int:
    read, write = os.pipe()
    os.close(read)
    os.close(write)
    return read


def test_pmi_variables_of_a_closed_socket_are_dropped():
    environ = {"PMI_FD": str(closed_descriptor()), "PMI_RANK": "0", "PMI_SIZE": "1",
               "PMI_JOBID": "7.0", "SLURM_JOB_ID": "7"}
    assert forget_lost_pmi(environ)
    assert not set(PMI_VARIABLES) & set(environ) and environ["SLURM_JOB_ID"] == "7"


def test_an_open_pmi_socket_is_kept():
    read, write = os.pipe()
    try:
        environ = {"PMI_FD": str(read), "PMI_RANK": "0"}
        assert not forget_lost_pmi(environ)
        assert environ == {"PMI_FD": str(read), "PMI_RANK": "0"}
    finally:
        os.close(read)
        os.close(write)


def test_no_pmi_no_change():
    environ = {"HOME": "/root"}
    assert not forget_lost_pmi(environ) and environ == {"HOME": "/root"}


def test_a_lammps_instance_starts_where_the_pmi_socket_was_lost():
    # what the analysis met in a SLURM job step: MPICH aborted in MPI_Init ("PMI_Init returned
    # -1") on PMI variables whose descriptor its parent had closed
    env = dict(os.environ, PMI_FD=str(closed_descriptor()), PMI_RANK="0", PMI_SIZE="1",
               PMI_JOBID="7.0", PYTHONPATH=str(ROOT))
    code = ("from driver.lammps_instance import new_lammps; lmp = new_lammps(); "
            "lmp.command('units lj'); print('ok', lmp.extract_setting('world_size'))")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0 and out.stdout.split() == ["ok", "1"], out.stderr[-1500:]


def test_lammps_is_imported_without_its_console_scripts_metadata_read():
    # lammps.executable reads mpich's file list via importlib.metadata (~0.06 s of start-up);
    # the driver's instances skip it, a later explicit import still gets the real module
    code = ("import sys\nfrom driver.lammps_instance import lammps_module\n"
            "lmp = lammps_module().lammps(cmdargs=['-screen', 'none', '-log', 'none'])\n"
            "lmp.command('units lj'); lmp.close()\n"
            "skipped = [m for m in ('importlib.metadata', 'lammps.executable') if m in sys.modules]\n"
            "import lammps.executable\nprint(skipped, hasattr(lammps.executable, 'lmp'))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True, cwd=ROOT)
    assert done.stdout.strip() == "[] True", done.stderr[-2000:]
