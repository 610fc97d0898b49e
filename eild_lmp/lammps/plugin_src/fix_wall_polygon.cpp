/* eild-lmp: fix ID group eild/wall/polygon xc zc R nseg phase ylo yhi Ew nuw Es nus tan_phi static|vz V [facets]
              [engage PISTON_FIX VMAX] [servo VAR VMAX UNTIL SCALE] [pad W] [circle] [ramp T]

   A regular prism with nseg sides along y, its axis at (xc, zc) in the x-z
   plane, vertices at (xc + R sin(t_k), zc + R cos(t_k)), t_k = phase + 2 pi k /
   nseg, over ylo <= y <= yhi, optionally moving along z at speed V from step
   0. It is the facetCylinder loader of Yade's three-point-bending script
   (20 segments, a vertex at t = 0 pointing up, at pi pointing down) with the
   contact law Yade uses between a sphere and a facet (Ig2_Facet_Sphere_ScGeom,
   FrictPhys, Law2_ScGeom_FrictPhys_CundallStrack), measured in FINDINGS.md
   section 9:

     kn = 2 Ew (2r) Es r / (Ew 2r + Es r),  ks = 2 Ew 2r nuw Es r nus / (Ew 2r nuw + Es r nus),
     Fn = kn p (p = overlap with the nearest point of the polygon),
     Fs <- Fs - Fs x (n_old x n) - Fs x ((dt/2) n_old.w n_old) - ks du,
     |Fs| <= Fn tan_phi (Coulomb; tan_phi = tan(min(wall, sphere friction))),

   du the tangential relative displacement of the contact point in the step
   (sphere velocity, its spin at the contact point, minus the wall velocity).
   The force acts on the sphere at the contact point; the global vector is the
   total force of the spheres on the wall (fx, fy, fz), then the prism's travel
   (below), then the first moment along x of the wall's z force, sum of x_c fz
   over the contact points x_c: divided by fz it is where along the beam the
   loader's resultant acts (the lever arm of a support, the piston's true line).

   Without `facets` a sphere has one contact with the whole prism, at the
   nearest point of the polygon. With `facets` it has one per triangular facet
   it overlaps, as in Yade: facetCylinder splits each side k (vertices k, k+1)
   into the triangles (k+1 at yhi, k+1 at ylo, k at ylo) and (k at ylo, k at
   yhi, k+1 at yhi), and Ig2_Facet_Sphere_ScGeom measures each from its nearest
   point, so a sphere at an edge (the prism's vertex that points at the beam,
   or a side's diagonal) is pushed by two contacts at once.

   With `engage` (supports only) the prism is driven along z as the author's
   bendingTest.py drives its supports (ensureBlockEngagement, Yade's run_3pb.py
   --engage): after every step its speed becomes VMAX (P/2 - R)/(P/2), P the load
   on the piston (fix PISTON_FIX, z force of the spheres on it) and R this
   support's reaction, so that each support carries half the load; it moves by
   that speed in the next step. The fourth global value is its travel along z
   (up positive), which the deflection adds.

   With `pad W` (an even nseg) the loader is a bearing pad: the convex hull of
   two copies of the polygon W apart along x, i.e. flat faces of width W at
   its top and bottom (where a vertex pointed at the beam) and the polygon's
   halves as rounded ends, so that the spheres under it are pushed straight
   along z.

   With `ramp T` (a moving prism) the speed rises linearly from 0 to V over the
   time T from step 0 and stays V after it: the travel is V t^2 / (2 T), then
   V (t - T/2). A piston that starts at full speed strikes the beam; over a few
   of its flexural periods the beam follows it quasi-statically.

   With `servo VAR VMAX UNTIL SCALE` (a moving prism) the prism is held at a force
   until the time UNTIL: after every step its speed along the direction of vz becomes
   VMAX (F_target - F) / SCALE, clipped to +-VMAX, F_target the equal-style variable
   VAR [N] and F the spheres' push on it against that direction (for a platen moving
   down, its z force); from UNTIL on it moves at V from where the servo left it. The
   fourth global value is the servo's travel. A lab seats its piston this way while
   the cell pressure rises (the triaxial test's hydrostatic stage).

   With `circle` the loader is a smooth cylinder of radius R (nseg and pad
   unused): one contact per sphere at the nearest point of the circle, with
   the same contact law. */

