/* moldseg — physical constants and defaults, each with its source.
 *
 * SI units throughout (m, s, kg, N). This is the one place where defaults
 * live; the scene module reads them from here.
 */
#ifndef MOLDSEG_CONSTANTS_H
#define MOLDSEG_CONSTANTS_H

/* Reference plaque of the published glass-bead segregation study
 * (docs/method.md, the reference case): 80 x 80 x 2 mm, film gate 80 mm wide,
 * 1.0 mm thick, 1.2 mm long. */
#define MS_DEFAULT_LENGTH_M          80.0e-3
#define MS_DEFAULT_WIDTH_M           80.0e-3
#define MS_DEFAULT_THICKNESS_M       2.0e-3
#define MS_DEFAULT_GATE_THICKNESS_M  1.0e-3
#define MS_DEFAULT_GATE_LENGTH_M     1.2e-3

/* Glass beads, soda-lime glass: 2600 kg/m^3 (docs/method.md, the reference case). */
#define MS_DEFAULT_GLASS_DENSITY_KG_M3    2600.0
/* Polypropylene melt: 738 kg/m^3 at 230 C (the melt temperature of the
 * reference case; PP's solid density is 905 kg/m^3, its melt density
 * 0.73-0.75 g/cm^3 at 200-250 C in material data sheets). The simulated
 * volume is molten, so the same density converts the nominal weight
 * fraction to the inserted volume fraction and a bin's glass volume back
 * to wt%: a uniform distribution reports the nominal wt%. */
#define MS_DEFAULT_MELT_DENSITY_KG_M3  738.0

/* Method constants (published method, docs/method.md "Step pipeline"):
 * stiffness keeps the overlap <= 5 % of d at the characteristic speed,
 * k = m (v_c / (0.05 d))^2, and Eq. (2) dt = 0.3 sqrt(m / k). */
#define MS_STIFFNESS_OVERLAP_FRACTION  0.05
#define MS_TIME_STEP_FACTOR            0.3
/* Capture threshold: embedded deeper than theta * r is frozen; theta = 1 in
 * the method. */
#define MS_DEFAULT_THETA               1.0

/* Verlet skin of the DEM's pair list as a fraction of d (our choice):
 * beads move at most 0.015 d per step under Eq. (2) at v_c, so the list
 * lasts ~10 steps or more; a larger skin only adds pairs. The strip must be
 * at least 2 (d + skin) wide (minimum image across the periodic strip). */
#define MS_DEM_SKIN_FRACTION           0.3
/* The stokes scheme's skin (our choice): a step moves the fastest beads by
 * more than half of any skin worth having (u dt ~ relative_step H / 4 at
 * the cavity's largest shear rate), so the list is rebuilt after the
 * advection of most steps and only has to hold the sweeps' moves of one
 * step, a share of the overlaps the step made. Measured against 0.3 on
 * 20 cm3/s, 75 um, 40 wt% (0.25 s of the fill, one thread, alternated
 * twice): 0.15 d 12 % and 0.1 d 17 % less CPU, 0.05 d 9 % less (more
 * rebuilds); at 10 wt% no change. Test stokes_list_holds_every_overlap:
 * no overlap outside the list after any step of a dense fill. */
#define MS_STOKES_SKIN_FRACTION        0.1

/* The stokes scheme (docs/method.md "The stokes scheme"): the step lets
 * neighbours move past each other by at most this share of d, at the
 * export's largest shear rate: dt = f / gamma_max. Our choice, from
 * tools/bench/accuracy (docs/accuracy.md): at 0.2 every quarter is within
 * 0.09 +- 0.06 wt% of the scheme's converged reference (0.025) on 125 um,
 * 25 wt%, 20 cm3/s, less than the method's own step error there (0.15),
 * with 20x fewer bead-steps than the method. */
#define MS_DEFAULT_RELATIVE_STEP       0.2
/* Pair-list rebuilds between two sorts of the bead arrays into cell order
 * ([numerics] sort_every; measured, docs/performance.md "Beads in space
 * order"). */
