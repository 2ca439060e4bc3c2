# Yade 2023.02a peer of `pavegrid triaxial --preset ag`: the AG genesis (no grid) and one
# load-unload cycle to 1 % axial strain at 1 MPa confinement, on one core.
#
# Usage: yade -j1 -n -x benches/triaxial/yade_ag.py
#   PAVEGRID_BENCH_SMALL=1   halve the box in every direction (~68 grains) for a quick check
#   PAVEGRID_BENCH_SEED=S    seed of makeCloud (default 10001, pavegrid's S_RN; the RNGs differ)
#   PAVEGRID_BENCH_TIMING=1  print Yade's per-engine timings at the end (O.timingEnabled)
#
# The protocol follows crates/triaxial/src/{genesis,test}.rs; where Yade does it differently
# the difference is stated at the place (and in benches/triaxial/README.md):
#
# * Axes: Yade's TriaxialStressController (TSC) loads along y (walls bottom/top = minY/maxY),
#   so the 120 x 120 x 240 mm box is 120 (x) x 240 (y) x 120 (z) here; pavegrid loads along z.
# * Grains: FrictMat + Ip2_FrictMat_FrictMat_MindlinPhys / Law2_ScGeom_MindlinPhys_Mindlin
#   (Hertz-Mindlin, E = 29 GPa, nu = 0.15, no viscous damping: betan = betas = 0), density 2650,
#   NewtonIntegrator(damping=0.7) (Cundall local damping, as pavegrid's local_damping 0.7).
# * Walls: six zero-thickness boxes (utils.aabbWalls), frictionless. DIFFERENCE: Yade has no
#   linear grain-wall law beside Hertz-Mindlin grains for one material class, so the walls are
#   Hertz-Mindlin too, with the grains' E and nu: at 1 MPa (~700 N per wall contact) their
#   tangent stiffness is ~1.6e7 N/m against pavegrid's linear k_n = pi r E* = 1.3e7 N/m
#   (E* = 500 MPa), i.e. the same order.
# * Cloud: pack.SpherePack.makeCloud, radii uniform by number in 7-10 mm (rMean 8.5 mm,
#   rRelFuzz 3/17), N = round(0.42 V / mean grain volume) = 547 (pavegrid draws grains until
#   their volume reaches 0.42 V: 547 +- a few). DIFFERENCE: makeCloud places non-overlapping
#   spheres and cannot reach a solid fraction of 0.42 that way (random sequential addition jams
#   near 0.38), whereas pavegrid's cloud puts grains at uniformly random positions with any
#   overlap. So the cloud is made with radii x s in a box shrunk by the growth margin (s from
#   CLOUD_SHRINK = 0.9 down by 0.05 until makeCloud places all N: 0.85 for the AG box, 0.8 for
#   --small), then every radius is scaled by one factor (~1/s) so that the grain volume is
#   exactly (1 - 0.58) V: the same porosity 0.58, grains overlapping each other (by up to
#   ~1/s - 1 of the radius, not arbitrarily as in pavegrid) and not the walls (as in pavegrid).
# * Time step: GlobalStiffnessTimeStepper(timestepSafetyCoefficient=0.8), every iteration, capped
#   at 1e-4 s (pavegrid: the PFC estimate min sqrt(m/k) x 0.8 every cycle, 1e-4 s with no
#   contact). GSTS lets dt grow by at most 10 % per update and keeps it when nothing touches.
# * Step 3 (relax, mu = 0, walls fixed): utils.calm() every 10 iterations (PFC/pavegrid's calm),
#   checked every 100 iterations (pavegrid's check_interval) until the contact mean stress
#   <= 1e4 Pa or utils.unbalancedForce() <= 8e-3. DIFFERENCE: the mean stress is the trace of
#   the summed utils.bodyStressTensors() over the grains (Love-Weber per grain, so grain-wall
#   contacts count too; pavegrid sums grain-grain contacts only) over the box volume.
# * Step 4 (servo to P_m = 1 MPa, mu = 0): TSC with stressMask = 7, goals -1 MPa (Yade:
#   tension positive), internalCompaction False, max_vel 1 m/s (pavegrid's v_lim), Yade's own
#   servo (DIFFERENCE: TSC's step is dF / k_wall, capped at max_vel dt, relaxed by
#   (1 - stressDamping) = 0.75 with 0.8 of the previous step carried over; pavegrid's is
#   0.5 dF / k_wall, capped, no memory), until every wall is within 1 % of 1 MPa and the
#   unbalanced ratio <= 8e-3, checked every 100 iterations (wall stresses: O.forces on each box
#   over the current face area, as pavegrid's wall_stress).
# * Step 6: utils.setContactFriction(atan(0.4)) (existing contacts and the grain material; the
#   walls stay frictionless).
# * Test: consolidation to 1 MPa on all walls (TSC, as step 4; converged at once unless the
#   friction change moved something), then TSC stressMask = 5 (x and z walls at -1 MPa) and a
#   strain rate on y of -0.05 /s (loading) / +0.05 /s (unloading). DIFFERENCE: TSC moves each
#   platen at 0.5 rate H with H the current height (pavegrid: H0, < 1 % apart at 1 %), and
#   reaches the rate exponentially (strainDamping) instead of pavegrid's linear ramp over 5 % of
#   the leg (0.01 s); strainDamping is set so that the time constant is half the ramp (the
#   same mean lag), from the time step at the start of the test. The ends of the legs (axial
#   strain >= 1 % from the start of the test, then q <= 0) are checked every 10 iterations
#   (pavegrid: every cycle; 10 iterations are ~3e-6 of strain).
# * M_r = (q_peak - q_end) / (eps_peak - eps_end), wall-based stresses, as pavegrid.
# * porosity (RESULT) = 1 - grain volume / box volume at the end of genesis (pavegrid's
#   porosity_vessel; its `porosity` is the three measurement spheres' mean).
import math
import os
import time

