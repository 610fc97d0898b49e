/* eild-lmp: bond_style jcfpm.

   The bond law of Yade 2023.02a's JCFpm (Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM
   with Ig2_Sphere_Sphere_ScGeom, avoidGranularRatcheting on), per bond with its
   own coefficients:

     bond_style jcfpm store/local ID N
     bond_coeff T kn ks Fn_max Fs_max tan_phi

   Bond 1-2 (1 = the lower tag), normal n from 1 to 2, d the centre distance,
   d0 = d at the first step (force-free at creation), D = d0 - d (> 0 in
   compression).

   Geometry, every step (Yade's ScGeom::precompute):
     axis = n_old x n,  twist = (dt/2) n_old.(w1 + w2) n_old,
     v    = (v2 - v1) (R1+R2)/d + w2 x (-R2 n) - w1 x (R1 n),
     du   = (v - (n.v) n) dt,   n_old <- n.
   Law:
     tension (D < 0): a broken bond carries nothing; a cohesive one breaks
       (tensile) when |D| > Fn_max/kn.
     Fn = kn D;  Fs <- Fs - Fs x axis;  Fs <- Fs - Fs x twist;  Fs <- Fs - ks du;
     Mohr-Coulomb: if |Fs| > Fs_max + Fn tan_phi (Fs_max = 0 once broken), Fs is
       scaled back to that limit, and a cohesive bond breaks (shear); if it is
       then in tension it carries nothing.
     The force f = Fn n + Fs acts as -f on 1 and +f on 2 at the contact point,
       with torques (R_k - p/2) n x (-f), p = R1 + R2 - d.
   The strain energy 0.5 (Fn^2/kn + |Fs|^2/ks) of the step's forces is returned
   by single() (compute bond/local engpot), computed when asked from the Fn and
   Fs the bond keeps, with the extra values b1..b10 = Fn (tension +), |Fs|,
   status (1 cohesive, 2 broken), kn, ks, Fn_max, Fs_max, tan_phi, d0, bond type
   (with one type per bond: the bond's id + 1, so one compute gives energies
   and whose they are).

   How a step runs (the same results, bit for bit, as the plain loop of earlier
   versions, checked on the shipped scenes): after each neighbour-list build the
   bond list becomes, in bond-list order, a pair of atom indices per bond (tag
   order resolved) and one array per coefficient; the bonds' state lives in one
   array per component (FixJCFpmState::comp). A step takes the bonds in blocks of
   Lanes::N: gathers their atoms' positions, velocities, spins and radii into
   arrays, computes the law's branch-free arithmetic over the block (law_lanes:
   several bonds per vector instruction, an AVX2 clone where the CPU has it),
   which reads the state and coefficients in place and writes the state back as
   a bond that neither breaks nor slides leaves it, then goes through the block
   bond by bond in bond-list order to sum forces and torques on the atoms in the
   order they were always summed in, taking the law's branches (breaks,
   Mohr-Coulomb, a broken bond in tension) only for the bonds the lanes flagged.
   |Fs| is compared with its limit through |Fs|^2 unless the two are too close
   to tell, so the square root is taken only then. */

#include "bond_jcfpm.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_jcfpm_breaks.h"
#include "fix_jcfpm_state.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "update.h"
#include "utils.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;

static constexpr const char *STATE_ID = "JCFPM_STATE";
using S = FixJCFpmState;

BondJCFpm::BondJCFpm(LAMMPS *lmp) :
    Bond(lmp), kn(nullptr), ks(nullptr), fnmax(nullptr), fsmax(nullptr), tanphi(nullptr), state(nullptr),
    breaks(nullptr), id_breaks(nullptr), nreset(1)
{
  writedata = 0;
  single_extra = 10;
  svector = new double[single_extra];
}

