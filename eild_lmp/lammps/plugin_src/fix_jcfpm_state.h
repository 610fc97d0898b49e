/* eild-lmp: per-bond state of bond_style jcfpm, stored with the atom that owns the bond.
   The bond style creates this fix itself; users never type it. */
#ifndef EILD_FIX_JCFPM_STATE_H
#define EILD_FIX_JCFPM_STATE_H

#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

class FixJCFpmState : public Fix {
 public:
  // the doubles of one bond's state as the bond style reads and writes them (comp(), read(), find()).
  // The bond's |Fs| and strain energy follow from FN and the shear vector (BondJCFpm::shear_force,
  // energy) and are computed when asked for, not at every step.
  enum { FSX, FSY, FSZ, NX, NY, NZ, D0, STATUS, FN, NSTATE };
  // STATUS: 0 = not yet seen, 1 = cohesive, 2 = broken (a frictional contact in compression)
  // The per-atom rows (what migrates and goes into restarts) keep the layout of earlier
  // versions, with two slots that once held |Fs| and the energy, so that their checkpoints still
  // load: FSX..D0 at 0..6, STATUS at 8, FN at 9, NROW doubles per bond.
  enum { NROW = 11 };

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

  // the state of the bond list: between neighbour-list builds it lives in compact arrays in
  // bond-list order, one per component (component c of entry n at comp(c)[n]: the kernel reads
  // and writes them in vector lanes), and the per-atom rows are brought up to date from them
  // before anything reads or moves the rows (sync)
  double *comp(int c) { return live.data() + (size_t) c * nlive; }
  void read(int n, double *st) const    // entry n's state into st[NSTATE]
  {
    for (int c = 0; c < NSTATE; c++) st[c] = live[(size_t) c * nlive + n];
  }
  void touch() { dirty = true; }    // the bond style wrote the live state
  bigint map_version = 0;           // incremented whenever the bondlist -> slot map is rebuilt
  const double *find(int i, tagint partner);    // state of atom i's bond to partner, or nullptr
  int maxbond;                            // slots per atom

 private:
  double **state;    // [nmax][maxbond*NROW]: what migrates with the atoms and goes into restarts
  std::vector<int> slot_atom, slot_index;    // bondlist entry -> owning atom, bond slot
  std::vector<double> live;                  // [NSTATE][nbondlist], bond-list order
  size_t nlive = 0;                          // entries of each component
  std::vector<int> row_live;                 // [nlocal][maxbond] at the build: row -> bondlist entry, or -1
  bool dirty = false;                        // live holds newer values than the rows
  double probe[NSTATE];                      // find()'s copy of a bond read from its row
  void map_bondlist();
  void sync();
  void row_to_live(const double *row, int n);
  void live_to_row(int n, double *row) const;
};

}    // namespace LAMMPS_NS

#endif
