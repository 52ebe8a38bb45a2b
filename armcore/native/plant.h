/* C twin of armcore/plant.py (class Plant): the true arm, fixed-step RK4. */
#ifndef ARMCORE_PLANT_H
#define ARMCORE_PLANT_H

#include "arm.h"
#include "disturbance.h"

typedef struct {
    arm_t arm;
    disturbance_t disturbance;
    double max_step;
    double start[4];
    double q1, q2, dq1, dq2;
} plant_t;

/* values in PLANT_SPEC order: l1..g (7), q1_start..dq2_start (4), disturbance (10), max_step */
void plant_init(plant_t *p, const double v[22]);
long long plant_substeps(const plant_t *p, double h, py_status *st);
/* Plant.step; returns 0, or 1 with the reason in msg (Python's ModelError text, or the exception a
   Python operation would have raised); the state is unchanged on failure */
int plant_step(plant_t *p, double t, double h, double tau1, double tau2, char *msg, size_t size,
               py_status *st);
/* state derivative (dq1, dq2, ddq1, ddq2) at t for the torque (tau1, tau2) plus the disturbance at t:
   the right-hand side that Plant.step integrates (for Model Exchange) */
void plant_derivatives(const plant_t *p, double t, double tau1, double tau2, double dx[4], py_status *st);

#endif