BondJCFpm::~BondJCFpm()
{
  delete[] svector;
  delete[] id_breaks;
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(kn);
    memory->destroy(ks);
    memory->destroy(fnmax);
    memory->destroy(fsmax);
    memory->destroy(tanphi);
    memory->destroy(dnmax);
  }
  if (modify->get_fix_by_id(STATE_ID)) modify->delete_fix(STATE_ID);
  if (id_breaks && modify->get_fix_by_id(id_breaks)) modify->delete_fix(id_breaks);
}

void BondJCFpm::allocate()
{
  allocated = 1;
  const int n = atom->nbondtypes + 1;
  memory->create(kn, n, "jcfpm:kn");
  memory->create(ks, n, "jcfpm:ks");
  memory->create(fnmax, n, "jcfpm:fnmax");
  memory->create(fsmax, n, "jcfpm:fsmax");
  memory->create(tanphi, n, "jcfpm:tanphi");
  memory->create(dnmax, n, "jcfpm:dnmax");
  memory->create(setflag, n, "jcfpm:setflag");
  for (int i = 1; i < n; i++) setflag[i] = 0;
}

void BondJCFpm::settings(int narg, char **arg)
{
  delete[] id_breaks;
  id_breaks = utils::strdup("brk");
  nreset = 1;
  int iarg = 0;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "store/local") == 0) {
      if (iarg + 3 > narg) error->all(FLERR, "bond_style jcfpm: store/local needs an ID and an interval");
      delete[] id_breaks;
      id_breaks = utils::strdup(arg[iarg + 1]);
      nreset = utils::inumeric(FLERR, arg[iarg + 2], false, lmp);
      iarg += 3;
    } else {
      error->all(FLERR, "bond_style jcfpm: unknown keyword {}", arg[iarg]);
    }
  }
  make_fixes();
}

void BondJCFpm::make_fixes()
{
  if (!modify->get_fix_by_id(id_breaks))
    modify->add_fix(std::string(id_breaks) + " all JCFPM/BREAKS " + std::to_string(nreset));
  breaks = dynamic_cast<FixJCFpmBreaks *>(modify->get_fix_by_id(id_breaks));
  if (!breaks) error->all(FLERR, "bond_style jcfpm: fix {} is not its break log", id_breaks);
}

void BondJCFpm::coeff(int narg, char **arg)
{
  if (narg != 6) error->all(FLERR, "bond_coeff jcfpm: expected type kn ks Fn_max Fs_max tan_phi");
  if (!allocated) allocate();
  int ilo, ihi;
  utils::bounds(FLERR, arg[0], 1, atom->nbondtypes, ilo, ihi, error);
  double v[5];
  for (int k = 0; k < 5; k++) v[k] = utils::numeric(FLERR, arg[k + 1], false, lmp);
  if (v[0] <= 0 || v[1] < 0 || v[2] < 0 || v[3] < 0 || v[4] < 0)
    error->all(FLERR, "bond_coeff jcfpm: kn must be > 0 and ks, Fn_max, Fs_max, tan_phi >= 0");
  int count = 0;
  for (int i = ilo; i <= ihi; i++) {
    kn[i] = v[0];
    ks[i] = v[1];
    fnmax[i] = v[2];
    fsmax[i] = v[3];
    tanphi[i] = v[4];
    dnmax[i] = v[2] / v[0];
    setflag[i] = 1;
    count++;
  }
  coeff_version++;
  if (count == 0) error->all(FLERR, "Incorrect args for bond coefficients");
}

void BondJCFpm::init_style()
{
  if (!atom->radius_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "bond_style jcfpm needs finite-size spheres (radius, omega, torque)");
  if (comm->ghost_velocity == 0) error->all(FLERR, "bond_style jcfpm needs comm_modify vel yes");
  if (!force->newton_bond) error->all(FLERR, "bond_style jcfpm needs newton on for bonds");
  if (!modify->get_fix_by_id(STATE_ID)) modify->add_fix(std::string(STATE_ID) + " all JCFPM/STATE");
  state = dynamic_cast<FixJCFpmState *>(modify->get_fix_by_id(STATE_ID));
  make_fixes();
  // write_restart() runs on rank 0 only, so it cannot sum the per-rank break counts;
  // the write_restart command initialises the system first, so sum them here (collective)
  restart_totals[0] = breaks ? breaks->compute_vector(0) : 0.0;
  restart_totals[1] = breaks ? breaks->compute_vector(1) : 0.0;
}

