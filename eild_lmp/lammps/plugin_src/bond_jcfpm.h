/* eild-lmp: bond_style jcfpm, the jointed cohesive frictional bond of Yade's JCFpm. */
#ifndef EILD_BOND_JCFPM_H
#define EILD_BOND_JCFPM_H

#include "bond.h"
#include "fix_jcfpm_state.h"

#include <vector>

namespace LAMMPS_NS {

class FixJCFpmBreaks;

class BondJCFpm : public Bond {
 public:
  BondJCFpm(class LAMMPS *);
  ~BondJCFpm() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double equilibrium_distance(int) override { return 0.0; }
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  double single(int, double, int, int, double &) override;
  double memory_usage() override;

  // |Fs| (N) and strain energy 0.5 (Fn^2/kn + |Fs|^2/ks) (J) of a bond of type `type` from its
  // state slot: the same arithmetic the law applied to the step's forces, done on demand
  double shear_force(const double *st) const;
  double energy(int type, const double *st) const;

 protected:
  double *kn, *ks, *fnmax, *fsmax, *tanphi, *dnmax;
  FixJCFpmState *state;
  FixJCFpmBreaks *breaks;
  char *id_breaks;
  int nreset;
  double restart_totals[2] = {0.0, 0.0};    // global break counts at the last init (see init_style)
  void allocate();
  void make_fixes();

  // The bonds of this rank's bond list as the kernel reads them, in bond-list order: both atoms
  // with the tag order resolved (i1 is Yade's body 1, the lower tag), and the coefficients, one
  // array each (structure of arrays: the law reads them in vector lanes; the state is entry n of
  // the state's compact arrays, the type bondlist[n][2]). Rebuilt after every neighbour-list
  // build and every bond_coeff.
  struct Record {
    int i1, i2;
  };
  std::vector<Record> records;
  std::vector<double> c_kn, c_ks, c_fsmax, c_tanphi;
  std::vector<double> c_dnmax;    // Fn_max / kn, the tensile limit of -D; +inf for a bond that cannot break in tension
  bigint records_map_version = -1;
  int coeff_version = 0, records_coeff_version = -1;
  void build_records();

 public:
  // the per-atom arrays a step reads and writes (LAMMPS's are contiguous: x[0] + 3 i is atom i),
  // and the bonds' state and coefficients
  struct Arrays {
    const double *x, *v, *omega;
    double *f, *torque;
    const double *radius;
    double *s[FixJCFpmState::NSTATE];    // the state's compact arrays, by component
    const double *kn, *ks, *fsmax, *tanphi, *dnmax;
    const tagint *tag;
    int nlocal;
    double dt, step;
  };
  // a block of bonds, structure of arrays: the inputs of the law's arithmetic gathered from the
  // atoms, and its results
  struct Lanes {
    static constexpr int N = 32;
    alignas(64) double dx[N], dy[N], dz[N], dvx[N], dvy[N], dvz[N], w1x[N], w1y[N], w1z[N], w2x[N], w2y[N],
        w2z[N], r1[N], r2[N];
    alignas(64) double nx[N], ny[N], nz[N], pen[N], D[N], Fn[N], maxfs[N], fs2[N], fx[N], fy[N], fz[N], gx[N],
        gy[N], gz[N], cx[N], cy[N], cz[N], a1[N], a2[N], fso2[N], first[N], exc[N];
  };

 protected:
  Lanes lanes;
  Arrays arrays();
  // bonds b0 .. b0+m-1 of the records take one step
  template <bool PERIODIC, bool EVFLAG> void advance_block(int b0, int m, const Arrays &);
  template <bool PERIODIC, bool EVFLAG> void advance_bonds();
  void reevaluate_bonds();
};

}    // namespace LAMMPS_NS

#endif
