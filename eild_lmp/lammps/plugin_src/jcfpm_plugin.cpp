/* eild-lmp: registers bond_style jcfpm, its helper fixes, the AE energy fix, the polygon wall, the force carry, the predicted-velocity damping and the triaxial jacket with LAMMPS (plugin load). */
#include "bond_jcfpm.h"
#include "fix_carry.h"
#include "fix_damping_predicted.h"
#include "fix_jacket.h"
#include "fix_jcfpm_ae.h"
#include "fix_jcfpm_breaks.h"
#include "fix_jcfpm_state.h"
#include "fix_wall_polygon.h"
#include "lammps.h"

extern "C" {
typedef void *(lammpsplugin_factory1)(void *);
typedef void *(lammpsplugin_factory2)(void *, int, char **);
typedef struct {
  const char *version;
  const char *style;
  const char *name;
  const char *info;
  const char *author;
  union {
    lammpsplugin_factory1 *v1;
    lammpsplugin_factory2 *v2;
  } creator;
  void *handle;
} lammpsplugin_t;
typedef void (*lammpsplugin_regfunc)(lammpsplugin_t *, void *);
void lammpsplugin_init(void *, void *, void *);
}

#ifndef LAMMPS_VERSION
#define LAMMPS_VERSION "22 Jul 2025"
#endif

using namespace LAMMPS_NS;

static Bond *bond_creator(LAMMPS *lmp)
{
  return new BondJCFpm(lmp);
}
static Fix *state_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixJCFpmState(lmp, argc, argv);
}
static Fix *breaks_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixJCFpmBreaks(lmp, argc, argv);
}
static Fix *ae_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixJCFpmAE(lmp, argc, argv);
}
static Fix *wall_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixWallPolygon(lmp, argc, argv);
}
static Fix *carry_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixCarry(lmp, argc, argv);
}

static Fix *jacket_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixJacket(lmp, argc, argv);
}

static Fix *damping_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixDampingPredicted(lmp, argc, argv);
}

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  lammpsplugin_t plugin;
  auto reg = (lammpsplugin_regfunc) regfunc;
  plugin.version = LAMMPS_VERSION;
  plugin.author = "eild-lmp";
  plugin.handle = handle;

  plugin.style = "bond";
  plugin.name = "jcfpm";
  plugin.info = "eild-lmp: Yade JCFpm cohesive frictional bond";
  plugin.creator.v1 = (lammpsplugin_factory1 *) &bond_creator;
  (*reg)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "JCFPM/STATE";
  plugin.info = "eild-lmp: per-bond state of bond_style jcfpm";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &state_creator;
  (*reg)(&plugin, lmp);

  plugin.name = "JCFPM/BREAKS";
  plugin.info = "eild-lmp: break log of bond_style jcfpm";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &breaks_creator;
  (*reg)(&plugin, lmp);

  plugin.name = "JCFPM/AE";
  plugin.info = "eild-lmp: strain-energy sums of the in-run AE detector";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &ae_creator;
  (*reg)(&plugin, lmp);

  plugin.name = "eild/wall/polygon";
  plugin.info = "eild-lmp: polygonal prism loader with Yade's sphere-facet contact law";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &wall_creator;
  (*reg)(&plugin, lmp);

  plugin.name = "eild/carry";
  plugin.info = "eild-lmp: forces and torques of the last step carried into the next run command";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &carry_creator;
  (*reg)(&plugin, lmp);

  plugin.name = "eild/damping";
  plugin.info = "eild-lmp: Cundall's local damping with the predicted velocity (Yade's NewtonIntegrator)";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &damping_creator;
  (*reg)(&plugin, lmp);

  plugin.name = "eild/jacket";
  plugin.info = "eild-lmp: the triaxial test's membrane pressure on the mantle spheres";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &jacket_creator;
  (*reg)(&plugin, lmp);
}