#define MS_DEFAULT_SORT_EVERY          8
/* A bound on the stokes scheme's step, off by default since the bound on
 * meetings of three below (2026-12-24): a bead meets at most this
 * many new neighbours a step, on average, at the cavity's largest shear
 * rate. In simple shear a sphere meets others of its size at
 * Smoluchowski's rate (8/pi) phi_v gamma (the flux n gamma |z| into its
 * collision sphere of radius d, (4/3) n gamma d^3, with n = 6 phi_v /
 * (pi d^3)), so dt <= c pi / (8 phi_v gamma_max). Our choice, from the
 * 27-case campaign against its reference at a six times finer step
 * (docs/accuracy.md): at relative_step 0.2 alone (0.081 new neighbours
 * per step at 40 wt%) quarter 1 came out up to 0.31 wt% too rich and
 * quarter 4 up to 0.25 too poor at 25 and 40 wt%, the error growing with
 * phi_v f; at 0.025, 107 of 108 quarters are within 0.2 wt% of the
 * reference, the last at the limit (-0.220 +- 0.058 wt%), at 1.76x the
 * steps at 25 wt% and 3.2x at 40 wt%.
 * The bound was the smaller step from about 15 wt% of glass on (phi_v 0.049
 * with the densities 2600 and 738 kg/m3 of the bundled scenes). Its
 * default until 2026-12-24 was 0.025; 0 now (off). */
#define MS_DEFAULT_COLLISIONS_PER_STEP 0.0
/* The stokes scheme's second bound on the step: a bead meets at most this
 * many new neighbours a step while it touches another, on average, at the
 * cavity's largest shear rate: (8/pi) phi_v^2 gamma dt, Smoluchowski's
 * rate of new neighbours (8/pi) phi_v gamma (above) times phi_v, taken as
 * the order of the share of the time a bead spends touching one (an
 * argument, not measured), so dt <= c3 pi / (8 phi_v^2 gamma_max). It was
 * made (at 0.004) for a step error at 40 wt% that turned out to be,
 * most of it, the inlet's spot test (src/dem/gate.c, insert_beads; docs/
 * accuracy.md, "The step error was the inlet's"): with the spots tested
 * where the beads were when they entered, 8 paired seeds against
 * relative_step 1/30 (20 cm3/s, 75 um, 40 wt%) give every quarter within
 * 0.034 wt% at f = 0.111 and within 0.024 at 0.062, but quarter 4
 * -0.084 +- 0.032 and end - begin -0.14 +- 0.06 at 0.2 (250 um, 80 cm3/s:
 * within 0.045 at 0.111, quarters 1 and 3 -0.065 +- 0.039 and
 * +0.070 +- 0.072 at 0.2). Our choice: 0.01, which puts 40 wt% at
 * f 0.155 (8 paired seeds against 1/30: every quarter within 0.055 wt%
 * at 75 um / 20 cm3/s and within 0.052 at 250 um / 80 cm3/s,
 * fixtures/campaigns/step_error_f0155.ini) and leaves contents up to
 * 36 wt% at relative_step's 0.2; 50 wt% takes f 0.080 (not measured);
 * not measured on a size distribution (phi_v the total). It was 0.007
 * (f 0.109 at 40 wt%) until 2026-12-25, while the sweeps left unswept
 * the overlaps of the beads they pushed far, which at f 0.155 reached
 * 8.5 % of d by the front (src/dem/project.c, ms_dem_project; test
 * stokes_list_holds_every_overlap): docs/performance.md. */
#define MS_DEFAULT_MEETINGS_PER_STEP   0.01
/* A free bead whose surface is farther than this many of its diameters
 * from the frozen surface (with the largest frozen fraction of the frames
 * in use at the stations around its x) reads no frozen fraction and takes
 * no capture test that step (src/dem/sim.c sample_range). Our choice: a
 * step moves a bead across the thickness by a few per cent of d (w dt,
 * the projection's pushes) and, with the frames blended linearly in time,
 * the frozen surface by microns, so such a bead does not reach the
 * surface at the next step, where its frozen speed would be wanted; the
 * runs count the bead-steps where one did (surface_misses). With
 * interpolation hold the layer jumps at the frames (tens of microns on
 * the bundled exports): no bead skips. */