static inline double dot3(const double *a, const double *b)
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static inline void cross3(const double *a, const double *b, double *c)
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

void BondJCFpm::build_records()
{
  int **bondlist = neighbor->bondlist;
  const int nb = neighbor->nbondlist;
  tagint *tag = atom->tag;
  records.resize(nb);
  for (auto *c : {&c_kn, &c_ks, &c_fsmax, &c_tanphi, &c_dnmax}) c->resize(nb);
  for (int n = 0; n < nb; n++) {
    Record &r = records[n];
    r.i1 = bondlist[n][0];
    r.i2 = bondlist[n][1];
    if (tag[r.i2] < tag[r.i1]) std::swap(r.i1, r.i2);
    const int t = bondlist[n][2];
    c_kn[n] = kn[t];
    c_ks[n] = ks[t];
    c_fsmax[n] = fsmax[t];
    c_tanphi[n] = tanphi[t];
    // -D > inf never holds: the same outcome as testing Fn_max > 0 first
    c_dnmax[n] = fnmax[t] > 0.0 ? dnmax[t] : INFINITY;
  }
  records_map_version = state->map_version;
  records_coeff_version = coeff_version;
}

void BondJCFpm::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  if (neighbor->nbondlist == 0) return;
  if (records_map_version != state->map_version || records_coeff_version != coeff_version ||
      (int) records.size() != neighbor->nbondlist)
    build_records();
  // setup() of every run command evaluates the forces of the current step again:
  // then the state (shear increment, rotation, breaks) must not advance, as LAMMPS's
  // granular contacts do with their history
  state->touch();    // the step writes the live state (in set-up: bonds not seen yet take their first step)
  if (update->setupflag) {
    reevaluate_bonds();
    return;
  }
  const bool periodic = domain->xperiodic || domain->yperiodic || domain->zperiodic;
  if (periodic)
    evflag ? advance_bonds<true, true>() : advance_bonds<true, false>();
  else
    evflag ? advance_bonds<false, true>() : advance_bonds<false, false>();
}

namespace {
// Whether |Fs| > maxfs can be decided without the square root: true when |Fs|^2 lies clearly
// below maxfs^2, so far that the correctly rounded sqrt(fs2) cannot exceed maxfs (the margin,
// 1e-10 relative, is some 10^5 times the rounding of the two products; the bounds on maxfs keep
// maxfs^2 a normal number). Otherwise the caller
// takes the square root and compares exactly as the law states it, so the outcome never differs.
// (& rather than &&: no branch, so that the vector lanes can evaluate it)
inline bool clearly_within(double fs2, double maxfs)
{
  return (maxfs > 1e-140) & (maxfs < 1e140) & (fs2 < maxfs * maxfs * (1.0 - 1e-10));
}
}    // namespace

namespace {
// -f on atom 1 and +f on atom 2, and the torques (R_k - p/2) n x (-f) at the contact point,
// with (gx, gy, gz) = f, (cx, cy, cz) = n x f and a_k = R_k - p/2
inline void add_bond_force(const BondJCFpm::Arrays &a, int i1, int i2, double gx, double gy, double gz, double cx,
                           double cy, double cz, double a1, double a2)
{
  double *__restrict f1 = a.f + 3 * i1, *__restrict f2 = a.f + 3 * i2;
  double *__restrict t1 = a.torque + 3 * i1, *__restrict t2 = a.torque + 3 * i2;
  f1[0] -= gx;
  t1[0] -= a1 * cx;
  f1[1] -= gy;
  t1[1] -= a1 * cy;
  f1[2] -= gz;
  t1[2] -= a1 * cz;
  f2[0] += gx;
  t2[0] -= a2 * cx;
  f2[1] += gy;
  t2[1] -= a2 * cy;
  f2[2] += gz;
  t2[2] -= a2 * cz;
}
}    // namespace

