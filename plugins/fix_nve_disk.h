// fix nve/disk: velocity Verlet for point masses in the xy plane only (2D), with per-type masses.
// The same scheme as fix nve, minus the z component and the per-atom mass branch: the lean
// integrator the freely cooling scene needs (pair ihs/disk relies on x(t) - x(t-dt) = dt v(t-dt/2),
// which this keeps).

#ifndef LMP_FIX_NVE_DISK_H
#define LMP_FIX_NVE_DISK_H

#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

class FixNVEDisk : public Fix {
 public:
  FixNVEDisk(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void initial_integrate(int) override;
  void final_integrate() override;
  void setup(int) override;
  void reset_dt() override;

 private:
  template <bool ALL, bool DRIFT> void kick();
  double dtv, dtf;
  std::vector<double> dtfm;    // dtf / mass per type: no division in the loops
};

}    // namespace LAMMPS_NS

#endif
