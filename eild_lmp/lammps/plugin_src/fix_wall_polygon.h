/* eild-lmp: a polygonal prism loader (Yade's facetCylinder) with Yade's sphere-facet contact law. */
#ifndef EILD_FIX_WALL_POLYGON_H
#define EILD_FIX_WALL_POLYGON_H

#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

class FixWallPolygon : public Fix {
 public:
  FixWallPolygon(class LAMMPS *, int, char **);
  ~FixWallPolygon() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_force(int) override;
  void end_of_step() override;
  double compute_vector(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;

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
  // per atom: NSLOT contacts of (facet id + 1, 0 = none; shear force; last normal)
  enum { ID, FSX, FSY, FSZ, NX, NY, NZ, SLOT };
  static constexpr int NSLOT = 4;
  static constexpr int NSTATE = NSLOT * SLOT;
  double xc, zc0, radius, phase, ylo, yhi, vz;
  // ramp: the speed rises from 0 to vz over this time [s] (0: full speed from step 0); vnow: this step's
  double ramp, vnow;
  int nseg, facets;
  // support engagement (the author's ensureBlockEngagement): the prism moves along z at
  // vmax (P/2 - R)/(P/2), P the load on the piston fix, R this prism's reaction
  int engage;
  char *id_piston;
  Fix *piston;
  double vmax, offset, vengage;
  // servo (a platen held at a force before it moves): until time servo_until the prism moves along
  // vz's direction at vmax (F_target - F) / servo_scale, clipped to +-vmax, F_target an equal-style
  // variable; from then on at vz, from where the servo left it
  int servo, servo_ivar;
  char *servo_var;
  double servo_until, servo_scale;
  // the polygon's sides as offsets from the axis, clockwise in the x-z plane: side k runs from
  // (ax[k], az[k]) to (bx[k], bz[k])
  double pad;
  std::vector<double> ax, az, bx, bz;
  void build_sides();
  double ew, nuw, es, nus, tanphi;
  double **state;
  // fx, fy, fz of the spheres on the wall and the first moment sum x_c fz
  double wallforce[4], wallforce_all[4];
  int nsum, force_flag;
  bool inside_polygon(double px, double pz, double zc) const;
  void prism_contact(int i, double zc);
  void circle_contact(int i, double zc);
  int circle;    // a smooth cylinder of radius R instead of the polygon
  void facet_contacts(int i, double zc);
  void apply(int i, double *slot, bool fresh, const double *n, double pen);
  // the local atoms that may touch the prism before the next rebuild: those within its reach
  // plus a margin of one neighbour skin, rebuilt at every run's set-up, after every neighbour-list build or when the
  // prism has moved half a skin (atoms move at most half a skin between builds), so that a
  // step visits a few hundred atoms instead of all of them and their contact state
  std::vector<int> near;
  bigint near_ncalls;
  double near_zc;
  bool near_valid(double zc) const;
  void build_near(double zc);
};

}    // namespace LAMMPS_NS

#endif