// The law at one step (see the file's head), in blocks of bonds.
template <bool PERIODIC, bool EVFLAG> void BondJCFpm::advance_bonds()
{
  const Arrays a = arrays();
  const int nb = (int) records.size();
  for (int b0 = 0; b0 < nb; b0 += Lanes::N) advance_block<PERIODIC, EVFLAG>(b0, std::min(Lanes::N, nb - b0), a);
}

// The arithmetic of the law that does not branch, for up to N bonds at once. Inputs and results
// are arrays over the bonds of a block (structure of arrays), so that the compiler can compute
// several bonds per instruction; each lane's operations are those of the law written one bond
// at a time (the plain loop of earlier versions), in the same order, and IEEE arithmetic is the
// same in a vector lane as in a scalar register (no fused multiply-add: the avx2 clone is built
// without the fma target, and the plugin without -ffast-math), so the results are bit for bit
// those of the plain loop. The bonds' state is read and written in place (s: the compact arrays
// from the block's first bond), written as a bond that neither breaks nor slides leaves it; the
// bonds that do (exc) are finished bond by bond by the caller.
__attribute__((target_clones("avx2", "default"))) static void law_lanes(BondJCFpm::Lanes &L, int m, double dt,
                                                                        double *const *s, const double *kn_,
                                                                        const double *ks_, const double *fsmax_,
                                                                        const double *tanphi_, const double *dnmax_)
{
  using S = FixJCFpmState;
  double *__restrict sfx = s[S::FSX], *__restrict sfy = s[S::FSY], *__restrict sfz = s[S::FSZ];
  double *__restrict snx = s[S::NX], *__restrict sny = s[S::NY], *__restrict snz = s[S::NZ];
  double *__restrict sd0 = s[S::D0], *__restrict sst = s[S::STATUS], *__restrict sfn = s[S::FN];
  const double *__restrict kn = kn_, *__restrict ks = ks_, *__restrict fsmax = fsmax_,
                           *__restrict tanphi = tanphi_, *__restrict dnmax = dnmax_;
#pragma GCC ivdep
  for (int k = 0; k < m; k++) {
    const double status = sst[k];
    const bool first = status == 0.0;
    const double dx = L.dx[k], dy = L.dy[k], dz = L.dz[k];
    const double d = sqrt(dx * dx + dy * dy + dz * dz);
    const double nx = dx / d, ny = dy / d, nz = dz / d;
    const double r1 = L.r1[k], r2 = L.r2[k];
    const double pen = r1 + r2 - d;
    const double ox = snx[k], oy = sny[k], oz = snz[k];
    const double w1x = L.w1x[k], w1y = L.w1y[k], w1z = L.w1z[k];
    const double w2x = L.w2x[k], w2y = L.w2y[k], w2z = L.w2z[k];
    // every value is computed in every lane and the first step's zeros selected after, so that
    // the loop has no branches
    const double axc = oy * nz - oz * ny, ayc = oz * nx - ox * nz, azc = ox * ny - oy * nx;
    const double angle = dt * 0.5 * (ox * (w1x + w2x) + oy * (w1y + w2y) + oz * (w1z + w2z));
    const double txc = angle * ox, tyc = angle * oy, tzc = angle * oz;
    const double ax = first ? 0.0 : axc, ay = first ? 0.0 : ayc, az = first ? 0.0 : azc;
    const double tx = first ? 0.0 : txc, ty = first ? 0.0 : tyc, tz = first ? 0.0 : tzc;
    const double alpha = (r1 + r2) / d;
    const double vrx = L.dvx[k] * alpha - r2 * (w2y * nz - w2z * ny) - r1 * (w1y * nz - w1z * ny);
    const double vry = L.dvy[k] * alpha - r2 * (w2z * nx - w2x * nz) - r1 * (w1z * nx - w1x * nz);
    const double vrz = L.dvz[k] * alpha - r2 * (w2x * ny - w2y * nx) - r1 * (w1x * ny - w1y * nx);
    const double vn = vrx * nx + vry * ny + vrz * nz;
    const double dux = (vrx - vn * nx) * dt, duy = (vry - vn * ny) * dt, duz = (vrz - vn * nz) * dt;
    const double d0 = sd0[k];
    const double D = (first ? d : d0) - d;
    const double Fn = kn[k] * D;
    const double fxo = sfx[k], fyo = sfy[k], fzo = sfz[k];
    double fx = first ? 0.0 : fxo, fy = first ? 0.0 : fyo, fz = first ? 0.0 : fzo;
    {
      const double cx = fy * az - fz * ay, cy = fz * ax - fx * az, cz = fx * ay - fy * ax;
      fx -= cx;
      fy -= cy;
      fz -= cz;
    }
    {
      const double ksk = ks[k];
      const double cx = fy * tz - fz * ty, cy = fz * tx - fx * tz, cz = fx * ty - fy * tx;
      fx -= cx + ksk * dux;
      fy -= cy + ksk * duy;
      fz -= cz + ksk * duz;
    }
    const bool cohesive = first | (status == 1.0);
    const double maxfs = (cohesive ? fsmax[k] : 0.0) + Fn * tanphi[k];
    const double fs2 = fx * fx + fy * fy + fz * fz;
    // the bonds the caller finishes: in tension and broken or breaking, or with Fs that may
    // exceed the Mohr-Coulomb limit (see clearly_within)
    const bool exc = ((D < 0.0) & (!cohesive | (-D > dnmax[k]))) | !clearly_within(fs2, maxfs);
    // the force and the torques' cross product as they are when Fs stays within the limit (almost
    // always); a bond whose Fs is scaled back has them computed again with the scaled Fs
    const double gx = Fn * nx + fx, gy = Fn * ny + fy, gz = Fn * nz + fz;
    L.gx[k] = gx;
    L.gy[k] = gy;
    L.gz[k] = gz;
    L.cx[k] = ny * gz - nz * gy;
    L.cy[k] = nz * gx - nx * gz;
    L.cz[k] = nx * gy - ny * gx;
    L.a1[k] = r1 - 0.5 * pen;
    L.a2[k] = r2 - 0.5 * pen;
    L.nx[k] = nx;
    L.ny[k] = ny;
    L.nz[k] = nz;
    L.pen[k] = pen;
    L.D[k] = D;
    L.Fn[k] = Fn;
    L.maxfs[k] = maxfs;
    L.fs2[k] = fs2;
    L.fx[k] = fx;
    L.fy[k] = fy;
    L.fz[k] = fz;
    L.fso2[k] = fxo * fxo + fyo * fyo + fzo * fzo;    // |Fs|^2 before this step: a tensile break records it
    L.first[k] = first ? 1.0 : 0.0;
    L.exc[k] = exc ? 1.0 : 0.0;
    snx[k] = nx;
    sny[k] = ny;
    snz[k] = nz;
    sd0[k] = first ? d : d0;
    sst[k] = first ? 1.0 : status;
    sfx[k] = fx;
    sfy[k] = fy;
    sfz[k] = fz;
    sfn[k] = -Fn;
  }
}

