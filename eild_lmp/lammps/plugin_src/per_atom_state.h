/* Per-atom state rows of the plugin's fixes (eild/carry, eild/wall/polygon): migrating
   with their atoms and travelling in restart files. One copy of LAMMPS's per-atom array
   protocol, so that the fixes that keep n doubles per atom say only what n is. */

#ifndef EILD_PER_ATOM_STATE_H
#define EILD_PER_ATOM_STATE_H

#include <cstring>

namespace EildState {

inline void copy(double **state, int i, int j, int n)
{
  std::memcpy(state[j], state[i], sizeof(double) * n);
}

inline void zero(double **state, int i, int n)
{
  for (int k = 0; k < n; k++) state[i][k] = 0.0;
}

inline int pack_exchange(double **state, int i, double *buf, int n)
{
  std::memcpy(buf, state[i], sizeof(double) * n);
  return n;
}

inline int unpack_exchange(double **state, int nlocal, const double *buf, int n)
{
  std::memcpy(state[nlocal], buf, sizeof(double) * n);
  return n;
}

// a restart row: its length (n + 1) first, then the n values
inline int pack_restart(double **state, int i, double *buf, int n)
{
  buf[0] = n + 1;
  std::memcpy(buf + 1, state[i], sizeof(double) * n);
  return n + 1;
}

// this fix's row is the nth of the atom's extra restart values: skip the rows before it
inline void unpack_restart(double **state, double **extra, int nlocal, int nth, int n)
{
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  std::memcpy(state[nlocal], &extra[nlocal][m + 1], sizeof(double) * n);
}

}    // namespace EildState

#endif