#define MS_SURFACE_SKIP_MARGIN         1.0
/* Method scheme: bead-bead overlaps above this share of the contact
 * distance are moved back to it after each step. 0.05 is the overlap the
 * stiffness rule is designed for (k = m (v_c / (0.05 d))^2, at v_c); beads
 * held against the flow (a jam at the end wall) would otherwise settle at
 * delta/d = (1/6) u/v_c per bead of the chain (docs/method.md). 0: off. */
#define MS_DEFAULT_OVERLAP_CAP         0.05
/* Overlap projection of the stokes scheme: sweeps over the pair list per
 * step, at most; it stops earlier when every overlap is below the
 * tolerance (share of the contact distance). Our choice. */
#define MS_STOKES_SWEEPS               20
#define MS_STOKES_OVERLAP_TOL          0.01
#define MS_STOKES_FULL_EVERY           4
/* Over-relaxation of those sweeps (the factor of successive
 * over-relaxation, Young 1954, 1 < omega < 2): a sweep moves an
 * overlapping pair apart by this many times its overlap (1: to touching),
 * so that the chains of overlaps of a crowd settle in fewer sweeps. The
 * constraint is one-sided, so the overshoot is not pulled back: a pair
 * the last sweep moved is left (omega - 1) times its overlap apart. A
 * step makes overlaps of at most about step_relative_motion d (0.06 to
 * 0.2 d with the default step rule), and those shrink with the step, so
 * the extra separation is of the order of the step and vanishes with it.
 * Our choice, measured (docs/performance.md, "Over-relaxed sweeps";
 * docs/accuracy.md, "Over-relaxed sweeps and the step"): at 20 cm3/s /
 * 75 um / 40 wt% 3.79 -> 3.40 sweeps a step and 10 % less CPU at 1.2,
 * 1 % more at 1.4, and at 1.6 an overlap of 3.7 % of d got through; the
 * quarters within the seeds' noise of 1's at relative_step 1/30 and at
 * the default step rule (8 paired seeds; quarter 2 -0.13 wt% at
 * relative_step 0.2 with the collision bound off). */
#define MS_STOKES_OVER_RELAXATION      1.2

/* Limits of a plan (src/dem/plan.c), refused before stepping (our choices):
 * random close packing of equal spheres, 0.64 (Scott and Kilgour 1969,
 * J. Phys. D 2, 863); a collision at v_c may sink at most half a diameter
 * into a contact (the method's rule aims at 0.05); the stokes scheme's
 * projection is meant for relative moves up to half a diameter a step; at
 * most 1e9 steps; about 400 bytes a bead (24 per-bead arrays and ~8 pairs
 * of 24 bytes). */
#define MS_RANDOM_CLOSE_PACKING        0.64
#define MS_MAX_OVERLAP_AT_VC           0.5
#define MS_STOKES_MAX_RELATIVE_STEP    0.5
/* Most substeps a stokes step gives the gate beads (our bound: a gate
 * shear 64 times the cavity's is an export to look at, not to run). */
#define MS_STOKES_MAX_GATE_SUBSTEPS    64
#define MS_PLAN_MAX_STEPS              1000000000UL
#define MS_BYTES_PER_BEAD              400.0
/* A run stops when two beads overlap by more than this share of the contact
 * distance (our choice: well above the 5-12 % the method's scheme reaches
 * in the campaign, far below beads passing through each other). */
#define MS_RUN_MAX_OVERLAP             0.5

/* Rate capture (docs/method.md): a bead on the frozen front is rolled out
 * at c gamma_w r. c is of order one from the moment balance on a partly
 * embedded sphere; 0.5 because a sphere almost touching a wall in simple
 * shear rolls at roughly half of gamma r (Goldman, Cox and Brenner 1967,
 * Chem. Eng. Sci. 22, 653). Not fitted to any result. */
#define MS_DEFAULT_ROLLOUT_C           0.5

/* Tear-out from the moment balance about the downstream rim
 * (docs/tearout.md; src/dem/tearout.c, the balance reading).
 * A sphere of radius r held fixed touching a plane wall in a simple shear
 * flow G n: force F = 6 pi mu r (G r) f*, torque about its centre
 * T = 4 pi mu r^3 G t*, f* = 1.7005 and t* = 0.9440 (O'Neill 1968, Chem.
 * Eng. Sci. 23, 1293, the exact solution at contact; the limit of Goldman,
 * Cox and Brenner 1967, Chem. Eng. Sci. 22, 653). Theory, not keys. */