template <bool PERIODIC, bool EVFLAG> void BondJCFpm::advance_block(int b0, int m, const Arrays &a)
{
  Lanes &L = lanes;
  const Record *rec = records.data() + b0;
  for (int k = 0; k < m; k++) {
    const Record &r = rec[k];
    const int j1 = 3 * r.i1, j2 = 3 * r.i2;
    double del[3] = {a.x[j2] - a.x[j1], a.x[j2 + 1] - a.x[j1 + 1], a.x[j2 + 2] - a.x[j1 + 2]};
    if (PERIODIC) domain->minimum_image(FLERR, del);
    L.dx[k] = del[0];
    L.dy[k] = del[1];
    L.dz[k] = del[2];
    L.dvx[k] = a.v[j2] - a.v[j1];
    L.dvy[k] = a.v[j2 + 1] - a.v[j1 + 1];
    L.dvz[k] = a.v[j2 + 2] - a.v[j1 + 2];
    L.w1x[k] = a.omega[j1];
    L.w1y[k] = a.omega[j1 + 1];
    L.w1z[k] = a.omega[j1 + 2];
    L.w2x[k] = a.omega[j2];
    L.w2y[k] = a.omega[j2 + 1];
    L.w2z[k] = a.omega[j2 + 2];
    L.r1[k] = a.radius[r.i1];
    L.r2[k] = a.radius[r.i2];
  }
  double *s[S::NSTATE];
  for (int c = 0; c < S::NSTATE; c++) s[c] = a.s[c] + b0;
  law_lanes(L, m, a.dt, s, a.kn + b0, a.ks + b0, a.fsmax + b0, a.tanphi + b0, a.dnmax + b0);
  // where a breaking bond broke: on the line of centres, R1 - p/2 from atom 1
  auto contact_point = [&](int i1, int k, double cp[3]) {
    const double *x1 = a.x + 3 * i1;
    const double h = L.r1[k] - 0.5 * L.pen[k];
    cp[0] = x1[0] + h * L.nx[k];
    cp[1] = x1[1] + h * L.ny[k];
    cp[2] = x1[2] + h * L.nz[k];
  };
  // the forces summed on the atoms bond by bond in bond-list order, and the branches of the law
  // for the bonds that break, slide or carry nothing
  for (int k = 0; k < m; k++) {
    const Record &r = rec[k];
    const int i1 = r.i1, i2 = r.i2;
    double g[3] = {L.gx[k], L.gy[k], L.gz[k]};
    double c[3] = {L.cx[k], L.cy[k], L.cz[k]};
    if (L.exc[k] != 0.0) {
      const double nx = L.nx[k], ny = L.ny[k], nz = L.nz[k];
      const double D = L.D[k], Fn = L.Fn[k];
      double &status = s[S::STATUS][k];
      double &sfx = s[S::FSX][k], &sfy = s[S::FSY][k], &sfz = s[S::FSZ][k], &sfn = s[S::FN][k];
      const bool cohesive = status == 1.0;
      if (D < 0.0) {
        if (!cohesive) {
          sfx = sfy = sfz = 0.0;
          sfn = 0.0;
          continue;
        }
        if (-D > a.dnmax[b0 + k]) {
          double cp[3];
          contact_point(i1, k, cp);
          // |Fs| before this step (a first step has none)
          const double fso = L.first[k] != 0.0 ? 0.0 : sqrt(L.fso2[k]);
          breaks->add(a.step, a.tag[i1], a.tag[i2], cp, 1, -a.kn[b0 + k] * D, fso);
          status = 2.0;
          sfx = sfy = sfz = 0.0;
          sfn = 0.0;
          continue;
        }
      }
      const double maxfs = L.maxfs[k];
      const double fs2 = L.fs2[k];
      if (!clearly_within(fs2, maxfs)) {
        const double fsmag = sqrt(fs2);
        if (fsmag > maxfs) {
          const double scale = fsmag != 0.0 ? maxfs / fsmag : 0.0;
          if (cohesive) {
            double cp[3];
            contact_point(i1, k, cp);
            breaks->add(a.step, a.tag[i1], a.tag[i2], cp, 2, -Fn, fsmag);
            status = 2.0;
          }
          const double fx = L.fx[k] * scale, fy = L.fy[k] * scale, fz = L.fz[k] * scale;
          if (cohesive && D < 0.0) {
            sfx = sfy = sfz = 0.0;
            sfn = 0.0;
            continue;
          }
          sfx = fx;
          sfy = fy;
          sfz = fz;
          g[0] = Fn * nx + fx;
          g[1] = Fn * ny + fy;
          g[2] = Fn * nz + fz;
          c[0] = ny * g[2] - nz * g[1];
          c[1] = nz * g[0] - nx * g[2];
          c[2] = nx * g[1] - ny * g[0];
        }
      }
    }
    add_bond_force(a, i1, i2, g[0], g[1], g[2], c[0], c[1], c[2], L.a1[k], L.a2[k]);
    if (EVFLAG) {
      double st[S::NSTATE];
      state->read(b0 + k, st);
      ev_tally_xyz(i1, i2, a.nlocal, 1, energy(neighbor->bondlist[b0 + k][2], st), -g[0], -g[1], -g[2], -L.dx[k],
                   -L.dy[k], -L.dz[k]);
    }
  }
}

