/* eild-lmp: fix ID group eild/jacket XC YC PVAR AREA VFOLLOW

   The triaxial test's jacket (eild_lmp/loadings/triaxial.py): each sphere of the
   group is pushed towards the axis (x = XC, y = YC, along z) with the force
   p AREA, p the equal-style variable PVAR [Pa] evaluated every step, along the
   sphere's current direction to the axis, unless it moves inward faster than
   VFOLLOW [m/s]: a membrane cannot follow a sphere thrown into an opening crack,
   and such a sphere carries no pressure until it slows down. The global scalar
   is the number of group spheres moving inward faster than VFOLLOW now.

   It replaces fix addforce with six atom-style variables, which LAMMPS parsed
   again for every atom at every step: half of a triaxial run's time. With the
   variables' arithmetic (pow for ^, the pressure printed with %.15g as LAMMPS
   passes an equal-style variable into a formula) it gave the old deck's records
   to the bit (docs/labtests.md); it keeps the full precision instead. Like fix
   addforce it adds its force in the setup as well. */

#include "fix_jacket.h"

#include "atom.h"
#include "error.h"
#include "input.h"
#include "update.h"
#include "utils.h"
#include "variable.h"

#include <cmath>
#include <mpi.h>

using namespace LAMMPS_NS;
using namespace FixConst;

FixJacket::FixJacket(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg), pvar(nullptr), ivar(-1)
{
  if (narg != 8) error->all(FLERR, "Illegal fix eild/jacket command: fix ID group eild/jacket xc yc pvar area vfollow");
  xc = utils::numeric(FLERR, arg[3], false, lmp);
  yc = utils::numeric(FLERR, arg[4], false, lmp);
  pvar = utils::strdup(arg[5]);
  area = utils::numeric(FLERR, arg[6], false, lmp);
  vfollow = utils::numeric(FLERR, arg[7], false, lmp);
  if (area <= 0.0 || vfollow <= 0.0) error->all(FLERR, "Fix eild/jacket: area and vfollow must be > 0");
  scalar_flag = 1;
  global_freq = 1;
  extscalar = 0;
}

FixJacket::~FixJacket()
{
  delete[] pvar;
}

int FixJacket::setmask()
{
  return POST_FORCE;
}

void FixJacket::init()
{
  ivar = input->variable->find(pvar);
  if (ivar < 0 || !input->variable->equalstyle(ivar))
    error->all(FLERR, "Fix eild/jacket {}: needs an equal-style variable, not {}", id, pvar);
}

void FixJacket::setup(int vflag)
{
  post_force(vflag);
}

inline void FixJacket::inward(int i, double &ux, double &uy, bool &on) const
{
  const double *x = atom->x[i], *v = atom->v[i];
  const double dx = x[0] - xc, dy = x[1] - yc;
  const double rho = sqrt(dx * dx + dy * dy);
  ux = -dx / rho;
  uy = -dy / rho;
  on = (v[0] * ux + v[1] * uy) < vfollow;
}

void FixJacket::post_force(int /*vflag*/)
{
  const double pa = input->variable->compute_equal(ivar) * area;
  double **f = atom->f;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    double ux, uy;
    bool on;
    inward(i, ux, uy, on);
    const double s = on ? 1.0 : 0.0;
    f[i][0] += pa * ux * s;
    f[i][1] += pa * uy * s;
    f[i][2] += 0.0;
  }
}

double FixJacket::compute_scalar()
{
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  double off = 0.0;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    double ux, uy;
    bool on;
    inward(i, ux, uy, on);
    off += on ? 0.0 : 1.0;
  }
  double all = 0.0;
  MPI_Allreduce(&off, &all, 1, MPI_DOUBLE, MPI_SUM, world);
  return all;
}
