/* eild-lmp: log of broken jcfpm bonds, read like store/local. Created by the bond style. */
#ifndef EILD_FIX_JCFPM_BREAKS_H
#define EILD_FIX_JCFPM_BREAKS_H

#include "fix.h"

namespace LAMMPS_NS {

class FixJCFpmBreaks : public Fix {
 public:
  // columns of the local array
  enum { STEP, ID1, ID2, CX, CY, CZ, MODE, FN, FS, NCOL };

  FixJCFpmBreaks(class LAMMPS *, int, char **);
  ~FixJCFpmBreaks() override;
  int setmask() override;
  void post_force(int) override;
  double compute_vector(int) override;
  double memory_usage() override;
  void set_totals(bigint tensile, bigint shear)
  {
    ncracks[0] = tensile;
    ncracks[1] = shear;
  }

  int interval() const { return nreset; }

  void add(double step, double id1, double id2, const double *cp, int mode, double fn, double fs);

 private:
  int nreset, ncount, nmax;
  double **buffer;
  bigint ncracks[2];    // tensile, shear on this rank since the start
};

}    // namespace LAMMPS_NS

#endif
