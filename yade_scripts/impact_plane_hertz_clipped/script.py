# -*- coding: utf-8 -*-
# YADE 2023.02 script written by demx 0.1.0 for case impact_plane_hertz_clipped
# Run: OMP_WAIT_POLICY=PASSIVE yade -n -j 1 -x script.py   (demx run --engine yade does this)
# Generated: edit the case, not this file. All data (particles, parameters, names, paths)
# is read from case.json; the numbers below are the derivations of what it holds.
#
# Contact law: Hertz–Mindlin, FrictMat + Ip2_FrictMat_FrictMat_MindlinPhys +
# Law2_ScGeom_MindlinPhys_Mindlin (yade pkg/dem/HertzMindlin.cpp): F_n = kno δ^1.5 − cn v_n, clipped
# at 0 (the case has attraction = false), kno = 4/3 E* √R, E* = Ea Eb/((1−νa²)Eb + (1−νb²)Ea),
# R = Da Db/(Da + Db) (two spheres: their radii, R* as native's; a facet: Da = 2r, Db = r, R = 2r/3,
# native's R* = r: the wall materials' E below compensate); cn = 2 βn √(m̄ kn), kn = 3/2 kno √δ = 2E*√(Rδ).
# F_s incremental, F_s −= ks Δu_s, ks = kso √δ, kso = 4√R Ḡ/(2 − ν̄) (mean G and ν), capped at
# tan(φ) |F_n| (the spring alone, as the case's coulomb_limit = "spring"), plus cs v_s while
# sticking, cs = 2 βs √(m̄ ks). Native (LIGGGHTS' model hertz): γ_n = −2√(5/6) β √(S_n m*),
# S_n = 2E*√(R*δ), β = ln e/√(ln²e + π²): βn = βs = −√(5/6) β per pair (Ip2 betan, betas =
# MatchMakers of material ids; friction angles likewise through frictAngle):
#   pair glass–plate (wall) (materials 0 and 1): mu = 0e0, friction angle atan(mu) = 0e0 rad
#       E* = 1/((1−ν₁²)/E₁ + (1−ν₂²)/E₂) = 7.2529465095e7 Pa; G* = 1.5134317064e7 Pa; β = ln e/√(ln²e+π²) = -0.2154537620 from e = 0.5
#       betan = betas = −√(5/6) β = 1.9668147588043666e-1 (conversions::yade_mindlin_damping, β = -2.154537619662468e-1)
#       kno/√R* = 9.670595346025988e7 Pa = native's 4/3 E*; kso/√R* = 1.210745365115399e8 Pa, native's 8G* = 1.2107453651153992e8 Pa
#   material 0: case material glass (particles)
#       young = 1e8 Pa, poisson = 3e-1 (the case material's: YADE's E* is the standard one)
#       frictionAngle = 0e0 rad = the largest atan(mu) of this material's pairs (only the MatchMaker's fallback)
#   material 1: case material plate (walls)
#       young = (1 − poisson²)/c_w = 2.4701573727282903e8 Pa (1.2350786863641452e0 × the case material's E = 2e8 Pa), c_w = √(2/3)/E* − (1 − ν_p²)/E_p = 2.157446609541023e-9 1/Pa (conversions::yade_wall_compliance) from native's E* = 7.252946509519492e7 Pa of pair glass–plate (wall) and the particle's E_p = 1e8 Pa, ν_p = 3e-1: YADE's facet contact radius 2r/3 then gives native's kno = 4/3 E*√r (R* = r)
#       poisson = 6.834301245317321e-1 (the case's 2.5e-1) solved so that YADE's kso = 4√(2r/3) Ḡ/(2 − ν̄) equals native's 8G*√r, G* = 1.513431706394249e7 Pa (conversions::yade_wall_poisson)
#       frictionAngle = 0e0 rad = the largest atan(mu) of this material's pairs (only the MatchMaker's fallback)
#
# Walls are facets: contact point in the middle of the overlap, lever arm r − δ/2 (the case's
# lever_arm = "overlap_midpoint").
# wall 0 (floor): plane → one facet, inscribed radius 1e0 m = 100 × the particles' extent 1e-2 m around their centroid (facets: lever arm r − δ/2 as the case asks; utils.wall would give r − δ)
# Integrator: NewtonIntegrator(damping=0) (its default 0.2 would damp), gravity = (0e0, 0e0, 0e0) m/s², O.dt = 1.8160124179063113e-7 s fixed,
# 11013 + 1 iterations (the last records step 11013).
# Leapfrog: YADE takes the initial velocity as v(−Δt/2); case.json holds v0 − g Δt/2 = v0 + (-0e0, -0e0, -0e0) m/s
# so that v(+Δt/2) is velocity Verlet's (no contact force at t = 0).
# Recording at step 0, every 1 steps (series_interval / dt = 0e0 / 1.8160124179063113e-7) and at the last step, by a PyRunner after the
# InteractionLoop and before NewtonIntegrator; every particle at step 0, every 11013 steps and at the last step by a second one.
# There O.iter = i, positions are x(i Δt) and the
# forces are those at x(i Δt), while velocities are v((i − 1/2) Δt); the recorder writes
# v(i Δt) = v + (F/m + g) Δt/2 and ω(i Δt) = ω + T/I Δt/2, the state velocity Verlet reports.
# (A PyRunner first in O.engines would see the previous step's forces.)
# CAVEAT: Hertz tangential spring: YADE's is incremental (F_s −= ks(δ) Δu_s), native's and LIGGGHTS' total (F_t = −k_t(δ) ξ): under a tangential load with a changing overlap the forces differ: little in gross sliding, by up to +156 % in the rebound spin at 5° incidence (docs/engines.md, "YADE's Hertz tangential spring in oblique impacts")

