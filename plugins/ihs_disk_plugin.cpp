// Plugin entry point: registers pair_style ihs/disk, fix nve/disk and fix ihs/rescale with LAMMPS ("plugin load ihsdiskplugin.so").
//
// The wheel ships no lammpsplugin.h, so the documented plugin ABI ("Writing plugins" in the
// LAMMPS manual) is declared here.

#include "lammps.h"
#include "fix_ihs_rescale.h"
#include "fix_nve_disk.h"
#include "pair_ihs_disk.h"

using namespace LAMMPS_NS;

extern "C" {
typedef void *(lammpsplugin_factory1) (void *);
typedef void *(lammpsplugin_factory2) (void *, int, char **);
typedef struct {
  const char *version;
  const char *style;
  const char *name;
  const char *info;
  const char *author;
  union {
    lammpsplugin_factory1 *v1;
    lammpsplugin_factory2 *v2;
  } creator;
  void *handle;
} lammpsplugin_t;
typedef void (*lammpsplugin_regfunc)(lammpsplugin_t *, void *);
void lammpsplugin_init(void *lmp, void *handle, void *regfunc);
}

static Pair *ihs_disk_creator(LAMMPS *lmp)
{
  return new PairIHSDisk(lmp);
}

static Fix *ihs_rescale_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixIHSRescale(lmp, argc, argv);
}

static Fix *nve_disk_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixNVEDisk(lmp, argc, argv);
}

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  lammpsplugin_t plugin;
  auto register_plugin = (lammpsplugin_regfunc) regfunc;
  // the host's own version string: this plugin is built against the wheel it is loaded into
  plugin.version = static_cast<LAMMPS *>(lmp)->version;
  plugin.style = "pair";
  plugin.name = "ihs/disk";
  plugin.info = "ihs/disk: linear spring-dashpot smooth inelastic disks with exact restitution v1.0";
  plugin.author = "ihs-vortex project";
  plugin.creator.v1 = (lammpsplugin_factory1 *) &ihs_disk_creator;
  plugin.handle = handle;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "nve/disk";
  plugin.info = "nve/disk: 2D velocity Verlet for point masses with per-type masses v1.0";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &nve_disk_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.name = "ihs/rescale";
  plugin.info = "ihs/rescale: clocks and uniform velocity rescaling of the freely cooling gas v1.0";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &ihs_rescale_creator;
  (*register_plugin)(&plugin, lmp);
}