from yade import pack, utils

SMALL = os.environ.get("PAVEGRID_BENCH_SMALL", "") not in ("", "0")
SEED = int(os.environ.get("PAVEGRID_BENCH_SEED", "10001"))
TIMING = os.environ.get("PAVEGRID_BENCH_TIMING", "") not in ("", "0")
SCALE = 0.5 if SMALL else 1.0
SIZE = Vector3(0.12, 0.24, 0.12) * SCALE  # x, y (axial), z
D_MIN, D_MAX = 14e-3, 20e-3
CLOUD_POROSITY = 0.58
CLOUD_SHRINK = 0.9
E, NU, RHO = 29e9, 0.15, 2650.0
MU = 0.4
DAMPING = 0.7
P_M = 1e6
TOL_P = 1e-2
RATIO_LIM = 8e-3
CALM_EVERY = 10
CHECK_EVERY = 100
LEG_CHECK_EVERY = 10
MAX_CYCLES = 2_000_000
RATE = 0.05
STRAIN = 0.01
RAMP_FRACTION = 0.05
MAX_DT = 1e-4

t_wall0, t_cpu0 = time.time(), time.process_time()

# ------------------------------------------------------------------ materials, walls, cloud
grain_mat = O.materials.append(
    FrictMat(young=E, poisson=NU, density=RHO, frictionAngle=0.0, label="grain")
)
wall_mat = O.materials.append(
    FrictMat(young=E, poisson=NU, density=RHO, frictionAngle=0.0, label="wall")
)
lo, hi = -0.5 * SIZE, 0.5 * SIZE
# ids 0..5: minX, maxX, minY, maxY, minZ, maxZ = TSC's left, right, bottom, top, back, front
walls = utils.aabbWalls([lo, hi], thickness=0, material=wall_mat)
wall_ids = O.bodies.append(walls)