DATA_FILE = 'case.json'

import json
from yade import ymport, utils

with open(DATA_FILE, encoding='utf-8') as f:
    D = json.load(f)

O.dt = D['dt']
if D['law'] == 'linear':
    mats = [O.materials.append(ViscElMat(kn=m['kn'], ks=m['ks'], cn=m['cn'], cs=m['cs'],
                                         frictionAngle=m['friction_angle'],
                                         density=m['density']))
            for m in D['materials']]
else:
    mats = [O.materials.append(FrictMat(young=m['young'], poisson=m['poisson'],
                                        frictionAngle=m['friction_angle'],
                                        density=m['density']))
            for m in D['materials']]

def per_pair(rows):
    # Values keyed by YADE material ids, one for every pair of materials that can touch.
    return MatchMaker(matches=[(mats[a], mats[b], x) for a, b, x in rows])

if D['law'] == 'linear':
    physics = Ip2_ViscElMat_ViscElMat_ViscElPhys(frictAngle=per_pair(D['friction']))
    law = Law2_ScGeom_ViscElPhys_Basic()
else:
    physics = Ip2_FrictMat_FrictMat_MindlinPhys(frictAngle=per_pair(D['friction']),
                                                betan=per_pair(D['damping']),
                                                betas=per_pair(D['damping']))
    law = Law2_ScGeom_MindlinPhys_Mindlin()

body = {}        # case id -> YADE body id
sphere_rows = []  # (case id, case material, radius, body id)
for s in D['spheres']:
    b = utils.sphere(Vector3(*s['position']), s['radius'], material=mats[s['slot']])
    b.state.vel = Vector3(*s['velocity'])
    b.state.angVel = Vector3(*s['spin'])
    i = O.bodies.append(b)
    body[s['id']] = i
    sphere_rows.append((s['id'], s['material'], s['radius'], i))

wall_ids = []    # per wall, its facets' body ids (emptied when the wall is removed)
motion = []
wall_motion = []  # per wall, its motion engine or None
removals = {}     # step -> walls whose facets are erased before it
for k, w in enumerate(D['walls']):
    wall_motion.append(None)
    if w['kind'] == 'absent':
        wall_ids.append([])
        continue
    if w['remove_at_step'] is not None:
        removals.setdefault(w['remove_at_step'], []).append(k)
    if w['kind'] == 'stl':
        fs = ymport.stl(w['stl'], material=mats[w['slot']])
    else:
        fs = [utils.facet([Vector3(*p) for p in t], material=mats[w['slot']], fixed=True)
              for t in w['triangles']]
    ids = O.bodies.append(fs)
    wall_ids.append(ids)
    m = w['motion']
    if m['kind'] == 'translate':
        wall_motion[k] = TranslationEngine(ids=ids, translationAxis=Vector3(*m['axis']),
                                           velocity=m['speed'])
    elif m['kind'] == 'rotate':
        wall_motion[k] = RotationEngine(ids=ids, rotationAxis=Vector3(*m['axis']),
                                        angularVelocity=m['omega'], rotateAroundZero=True,
                                        zeroPoint=Vector3(*m['origin']))
    if wall_motion[k] is not None:
        motion.append(wall_motion[k])
sphere_rows.sort()  # ids increasing, as a frame's
facet_wall = {i: k for k, ids in enumerate(wall_ids) for i in ids}
# Two contacts of one sphere with one wall whose normals agree within 30 degrees touch one
# physical surface twice: coplanar facets meeting at an edge or a vertex, a convex edge, or
# neighbouring facets of a tessellated curve. Native and LIGGGHTS count such a touch once; YADE
# gives each facet its own contact, so the count of such spheres, per wall and frame, is
# recorded and any nonzero count makes the run not comparable (docs/engines.md "Shared edges").
ONE_SURFACE = 0.8660254037844387  # cos 30 degrees
wall_origin = [Vector3(*w.get('motion', {}).get('origin', [0.0, 0.0, 0.0])) for w in D['walls']]

