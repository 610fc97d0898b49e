/* eild-lmp: the energy side of the AE detector, evaluated in the run.

     fix ID all JCFPM/AE

   eild-lmp's in-run AE detector (eild_lmp/ae/online_plugin.py) decides in
   Python, at the steps with breaks, which event a break starts or joins and
   which bonds are its neighbours. Every step an event is open, its
   neighbours' strain energies must be summed and compared with the reference:
   this fix does that part, so Python is not needed at the other steps.

   An event (a "slot") holds its neighbour bonds in the detector's list order.
   At the end of each step (after the bond forces and the Python hook of the
   step) the fix evaluates every open event as the Python detector does
   (eild_lmp.ae.events._evaluate):

     S = sum of the neighbours' energies, left to right;
     members joined at this step add their energy to the reference first;
     at the first evaluation the reference is S; dE = S - reference;
     dE_max = max(dE_max, dE); elapsed += 1; closed when elapsed >= window.

   The energy of an intact bond is the one bond_style jcfpm stored at this
   step; a bond that broke keeps the energy it had at the step before its
   break (Yade never updates a broken bond's strain energy). Each energy comes
   from the one rank whose bond list holds the bond and is spread to all
   ranks by a sum in which every other rank adds an exact zero, so every rank
   sees the same bits and sums them in the same order: the results do not
   depend on the number of ranks or on which rank holds which bond, and equal
   the Python detector's to the last bit.

   Optionally (eild_ae_set_trigger) the fix calls a function at every step
   with breaks, after the break log has collected them: the Python side then
   needs no hook at the other steps.

   The same fix records, for `[ae] mode = "record"`, the strain energy of
   every bond of a set at every step (eild_lmp/ae/live/recorder_plugin.py):
   Python sets the set at the steps where recording groups open or close
   (and asks to be called at the step the next group closes, breaks or not),
   the fix appends the energies to a buffer at the end of each step, and
   Python takes the buffer when it writes a chunk. Each rank records the
   bonds its bond list holds and NaN for the others; each energy is the
   value compute bond/local reports for the bond (BondJCFpm::single), so the
   recorded chunks are the ones the Python recorder writes, bit for bit.

   Bond ids: bond_style jcfpm decks give each bond its own type, type = id + 1. */

#include "fix_jcfpm_ae.h"

#include "atom.h"
#include "bond_jcfpm.h"
#include "error.h"
#include "fix_jcfpm_breaks.h"
#include "fix_jcfpm_state.h"
#include "force.h"
#include "lammps.h"
#include "modify.h"
#include "neighbor.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

using namespace LAMMPS_NS;
using namespace FixConst;

static constexpr double NaN = std::numeric_limits<double>::quiet_NaN();

FixJCFpmAE::FixJCFpmAE(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), nevaluated(0), rec_probed(0), max_watched(0), seconds(0.0), map_calls(-1), state(nullptr), bond(nullptr), breaks(nullptr), nbonds(0)
{
  if (narg != 3) error->all(FLERR, "Illegal fix JCFPM/AE command: expected fix ID group JCFPM/AE");
  nevery = 1;
  nbonds = atom->nbondtypes;
  owned.assign(nbonds, -1);
  count.assign(nbonds, 0);
  pos.assign(nbonds, -1);
  last_e.assign(nbonds, NaN);
  frozen.assign(nbonds, NaN);
  rec_set_offsets.assign(1, 0);
}

int FixJCFpmAE::setmask()
{
  return POST_FORCE | END_OF_STEP;
}

