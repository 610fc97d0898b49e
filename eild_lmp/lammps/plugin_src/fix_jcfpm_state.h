/* eild-lmp: per-bond state of bond_style jcfpm, stored with the atom that owns the bond.
   The bond style creates this fix itself; users never type it. */
#ifndef EILD_FIX_JCFPM_STATE_H
#define EILD_FIX_JCFPM_STATE_H

#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

class FixJCFpmState : public Fix {
 public:
  // doubles kept per bond slot. The bond's |Fs| and strain energy follow from FN and the shear
  // vector (BondJCFpm::shear_force, energy) and are computed when asked for, not at every step;
  // their two slots stay in the layout so that checkpoints of earlier versions still load.
  enum { FSX, FSY, FSZ, NX, NY, NZ, D0, UNUSED7, STATUS, FN, UNUSED10, NSTATE };
  // STATUS: 0 = not yet seen, 1 = cohesive, 2 = broken (a frictional contact in compression)

  FixJCFpmState(class LAMMPS *, int, char **);
  ~FixJCFpmState() override;
  int setmask() override;
  void init() override;
  void setup_post_neighbor() override;
  void post_neighbor() override;

  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;
  double memory_usage() override;

  double *slot(int n) { return state[slot_atom[n]] + slot_index[n] * NSTATE; }
  // the same slot as an offset from base(): stable while atoms keep their indices (until the next
  // neighbour-list build), even when the per-atom rows are reallocated
  bigint offset(int n) const { return ((bigint) slot_atom[n] * maxbond + slot_index[n]) * NSTATE; }
  double *base() { return state ? state[0] : nullptr; }
  bigint map_version = 0;    // incremented whenever the bondlist -> slot map is rebuilt
  double *find(int i, tagint partner);    // state of atom i's bond to partner, or nullptr
  int maxbond;                            // slots per atom

 private:
  double **state;    // [nmax][maxbond*NSTATE]
  std::vector<int> slot_atom, slot_index;    // bondlist entry -> owning atom, bond slot
  void map_bondlist();
};

}    // namespace LAMMPS_NS

#endif