out = D['outputs']
f_probes = open(out['probes'], 'w')
f_probes.write('step,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz\n')
f_parts = open(out['particles'], 'w')
f_parts.write('step,id,material,radius,x,y,z,vx,vy,vz,wx,wy,wz\n')
f_contacts = open(out['contacts'], 'w')
f_contacts.write('step,particle_contacts,wall_contacts,kinetic,rotational,potential\n')
f_walls = open(out['walls'], 'w')
f_walls.write('step,wall,fx,fy,fz,tx,ty,tz,doubled\n')
probe_bodies = [(pid, body[pid]) for pid in D['probes'] if pid in body]
GRAVITY = Vector3(*D['gravity'])

def state_now(i):
    # Velocities at the full step (see the header): v + (F/m + g) dt/2, w + T/I dt/2.
    st = O.bodies[i].state
    f = O.forces.f(i, sync=True)
    t = O.forces.t(i, sync=True)
    h = 0.5 * O.dt
    v = st.vel + (f / st.mass + GRAVITY) * h
    w = st.angVel + t * (h / st.inertia[0])
    return st.pos, v, w, f

def row(vals):
    return ','.join(repr(float(x)) for x in vals)

def xyz(*vs):
    # The components of Vector3s by index: list(v) iterates until an IndexError, about ten
    # times slower, and the recorder runs on every series step.
    return [v[c] for v in vs for c in range(3)]

NOTE_EVERY = max(1, D['steps'] // 10)
next_note = [0]

def demx_snapshot():
    step = O.iter
    for pid, mat, rad, i in sphere_rows:
        p, v, w, f = state_now(i)
        f_parts.write('%d,%d,%d,%s\n' % (step, pid, mat, row([rad] + xyz(p, v, w))))

def demx_record():
    step = O.iter
    if step >= next_note[0]:
        # Read by demx while the run goes on (its progress lines): flushed at once.
        print('demx: step %d of %d' % (step, D['steps']), flush=True)
        next_note[0] = step + NOTE_EVERY
    for pid, i in probe_bodies:
        p, v, w, f = state_now(i)
        f_probes.write('%d,%d,%s\n' % (step, pid, row(xyz(p, v, w, f))))
    kinetic = rotational = potential = 0.0
    for pid, mat, rad, i in sphere_rows:
        p, v, w, f = state_now(i)
        st = O.bodies[i].state
        kinetic += 0.5 * st.mass * v.dot(v)
        rotational += 0.5 * st.inertia[0] * w.dot(w)
        potential -= st.mass * GRAVITY.dot(p)
    npp = nw = 0
    touching = {}  # (sphere, wall) -> unit normals from the contact points to the centre
    for I in O.interactions:
        if not I.isReal:
            continue
        k = facet_wall.get(I.id1, facet_wall.get(I.id2))
        if k is None:
            npp += 1
            continue
        nw += 1
        s = I.id2 if I.id1 in facet_wall else I.id1
        n = O.bodies[s].state.pos - I.geom.contactPoint
        if n.norm() > 0.0:
            touching.setdefault((s, k), []).append(n / n.norm())
    doubled = [0] * len(wall_ids)
    for (s, k), ns in touching.items():
        if any(ns[a].dot(ns[b]) > ONE_SURFACE for a in range(len(ns)) for b in range(a)):
            doubled[k] += 1
    f_contacts.write('%d,%d,%d,%s\n' % (step, npp, nw, row([kinetic, rotational, potential])))
    for k, ids in enumerate(wall_ids):
        F = Vector3(0, 0, 0)
        T = Vector3(0, 0, 0)
        for i in ids:
            fi = O.forces.f(i, sync=True)
            F += fi
            T += O.forces.t(i, sync=True) + (O.bodies[i].state.pos - wall_origin[k]).cross(fi)
        f_walls.write('%d,%d,%s,%d\n' % (step, k, row(xyz(F, T)), doubled[k]))

O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Facet_Sphere_ScGeom()], [physics], [law]),
] + motion + [
    PyRunner(command='demx_record()', iterPeriod=D['series_every'], initRun=True,
             label='demx_recorder'),
    PyRunner(command='demx_snapshot()', iterPeriod=D['snapshot_every'], initRun=True,
             label='demx_snapshots'),
    NewtonIntegrator(damping=0.0, gravity=GRAVITY),
]

def remove_walls(ks):
    # Between two steps: the next force evaluation no longer sees these walls.
    for k in ks:
        for i in wall_ids[k]:
            O.bodies.erase(i)
        wall_ids[k] = []
        if wall_motion[k] is not None:
            wall_motion[k].dead = True

def run_to(step):
    if step > O.iter:
        O.run(step - O.iter, True)

# Steps 0 .. steps-1 (with the walls removed on their steps), then step `steps` itself recorded
# whatever its remainder (as native).
for step in sorted(removals):
    run_to(step)
    remove_walls(removals[step])
run_to(D['steps'])
demx_recorder.iterPeriod = 1
demx_snapshots.iterPeriod = 1
run_to(D['steps'] + 1)
for f in (f_probes, f_parts, f_contacts, f_walls):
    f.close()
with open(out['done'], 'w') as f:
    json.dump({'steps': D['steps'], 'iterations': O.iter, 'realtime': O.realtime}, f)
print('demx: YADE finished %d steps in %.3f s' % (D['steps'], O.realtime))