void FixJCFpmAE::init()
{
  if (!force->bond || strcmp(force->bond_style, "jcfpm") != 0)
    error->all(FLERR, "fix JCFPM/AE needs bond_style jcfpm");
  bond = dynamic_cast<BondJCFpm *>(force->bond);
  state = dynamic_cast<FixJCFpmState *>(modify->get_fix_by_id("JCFPM_STATE"));
  if (!state || !bond) error->all(FLERR, "fix JCFPM/AE: the state of bond_style jcfpm is missing");
  if (atom->nbondtypes != nbonds) error->all(FLERR, "fix JCFPM/AE: the number of bond types changed");
  auto logs = modify->get_fix_by_style("^JCFPM/BREAKS$");
  breaks = logs.empty() ? nullptr : dynamic_cast<FixJCFpmBreaks *>(logs.front());
  if (trigger && (!breaks || breaks->interval() != 1))
    error->all(FLERR, "fix JCFPM/AE: a break trigger needs the break log read every step (store/local ID 1)");
  // the trigger must see this step's breaks: the break log's post_force has to come first
  if (trigger) {
    int me = -1, log = -1;
    for (int i = 0; i < modify->nfix; i++) {
      if (modify->fix[i] == this) me = i;
      if (modify->fix[i] == breaks) log = i;
    }
    if (log > me) error->all(FLERR, "fix JCFPM/AE: define it after the break log of bond_style jcfpm");
  }
  map_calls = -1;    // a new run may have rebuilt the bond list
}

FixJCFpmAE::Slot *FixJCFpmAE::find(int number)
{
  for (auto &s : slots)
    if (s.number == number && !s.closed) return &s;
  return nullptr;
}

bool FixJCFpmAE::valid(const int *bonds, int n) const
{
  for (int k = 0; k < n; k++)
    if (bonds[k] < 0 || bonds[k] >= nbonds) return false;
  return true;
}

int FixJCFpmAE::open(int number, int window, const int *bonds, int n)
{
  if (n < 0 || !valid(bonds, n) || find(number)) return -2;
  Slot s;
  s.number = number;
  s.window = window;
  s.elapsed = 1;
  s.first = true;
  s.closed = false;
  s.reference = 0.0;
  s.de_max = 0.0;
  s.end_step = -1;
  s.members.assign(bonds, bonds + n);
  s.fresh_from = s.members.size();
  slots.push_back(std::move(s));
  for (int k = 0; k < n; k++) watch(bonds[k]);
  return 0;
}

int FixJCFpmAE::join(int number, const int *bonds, int n)
{
  Slot *s = find(number);
  if (!s || n < 0 || !valid(bonds, n)) return -2;
  s->members.insert(s->members.end(), bonds, bonds + n);
  s->elapsed = 1;
  for (int k = 0; k < n; k++) watch(bonds[k]);
  return 0;
}

int FixJCFpmAE::restore(int number, int window, const int *bonds, int n, const double *values)
{
  int rc = open(number, window, bonds, n);
  if (rc) return rc;
  Slot &s = slots.back();
  s.reference = values[REFERENCE];
  s.first = values[FIRST] != 0.0;
  s.elapsed = (int) values[ELAPSED];
  s.de_max = values[DE_MAX];
  return 0;
}

void FixJCFpmAE::values_of(const Slot &s, double *v)
{
  v[REFERENCE] = s.reference;
  v[FIRST] = s.first;
  v[ELAPSED] = s.elapsed;
  v[DE_MAX] = s.de_max;
  v[END_STEP] = (double) s.end_step;
}

int FixJCFpmAE::take_closed(int *numbers, double *values, int cap)
{
  int k = 0;
  std::vector<Slot> keep;
  for (auto &s : slots) {
    if (s.closed && k < cap) {
      numbers[k] = s.number;
      values_of(s, values + (size_t) k * NVAL);
      k++;
    } else {
      keep.push_back(std::move(s));
    }
  }
  slots.swap(keep);
  return k;
}

int FixJCFpmAE::open_state(int *numbers, double *values, int cap) const
{
  int k = 0;
  for (const auto &s : slots) {
    if (s.closed) continue;
    if (k >= cap) return -3;
    numbers[k] = s.number;
    values_of(s, values + (size_t) k * NVAL);
    k++;
  }
  return k;
}

int FixJCFpmAE::n_open() const
{
  int k = 0;
  for (const auto &s : slots) k += !s.closed;
  return k;
}