#include "fix_wall_polygon.h"
#include "per_atom_state.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "input.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "update.h"
#include "utils.h"
#include "variable.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

FixWallPolygon::FixWallPolygon(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), engage(0), id_piston(nullptr), piston(nullptr), vmax(0.0), offset(0.0), vengage(0.0),
    servo(0), servo_ivar(-1), servo_var(nullptr), servo_until(0.0), servo_scale(0.0), state(nullptr), near_ncalls(-1), near_zc(0.0)
{
  if (narg < 16)
    error->all(FLERR, "fix eild/wall/polygon: expected xc zc R nseg phase ylo yhi Ew nuw Es nus tan_phi "
                      "static|vz V [facets]");
  xc = utils::numeric(FLERR, arg[3], false, lmp);
  zc0 = utils::numeric(FLERR, arg[4], false, lmp);
  radius = utils::numeric(FLERR, arg[5], false, lmp);
  nseg = utils::inumeric(FLERR, arg[6], false, lmp);
  phase = utils::numeric(FLERR, arg[7], false, lmp);
  ylo = utils::numeric(FLERR, arg[8], false, lmp);
  yhi = utils::numeric(FLERR, arg[9], false, lmp);
  ew = utils::numeric(FLERR, arg[10], false, lmp);
  nuw = utils::numeric(FLERR, arg[11], false, lmp);
  es = utils::numeric(FLERR, arg[12], false, lmp);
  nus = utils::numeric(FLERR, arg[13], false, lmp);
  tanphi = utils::numeric(FLERR, arg[14], false, lmp);
  vz = 0.0;
  facets = 0;
  pad = 0.0;
  circle = 0;
  ramp = 0.0;
  vnow = 0.0;
  int iarg = 15;
  if (strcmp(arg[iarg], "static") == 0) {
    iarg += 1;
  } else if (strcmp(arg[iarg], "vz") == 0 && iarg + 1 < narg) {
    vz = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
    iarg += 2;
  } else {
    error->all(FLERR, "fix eild/wall/polygon: expected static or vz V, got {}", arg[iarg]);
  }
  for (; iarg < narg; iarg++) {
    if (strcmp(arg[iarg], "facets") == 0) {
      facets = 1;
    } else if (strcmp(arg[iarg], "circle") == 0) {
      circle = 1;
    } else if (strcmp(arg[iarg], "pad") == 0 && iarg + 1 < narg) {
      pad = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      iarg += 1;
    } else if (strcmp(arg[iarg], "ramp") == 0 && iarg + 1 < narg) {
      ramp = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      iarg += 1;
    } else if (strcmp(arg[iarg], "servo") == 0 && iarg + 4 < narg) {
      servo = 1;
      servo_var = utils::strdup(arg[iarg + 1]);
      vmax = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
      servo_until = utils::numeric(FLERR, arg[iarg + 3], false, lmp);
      servo_scale = utils::numeric(FLERR, arg[iarg + 4], false, lmp);
      iarg += 4;
    } else if (strcmp(arg[iarg], "engage") == 0 && iarg + 2 < narg) {
      engage = 1;
      id_piston = utils::strdup(arg[iarg + 1]);
      vmax = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
      iarg += 2;
    } else {
      error->all(FLERR, "fix eild/wall/polygon: unknown keyword {}", arg[iarg]);
    }
  }
  if (radius <= 0 || nseg < 3 || ew <= 0 || es <= 0) error->all(FLERR, "fix eild/wall/polygon: bad geometry or moduli");
  if (servo && (vz == 0.0 || vmax <= 0.0 || servo_until <= 0.0 || servo_scale <= 0.0 || ramp > 0.0 || engage))
    error->all(FLERR, "fix eild/wall/polygon: servo needs a moving prism (vz V), VMAX, UNTIL and SCALE > 0, "
                      "and neither ramp nor engage");
  if (engage && (vz != 0.0 || vmax <= 0.0))
    error->all(FLERR, "fix eild/wall/polygon: engage needs a static prism and VMAX > 0");
  if (ramp < 0.0 || (ramp > 0.0 && vz == 0.0))
    error->all(FLERR, "fix eild/wall/polygon: ramp needs T >= 0 and a moving prism (vz V)");
  if (pad < 0.0 || (pad > 0.0 && nseg % 2))
    error->all(FLERR, "fix eild/wall/polygon: pad needs W >= 0 and an even number of sides");
  if (circle && (facets || pad > 0.0))
    error->all(FLERR, "fix eild/wall/polygon: a circle has no facets and no pad");
  build_sides();
  vector_flag = 1;
  size_vector = 5;
  global_freq = 1;
  extvector = -1;
  extlist = new int[5]{1, 1, 1, 0, 1};
  restart_global = 1;
  if (engage) nevery = 1;
  restart_peratom = 1;
  FixWallPolygon::grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  for (int i = 0; i < atom->nmax; i++) set_arrays(i);
}

