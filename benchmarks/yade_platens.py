# -*- coding: utf-8 -*-
# ruff: noqa: F821  (Yade injects its classes and O into the script namespace)
"""Yade 2023.02a run of a platen test (UCS or Brazilian) on eild-lmp's own specimen, for the side-by-side.

    yade -j1 -x -n benchmarks/yade_platens.py --setup setup.json --out DIR

``setup.json`` (written by benchmarks/yade_labtests.py from an eild-lmp run directory)
gives the packing and alpha_w files, Table 1, dt, damping, the platen speed, the
platens (two triangular facets each, the same diagonal as eild-lmp's ``facets`` mode),
or ``held``: the end spheres (UCS caps, Brazilian jaws) moved along the load, ``lateral``
``free`` (``blockedDOFs = 'x'``) or ``fixed`` (``'xyzXYZ'``), and the spheres that measure the strains. The JCFpm set-up is the shared harness's
(run_3pb.py): bonds at iteration 0 with gamma_int, per-bond alpha_w after it,
cohesiveTresholdIteration 10, walls FrictMat(80 GPa, 0.45, 45 deg); the stop rule is
eild-lmp's (the trailing mean of the load over 2 H / vp below half its peak for 5
records, with a break since the peak). Axes: the file's x is the height (the load).

Writes DIR/load.txt (iter time disp_m P_N R_N gauge_strain lateral_extension nTens
nShear) and DIR/run_info.json.
"""
import sys, os, time, json, math, argparse
from collections import deque
import numpy as np

T0 = time.time()
ap = argparse.ArgumentParser()
ap.add_argument('--setup', required=True)
ap.add_argument('--out', required=True)
args = ap.parse_args(sys.argv[1:])
S = json.load(open(args.setup))
os.makedirs(args.out, exist_ok=True)
os.chdir(args.out)
m = S['material']
wallMat = O.materials.append(FrictMat(young=80e9, poisson=.45, frictionAngle=math.radians(45), density=7000))
jcf = O.materials.append(JCFpmMat(young=m['young'], poisson=m['ks_over_kn'], frictionAngle=math.radians(m['friction_deg']),
                                  cohesion=m['cohesion'], tensileStrength=m['tensile'], density=m['density']))
P = np.loadtxt(S['packing'], ndmin=2)
for k, (x, y, z, r) in enumerate(P):
    assert O.bodies.append(sphere((x, y, z), r, material=jcf)) == k


def yade_point(p):
    """eild-lmp's internal (x = length, y = depth, z = height) -> the file's (height, length, depth)."""
    return Vector3(p[2], p[0], p[1])


g = S['platens']
xc, h, ylo, yhi = g['xc'], g['half_width'], g['y_lo'], g['y_hi']
zt, zb = g['z_top'], g['z_bottom']
top_tris = [[(xc - h, yhi, zt), (xc - h, ylo, zt), (xc + h, ylo, zt)], [(xc + h, ylo, zt), (xc + h, yhi, zt), (xc - h, yhi, zt)]]
bot_tris = [[(xc + h, yhi, zb), (xc + h, ylo, zb), (xc - h, ylo, zb)], [(xc - h, ylo, zb), (xc - h, yhi, zb), (xc + h, yhi, zb)]]
HELD = S.get('held')
if HELD:
    # the end spheres move with the platens instead of facets (eild-lmp's caps or jaws): along the load
    # only, free across it and rotating ('x', the file's height) or held in every direction ('xyzXYZ')
    top, bot = list(HELD['hi']), list(HELD['lo'])
    for i in top + bot:
        O.bodies[i].state.blockedDOFs = 'x' if HELD['lateral'] == 'free' else 'xyzXYZ'
else:
    top = [O.bodies.append(facet([yade_point(v) for v in t], material=wallMat, fixed=True)) for t in top_tris]
    bot = [O.bodies.append(facet([yade_point(v) for v in t], material=wallMat, fixed=True)) for t in bot_tris]

