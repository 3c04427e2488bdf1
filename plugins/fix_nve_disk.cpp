#include "fix_nve_disk.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "update.h"

using namespace LAMMPS_NS;
using namespace FixConst;

FixNVEDisk::FixNVEDisk(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
{
  if (narg != 3) error->all(FLERR, "fix nve/disk takes no arguments: fix ID group nve/disk");
  dynamic_group_allow = 1;
  time_integrate = 1;
}

int FixNVEDisk::setmask()
{
  return INITIAL_INTEGRATE | FINAL_INTEGRATE;
}

void FixNVEDisk::init()
{
  if (domain->dimension != 2)
    error->all(FLERR, "fix nve/disk integrates in the xy plane only: use it with 'dimension 2' (fix nve in 3D)");
  if (atom->rmass_flag)
    error->all(FLERR, "fix nve/disk uses per-type masses: use atom_style atomic (or fix nve)");
  reset_dt();
}

void FixNVEDisk::setup(int /*vflag*/)
{
  reset_dt();    // masses may have been set after init
}

void FixNVEDisk::reset_dt()
{
  dtv = update->dt;
  dtf = 0.5 * update->dt * force->ftm2v;
  dtfm.assign(atom->ntypes + 1, 0.0);
  for (int t = 1; t <= atom->ntypes; t++) dtfm[t] = dtf / atom->mass[t];
}

void FixNVEDisk::initial_integrate(int /*vflag*/)
{
  double **x = atom->x, **v = atom->v, **f = atom->f;
  const double *scale = dtfm.data();
  const int *type = atom->type, *mask = atom->mask;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double s = scale[type[i]];
    v[i][0] += s * f[i][0];
    v[i][1] += s * f[i][1];
    x[i][0] += dtv * v[i][0];
    x[i][1] += dtv * v[i][1];
  }
}

void FixNVEDisk::final_integrate()
{
  double **v = atom->v, **f = atom->f;
  const double *scale = dtfm.data();
  const int *type = atom->type, *mask = atom->mask;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double s = scale[type[i]];
    v[i][0] += s * f[i][0];
    v[i][1] += s * f[i][1];
  }
}
