/* ProposedANFTSMC on the fmikit native layer. */
#define LAW_T proposed_t
#define LAW_INIT proposed_init
#define LAW_TORQUE proposed_torque
#define N_GAINS 16
#define GAIN_VRS VR_a, VR_a3, VR_beta, VR_delta, VR_mu, VR_r1, VR_r2, VR_r3, VR_r4, VR_r5, VR_lambda1, \
    VR_lambda2, VR_epsilon, VR_phi0_hat_start, VR_phi1_hat_start, VR_phi2_hat_start
#define DIAG_VRS VR_s1, VR_s2, VR_eta_hat
#define STATE_VRS VR_phi0_hat, VR_phi1_hat, VR_phi2_hat
#include "fmu_controller.h"