ip2 = Ip2_JCFpmMat_JCFpmMat_JCFpmPhys(cohesiveTresholdIteration=10, xSectionWeibullShapeParameter=0.0)
law = Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM(recordCracks=False, Key='lab', label='law')
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=m['gamma'], label='Saabb'), Bo1_Facet_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=m['gamma'], label='SSgeom'), Ig2_Facet_Sphere_ScGeom()],
                    [Ip2_FrictMat_FrictMat_FrictPhys(), ip2],
                    [law, Law2_ScGeom_FrictPhys_CundallStrack()]),
    *([] if HELD else [TranslationEngine(ids=top, translationAxis=(1, 0, 0), velocity=0.0, label='platen')]),
    PyRunner(iterPeriod=S['record_every'], command='record()', label='recorder', dead=True),
    NewtonIntegrator(damping=S['damping']),
]
O.dt = S['dt']
O.step()
SSgeom.interactionDetectionFactor = -1.
Saabb.aabbEnlargeFactor = -1.
alpha = {(int(a), int(b)): float(c) for a, b, c in np.loadtxt(S['alpha'], ndmin=2)}


def override(I):
    key = (min(I.id1, I.id2), max(I.id1, I.id2))
    if key not in alpha:
        return False
    p = I.phys
    p.crossSection = math.pi * (alpha[key] * min(O.bodies[I.id1].shape.radius, O.bodies[I.id2].shape.radius)) ** 2
    p.FnMax, p.FsMax = m['tensile'] * p.crossSection, m['cohesion'] * p.crossSection
    return True


def jcf_ints():
    return [I for I in O.interactions if I.isReal and isinstance(I.phys, JCFpmPhys) and I.phys.isCohesive]


missing = sum(not override(I) for I in jcf_ints())
first = set((min(I.id1, I.id2), max(I.id1, I.id2)) for I in jcf_ints())
O.run(9, True)
for I in jcf_ints():
    if (min(I.id1, I.id2), max(I.id1, I.id2)) not in first and not override(I):
        missing += 1
n_bonds = len(jcf_ints())

gl, gh, mantle = S['gauge_lo'], S['gauge_hi'], S['mantle']
vp = math.sqrt(m['young'] / m['density'])
n_smooth = max(1, int(round(S['smoothing_window_s'] / (S['record_every'] * O.dt))))
buf = deque(maxlen=n_smooth)
REC, st = [], dict(peak=0.0, below=0, stop=False, brk_peak=0)
x0 = O.bodies[top[0]].state.pos[0]


def record():
    p = sum(O.forces.f(i)[0] for i in top)
    r = -sum(O.forces.f(i)[0] for i in bot)
    disp = x0 - O.bodies[top[0]].state.pos[0]
    gauge = lat = 0.0
    if gl:
        zl = np.mean([O.bodies[i].state.pos[0] for i in gl])
        zh = np.mean([O.bodies[i].state.pos[0] for i in gh])
        gauge = 1.0 - (zh - zl) / S['gauge_length']
    if mantle:
        rho = np.mean([math.hypot(O.bodies[i].state.pos[1] - g['xc'], O.bodies[i].state.pos[2] - g['yc']) for i in mantle])
        lat = rho / S['mantle_reference'] - 1.0
    nb = law.nbTensCracks + law.nbShearCracks
    REC.append((O.iter, O.time, disp, p, r, gauge, lat, law.nbTensCracks, law.nbShearCracks))
    buf.append(p)
    sm = sum(buf) / len(buf)
    if len(buf) == n_smooth and sm >= st['peak']:
        st['peak'], st['brk_peak'], st['below'] = sm, nb, 0
    elif st['peak'] > 0 and sm < 0.5 * st['peak'] and nb - st['brk_peak'] >= 1:
        st['below'] += 1
    else:
        st['below'] = 0
    if st['below'] >= 5 or O.iter > S['max_steps']:
        st['stop'] = True
        O.pause()


if HELD:
    for i in top:
        O.bodies[i].state.vel = Vector3(-S['velocity'], 0, 0)
else:
    platen.velocity = -S['velocity']
recorder.dead = False
T1 = time.time()
while not st['stop']:
    O.run(); O.wait()
T2 = time.time()
np.savetxt('load.txt', np.array(REC), header='iter time disp_m P_N R_N gauge_strain lateral_extension nTens nShear')
json.dump(dict(n_spheres=len(P), n_bonds=n_bonds, bonds_without_alpha=missing, threads=O.numThreads, iterations=O.iter,
               wall_setup_s=T1 - T0, wall_loading_s=T2 - T1, wall_total_s=T2 - T0), open('run_info.json', 'w'), indent=1)
print('DONE', json.dumps(dict(iterations=O.iter, wall_total_s=T2 - T0, n_bonds=n_bonds)))
