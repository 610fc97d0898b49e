/* eild-lmp: log of broken jcfpm bonds (see fix_jcfpm_breaks.h).

   Like LAMMPS's store/local: breaks accumulate over intervals of N steps;
   at the end of each interval (post_force of a step that is a multiple of N)
   the local array exposes them and the next interval starts. Columns:
   step id1 id2 x y z (contact point) mode (1 tensile, 2 shear, as Yade's
   cracks file) fn (normal force, tension positive) fs (|shear force|), the
   force state that broke the bond. The global vector holds the total
   numbers of tensile and shear breaks since the start (all ranks); the bond
   style keeps them in restart files. */

#include "fix_jcfpm_breaks.h"

#include "comm.h"
#include "error.h"
#include "memory.h"
#include "update.h"
#include "utils.h"

#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

FixJCFpmBreaks::FixJCFpmBreaks(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), nreset(1), ncount(0), nmax(0), buffer(nullptr)
{
  if (narg != 4) error->all(FLERR, "Illegal fix JCFPM/BREAKS command: it is created by bond_style jcfpm");
  nreset = utils::inumeric(FLERR, arg[3], false, lmp);
  if (nreset <= 0) error->all(FLERR, "bond_style jcfpm: the store/local interval must be > 0");
  local_flag = 1;
  local_freq = nreset;
  size_local_cols = NCOL;
  size_local_rows = 0;
  vector_flag = 1;
  size_vector = 2;
  global_freq = 1;
  extvector = 0;
  ncracks[0] = ncracks[1] = 0;
  array_local = nullptr;
}

FixJCFpmBreaks::~FixJCFpmBreaks()
{
  memory->destroy(buffer);
}

int FixJCFpmBreaks::setmask()
{
  return POST_FORCE;
}

void FixJCFpmBreaks::add(double step, double id1, double id2, const double *cp, int mode, double fn, double fs)
{
  if (ncount >= nmax) {
    nmax += 1024;
    memory->grow(buffer, nmax, NCOL, "jcfpm:breaks");
    array_local = buffer;
  }
  double *row = buffer[ncount++];
  row[STEP] = step;
  row[ID1] = id1;
  row[ID2] = id2;
  row[CX] = cp[0];
  row[CY] = cp[1];
  row[CZ] = cp[2];
  row[MODE] = mode;
  row[FN] = fn;
  row[FS] = fs;
  ncracks[mode == 1 ? 0 : 1]++;
}

void FixJCFpmBreaks::post_force(int /*vflag*/)
{
  if (update->ntimestep % nreset == 0) {
    size_local_rows = ncount;
    ncount = 0;
  }
}

double FixJCFpmBreaks::compute_vector(int i)
{
  bigint mine = ncracks[i], all = 0;
  MPI_Allreduce(&mine, &all, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  return (double) all;
}

double FixJCFpmBreaks::memory_usage()
{
  return (double) nmax * NCOL * sizeof(double);
}