FixWallPolygon::~FixWallPolygon()
{
  delete[] id_piston;
  delete[] servo_var;
  delete[] extlist;    // the base class leaves it to the fix that made it
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(state);
}

int FixWallPolygon::setmask()
{
  return (engage || servo) ? (POST_FORCE | END_OF_STEP) : POST_FORCE;
}

void FixWallPolygon::init()
{
  if (!atom->radius_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "fix eild/wall/polygon needs finite-size spheres");
  if (servo) {
    servo_ivar = input->variable->find(servo_var);
    if (servo_ivar < 0 || !input->variable->equalstyle(servo_ivar))
      error->all(FLERR, "fix eild/wall/polygon {}: servo needs an equal-style variable, not {}", id, servo_var);
  }
  if (engage) {
    piston = modify->get_fix_by_id(id_piston);
    if (!piston || strcmp(piston->style, style) != 0)
      error->all(FLERR, "fix eild/wall/polygon {}: engage needs the piston's eild/wall/polygon fix, not {}", id,
                 id_piston);
  }
}

void FixWallPolygon::end_of_step()
{
  if (servo) {
    // the push against the direction of travel: for a platen moving down (vz < 0), its z force
    const double dir = vz > 0.0 ? 1.0 : -1.0;
    const double push = -dir * compute_vector(2);
    if (update->ntimestep * update->dt < servo_until) {
      const double target = input->variable->compute_equal(servo_ivar);
      const double v = vmax * (target - push) / servo_scale;
      vengage = dir * std::fmax(-vmax, std::fmin(vmax, v));
    } else {
      vengage = 0.0;
    }
    return;
  }
  // the author's rule, from this step's forces: move towards the beam while carrying less than P/2
  const double load = piston->compute_vector(2);
  const double reaction = -compute_vector(2);
  vengage = load > 0.0 ? vmax * (0.5 * load - reaction) / (0.5 * load) : 0.0;
}

void FixWallPolygon::write_restart(FILE *fp)
{
  if (comm->me != 0) return;
  const double list[2] = {offset, vengage};
  const int size = sizeof(list);    // LAMMPS reads the size in bytes first
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list, sizeof(double), 2, fp);
}

void FixWallPolygon::restart(char *buf)
{
  const double *list = reinterpret_cast<double *>(buf);
  offset = list[0];
  vengage = list[1];
}

void FixWallPolygon::setup(int vflag)
{
  near_ncalls = -1;    // a run's set-up may move atoms between ranks without a counted build
  post_force(vflag);
}

