/* ANFTSMC16 on the fmikit native layer. */
#define LAW_T anftsmc16_t
#define LAW_INIT anftsmc16_init
#define LAW_TORQUE anftsmc16_torque
#define N_GAINS 12
#define GAIN_VRS VR_alpha, VR_beta, VR_k1, VR_k2, VR_eta, VR_k, VR_rho0, VR_rho1, VR_rho2, \
    VR_omega1_hat_start, VR_omega2_hat_start, VR_omega3_hat_start
#define DIAG_VRS VR_s1, VR_s2
#define STATE_VRS VR_omega1_hat, VR_omega2_hat, VR_omega3_hat
#include "fmu_controller.h"
