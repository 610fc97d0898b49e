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

  // the state of bondlist entry n: between neighbour-list builds it lives in a compact array in
  // bond-list order (the kernel streams through it), and the per-atom rows are brought up to date
  // from it before anything reads or moves them (sync)
  double *slot(int n) { return live.data() + (size_t) n * NSTATE; }
  double *base() { return live.data(); }
  void touch() { dirty = true; }    // the bond style wrote the live state
  bigint map_version = 0;           // incremented whenever the bondlist -> slot map is rebuilt
  double *find(int i, tagint partner);    // state of atom i's bond to partner, or nullptr
  int maxbond;                            // slots per atom

 private:
  double **state;    // [nmax][maxbond*NSTATE]: what migrates with the atoms and goes into restarts
  std::vector<int> slot_atom, slot_index;    // bondlist entry -> owning atom, bond slot
  std::vector<double> live;                  // [nbondlist][NSTATE], bond-list order
  std::vector<int> row_live;                 // [nlocal][maxbond] at the build: row -> bondlist entry, or -1
  bool dirty = false;                        // live holds newer values than the rows
  void map_bondlist();
  void sync();
};

}    // namespace LAMMPS_NS

#endif