volume = SIZE[0] * SIZE[1] * SIZE[2]
mean_grain_volume = math.pi / 6 * (D_MAX**4 - D_MIN**4) / (4 * (D_MAX - D_MIN))
n_grains = int(round((1 - CLOUD_POROSITY) * volume / mean_grain_volume))
r_mean, fuzz = 0.25 * (D_MIN + D_MAX), (D_MAX - D_MIN) / (D_MAX + D_MIN)
# makeCloud cannot place the grains without overlap at 0.42: shrink them until it can
# (0.85 for the AG box, 0.8 for --small), then grow them back.
shrink = CLOUD_SHRINK
while True:
    margin = (1 / shrink - 1) * 0.5 * D_MAX * 1.02
    sp = pack.SpherePack()
    got = sp.makeCloud(
        lo + Vector3(margin, margin, margin),
        hi - Vector3(margin, margin, margin),
        rMean=r_mean * shrink,
        rRelFuzz=fuzz,
        num=n_grains,
        periodic=False,
        seed=SEED,
    )
    if got == n_grains:
        break
    if shrink < 0.5:
        raise SystemExit("makeCloud placed %d of %d grains" % (got, n_grains))
    shrink -= 0.05
cloud = list(sp)
solid = sum(4 / 3 * math.pi * r**3 for _, r in cloud)
grow = ((1 - CLOUD_POROSITY) * volume / solid) ** (1 / 3)
grain_ids = []
for c, r in cloud:
    rf = r * grow
    # keep every grain inside the box (the margin already does, up to rounding)
    c = Vector3(*[min(max(c[k], lo[k] + rf), hi[k] - rf) for k in range(3)])
    grain_ids.append(O.bodies.append(utils.sphere(c, rf, material=grain_mat)))
grain_volume = sum(4 / 3 * math.pi * O.bodies[i].shape.radius ** 3 for i in grain_ids)
cloud_porosity = 1 - grain_volume / volume

# ------------------------------------------------------------------ engines
triax = TriaxialStressController(
    thickness=0,
    stressMask=7,
    internalCompaction=False,
    goal1=-P_M,
    goal2=-P_M,
    goal3=-P_M,
    max_vel=1.0,
    label="triax",
)
triax.dead = True  # step 3: walls fixed
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
    InteractionLoop(
        [Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
        [Ip2_FrictMat_FrictMat_MindlinPhys()],
        [Law2_ScGeom_MindlinPhys_Mindlin()],
    ),
    GlobalStiffnessTimeStepper(timestepSafetyCoefficient=0.8, maxDt=MAX_DT, label="tstep"),
    triax,
    NewtonIntegrator(damping=DAMPING, label="newton"),
    PyRunner(iterPeriod=CALM_EVERY, command="utils.calm()", label="calmer"),
    PyRunner(iterPeriod=CHECK_EVERY, command="check()", label="checker"),
]
O.dt = 0.8 * utils.PWaveTimeStep()
O.timingEnabled = TIMING

AXES = (0, 0, 1, 1, 2, 2)


def dims():
    p = [O.bodies[i].state.pos for i in wall_ids]
    return p[1][0] - p[0][0], p[3][1] - p[2][1], p[5][2] - p[4][2]


def wall_stresses():
    """Normal stress on each wall (Pa), compression positive, over its current face."""
    w, h, d = dims()
    area = (h * d, h * d, w * d, w * d, w * h, w * h)
    return [abs(O.forces.f(i, sync=True)[AXES[k]]) / area[k] for k, i in enumerate(wall_ids)]


def contact_mean_stress():
    """Mean stress in the grains (Pa), compression positive: the Love-Weber sum over the box."""
    s = utils.bodyStressTensors()
    tr = 0.0
    for i in grain_ids:
        b = O.bodies[i]
        tr += s[i].trace() * 4 / 3 * math.pi * b.shape.radius**3
    w, h, d = dims()
    return -tr / 3 / (w * h * d)


state = {"goal": None, "done": False, "start": 0, "last": None}


def check():
    """Genesis steps 3 and 4 (and the test's consolidation): pause when the step is done."""
    ratio = utils.unbalancedForce()
    if state["goal"] == "relax":
        sm = contact_mean_stress()
        done = abs(sm) <= TOL_P * P_M or (0 < ratio <= RATIO_LIM)
        state["last"] = (sm, ratio)
    else:
        ws = wall_stresses()
        done = 0 < ratio <= RATIO_LIM and all(abs(s - P_M) <= TOL_P * P_M for s in ws)
        state["last"] = (ws, ratio)
    if done or O.iter - state["start"] >= MAX_CYCLES:
        state["done"] = done
        O.pause()