#define MS_TOUCHING_SPHERE_FORCE_COEFF   1.7005
#define MS_TOUCHING_SPHERE_TORQUE_COEFF  0.9440
/* Resistance to rotation about a point of a sphere's surface in an
 * unbounded fluid of viscosity mu, in units of pi mu r^3: 8 (rotation
 * about the centre, Stokes/Kirchhoff) + 6 (the centre's translation at
 * Omega r, Stokes drag 6 pi mu r U, on the lever r); translation and
 * rotation of one sphere do not couple (Happel and Brenner 1965, Low
 * Reynolds number hydrodynamics, ch. 5). The anchor of both resistances. */
#define MS_ROTATION_ABOUT_SURFACE_POINT  14.0
/* The free constants of the tear-out balance: the real resistances over
 * their anchor, front side (C_h: the viscous material at the freezing
 * front around the embedded cap) and melt side (C_m: the bead's exposed
 * part rolling in the melt at a surface). 1 = the anchor; the calibration
 * issue fits them. Not fitted to any result. */
#define MS_DEFAULT_TEAROUT_HOLD_C        1.0
/* The band of the frozen surface, in bead radii: a bead whose surface lies
 * within it of the frozen surface sits "at the surface" (JSON skin
 * beads_at_surface); a bead embedded deeper has been engulfed as far as a
 * cross-section can tell, and the roll that lifts it from there is a
 * tear-out (counted). The resolution of a polished section of 0.1 r
 * (6 um at 125 um beads) is our choice, not a property of the melt. */
#define MS_SKIN_SURFACE_BAND             0.1
/* Bins of |zeta| of a quarter's through-thickness profile: 0.1 H wide, 4 to
 * 13 bead diameters at 75-250 um in the 2 mm plaque (our choice: about the
 * layer spacing of an export, enough to see the skin). */
#define MS_DEFAULT_THICKNESS_BINS        10
#define MS_DEFAULT_TEAROUT_MELT_C        1.0
/* The fixtures' material where an export carries neither viscosity nor
 * temperature: Cross-WLF of a public Moldflow-measured PP grade, the law of
 * tools/fillmodel (docs/fillmodel.md), melt 230 C, no-flow 130 C. The
 * front's viscosity is the law's eta0 at the no-flow temperature
 * (1.09e4 Pa s; 5.4e2 at 230 C). */
#define MS_FIXTURE_CROSS_WLF_N           0.2895
#define MS_FIXTURE_CROSS_WLF_TAU_STAR_PA 37623.5
#define MS_FIXTURE_CROSS_WLF_D1_PA_S     2.17218e14
#define MS_FIXTURE_CROSS_WLF_D2_K        263.15
#define MS_FIXTURE_CROSS_WLF_D3_K_PA     0.0
#define MS_FIXTURE_CROSS_WLF_A1          32.463
#define MS_FIXTURE_CROSS_WLF_A2_K        51.6
#define MS_FIXTURE_MELT_TEMPERATURE_K    503.15
#define MS_FIXTURE_NOFLOW_TEMPERATURE_K  403.15

/* Default strip width of the periodic 2.5-D model (across the flow). Our
 * choice: 1 mm keeps the demo case below a minute on two cores while holding
 * thousands of beads; the scene can widen it. */
#define MS_DEFAULT_STRIP_WIDTH_M       1.0e-3

/* Export flow rate versus the scene's injection rate: relative deviation
 * above which a run refuses the export (our choice; a trapezoidal integral
 * over 21 layers of a power-law profile is within ~2 %). */
#define MS_DEFAULT_FLOW_TOLERANCE      0.05

/* Moldflow writes values >= 1e29 for "no value" (docs/formats.md, Moldflow XML); the CSV
 * importer honours the same convention. */
#define MS_NO_VALUE_THRESHOLD          1.0e29

#endif /* MOLDSEG_CONSTANTS_H */
