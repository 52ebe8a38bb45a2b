/* SFSMC21 on the fmikit native layer. */
#define LAW_T sfsmc21_t
#define LAW_INIT sfsmc21_init
#define LAW_TORQUE sfsmc21_torque
#define N_GAINS 13
#define GAIN_VRS VR_alpha, VR_beta, VR_gamma1, VR_gamma2, VR_C1, VR_C2, VR_K1, VR_K2, VR_r, VR_delta, VR_b0, \
    VR_b1, VR_sigma
#define DIAG_VRS VR_s1, VR_s2
#include "fmu_controller.h"
