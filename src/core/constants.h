/* Physical constants and unit conversions. Internal units: LAMMPS "metal"
 * (Angstrom, eV, ps, amu, K). Conversions happen at I/O only, never in kernels. */
#ifndef TN_CORE_CONSTANTS_H
#define TN_CORE_CONSTANTS_H

#define TN_PI 3.14159265358979323846

#define TN_BOLTZMANN      8.617333262e-5     /* k_B [eV/K] */
#define TN_MVV2E          1.0364269e-4       /* amu A^2/ps^2 -> eV (LAMMPS metal mvv2e) */
#define TN_FTM2V          (1.0 / TN_MVV2E)   /* (eV/A)/amu -> A/ps^2 */
#define TN_AMU_G          1.66053906660e-24  /* g per amu */
#define TN_A3_CM3         1.0e-24            /* cm^3 per A^3 */
#define TN_EVA3_GPA       160.21766208       /* eV/A^3 -> GPa */

/* Largest coordinate, box length or tube length accepted anywhere [A] (10 cm): beyond it a value is an
 * input error or a blow-up, and int image counters or cell indices would overflow. */
#define TN_MAX_COORDINATE 1.0e9
#define TN_MAX_VELOCITY   1.0e6  /* [A/ps] = 1e8 m/s */

#define TN_CC_BOND        1.421              /* graphene C-C distance l_c [A] (Section 1.1) */
#define TN_CARBON_MASS    12.0107            /* m_C [amu] */
#endif