def run_step(goal):
    state.update(goal=goal, done=False, start=O.iter)
    # as pavegrid: checks after every 100th cycle of the step (calm: every 10th)
    checker.iterLast = calmer.iterLast = O.iter
    checker.dead = False
    O.run()
    O.wait()
    checker.dead = True
    if not state["done"]:
        raise SystemExit("step %s did not converge in %d cycles: %s" % (goal, MAX_CYCLES, state["last"]))
    return O.iter - state["start"]


steps = {}
# Step 3: relax the cloud, mu = 0, walls fixed, calm every 10 iterations.
calmer.dead = False
steps["relax"] = run_step("relax")
calmer.dead = True
# Step 4: servo every wall to P_m, mu = mu_CA = 0.
triax.dead = False
steps["servo"] = run_step("pressure")
# Step 6: friction 0.4 on existing and new grain-grain contacts.
utils.setContactFriction(math.atan(MU))
genesis_cycles = O.iter
w, h, d = dims()
porosity = 1 - grain_volume / (w * h * d)
genesis_ratio = utils.unbalancedForce()
genesis_stresses = wall_stresses()
gg = sum(1 for i in O.interactions if i.isReal and i.id1 >= 6 and i.id2 >= 6)
t_genesis = time.time() - t_wall0

# ------------------------------------------------------------------ the test
steps["consolidation"] = run_step("pressure")
_, h0, _ = dims()
dt0 = O.dt
ramp_time = RAMP_FRACTION * STRAIN / RATE
triax.strainDamping = max(0.0, 1.0 - dt0 / (0.5 * ramp_time))
triax.stressMask = 5  # x and z walls at -P_M; y (axial) strain-rate controlled
triax.goal1 = triax.goal3 = -P_M


def q_and_strain():
    s = wall_stresses()
    _, h, _ = dims()
    return 0.5 * (s[2] + s[3]) - 0.25 * (s[0] + s[1] + s[4] + s[5]), (h0 - h) / h0


leg = {"k": 0, "q": None, "e": None}


def check_leg():
    q, e = q_and_strain()
    done = e >= STRAIN if leg["k"] == 0 else q <= 0.0
    if done:
        leg["q"], leg["e"] = q, e
        O.pause()


O.engines = O.engines + [PyRunner(iterPeriod=LEG_CHECK_EVERY, command="check_leg()", label="legcheck")]
q0, e0 = q_and_strain()
legs = []
for k, rate in enumerate((-RATE, RATE)):
    leg["k"] = k
    triax.goal2 = rate
    start = O.iter
    legcheck.iterLast = O.iter
    O.run()
    O.wait()
    legs.append((O.iter - start, leg["q"], leg["e"]))
triax.goal2 = 0.0
(n_load, q_peak, e_peak), (n_unload, q_end, e_end) = legs
mr = (q_peak - q_end) / (e_peak - e_end)
t_wall, t_cpu = time.time() - t_wall0, time.process_time() - t_cpu0
print(
    "GENESIS grains=%d cloud_shrink=%.2f cloud_porosity=%.4f porosity=%.4f grain_grain_contacts=%d relax_cycles=%d "
    "servo_cycles=%d ratio=%.3e wall_stresses=%s seconds=%.2f"
    % (len(grain_ids), shrink, cloud_porosity, porosity, gg, steps["relax"], steps["servo"], genesis_ratio,
       ",".join("%.4e" % s for s in genesis_stresses), t_genesis)
)
print(
    "TEST consolidation_cycles=%d load_cycles=%d unload_cycles=%d dt0=%.4e q_start_kpa=%.2f "
    "q_peak_kpa=%.2f q_end_kpa=%.3f eps_peak=%.5e eps_end=%.5e"
    % (steps["consolidation"], n_load, n_unload, dt0, q0 / 1e3, q_peak / 1e3, q_end / 1e3, e_peak, e_end)
)
print(
    "RESULT grains=%d porosity=%.4f cycles=%d genesis_cycles=%d seconds=%.3f cpu=%.3f mr_mpa=%.2f "
    "threads=%d small=%d"
    % (len(grain_ids), porosity, O.iter, genesis_cycles, t_wall, t_cpu, mr / 1e6, O.numThreads, SMALL)
)
if TIMING:
    from yade import timing

    timing.stats()
