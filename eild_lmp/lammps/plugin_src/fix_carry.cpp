/* eild-lmp: fix ID all eild/carry [rebuild K]

   A run split into several run commands (a checkpoint, the post-peak steps, a
   resumed run from a restart file) evaluates the forces of its first step
   again in setup, with the full-step velocities: velocity-dependent forces
   (the contact damping, the local damping's sign) then differ in the last
   bits from the ones the step itself used, and a three-point bending test,
   chaotic near its peak, departs from the unsplit run. This fix keeps every
   atom's force and torque at the end of each step (after the integrator:
   what the next step starts from) and puts them back at the end of the setup
   of the next run command, so the split is invisible. It must be the last
   fix that changes forces in setup (eild-lmp's decks define it last); it
   moves with its atoms and travels in restart files. An atom without a
   stored step (the first run) keeps the setup's forces.

   The setup of a run command also builds the neighbour lists anew, and the
   order of a list depends on the bins the atoms sit in when it is built.
   With `rebuild K` the lists are also built at every multiple of K steps, so
   a run that starts at such a step (eild-lmp checkpoints only there) builds
   the lists the unsplit run built at that step, from the same positions.

   The set-up's force evaluation also rewrites the history of a sliding
   granular contact: pair granular caps a contact's tangential (and rolling,
   twisting) history to the friction limit with the velocities it is given,
   outside its history-update guard, and the set-up's full-step velocities are
   not the half-step ones the step used. So the fix also puts the contact
   histories back: the neighbour history fix still holds, per atom, the
   values it stored at the end of the last run (or read from the restart
   file), and its post_neighbor() copies them into the list again. That copy
   keeps a pair's values only if the list marked the pair as touching when it
   was built, and the first copy of the set-up has cleared those marks; the
   pair style's beyond_contact flag makes it keep every stored pair instead,
   which is the same set here: the stored pairs touched at the last step, at
   the positions the set-up's list was built from. */

#include "fix_carry.h"
#include "per_atom_state.h"

#include "atom.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "pair.h"
#include "update.h"
#include "utils.h"

#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

FixCarry::FixCarry(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg), state(nullptr), rebuild(0)
{
  if (narg == 5 && strcmp(arg[3], "rebuild") == 0)
    rebuild = utils::bnumeric(FLERR, arg[4], false, lmp);
  else if (narg != 3)
    error->all(FLERR, "fix eild/carry: expected no arguments or rebuild K");
  if (rebuild < 0) error->all(FLERR, "fix eild/carry: rebuild K needs K >= 0");
  force_reneighbor = rebuild > 0 ? 1 : 0;
  next_reneighbor = -1;
  if (!atom->torque_flag) error->all(FLERR, "fix eild/carry needs atoms with torques");
  nevery = 1;
  restart_peratom = 1;
  FixCarry::grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  for (int i = 0; i < atom->nmax; i++) set_arrays(i);
}

FixCarry::~FixCarry()
{
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(state);
}

int FixCarry::setmask()
{
  return END_OF_STEP;
}

void FixCarry::schedule()
{
  if (rebuild > 0) next_reneighbor = (update->ntimestep / rebuild + 1) * rebuild;
}

void FixCarry::init()
{
  schedule();
}

void FixCarry::setup(int /*vflag*/)
{
  double **f = atom->f, **torque = atom->torque;
  bool carried = false;
  for (int i = 0; i < atom->nlocal; i++) {
    if (state[i][VALID] == 0.0) continue;
    carried = true;
    f[i][0] = state[i][FX];
    f[i][1] = state[i][FY];
    f[i][2] = state[i][FZ];
    torque[i][0] = state[i][TX];
    torque[i][1] = state[i][TY];
    torque[i][2] = state[i][TZ];
  }
  if (carried) restore_contact_histories();
}

void FixCarry::restore_contact_histories()
{
  Fix *history = modify->get_fix_by_id("NEIGH_HISTORY_GRANULAR");
  Pair *pair = force->pair_match("granular", 1);
  if (history == nullptr || pair == nullptr) return;
  const int beyond = pair->beyond_contact;
  pair->beyond_contact = 1;
  history->post_neighbor();
  pair->beyond_contact = beyond;
}

void FixCarry::end_of_step()
{
  double **f = atom->f, **torque = atom->torque;
  for (int i = 0; i < atom->nlocal; i++) {
    state[i][FX] = f[i][0];
    state[i][FY] = f[i][1];
    state[i][FZ] = f[i][2];
    state[i][TX] = torque[i][0];
    state[i][TY] = torque[i][1];
    state[i][TZ] = torque[i][2];
    state[i][VALID] = 1.0;
  }
  schedule();
}

void FixCarry::grow_arrays(int nmax)
{
  memory->grow(state, nmax, NSTATE, "eild/carry:state");
}

void FixCarry::copy_arrays(int i, int j, int)
{
  EildState::copy(state, i, j, NSTATE);
}

void FixCarry::set_arrays(int i)
{
  EildState::zero(state, i, NSTATE);
}

int FixCarry::pack_exchange(int i, double *buf)
{
  return EildState::pack_exchange(state, i, buf, NSTATE);
}

int FixCarry::unpack_exchange(int nlocal, double *buf)
{
  return EildState::unpack_exchange(state, nlocal, buf, NSTATE);
}

int FixCarry::pack_restart(int i, double *buf)
{
  return EildState::pack_restart(state, i, buf, NSTATE);
}

void FixCarry::unpack_restart(int nlocal, int nth)
{
  EildState::unpack_restart(state, atom->extra, nlocal, nth, NSTATE);
}

double FixCarry::memory_usage()
{
  return (double) atom->nmax * NSTATE * sizeof(double);
}
