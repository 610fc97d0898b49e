/* eild-lmp: the energy side of the AE detector, in the run (see fix_jcfpm_ae.cpp). */
#ifndef EILD_FIX_JCFPM_AE_H
#define EILD_FIX_JCFPM_AE_H

#include "fix.h"

#include <cstdint>
#include <vector>

namespace LAMMPS_NS {

class FixJCFpmState;
class BondJCFpm;
class FixJCFpmBreaks;

class FixJCFpmAE : public Fix {
 public:
  FixJCFpmAE(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void post_force(int) override;
  void end_of_step() override;
  double memory_usage() override;

  // called from Python through the extern "C" functions of fix_jcfpm_ae.cpp; every rank
  // makes the same calls with the same arguments, so the slots are the same everywhere
  int open(int number, int window, const int *bonds, int n);
  int join(int number, const int *bonds, int n);
  int take_closed(int *numbers, double *values, int cap);
  int open_state(int *numbers, double *values, int cap) const;
  int restore(int number, int window, const int *bonds, int n, const double *values);
  int energies(const int *bonds, int n, double *last, double *frozen) const;
  int set_energies(const int *bonds, int n, const double *last, const double *frozen);
  int n_open() const;
  // recording (`[ae] mode = "record"`): the strain energy of every bond of a set at every
  // step, buffered here until Python takes it (eild_lmp/ae/live/recorder_plugin.py)
  int record_set(const int *bonds, int n, bigint wake);
  int record_sizes(int now, double *out);
  int record_take(int64_t *steps, int *set_index, int *sets, int *set_offsets, double *energy);
  // called at every step with breaks (on every rank, after the break log's post_force)
  typedef void (*Trigger)(void *ctx, bigint step);
  void set_trigger(Trigger f, void *ctx)
  {
    trigger = f;
    trigger_ctx = ctx;
  }
  bigint nevaluated;    // steps at which events were evaluated
  bigint rec_probed;    // steps recorded (the same on every rank)
  int max_watched;      // most bonds watched at one step
  double seconds;       // wall time spent in end_of_step on this rank

  // the per-event numbers exchanged with Python (values[k * NVAL + ...])
  enum { REFERENCE, FIRST, ELAPSED, DE_MAX, END_STEP, NVAL };

 private:
  struct Slot {
    int number, window, elapsed;
    bool first, closed;
    double reference, de_max;
    bigint end_step;
    std::vector<int> members;    // bond ids, in the detector's list order
    size_t fresh_from;           // members[fresh_from:] joined since the last evaluation
  };
  std::vector<Slot> slots;       // creation order: open events, then closed ones not yet taken
  // the open events' members, kept up to date member by member: rebuilding the set at every
  // break or close (sort, search) cost more than the whole bond law on a paper-size beam
  std::vector<int> watched;      // bond ids, in no particular order
  std::vector<int> count;        // bond id -> open events holding it
  std::vector<int> pos;          // bond id -> index in `watched`, -1 if not watched
  std::vector<int> owned;        // bond id -> this rank's bondlist entry, -1 if another rank computes it
  bigint map_calls;              // neighbor->ncalls when `owned` was built
  std::vector<double> last_e, frozen;    // by bond id, the same on every rank
  std::vector<double> e_mine, e_all;
  FixJCFpmState *state;
  BondJCFpm *bond;
  FixJCFpmBreaks *breaks;
  Trigger trigger = nullptr;
  void *trigger_ctx = nullptr;
  int nbonds;

  // the recorded set (sorted bond ids), the step at which Python asked to be called even
  // without breaks (a recording group closes), the last recorded step, and the buffer: per
  // step its set's index and one energy per member (NaN where another rank holds the bond)
  std::vector<int> rec_set;
  bigint rec_wake = -1, rec_last = -1;
  bool rec_set_new = false;
  std::vector<bigint> rec_steps;
  std::vector<int> rec_set_index, rec_sets, rec_set_offsets;
  std::vector<double> rec_energy;
  void record();

  Slot *find(int number);
  static void values_of(const Slot &s, double *v);
  void watch(int bond);
  void unwatch(int bond);
  void map_bonds();
  bool valid(const int *bonds, int n) const;
};

}    // namespace LAMMPS_NS

#endif
