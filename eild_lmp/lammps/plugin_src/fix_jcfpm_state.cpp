/* eild-lmp: per-bond state of bond_style jcfpm (see fix_jcfpm_state.h).

   With newton_bond on, LAMMPS stores each bond with one atom only (the first
   atom of its Bonds line: the lower tag in eild-lmp's data files) and the
   bond list entry n = (i, j, type) comes from local atom i. The state of the
   bond therefore lives in atom i's per-atom arrays, in the slot m with
   bond_atom[i][m] == tag[j]; it moves with the atom between processors and
   into restart files, and survives atom sorting through copy_arrays. After
   every neighbor list build the bondlist -> slot map is rebuilt, and the
   state is copied into compact arrays in bond-list order (one per component),
   where the bond style reads and writes it until the next build; whatever reads
   or moves the per-atom rows (migration, sorting, restarts) first copies the
   compact arrays back (sync); single() reads a bond in the compact arrays. Pure
   copies: the values are the same. */

#include "fix_jcfpm_state.h"

#include "atom.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neighbor.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

FixJCFpmState::FixJCFpmState(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg), state(nullptr)
{
  if (narg != 3) error->all(FLERR, "Illegal fix JCFPM/STATE command: it is created by bond_style jcfpm");
  restart_peratom = 1;
  maxbond = atom->bond_per_atom;
  if (maxbond <= 0) error->all(FLERR, "bond_style jcfpm needs atoms with bonds");
  FixJCFpmState::grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  for (int i = 0; i < atom->nmax; i++) set_arrays(i);
}

FixJCFpmState::~FixJCFpmState()
{
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(state);
}

int FixJCFpmState::setmask()
{
  return POST_NEIGHBOR;
}

void FixJCFpmState::init()
{
  if (atom->bond_per_atom != maxbond)
    error->all(FLERR, "bond_style jcfpm: the number of bonds per atom changed");
}

void FixJCFpmState::setup_post_neighbor()
{
  map_bondlist();
}

void FixJCFpmState::post_neighbor()
{
  map_bondlist();
}

void FixJCFpmState::map_bondlist()
{
  // the rows first take what the bond style wrote since the last build (the old map is still
  // right: whatever moves atoms between builds syncs before it moves them)
  sync();
  int **bondlist = neighbor->bondlist;
  int nb = neighbor->nbondlist;
  tagint *tag = atom->tag;
  slot_atom.resize(nb);
  slot_index.resize(nb);
  for (int n = 0; n < nb; n++) {
    int i = bondlist[n][0], j = bondlist[n][1];
    int m = 0;
    for (; m < atom->num_bond[i]; m++)
      if (atom->bond_atom[i][m] == tag[j]) break;
    if (m == atom->num_bond[i]) error->one(FLERR, "bond_style jcfpm: bond {}-{} not found on its atom", tag[i], tag[j]);
    slot_atom[n] = i;
    slot_index[n] = m;
  }
  row_live.assign((size_t) atom->nlocal * maxbond, -1);
  for (int n = 0; n < nb; n++)
    if (slot_atom[n] < atom->nlocal) row_live[(size_t) slot_atom[n] * maxbond + slot_index[n]] = n;
  nlive = nb;
  live.resize((size_t) nb * NSTATE);
  for (int n = 0; n < nb; n++) row_to_live(state[slot_atom[n]] + slot_index[n] * NROW, n);
  dirty = false;
  map_version++;
}

void FixJCFpmState::sync()
{
  if (!dirty) return;
  const int nb = (int) slot_atom.size();
  for (int n = 0; n < nb; n++) live_to_row(n, state[slot_atom[n]] + slot_index[n] * NROW);
  dirty = false;
}

// the row keeps the layout of earlier versions (see the header): FSX..D0, a spare, STATUS, FN, a spare
static constexpr int ROW[FixJCFpmState::NSTATE] = {0, 1, 2, 3, 4, 5, 6, 8, 9};    // component -> row slot

void FixJCFpmState::row_to_live(const double *row, int n)
{
  for (int c = 0; c < NSTATE; c++) live[(size_t) c * nlive + n] = row[ROW[c]];
}

void FixJCFpmState::live_to_row(int n, double *row) const
{
  for (int c = 0; c < NSTATE; c++) row[ROW[c]] = live[(size_t) c * nlive + n];
}

// the bond's state in the order of the components (a copy, valid until the next call)
const double *FixJCFpmState::find(int i, tagint partner)
{
  int m = 0;
  for (; m < atom->num_bond[i]; m++)
    if (atom->bond_atom[i][m] == partner) break;
  if (m == atom->num_bond[i]) return nullptr;
  // a probe of a few bonds reads them where the bond style wrote them, rather than copying the
  // whole compact array back (atom indices do not change between builds)
  if (dirty && (size_t) i * maxbond + m < row_live.size()) {
    const int n = row_live[(size_t) i * maxbond + m];
    if (n >= 0) {
      read(n, probe);
      return probe;
    }
  }
  sync();
  for (int c = 0; c < NSTATE; c++) probe[c] = state[i][m * NROW + ROW[c]];
  return probe;
}

void FixJCFpmState::grow_arrays(int nmax)
{
  memory->grow(state, nmax, maxbond * NROW, "jcfpm:state");
}

void FixJCFpmState::copy_arrays(int i, int j, int /*delflag*/)
{
  sync();
  memcpy(state[j], state[i], sizeof(double) * maxbond * NROW);
}

void FixJCFpmState::set_arrays(int i)
{
  for (int k = 0; k < maxbond * NROW; k++) state[i][k] = 0.0;
}

int FixJCFpmState::pack_exchange(int i, double *buf)
{
  sync();
  int n = maxbond * NROW;
  memcpy(buf, state[i], sizeof(double) * n);
  return n;
}

int FixJCFpmState::unpack_exchange(int nlocal, double *buf)
{
  int n = maxbond * NROW;
  memcpy(state[nlocal], buf, sizeof(double) * n);
  return n;
}

int FixJCFpmState::pack_restart(int i, double *buf)
{
  sync();
  int n = maxbond * NROW;
  buf[0] = n + 1;
  memcpy(buf + 1, state[i], sizeof(double) * n);
  return n + 1;
}

void FixJCFpmState::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  int n = static_cast<int>(extra[nlocal][m]) - 1;
  if (n != maxbond * NROW) error->one(FLERR, "bond_style jcfpm: restart state has another layout");
  memcpy(state[nlocal], &extra[nlocal][m + 1], sizeof(double) * n);
}

int FixJCFpmState::size_restart(int /*nlocal*/)
{
  return maxbond * NROW + 1;
}

int FixJCFpmState::maxsize_restart()
{
  return maxbond * NROW + 1;
}

double FixJCFpmState::memory_usage()
{
  return (double) atom->nmax * maxbond * NROW * sizeof(double) +
      (double) (slot_atom.capacity() + slot_index.capacity() + row_live.capacity()) * sizeof(int) + (double) live.capacity() * sizeof(double);
}
