/* eild-lmp: fix ID group eild/jacket xc yc pvar area vfollow (the triaxial test's membrane on the mantle). */
#ifndef EILD_FIX_JACKET_H
#define EILD_FIX_JACKET_H

#include "fix.h"

namespace LAMMPS_NS {

class FixJacket : public Fix {
 public:
  FixJacket(class LAMMPS *, int, char **);
  ~FixJacket() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_force(int) override;
  double compute_scalar() override;

 private:
  double xc, yc;       // the axis (parallel to z) [m]
  double area;         // each sphere's share of the lateral surface [m^2]
  double vfollow;      // the membrane's largest inward speed [m/s]
  char *pvar;          // the equal-style variable holding the pressure [Pa]
  int ivar;
  void inward(int i, double &ux, double &uy, bool &on) const;
};

}    // namespace LAMMPS_NS

#endif
