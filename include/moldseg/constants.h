/* moldseg — physical constants and defaults, each with its source.
 *
 * SI units throughout (m, s, kg, N). This is the one place where defaults
 * live; the scene module reads them from here.
 */
#ifndef MOLDSEG_CONSTANTS_H
#define MOLDSEG_CONSTANTS_H

/* Reference plaque of the published glass-bead segregation study
 * (DESIGN.md "reference case"): 80 x 80 x 2 mm, film gate 80 mm wide,
 * 1.0 mm thick, 1.2 mm long. */
#define MS_DEFAULT_LENGTH_M          80.0e-3
#define MS_DEFAULT_WIDTH_M           80.0e-3
#define MS_DEFAULT_THICKNESS_M       2.0e-3
#define MS_DEFAULT_GATE_THICKNESS_M  1.0e-3
#define MS_DEFAULT_GATE_LENGTH_M     1.2e-3

/* Glass beads, soda-lime glass: 2600 kg/m^3 (DESIGN.md, particles). */
#define MS_DEFAULT_GLASS_DENSITY_KG_M3    2600.0
/* Solid polypropylene: 905 kg/m^3 (DESIGN.md, report formula). The same
 * density converts the nominal weight fraction to the inserted volume
 * fraction, so that a uniform distribution reports the nominal wt%. */
#define MS_DEFAULT_POLYMER_DENSITY_KG_M3  905.0

/* Method constants (published method, DESIGN.md "The DEM pass"):
 * stiffness keeps the overlap <= 5 % of d at the characteristic speed,
 * k = m (v_c / (0.05 d))^2, and Eq. (2) dt = 0.3 sqrt(m / k). */
#define MS_STIFFNESS_OVERLAP_FRACTION  0.05
#define MS_TIME_STEP_FACTOR            0.3
/* Capture threshold: embedded deeper than theta * r is frozen; theta = 1 in
 * the method. */
#define MS_DEFAULT_THETA               1.0

/* Default strip width of the periodic 2.5-D model (across the flow). Our
 * choice: 1 mm keeps the demo case below a minute on two cores while holding
 * thousands of beads; the scene can widen it. */
#define MS_DEFAULT_STRIP_WIDTH_M       1.0e-3

/* Export flow rate versus the scene's injection rate: relative deviation
 * above which a run refuses the export (our choice; a trapezoidal integral
 * over 21 layers of a power-law profile is within ~2 %). */
#define MS_DEFAULT_FLOW_TOLERANCE      0.05

/* Moldflow writes values >= 1e29 for "no value" (FORMATS.md §1); the CSV
 * importer honours the same convention. */
#define MS_NO_VALUE_THRESHOLD          1.0e29

#endif /* MOLDSEG_CONSTANTS_H */
