/* The axial drill-string model: multi-section string, survey, BHA and bit law.
 *
 * Physics: Auriol, Kazemi, Niculescu, MSSP 2021, section 3 (equations 3-9), with the
 * conventions of ../shared/DESIGN.md section 1: x is measured depth (0 at the top,
 * L at the bit), the axial force w is positive in compression, the velocity v is
 * positive downward. This file knows nothing of FMI; slave.c and the fmi2/fmi3 entry
 * points wrap it.
 *
 * State: the Riemann invariants P = v + w~/Z (travelling down at +c) and
 * M = v - w~/Z (travelling up) at the nodes of a characteristic grid, where
 * w~(x) = w(x) - W_g(x) is the force minus the buoyed weight of the string above x.
 * Because W_g' = A rho h(x) (h of eq. 4), w~ obeys eqs. 3-4 with no gravity source:
 * gravity is integrated exactly (the integral of cos(theta) is piecewise analytic)
 * and returns only through the bit balance (7), where w(L) = w~(L) + W_g(L).
 */
#ifndef DS_MODEL_H
#define DS_MODEL_H

#include <stddef.h>

#include "model_variables.h"

/* Inputs held over an internal step. */
typedef struct {
    double top_force;        /* N, w(t,0) */
    double bit_omega;        /* rad/s */
    double intrinsic_energy; /* Pa */
} DsInputs;

/* Outputs that depend on the two ends of the string only. */
typedef struct {
    double top_velocity, top_force_applied, bit_force, bit_velocity, weight_on_bit, depth_of_cut;
} DsOutputs;

/* The invariants at the top node and at the bit node. */
typedef struct {
    double P_top, M_top, P_bit, M_bit;
} DsEnds;

/* Grid and constants: a function of the parameters only. */
typedef struct {
    int n_sections;
    int n_nodes;                          /* all nodes; a junction node appears once per side */
    int first[DS_MAX_SECTIONS + 1];       /* first node of each section; first[n_sections] = n_nodes */
    double impedance[DS_MAX_SECTIONS];    /* Z = A sqrt(E rho), N s/m */
    double cfl[DS_MAX_SECTIONS];          /* c dt / dx, in (0, 1] */
    double kappa[DS_MAX_SECTIONS];        /* k dt / 2 */
    double dx[DS_MAX_SECTIONS];           /* m */
    double mass_per_length[DS_MAX_SECTIONS]; /* A rho, kg/m */
    double axial_stiffness[DS_MAX_SECTIONS]; /* A E, N */
    double dt;                            /* s */
    double travel_time;                   /* s */
    double bha_mass;                      /* kg */
    double friction_weight;               /* N */
    double cutting_factor;                /* a zeta, m */
    double gravity_at_bit;                /* W_g(L) + axial buoyed BHA weight, N */
    double damping_load;                  /* D(L) = integral of A rho k dx, N s/m */
    double *gravity_load;                 /* W_g at each node, N */
} DsGrid;

/* Validate the parameters and build the grid. Returns 0 on success; otherwise 1 with a
 * message naming the variable and its allowed range in msg. */
int ds_grid_build(DsGrid *grid, const double *reals, const int *integers, char *msg, size_t msg_size);
void ds_grid_free(DsGrid *grid);

/* Check the inputs an internal step uses. 0 if valid, else 1 with a message. */
int ds_inputs_check(const DsInputs *in, char *msg, size_t msg_size);

/* Fill P, M (n_nodes each) with the steady state for constant inputs, or the rest state
 * v = 0, w = top_force + W_g(x). */
void ds_initial_state(const DsGrid *grid, const DsInputs *in, int at_rest, double *P, double *M);

/* One internal step of length grid->dt from (P, M) to (P_next, M_next). */
void ds_step(const DsGrid *grid, const DsInputs *in, const double *P, const double *M,
             double *P_next, double *M_next);

/* The ends of the state (P, M), and of the step after it (O(1): only the top and bit
 * updates of ds_step). */
void ds_ends(const DsGrid *grid, const double *P, const double *M, DsEnds *ends);
void ds_step_ends(const DsGrid *grid, const DsInputs *in, const double *P, const double *M, DsEnds *next);

/* Outputs at the ends with the inputs in. */
void ds_outputs(const DsGrid *grid, const DsInputs *in, const DsEnds *ends, DsOutputs *out);

/* Kinetic and strain energy of the string (J), trapezoidal rule over the nodes. */
void ds_energies(const DsGrid *grid, const double *P, const double *M, double *kinetic, double *strain);

#endif