void FixWallPolygon::post_force(int /*vflag*/)
{
  wallforce[0] = wallforce[1] = wallforce[2] = wallforce[3] = 0.0;
  force_flag = 0;
  // setup() of a run command evaluates this step again: an engaging support does not move then
  if ((engage || servo) && !update->setupflag) offset += vengage * update->dt;
  double zc;
  const double t = update->ntimestep * update->dt;
  if (servo) {
    zc = zc0 + offset + (t > servo_until ? vz * (t - servo_until) : 0.0);
    vnow = t > servo_until ? vz : vengage;
  } else if (ramp > 0.0 && t < ramp) {
    zc = zc0 + vz * t * t / (2.0 * ramp) + offset;
    vnow = vz * t / ramp;
  } else {
    zc = zc0 + (ramp > 0.0 ? vz * (t - 0.5 * ramp) : vz * update->ntimestep * update->dt) + offset;
    vnow = vz;
  }
  if (!near_valid(zc)) build_near(zc);
  double **x = atom->x;
  double *r = atom->radius;
  for (const int i : near) {
    const double dx = x[i][0] - xc, dz = x[i][2] - zc;
    const double reach = radius + 0.5 * pad + r[i];
    if (x[i][1] < ylo || x[i][1] > yhi || dx * dx + dz * dz > reach * reach) {
      for (int s = 0; s < NSLOT; s++) state[i][s * SLOT + ID] = 0.0;
      continue;
    }
    if (circle)
      circle_contact(i, zc);
    else if (facets)
      facet_contacts(i, zc);
    else
      prism_contact(i, zc);
  }
}

bool FixWallPolygon::near_valid(double zc) const
{
  // without the distance check an atom may move any distance between neighbour-list builds
  return neighbor->dist_check && near_ncalls == neighbor->ncalls && fabs(zc - near_zc) <= 0.5 * neighbor->skin;
}

void FixWallPolygon::build_near(double zc)
{
  int *mask = atom->mask;
  double **x = atom->x;
  double *r = atom->radius;
  const double margin = neighbor->dist_check ? neighbor->skin : 0.0;
  near.clear();
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double dx = x[i][0] - xc, dz = x[i][2] - zc;
    const double reach = radius + 0.5 * pad + r[i] + margin;
    if (x[i][1] < ylo - margin || x[i][1] > yhi + margin || dx * dx + dz * dz > reach * reach) {
      // out of reach until the next rebuild: no contact can be open
      for (int s = 0; s < NSLOT; s++) state[i][s * SLOT + ID] = 0.0;
      continue;
    }
    near.push_back(i);
  }
  near_ncalls = neighbor->ncalls;
  near_zc = zc;
}

void FixWallPolygon::build_sides()
{
  const double two_pi = 6.283185307179586;
  ax.clear();
  az.clear();
  bx.clear();
  bz.clear();
  if (pad == 0.0) {
    for (int k = 0; k < nseg; k++) {
      const double t0 = phase + two_pi * k / nseg, t1 = phase + two_pi * (k + 1) / nseg;
      ax.push_back(radius * sin(t0));
      az.push_back(radius * cos(t0));
      bx.push_back(radius * sin(t1));
      bz.push_back(radius * cos(t1));
    }
    return;
  }
  // the half with sin t >= 0 moved by +W/2, the other by -W/2; the two joins are the flat faces
  std::vector<double> vx, vz_;
  for (int k = 0; k <= nseg / 2; k++) {
    const double t = phase + two_pi * k / nseg;
    vx.push_back(0.5 * pad + radius * sin(t));
    vz_.push_back(radius * cos(t));
  }
  for (int k = nseg / 2; k <= nseg; k++) {
    const double t = phase + two_pi * k / nseg;
    vx.push_back(-0.5 * pad + radius * sin(t));
    vz_.push_back(radius * cos(t));
  }
  const int nv = vx.size();
  for (int k = 0; k < nv; k++) {
    const int j = (k + 1) % nv;
    if (vx[k] == vx[j] && vz_[k] == vz_[j]) continue;
    ax.push_back(vx[k]);
    az.push_back(vz_[k]);
    bx.push_back(vx[j]);
    bz.push_back(vz_[j]);
  }
}

bool FixWallPolygon::inside_polygon(double px, double pz, double zc) const
{
  // the vertices turn clockwise in the x-z plane (x right, z up): the inside of
  // every edge is where (p - a) x e > 0
  for (size_t k = 0; k < ax.size(); k++) {
    const double x0 = xc + ax[k], z0 = zc + az[k];
    const double ex = xc + bx[k] - x0, ez = zc + bz[k] - z0;
    if ((px - x0) * ez - (pz - z0) * ex < 0) return false;
  }
  return true;
}