BondJCFpm::Arrays BondJCFpm::arrays()
{
  Arrays a{atom->x[0], atom->v[0], atom->omega[0], atom->f[0], atom->torque[0], atom->radius, {}, c_kn.data(),
           c_ks.data(), c_fsmax.data(), c_tanphi.data(), c_dnmax.data(), atom->tag, atom->nlocal, update->dt,
           (double) update->ntimestep};
  for (int c = 0; c < S::NSTATE; c++) a.s[c] = state->comp(c);
  return a;
}

// Re-evaluation within a run's setup: the forces of the stored state, nothing advances.
void BondJCFpm::reevaluate_bonds()
{
  const Arrays a = arrays();
  const bool periodic = domain->xperiodic || domain->yperiodic || domain->zperiodic;
  const int nb = (int) records.size();
  for (int b = 0; b < nb; b++) {
    const Record &r = records[b];
    const int i1 = r.i1, i2 = r.i2;
    double st[S::NSTATE];
    state->read(b, st);
    // a bond not seen yet takes its first step here: it is force-free at the distance of the
    // first force evaluation, the set-up of the first run
    if (st[S::STATUS] == 0.0) {
      if (periodic)
        evflag ? advance_block<true, true>(b, 1, a) : advance_block<true, false>(b, 1, a);
      else
        evflag ? advance_block<false, true>(b, 1, a) : advance_block<false, false>(b, 1, a);
      continue;
    }
    const double *x1 = a.x + 3 * i1, *x2 = a.x + 3 * i2;
    double del[3] = {x2[0] - x1[0], x2[1] - x1[1], x2[2] - x1[2]};
    if (periodic) domain->minimum_image(FLERR, del);
    const double d = sqrt(dot3(del, del));
    const double n[3] = {del[0] / d, del[1] / d, del[2] / d};
    const double r1 = a.radius[i1], r2 = a.radius[i2];
    const double pen = r1 + r2 - d;
    const double D = st[S::D0] - d;
    if (st[S::STATUS] == 2.0 && D < 0.0) continue;
    const double *fs = &st[S::FSX];
    const double Fn = a.kn[b] * D;
    const double ftot[3] = {Fn * n[0] + fs[0], Fn * n[1] + fs[1], Fn * n[2] + fs[2]};
    double nxf[3];
    cross3(n, ftot, nxf);
    add_bond_force(a, i1, i2, ftot[0], ftot[1], ftot[2], nxf[0], nxf[1], nxf[2], r1 - 0.5 * pen, r2 - 0.5 * pen);
    if (evflag)
      ev_tally_xyz(i1, i2, a.nlocal, 1, energy(neighbor->bondlist[b][2], st), -ftot[0], -ftot[1], -ftot[2], -del[0], -del[1], -del[2]);
  }
}

