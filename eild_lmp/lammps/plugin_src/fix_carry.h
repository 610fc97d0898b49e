/* eild-lmp: carries each atom's force and torque of the last step into the next run command. */
#ifndef EILD_FIX_CARRY_H
#define EILD_FIX_CARRY_H

#include "fix.h"

namespace LAMMPS_NS {

class FixCarry : public Fix {
 public:
  FixCarry(class LAMMPS *, int, char **);
  ~FixCarry() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void end_of_step() override;

  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override { return NSTATE + 1; }
  int maxsize_restart() override { return NSTATE + 1; }
  double memory_usage() override;

 private:
  enum { FX, FY, FZ, TX, TY, TZ, VALID, NSTATE };
  double **state;
  bigint rebuild;    // force a neighbour list build at every multiple of this step count (0: never)
  void schedule();
  void restore_contact_histories();
};

}    // namespace LAMMPS_NS

#endif