int FixJCFpmAE::energies(const int *bonds, int n, double *last, double *frz) const
{
  if (!valid(bonds, n)) return -2;
  for (int k = 0; k < n; k++) {
    last[k] = last_e[bonds[k]];
    frz[k] = frozen[bonds[k]];
  }
  return 0;
}

int FixJCFpmAE::set_energies(const int *bonds, int n, const double *last, const double *frz)
{
  if (!valid(bonds, n)) return -2;
  for (int k = 0; k < n; k++) {
    last_e[bonds[k]] = last[k];
    frozen[bonds[k]] = frz[k];
  }
  return 0;
}

void FixJCFpmAE::watch(int bond)
{
  if (count[bond]++ == 0) {
    pos[bond] = (int) watched.size();
    watched.push_back(bond);
  }
}

void FixJCFpmAE::unwatch(int bond)
{
  if (--count[bond] == 0) {
    const int k = pos[bond], last = watched.back();
    watched[k] = last;
    pos[last] = k;
    watched.pop_back();
    pos[bond] = -1;
  }
}

void FixJCFpmAE::map_bonds()
{
  std::fill(owned.begin(), owned.end(), -1);
  int **bondlist = neighbor->bondlist;
  for (int n = 0; n < neighbor->nbondlist; n++) {
    const int id = bondlist[n][2] - 1;
    if (id >= 0 && id < nbonds) owned[id] = n;
  }
  map_calls = neighbor->ncalls;
}

void FixJCFpmAE::post_force(int /*vflag*/)
{
  if (!trigger) return;
  int mine = breaks->size_local_rows, all = 0;
  MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_SUM, world);
  if (all > 0 || update->ntimestep == rec_wake) trigger(trigger_ctx, update->ntimestep);
}

int FixJCFpmAE::record_set(const int *bonds, int n, bigint wake)
{
  if (n < 0 || !valid(bonds, n)) return -2;
  for (int k = 1; k < n; k++)
    if (bonds[k] <= bonds[k - 1]) return -2;    // sorted and distinct, as the chunks' sets
  if (rec_set.size() != (size_t) n || !std::equal(bonds, bonds + n, rec_set.begin())) {
    rec_set.assign(bonds, bonds + n);
    rec_set_new = true;
  }
  rec_wake = wake;
  return 0;
}

void FixJCFpmAE::record()
{
  if (map_calls != neighbor->ncalls) map_bonds();
  if (rec_set_new || rec_set_offsets.size() == 1) {
    rec_sets.insert(rec_sets.end(), rec_set.begin(), rec_set.end());
    rec_set_offsets.push_back((int) rec_sets.size());
    rec_set_new = false;
  }
  rec_steps.push_back(update->ntimestep);
  rec_set_index.push_back((int) rec_set_offsets.size() - 2);
  double st[FixJCFpmState::NSTATE];
  for (int b : rec_set) {
    const int n = owned[b];
    if (n >= 0) state->read(n, st);
    rec_energy.push_back(n < 0 ? NaN : bond->energy(neighbor->bondlist[n][2], st));
  }
  rec_probed++;
  rec_last = update->ntimestep;
}

int FixJCFpmAE::record_sizes(int now, double *out)
{
  // a chunk written inside a step's hook holds that step, as the Python recorder's does
  if (now && !rec_set.empty() && rec_last != update->ntimestep) record();
  out[0] = (double) rec_steps.size();
  out[1] = (double) rec_energy.size();
  out[2] = (double) rec_sets.size();
  out[3] = (double) rec_set_offsets.size();
  out[4] = (double) rec_probed;
  return 0;
}

int FixJCFpmAE::record_take(int64_t *steps, int *set_index, int *sets, int *set_offsets, double *energy)
{
  std::copy(rec_steps.begin(), rec_steps.end(), steps);
  std::copy(rec_set_index.begin(), rec_set_index.end(), set_index);
  std::copy(rec_sets.begin(), rec_sets.end(), sets);
  std::copy(rec_set_offsets.begin(), rec_set_offsets.end(), set_offsets);
  std::copy(rec_energy.begin(), rec_energy.end(), energy);
  rec_steps.clear();
  rec_set_index.clear();
  rec_sets.clear();
  rec_set_offsets.assign(1, 0);
  rec_energy.clear();
  return 0;
}