double BondJCFpm::shear_force(const double *st) const
{
  return sqrt(dot3(&st[S::FSX], &st[S::FSX]));
}

double BondJCFpm::energy(int type, const double *st) const
{
  const double Fn = -st[S::FN];
  const double fs2 = dot3(&st[S::FSX], &st[S::FSX]);
  return 0.5 * (Fn * Fn / kn[type] + (ks[type] > 0.0 ? fs2 / ks[type] : 0.0));
}

double BondJCFpm::single(int type, double /*rsq*/, int i, int j, double &fforce)
{
  fforce = 0.0;
  for (int k = 0; k < single_extra; k++) svector[k] = 0.0;
  if (type <= 0 || !state) return 0.0;
  const double *st = state->find(i, atom->tag[j]);
  if (!st) st = state->find(j, atom->tag[i]);
  if (!st) return 0.0;
  svector[0] = st[S::FN];
  svector[1] = shear_force(st);
  svector[2] = st[S::STATUS];
  svector[3] = kn[type];
  svector[4] = ks[type];
  svector[5] = fnmax[type];
  svector[6] = fsmax[type];
  svector[7] = tanphi[type];
  svector[8] = st[S::D0];
  svector[9] = type;
  fforce = -st[S::FN];
  return energy(type, st);
}

