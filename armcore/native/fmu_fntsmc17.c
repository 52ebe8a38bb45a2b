/* FNTSMC17 on the fmikit native layer. */
#define LAW_T fntsmc17_t
#define LAW_INIT fntsmc17_init
#define LAW_TORQUE fntsmc17_torque
#define N_GAINS 7
#define GAIN_VRS VR_gamma1, VR_gamma2, VR_K1, VR_K2, VR_b0, VR_b1, VR_b2
#define DIAG_VRS VR_s1, VR_s2, VR_xi
#include "fmu_controller.h"