void FixJCFpmAE::end_of_step()
{
  if (!rec_set.empty() && rec_last != update->ntimestep) {
    const double t0 = MPI_Wtime();
    record();
    seconds += MPI_Wtime() - t0;
  }
  bool any = false;
  for (const auto &s : slots) any = any || !s.closed;
  if (!any) return;    // nothing open: no work and no communication (the same on every rank)
  const double t0 = MPI_Wtime();
  if (map_calls != neighbor->ncalls) map_bonds();

  const size_t nw = watched.size();
  e_mine.resize(nw);
  e_all.resize(nw);
  nevaluated++;
  max_watched = std::max(max_watched, (int) nw);
  for (size_t k = 0; k < nw; k++) {
    const int n = owned[watched[k]];
    if (n < 0) {
      e_mine[k] = 0.0;
      continue;
    }
    double st[FixJCFpmState::NSTATE];
    state->read(n, st);
    // a broken bond reports NaN: every rank then takes its frozen energy
    e_mine[k] = st[FixJCFpmState::STATUS] == 2.0 ? NaN : bond->energy(neighbor->bondlist[n][2], st);
  }
  MPI_Allreduce(e_mine.data(), e_all.data(), (int) nw, MPI_DOUBLE, MPI_SUM, world);
  for (size_t k = 0; k < nw; k++) {
    const int b = watched[k];
    if (std::isnan(e_all[k])) {
      if (std::isnan(frozen[b])) frozen[b] = last_e[b];    // the energy of the step before the break
      e_all[k] = frozen[b];
    } else {
      last_e[b] = e_all[k];
    }
  }

  const bigint step = update->ntimestep;
  bool closing = false;
  for (auto &s : slots) {
    if (s.closed) continue;
    for (size_t k = s.fresh_from; k < s.members.size(); k++) s.reference += e_all[pos[s.members[k]]];
    s.fresh_from = s.members.size();
    double sum = 0.0;
    for (int b : s.members) sum += e_all[pos[b]];
    if (s.first) {
      s.reference = sum;
      s.first = false;
    }
    const double de = sum - s.reference;
    s.elapsed += 1;
    if (de > s.de_max) s.de_max = de;
    if (s.elapsed >= s.window) {
      s.closed = true;
      s.end_step = step;
      closing = true;
    }
  }
  // after the loop: unwatching reorders `watched`, which the sums above index
  if (closing)
    for (auto &s : slots)
      if (s.closed && s.end_step == step)
        for (int b : s.members) unwatch(b);
  seconds += MPI_Wtime() - t0;
}

double FixJCFpmAE::memory_usage()
{
  double bytes = (double) (owned.size() * sizeof(int) + (last_e.size() + frozen.size()) * sizeof(double));
  bytes += (double) ((watched.size() + count.size() + pos.size()) * sizeof(int) +
                     (e_mine.size() + e_all.size()) * sizeof(double));
  for (const auto &s : slots) bytes += (double) s.members.size() * sizeof(int);
  bytes += (double) ((rec_set.size() + rec_set_index.size() + rec_sets.size() + rec_set_offsets.size()) * sizeof(int) +
                     rec_steps.size() * sizeof(bigint) + rec_energy.size() * sizeof(double));
  return bytes;
}

/* ----------------------------------------------------------------------
   The Python side's entry points. `handle` is the LAMMPS instance (the
   lammps module's `lmp.lmp`), `id` the fix ID. Return values: >= 0 success
   (a count where one is returned), -1 no JCFPM/AE fix of that ID, -2 a bond
   id out of range or an unknown (or already open) event number, -3 the
   output arrays are too small.
------------------------------------------------------------------------- */