void BondJCFpm::write_restart(FILE *fp)
{
  // the break totals travel with the bond style, so that read_restart can recreate the
  // break log before any fix the input defines next (its order among fixes matters)
  if (comm->me != 0) return;
  fwrite(restart_totals, sizeof(double), 2, fp);
  int len = strlen(id_breaks) + 1;
  fwrite(&nreset, sizeof(int), 1, fp);
  fwrite(&len, sizeof(int), 1, fp);
  fwrite(id_breaks, sizeof(char), len, fp);
  fwrite(&kn[1], sizeof(double), atom->nbondtypes, fp);
  fwrite(&ks[1], sizeof(double), atom->nbondtypes, fp);
  fwrite(&fnmax[1], sizeof(double), atom->nbondtypes, fp);
  fwrite(&fsmax[1], sizeof(double), atom->nbondtypes, fp);
  fwrite(&tanphi[1], sizeof(double), atom->nbondtypes, fp);
}

void BondJCFpm::read_restart(FILE *fp)
{
  allocate();
  int len = 0;
  double totals[2] = {0.0, 0.0};
  if (comm->me == 0) {
    utils::sfread(FLERR, totals, sizeof(double), 2, fp, nullptr, error);
    utils::sfread(FLERR, &nreset, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &len, sizeof(int), 1, fp, nullptr, error);
  }
  MPI_Bcast(&nreset, 1, MPI_INT, 0, world);
  MPI_Bcast(&len, 1, MPI_INT, 0, world);
  delete[] id_breaks;
  id_breaks = new char[len];
  if (comm->me == 0) utils::sfread(FLERR, id_breaks, sizeof(char), len, fp, nullptr, error);
  MPI_Bcast(id_breaks, len, MPI_CHAR, 0, world);
  double *arrays[5] = {kn, ks, fnmax, fsmax, tanphi};
  for (auto *a : arrays) {
    if (comm->me == 0) utils::sfread(FLERR, &a[1], sizeof(double), atom->nbondtypes, fp, nullptr, error);
    MPI_Bcast(&a[1], atom->nbondtypes, MPI_DOUBLE, 0, world);
  }
  for (int i = 1; i <= atom->nbondtypes; i++) {
    dnmax[i] = fnmax[i] / kn[i];
    setflag[i] = 1;
  }
  coeff_version++;
  make_fixes();
  if (comm->me == 0) breaks->set_totals((bigint) totals[0], (bigint) totals[1]);
}

double BondJCFpm::memory_usage()
{
  return Bond::memory_usage() + 5.0 * (atom->nbondtypes + 1) * sizeof(double);
}