void FixWallPolygon::prism_contact(int i, double zc)
{
  double **x = atom->x;
  const double ri = atom->radius[i];
  const double px = x[i][0], pz = x[i][2];
  // nearest point of the polygon boundary, and whether the centre is inside
  double best = 1e300, qx = 0.0, qz = 0.0;
  for (size_t k = 0; k < ax.size(); k++) {
    const double x0 = xc + ax[k], z0 = zc + az[k];
    const double x1 = xc + bx[k], z1 = zc + bz[k];
    const double ex = x1 - x0, ez = z1 - z0;
    double t = ((px - x0) * ex + (pz - z0) * ez) / (ex * ex + ez * ez);
    t = t < 0 ? 0 : (t > 1 ? 1 : t);
    const double cx = x0 + t * ex, cz = z0 + t * ez;
    const double d2 = (px - cx) * (px - cx) + (pz - cz) * (pz - cz);
    if (d2 < best) {
      best = d2;
      qx = cx;
      qz = cz;
    }
  }
  if (inside_polygon(px, pz, zc))
    error->one(FLERR, "fix eild/wall/polygon: a sphere centre is inside loader {} (unstable run?)", id);
  double *slot = state[i];
  const double dist = sqrt(best);
  if (dist >= ri || dist == 0.0) {
    slot[ID] = 0.0;
    return;
  }
  const double n[3] = {(px - qx) / dist, 0.0, (pz - qz) / dist};    // from the wall to the sphere
  const bool fresh = slot[ID] == 0.0;
  slot[ID] = 1.0;
  apply(i, slot, fresh, n, ri - dist);
}

void FixWallPolygon::circle_contact(int i, double zc)
{
  double **x = atom->x;
  const double ri = atom->radius[i];
  const double dx = x[i][0] - xc, dz = x[i][2] - zc;
  const double rho = sqrt(dx * dx + dz * dz);
  if (rho < radius)
    error->one(FLERR, "fix eild/wall/polygon: a sphere centre is inside loader {} (unstable run?)", id);
  double *slot = state[i];
  const double dist = rho - radius;
  if (dist >= ri || rho == 0.0) {
    slot[ID] = 0.0;
    return;
  }
  const double n[3] = {dx / rho, 0.0, dz / rho};    // from the wall to the sphere
  const bool fresh = slot[ID] == 0.0;
  slot[ID] = 1.0;
  apply(i, slot, fresh, n, ri - dist);
}

// nearest point of triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5)
static void closest_on_triangle(const double *p, const double *a, const double *b, const double *c, double *q)
{
  double ab[3], ac[3], ap[3], bp[3], cp[3];
  for (int k = 0; k < 3; k++) {
    ab[k] = b[k] - a[k];
    ac[k] = c[k] - a[k];
    ap[k] = p[k] - a[k];
    bp[k] = p[k] - b[k];
    cp[k] = p[k] - c[k];
  }
  auto dot = [](const double *u, const double *v) { return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]; };
  auto set = [q](const double *o, const double *d, double t) {
    for (int k = 0; k < 3; k++) q[k] = o[k] + t * d[k];
  };
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return set(a, ab, 0.0);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return set(b, ab, 0.0);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return set(a, ab, d1 / (d1 - d3));
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return set(c, ab, 0.0);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return set(a, ac, d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double bc[3] = {c[0] - b[0], c[1] - b[1], c[2] - b[2]};
    return set(b, bc, (d4 - d3) / ((d4 - d3) + (d5 - d6)));
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  for (int k = 0; k < 3; k++) q[k] = a[k] + ab[k] * v + ac[k] * w;
}