static FixJCFpmAE *ae_fix(void *handle, const char *id)
{
  auto *lmp = static_cast<LAMMPS *>(handle);
  if (!lmp || !id) return nullptr;
  Fix *f = lmp->modify->get_fix_by_id(id);
  if (!f || strcmp(f->style, "JCFPM/AE") != 0) return nullptr;
  return static_cast<FixJCFpmAE *>(f);
}

extern "C" {

int eild_ae_nval()
{
  return FixJCFpmAE::NVAL;
}

int eild_ae_counts(void *handle, const char *id, double *out)
{
  FixJCFpmAE *f = ae_fix(handle, id);
  if (!f) return -1;
  out[0] = (double) f->nevaluated;
  out[1] = f->max_watched;
  out[2] = f->seconds;
  return 0;
}

int eild_ae_set_counts(void *handle, const char *id, const double *in)
{
  FixJCFpmAE *f = ae_fix(handle, id);
  if (!f) return -1;
  f->nevaluated = (bigint) in[0];
  f->max_watched = (int) in[1];
  return 0;
}

int eild_ae_set_trigger(void *handle, const char *id, FixJCFpmAE::Trigger f, void *ctx)
{
  FixJCFpmAE *fix = ae_fix(handle, id);
  if (!fix) return -1;
  fix->set_trigger(f, ctx);
  return 0;
}

int eild_ae_open(void *handle, const char *id, int number, int window, const int *bonds, int n)
{
  FixJCFpmAE *f = ae_fix(handle, id);
  return f ? f->open(number, window, bonds, n) : -1;
}

int eild_ae_join(void *handle, const char *id, int number, const int *bonds, int n)
{
  FixJCFpmAE *f = ae_fix(handle, id);
  return f ? f->join(number, bonds, n) : -1;
}

int eild_ae_take_closed(void *handle, const char *id, int *numbers, double *values, int cap)
{
  FixJCFpmAE *f = ae_fix(handle, id);
  return f ? f->take_closed(numbers, values, cap) : -1;
}

int eild_ae_n_open(void *handle, const char *id)
{
  FixJCFpmAE *f = ae_fix(handle, id);
  return f ? f->n_open() : -1;
}

int eild_ae_open_state(void *handle, const char *id, int *numbers, double *values, int cap)
{
  FixJCFpmAE *f = ae_fix(handle, id);
  return f ? f->open_state(numbers, values, cap) : -1;
}

int eild_ae_restore(void *handle, const char *id, int number, int window, const int *bonds, int n,
                    const double *values)
{
  FixJCFpmAE *f = ae_fix(handle, id);
  return f ? f->restore(number, window, bonds, n, values) : -1;
}

int eild_ae_energies(void *handle, const char *id, const int *bonds, int n, double *last, double *frozen)
{
  FixJCFpmAE *f = ae_fix(handle, id);
  return f ? f->energies(bonds, n, last, frozen) : -1;
}

int eild_ae_set_energies(void *handle, const char *id, const int *bonds, int n, const double *last,
                         const double *frozen)
{
  FixJCFpmAE *f = ae_fix(handle, id);
  return f ? f->set_energies(bonds, n, last, frozen) : -1;
}

int eild_ae_record_set(void *handle, const char *id, const int *bonds, int n, int64_t wake)
{
  FixJCFpmAE *f = ae_fix(handle, id);
  return f ? f->record_set(bonds, n, (bigint) wake) : -1;
}

int eild_ae_record_sizes(void *handle, const char *id, int now, double *out)
{
  FixJCFpmAE *f = ae_fix(handle, id);
  return f ? f->record_sizes(now, out) : -1;
}

int eild_ae_record_take(void *handle, const char *id, int64_t *steps, int *set_index, int *sets, int *set_offsets,
                        double *energy)
{
  FixJCFpmAE *f = ae_fix(handle, id);
  return f ? f->record_take(steps, set_index, sets, set_offsets, energy) : -1;
}
}