void FixWallPolygon::facet_contacts(int i, double zc)
{
  double **x = atom->x;
  const double ri = atom->radius[i];
  if (inside_polygon(x[i][0], x[i][2], zc))
    error->one(FLERR, "fix eild/wall/polygon: a sphere centre is inside loader {} (unstable run?)", id);
  double *st = state[i];
  bool touched[NSLOT] = {false, false, false, false};
  for (size_t k = 0; k < ax.size(); k++) {
    const double x0 = xc + ax[k], z0 = zc + az[k];
    const double x1 = xc + bx[k], z1 = zc + bz[k];
    // cheap rejection: the sphere is farther from the side's line segment than its radius
    const double ex = x1 - x0, ez = z1 - z0;
    double t = ((x[i][0] - x0) * ex + (x[i][2] - z0) * ez) / (ex * ex + ez * ez);
    t = t < 0 ? 0 : (t > 1 ? 1 : t);
    const double sx = x[i][0] - x0 - t * ex, sz = x[i][2] - z0 - t * ez;
    if (sx * sx + sz * sz >= ri * ri) continue;
    const double a_hi[3] = {x0, yhi, z0}, a_lo[3] = {x0, ylo, z0}, b_lo[3] = {x1, ylo, z1}, b_hi[3] = {x1, yhi, z1};
    // Yade's split of the side (walls.txt of the reference runs): the diagonal joins k at ylo and k+1 at yhi
    const double *tri[2][3] = {{b_hi, b_lo, a_lo}, {a_lo, a_hi, b_hi}};
    for (int h = 0; h < 2; h++) {
      double q[3];
      closest_on_triangle(x[i], tri[h][0], tri[h][1], tri[h][2], q);
      const double d[3] = {x[i][0] - q[0], x[i][1] - q[1], x[i][2] - q[2]};
      const double dist = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (dist >= ri || dist == 0.0) continue;
      const double fid = 2.0 * static_cast<double>(k) + h + 1.0;
      int s = 0;
      while (s < NSLOT && st[s * SLOT + ID] != fid) s++;
      bool fresh = false;
      if (s == NSLOT) {    // a new contact: the first slot not in use this step
        s = 0;
        while (s < NSLOT && (touched[s] || (st[s * SLOT + ID] != 0.0 && st[s * SLOT + ID] != fid))) s++;
        if (s == NSLOT) {
          // every slot is taken by a contact still active: drop the ones not touched yet this step
          s = 0;
          while (s < NSLOT && touched[s]) s++;
          if (s == NSLOT) error->one(FLERR, "fix eild/wall/polygon: more than {} facet contacts of one sphere", NSLOT);
        }
        fresh = true;
        st[s * SLOT + ID] = fid;
      }
      touched[s] = true;
      const double n[3] = {d[0] / dist, d[1] / dist, d[2] / dist};
      apply(i, &st[s * SLOT], fresh, n, ri - dist);
    }
  }
  for (int s = 0; s < NSLOT; s++)
    if (!touched[s]) st[s * SLOT + ID] = 0.0;
}

void FixWallPolygon::apply(int i, double *slot, bool fresh, const double *n, double pen)
{
  double **x = atom->x, **v = atom->v, **omega = atom->omega, **f = atom->f, **torque = atom->torque;
  const double ri = atom->radius[i];
  const double kn = 2.0 * ew * (2 * ri) * es * ri / (ew * 2 * ri + es * ri);
  const double ks = (nuw > 0 && nus > 0) ? 2.0 * ew * 2 * ri * nuw * es * ri * nus / (ew * 2 * ri * nuw + es * ri * nus) : 0.0;
  double *fs = &slot[FSX];
  double *nold = &slot[NX];
  // setup() of a run command evaluates this step again: the shear history must not advance
  const bool advance = !update->setupflag;
  if (fresh) {
    fs[0] = fs[1] = fs[2] = 0.0;
  } else if (advance) {
    double axis[3] = {nold[1] * n[2] - nold[2] * n[1], nold[2] * n[0] - nold[0] * n[2], nold[0] * n[1] - nold[1] * n[0]};
    const double angle = update->dt * 0.5 * (nold[0] * omega[i][0] + nold[1] * omega[i][1] + nold[2] * omega[i][2]);
    double twist[3] = {angle * nold[0], angle * nold[1], angle * nold[2]};
    double t1[3] = {fs[1] * axis[2] - fs[2] * axis[1], fs[2] * axis[0] - fs[0] * axis[2], fs[0] * axis[1] - fs[1] * axis[0]};
    for (int k = 0; k < 3; k++) fs[k] -= t1[k];
    double t2[3] = {fs[1] * twist[2] - fs[2] * twist[1], fs[2] * twist[0] - fs[0] * twist[2], fs[0] * twist[1] - fs[1] * twist[0]};
    for (int k = 0; k < 3; k++) fs[k] -= t2[k];
  }
  if (advance || fresh) {
    nold[0] = n[0];
    nold[1] = n[1];
    nold[2] = n[2];
  }
  // relative velocity of the sphere's contact point and the wall (the wall only translates)
  const double arm = ri - 0.5 * pen;
  double wxn[3] = {omega[i][1] * n[2] - omega[i][2] * n[1], omega[i][2] * n[0] - omega[i][0] * n[2],
                   omega[i][0] * n[1] - omega[i][1] * n[0]};
  double vr[3] = {v[i][0] - arm * wxn[0], v[i][1] - arm * wxn[1], v[i][2] - arm * wxn[2] - vnow};
  const double vn = vr[0] * n[0] + vr[1] * n[1] + vr[2] * n[2];
  if (advance && !fresh)
    for (int k = 0; k < 3; k++) fs[k] -= ks * (vr[k] - vn * n[k]) * update->dt;
  const double fn = kn * pen;
  const double fsmax = fn * tanphi;
  // in setup the stored shear force is only read: capping it again could move it by a rounding
  // step, and a run split in two would then depart from the unsplit one
  double fsetup[3];
  if (!advance && !fresh) {
    fsetup[0] = fs[0];
    fsetup[1] = fs[1];
    fsetup[2] = fs[2];
    fs = fsetup;
  }
  const double fsmag = sqrt(fs[0] * fs[0] + fs[1] * fs[1] + fs[2] * fs[2]);
  if (fsmag > fsmax && fsmag > 0) {
    const double sc = fsmax / fsmag;
    for (int k = 0; k < 3; k++) fs[k] *= sc;
  }
  double ftot[3] = {fn * n[0] + fs[0], fn * n[1] + fs[1], fn * n[2] + fs[2]};
  for (int k = 0; k < 3; k++) {
    f[i][k] += ftot[k];
    wallforce[k] -= ftot[k];
  }
  wallforce[3] -= (x[i][0] - arm * n[0]) * ftot[2];
  // torque (-arm n) x f
  torque[i][0] -= arm * (n[1] * ftot[2] - n[2] * ftot[1]);
  torque[i][1] -= arm * (n[2] * ftot[0] - n[0] * ftot[2]);
  torque[i][2] -= arm * (n[0] * ftot[1] - n[1] * ftot[0]);
}

double FixWallPolygon::compute_vector(int n)
{
  if (n == 3) return offset;
  if (force_flag == 0) {
    MPI_Allreduce(wallforce, wallforce_all, 4, MPI_DOUBLE, MPI_SUM, world);
    force_flag = 1;
  }
  return wallforce_all[n == 4 ? 3 : n];
}

void FixWallPolygon::grow_arrays(int nmax)
{
  memory->grow(state, nmax, NSTATE, "eild/wall/polygon:state");
}

void FixWallPolygon::copy_arrays(int i, int j, int)
{
  EildState::copy(state, i, j, NSTATE);
}

void FixWallPolygon::set_arrays(int i)
{
  EildState::zero(state, i, NSTATE);
}

int FixWallPolygon::pack_exchange(int i, double *buf)
{
  return EildState::pack_exchange(state, i, buf, NSTATE);
}

int FixWallPolygon::unpack_exchange(int nlocal, double *buf)
{
  return EildState::unpack_exchange(state, nlocal, buf, NSTATE);
}

int FixWallPolygon::pack_restart(int i, double *buf)
{
  return EildState::pack_restart(state, i, buf, NSTATE);
}

void FixWallPolygon::unpack_restart(int nlocal, int nth)
{
  EildState::unpack_restart(state, atom->extra, nlocal, nth, NSTATE);
}

double FixWallPolygon::memory_usage()
{
  return (double) atom->nmax * NSTATE * sizeof(double);
}
