/* The drill-string model on a characteristic grid: the model's data and the interface of
 * model.h (see model.h for the state; docs/model.md for the physics and docs/decisions.md
 * for the choices). The model is one translation unit: this file includes one file per
 * concern, each after those it uses:
 *
 *   survey.c        the well's inclination theta(x) and the integral of cos(theta)
 *   checks.c        the checks of the parameters and inputs
 *   grid.c          the characteristic grid and the constants of the parameters
 *   transport.c     the waves along the characteristics with the damping (3)-(5)
 *   friction.c      the Coulomb side friction of the interior nodes (44)-(45)
 *   top.c           the top: the top force (6), the top drive (7.2)
 *   bit.c           the bit: the BHA's balance (7) with the bit law (8), with torsion (7.2)
 *   bodies.c        the side friction of the end and junction bodies
 *   steady_state.c  the initial state: the steady state of the inputs, or rest
 *   step.c          one internal step, its parts in order
 *   outputs.c       the outputs and the energies between internal steps
 *
 * Torsion (paper section 7.2, `torsion`). The invariants Pt = Omega + tau/Zt and
 * Mt = Omega - tau/Zt (Zt = J fmu_sqrt(G rho)) live on their own characteristic grid with
 * the common time step: in each section floor(tau_t/dt) cells of dx_t ~ c_t dt, so that
 * the torsional CFL c_t dt/dx_t is 1 less than one cell's worth, the feet interpolated by
 * quadratics (second order; transport.c). The two grids share the ends and junctions; the side friction couples them
 * by linear interpolation (friction.c). The top is a rotary
 * inertia driven by a PI speed controller, the bottom the BHA's inertia with the torque
 * on bit; both are closed, as the axial ends, by the trapezoidal rule in the node's
 * own solve. The bit law couples the two motions (step_bit_torsion).
 *
 * Inputs. Each node update is implicit in the new time, so an internal step from t to
 * t + dt takes its inputs at t + dt: the top force (6) is imposed on the new top node,
 * and the bit law (8) uses omega and eps at t + dt for both ends of its trapezoid (they
 * are constant between changes in every scenario; a slope in them enters at first
 * order); so does the top drive's setpoint. The FMI layer evaluates the inputs at that
 * time (model_step).
 */
#include "model.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmu_math.h"

#define REAL(r, name, i) ((r)[DS_R_##name + (i)])

/* Inputs of an internal step: at its new time, and the means over it (ModelValues.means) of the two
 * whose integrals the step takes. */
typedef struct {
    double top_force;            /* N, w(t,0) */
    double bit_omega;            /* rad/s, the bit speed of the axial model */
    double intrinsic_energy;     /* Pa */
    double top_drive_speed;      /* rad/s, the setpoint of the PI controller, or the imposed speed (torsion) */
    double top_velocity;         /* m/s, v(t,0) imposed with the velocity top */
    double top_drive_speed_mean; /* rad/s, the setpoint's mean over the step */
    double top_velocity_mean;    /* m/s, the hook speed setpoint's mean over the step */
} DsInputs;

/* Outputs that depend on the two ends of the string only. */
typedef struct {
    double top_velocity, top_force_applied, hook_force, bit_force, bit_velocity, weight_on_bit, depth_of_cut;
    double top_torque, top_angular_velocity, bit_torque, bit_angular_velocity, torque_on_bit, bit_on_bottom;
} DsOutputs;

/* The scalar state (the state array MODEL_STATE_SCALARS). */
enum {
    S_PI_INTEGRAL,    /* rad: integral of (setpoint - Omega(0)) of the top drive's PI controller */
    S_BIT_POSITION,   /* m: bit depth relative to its start, positive downward */
    S_HOLE_DEPTH,     /* m: depth of the hole bottom relative to the bit's start */
    S_ON_BOTTOM,      /* 1 on bottom, 0 lifted off */
    S_WEIGHT_ON_BIT,  /* N: the contact force of the last step (torsion) */
    S_TORQUE_ON_BIT,  /* N m: the torque on bit of the last step (torsion) */
    S_DEPTH_OF_CUT,   /* m/rad: of the last step (torsion) */
    S_BIT_MODE,       /* BitMode of the last step (torsion) */
    S_FRICTION_ENERGY, /* J: dissipated by the side friction of the end and junction bodies */
    S_BIT_ENERGY,     /* J: work done by the bit on the rock */
    S_BIT_WALL_FORCE, /* N: the wall force on the bit node's half cell in the last step, resisting */
    S_BIT_WALL_TORQUE, /* N m: the same, the wall torque (torsion) */
    S_TOP_WALL_CHANGE,   /* m/s: the wall's change of the top node's velocity in the last step (view_ends) */
    S_TOP_WALL_CHANGE_T, /* rad/s: the same, of its angular velocity (torsion) */
    S_BIT_WALL_CHANGE,   /* m/s: the same, of the bit node's velocity */
    S_BIT_WALL_CHANGE_T, /* rad/s: the same, of its angular velocity (torsion) */
    S_BIT_HELD,       /* the motions the rock held in the last step: 1 axial, 2 rotary (torsion) */
    S_BIT_ANGLE,      /* rad: the bit's forward angle, integral of max(Omega(t,L), 0) (regenerative law) */
    S_HISTORY_LAST,   /* the index k of the last depth sample of the history, at angle k h (regenerative law) */
    S_DRAWWORKS_STRETCH, /* m: the drawworks line's stretch beyond the start's, integral of (V - v(t,0)) */
    S_DRAWWORKS_FORCE,   /* N: the hook force of the start, which the unstretched line carries */
    S_TOP_WALL_FORCE,    /* N: the wall's axial force on the top node's half cell in the last step that the rigid
                          * velocity top takes, resisting (view_ends; 0 with the other tops) */
    S_COUNT
};

/* The regenerative law's history (the state array MODEL_STATE_HISTORY): the bit's depth at the
 * forward angles k h, h = 2 pi / (N HISTORY_SAMPLES), sample k in slot k mod HISTORY_RING; the
 * ring holds the last blade angle 2 pi / N and the two samples around its far end. */
#define HISTORY_SAMPLES 1024
#define HISTORY_RING (HISTORY_SAMPLES + 2)

/* The energies dissipated since the start, J (the outputs damping_dissipation,
 * side_friction_dissipation and bit_dissipation). */
enum { DISSIPATED_DAMPING, DISSIPATED_FRICTION, DISSIPATED_BIT, DISSIPATED_COUNT };

/* What the bit did in a step (torsion): which of its motions the rock constrained. */
typedef enum { BIT_OFF_BOTTOM, BIT_CUTTING, BIT_ROTATING, BIT_STUCK } BitMode;

/* The state: pointers into the model's arrays (Dt, Pt, Mt, Wt NULL without torsion, F without
 * friction). Wt holds the wall's change of the angular velocity at each torsional node in the last step
 * (rad/s; transport.c's kinks). D, Dt and F hold the energy the axial and the torsional damping and the side
 * friction have dissipated at each node (J), so that the hot loops add to them element by
 * element (a running sum would stop their vectorization); the side friction of the end and
 * junction bodies is in S. */
typedef struct {
    double *S, *H, *D, *Dt, *F, *Ft, *Wt, *Pt, *Mt, *P, *M;
} DsState;

/* The two end nodes of a step, with the bit law's result. */
typedef struct {
    double P_top, M_top, P_bit, M_bit;     /* axial invariants */
    double Pt_top, Mt_top, Pt_bit, Mt_bit; /* torsional invariants */
    double weight_on_bit, torque_on_bit, depth_of_cut, on_bottom;
    double wall_force, wall_torque;        /* the bit node's half cell's wall force and torque, N, N m */
    double top_wall_torque;                /* the top node's half cell's wall torque the top drive takes, N m */
    double top_wall_force;                 /* its half cell's wall force the hook takes (hook_wall_force), N */
} DsEnds;

/* The nodes of one grid whose cells the survey points cut (a survey point lies inside the cell of at
 * most one node of a grid): the wall's normal force per length of such a node is the mean over the
 * pieces of its cell, each with its own inclination, curvature and sign inside |.| (grid.c,
 * cell_pieces); an uncut cell is one piece, in the grid's contact_base and curvature arrays. Also the
 * nodes that interpolate from a cut cell of the other grid, each as one piece (grid.c, mixed_contacts):
 * cut_contacts (friction.c) takes the impulses of all these. Sized for every node of the grid once (their
 * number beside a cut cell follows the ratio of the grids' spacings), the pieces for as many plus one per
 * survey point (grid.c, cut_cells_alloc). */
typedef struct {
    int count;
    int *node, *section;
    int *first;        /* the pieces of node s: first[s] .. first[s + 1] - 1 */
    double *weight;    /* a piece's length over its cell's */
    double *base;      /* q_b sin(theta) + W_g theta' at its midpoint, N/m */
    double *curvature; /* theta' on it, 1/m */
    int *of_node;      /* 1 + s at each of these nodes, 0 at the others */
    /* cut_contacts' lanes (friction.c, cut_lanes_build): the `interior` entries whose node is not a section's end
     * (an end's contact is a body's), entry interior_entry[e] in lane e of the lane block `lane`, its fields
     * (friction.c's CUT_ fields) each `lanes` doubles (interior rounded up to whole vectors) one after the other. */
    int interior, lanes;
    int *interior_entry;
    double *lane;
} CutCells;

/* A section's constants of the wall impulse of a node (per unit length): the mobilities a1 =
 * dt/(A rho) and a2 = r_o^2 dt/(rho J) (a1 without torsion), the Coulomb step's turn coefficients k1, k2
 * (friction.c, coulomb_turning), the contact radius r_o (0 without torsion), Z/2 and the axial and rotary
 * half masses A rho dx/2 and rho J dx_t/2 of its cells; and the grid's friction law (mu_s, mu_k, v_c^2).
 * The contact loops copy their section's into a local first, so that they read no constant from memory
 * (which their stores might alias: the loops would not vectorize). */
typedef struct {
    double a1, a2, k1, k2, r, half_z, half_m, half_i, mu_static, mu_kinetic, static_speed2;
} Mobility;

/* Grid and constants: a function of the parameters only. */
typedef struct {
    int n_sections;
    int n_nodes;                          /* all nodes; a junction node appears once per side */
    int first[DS_MAX_SECTIONS + 1];       /* first node of each section; first[n_sections] = n_nodes */
    double impedance[DS_MAX_SECTIONS];    /* Z = A fmu_sqrt(E rho), N s/m */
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
    /* Torsion (torsion = 1). */
    int torsion;
    double t_impedance[DS_MAX_SECTIONS];  /* Zt = J fmu_sqrt(G rho), N m s/rad */
    int t_n_nodes;                        /* nodes of the torsional grid (a junction once per side) */
    int t_first[DS_MAX_SECTIONS + 1];     /* first torsional node of each section */
    double t_dx[DS_MAX_SECTIONS];         /* torsional node spacing, about fmu_sqrt(G/rho) dt, m */
    double t_cfl[DS_MAX_SECTIONS];        /* fmu_sqrt(G/rho) dt / t_dx, in (0, 1] */
    double t_kappa[DS_MAX_SECTIONS];      /* k_t dt / 2 */
    double inertia_per_length[DS_MAX_SECTIONS]; /* rho J, kg m */
    double torsional_stiffness[DS_MAX_SECTIONS]; /* G J, N m^2 */
    double radius[DS_MAX_SECTIONS];       /* r_o, m */
    double t_travel_time;                 /* s */
    double top_drive_inertia, kp, ki;     /* kg m^2, N m s/rad, N m/rad */
    double bha_inertia;                   /* kg m^2 */
    double torque_factor;                 /* a^2 / 2: cutting torque a^2 eps d / 2 = torque_factor eps d, m^2 */
    double friction_torque;               /* mu gamma a w_f / 2, N m */
    double cutting_torque_per_weight;     /* a / (2 zeta): cutting torque per cutting weight, m */
    double contact_torque_per_weight;     /* mu gamma a / 2: friction torque per contact force, m */
    /* Side friction (friction = 1 when mu_s > 0). */
    int friction;
    double mu_static, mu_kinetic, static_speed2; /* -, -, v_c^2 (m/s)^2 */
    Mobility mobility[DS_MAX_SECTIONS];   /* each section's constants of the wall impulse */
    double *contact_base;                 /* q_b fmu_sin(theta) + W_g theta' at each node: F_N at w~ = 0, N/m */
    double *curvature;                    /* theta' = d theta / dx at each node, 1/m (both 0 at a cut node) */
    CutCells cut;                         /* the nodes whose cells the survey points cut */
    int contact_first[DS_MAX_SECTIONS];   /* the interior nodes that can touch the wall: */
    int contact_end[DS_MAX_SECTIONS];     /* contact_first <= j < contact_end (empty if equal) */
    double *held;                         /* scratch of a step: the motions the wall holds at each node */
    double *t_contact_base, *t_curvature; /* the same at the torsional nodes */
    int t_contact_first[DS_MAX_SECTIONS]; /* the interior torsional nodes that can touch the wall: */
    int t_contact_end[DS_MAX_SECTIONS];   /* t_contact_first <= k < t_contact_end (empty if equal) */
    CutCells t_cut;                       /* the same on the torsional grid */
    double *t_held;                       /* scratch of a step: the rotations the wall holds (torsional nodes) */
    double *omega_at;                     /* scratch of a step: Omega interpolated at the axial nodes, rad/s */
    double *velocity_at, *force_at;       /* scratch of a step: v and w~ interpolated at the torsional nodes */
    /* Linear interpolation between the grids inside each section: a value at torsional node k is
     * (1 - from_axial_weight[k]) f[from_axial[k]] + from_axial_weight[k] f[from_axial[k] + 1] of the
     * axial nodes' f, and the same the other way (from_torsional). */
    int *from_axial, *from_torsional;
    double *from_axial_weight, *from_torsional_weight;
    /* The same interpolations by windows (WINDOWS, on a CPU with AVX-512; windowed = 1 when every block
     * fits): the nodes of a section from its first on in blocks of WINDOW_LANES, each block reading the
     * 2 WINDOW_LANES consecutive source nodes from *_window[k] on (k the block's first node), node k's
     * left one at *_lane[k] of them; the section's last nodes short of a block node by node. */
    int windowed;
    int *from_axial_window, *from_torsional_window;
    long long *from_axial_lane, *from_torsional_lane;
    /* The BHA's own wall contact (bha_wall_contact, with side friction): its soft-string normal force. */
    double bha_weight_buoyed;             /* (1 - rho_mud/rho) Mb g, N */
    double bha_normal;                    /* buoyed BHA weight times sin(theta(L)), N; 0 without the contact */
    /* The bit law, the tops. */
    int regenerative;                     /* bit_law = 1 */
    int blades;                           /* N */
    double sample_angle;                  /* h = 2 pi / (N DS_HISTORY_SAMPLES): the history's angle step, rad */
    int velocity_top;                     /* top_boundary = 1 */
    int imposed_speed;                    /* top_drive_mode = 1 */
    double torque_max, power_max;         /* the top drive's motor limits, N m and W (0: none) */
    double drawworks_stiffness, drawworks_mass; /* N/m (0: rigid), kg: the velocity top's hook block */
} DsGrid;

struct Model {
    DsGrid grid;
    double *arrays[MODEL_STATE_ARRAYS];      /* committed state, indexed MODEL_STATE_* (model.h) */
    double *scratch[MODEL_STATE_ARRAYS];     /* the next step */
    size_t lengths[MODEL_STATE_ARRAYS];
    int outputs_valid, energies_valid;
    DsOutputs outputs;
    double kinetic_energy, strain_energy, dissipated[DISSIPATED_COUNT];
};

static DsInputs inputs_of(const ModelValues *v) {
    DsInputs in;
    in.top_force = v->reals[DS_R_TOP_FORCE];
    in.bit_omega = v->reals[DS_R_BIT_OMEGA];
    in.intrinsic_energy = v->reals[DS_R_ROCK_INTRINSIC_ENERGY];
    in.top_drive_speed = v->reals[DS_R_TOP_DRIVE_SPEED];
    in.top_velocity = v->reals[DS_R_TOP_VELOCITY_SETPOINT];
    in.top_drive_speed_mean = v->means[DS_R_TOP_DRIVE_SPEED];
    in.top_velocity_mean = v->means[DS_R_TOP_VELOCITY_SETPOINT];
    return in;
}

static DsState state_of(double *const arrays[MODEL_STATE_ARRAYS]) {
    DsState s;
    s.S = arrays[MODEL_STATE_SCALARS];
    s.H = arrays[MODEL_STATE_HISTORY];
    s.D = arrays[MODEL_STATE_DAMPING];
    s.Dt = arrays[MODEL_STATE_TORSIONAL_DAMPING];
    s.F = arrays[MODEL_STATE_FRICTION];
    s.Ft = arrays[MODEL_STATE_TORSIONAL_FRICTION];
    s.Wt = arrays[MODEL_STATE_TORSIONAL_WALL_CHANGE];
    s.Pt = arrays[MODEL_STATE_PT];
    s.Mt = arrays[MODEL_STATE_MT];
    s.P = arrays[MODEL_STATE_P];
    s.M = arrays[MODEL_STATE_M];
    return s;
}

/* The hot loops are compiled for AVX-512 and AVX2 besides the baseline (SSE2), the best one
 * chosen when the library loads (GCC's function multi-versioning, on x86-64 Linux): the same
 * IEEE operations element by element in wider vectors (no contraction into fused
 * multiply-adds in ISO C mode), so the same results. Elsewhere the baseline only.
 *
 * The interpolations between the two grids (friction.c) gather a value per node, which the
 * compiler emulates lane by lane. Where WIDE_VECTORS is and the CPU has AVX-512 they read instead
 * a block of WINDOW_LANES nodes' values by two permutations of a window of 2 WINDOW_LANES
 * consecutive source nodes (GCC's vector extensions): the same operations per lane, so the same
 * results. WINDOW_CODE marks the functions compiled for it.
 *
 * NO_ALIASING before a loop tells GCC that its arrays do not overlap, where it cannot see it (the
 * multi-versioned copies lose the restrict of their parameters, and a loop with more arrays than it
 * checks at run time stays scalar).
 *
 * Compiled with DS_BASELINE_ONLY defined, the model has none of these (the baseline loops, node by
 * node): the tests compare the two builds bit for bit. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) && \
    !defined(DS_BASELINE_ONLY)
#define WIDE_VECTORS __attribute__((target_clones("avx512f", "avx2", "default")))
#define NO_ALIASING _Pragma("GCC ivdep")
#define WINDOWS 1
#define WINDOW_CODE __attribute__((target("avx512f")))
#else
#define WIDE_VECTORS
#define NO_ALIASING
#define WINDOWS 0
#endif
#define WINDOW_LANES 8

#include "survey.c"
#include "checks.c"
#include "grid.c"
#include "transport.c"
#include "friction.c"
#include "top.c"
#include "bit.c"
#include "bodies.c"
#include "steady_state.c"
#include "step.c"
#include "outputs.c"

/* ---- The interface of model.h. */

static void state_lengths(const DsGrid *g, size_t lengths[MODEL_STATE_ARRAYS]) {
    size_t n = (size_t)g->n_nodes, nt = g->torsion ? (size_t)g->t_n_nodes : 0;
    lengths[MODEL_STATE_SCALARS] = S_COUNT;
    lengths[MODEL_STATE_HISTORY] = g->regenerative ? HISTORY_RING : 0;
    lengths[MODEL_STATE_DAMPING] = n;
    lengths[MODEL_STATE_TORSIONAL_DAMPING] = nt;
    lengths[MODEL_STATE_FRICTION] = g->friction ? n : 0;
    lengths[MODEL_STATE_TORSIONAL_FRICTION] = g->friction ? nt : 0;
    lengths[MODEL_STATE_TORSIONAL_WALL_CHANGE] = nt;
    lengths[MODEL_STATE_PT] = lengths[MODEL_STATE_MT] = nt;
    lengths[MODEL_STATE_P] = lengths[MODEL_STATE_M] = n;
}

Model *model_new(const ModelValues *v, const char *resource_dir, char *msg, size_t size) {
    Model *m = (Model *)calloc(1, sizeof(Model));
    int k;
    (void)resource_dir; /* the plant needs no resources: its case is in its parameters */
    if (!m) {
        snprintf(msg, size, "out of memory for the model");
        return NULL;
    }
    if (grid_build(&m->grid, v->reals, v->integers, v->booleans, msg, size)) {
        char detail[512];
        snprintf(detail, sizeof detail, "%s", msg);
        snprintf(msg, size, "invalid parameter: %s", detail);
        model_free(m);
        return NULL;
    }
    state_lengths(&m->grid, m->lengths);
    for (k = 0; k < MODEL_STATE_ARRAYS; k++) {
        if (m->lengths[k] == 0) continue;
        m->arrays[k] = (double *)calloc(m->lengths[k], sizeof(double));
        m->scratch[k] = (double *)calloc(m->lengths[k], sizeof(double));
        if (!m->arrays[k] || !m->scratch[k]) {
            snprintf(msg, size, "out of memory for %d grid nodes", m->grid.n_nodes);
            model_free(m);
            return NULL;
        }
    }
    return m;
}

void model_free(Model *m) {
    int k;
    if (!m) return;
    grid_free(&m->grid);
    for (k = 0; k < MODEL_STATE_ARRAYS; k++) {
        free(m->arrays[k]);
        free(m->scratch[k]);
    }
    free(m);
}

double model_step_size(const Model *m) { return m->grid.dt; }

int model_check_inputs(const ModelValues *v, char *msg, size_t size) {
    DsInputs in = inputs_of(v);
    return inputs_check(&in, v->booleans[DS_B_TORSION], msg, size);
}

void model_initialize(Model *m, const ModelValues *v, ModelLogger log, void *environment) {
    const DsGrid *g = &m->grid;
    DsInputs in = inputs_of(v);
    DsState st = state_of(m->arrays);
    int at_rest = v->booleans[DS_B_START_AT_REST];
    char text[256];
    int i;
    if (!g->torsion && !g->friction) {
        initial_state(g, &in, at_rest, st.P, st.M);
        memset(st.S, 0, S_COUNT * sizeof(double));
        memset(st.D, 0, (size_t)g->n_nodes * sizeof(double));
        st.S[S_ON_BOTTOM] = 1;
    } else if (initial_state_general(g, &in, at_rest, &st)) {
        log(environment, MODEL_WARNING,
            "no steady state on bottom: the top force pulls the bit off bottom; it starts off bottom, at rest");
    }
    /* the drawworks line carries the start's hook_force: the node's force and the block's share of its half
     * cell's wall force (hook_wall_force; the line's top holds nothing) */
    st.S[S_DRAWWORKS_FORCE] =
        0.5 * g->impedance[0] * (st.P[0] - st.M[0]) + hook_wall_force(g, st.S[S_TOP_WALL_CHANGE], 0);
    for (i = 0; i < g->n_sections; i++) {
        if (g->cfl[i] < DS_CFL_WARNING) {
            snprintf(text, sizeof text,
                     "section[%d] runs at CFL = %.3f: its waves are diffused; raise cells for a finer grid", i + 1,
                     g->cfl[i]);
            log(environment, MODEL_WARNING, text);
        }
        snprintf(text, sizeof text, "section[%d]: %d cells, dx = %g m, CFL = %.6f", i + 1,
                 g->first[i + 1] - g->first[i] - 1, g->dx[i], g->cfl[i]);
        log(environment, MODEL_INFO, text);
        if (g->torsion) {
            snprintf(text, sizeof text, "section[%d]: %d torsional cells, dx_t = %g m, torsional CFL = %.6f", i + 1,
                     g->t_first[i + 1] - g->t_first[i] - 1, g->t_dx[i], g->t_cfl[i]);
            log(environment, MODEL_INFO, text);
        }
    }
    snprintf(text, sizeof text, "grid: %d nodes, dt = %.9g s, travel time %.9g s", g->n_nodes, g->dt, g->travel_time);
    log(environment, MODEL_INFO, text);
    model_outputs_changed(m);
}

void model_calculated_parameters(const Model *m, double *reals, int *integers) {
    const DsGrid *g = &m->grid;
    int i;
    reals[DS_R_TRAVEL_TIME] = g->travel_time;
    reals[DS_R_TIME_STEP] = g->dt;
    reals[DS_R_TORSIONAL_TRAVEL_TIME] = g->t_travel_time;
    for (i = 0; i < DS_MAX_SECTIONS; i++) {
        int used = i < g->n_sections;
        reals[DS_R_SECTION_CFL + i] = used ? g->cfl[i] : 0;
        reals[DS_R_SECTION_TORSIONAL_CFL + i] = used && g->torsion ? g->t_cfl[i] : 0;
        integers[DS_I_SECTION_CELLS + i] = used ? g->first[i + 1] - g->first[i] - 1 : 0;
        integers[DS_I_SECTION_TORSIONAL_CELLS + i] = used && g->torsion ? g->t_first[i + 1] - g->t_first[i] - 1 : 0;
    }
}

void model_step(Model *m, const ModelValues *v) {
    DsInputs in = inputs_of(v);
    DsState old = state_of(m->arrays), new = state_of(m->scratch);
    int k;
    step(&m->grid, &in, &old, &new);
    for (k = 0; k < MODEL_STATE_ARRAYS; k++) {
        double *swap = m->arrays[k];
        m->arrays[k] = m->scratch[k];
        m->scratch[k] = swap;
    }
    model_outputs_changed(m);
}

void model_outputs_changed(Model *m) { m->outputs_valid = m->energies_valid = 0; }

double model_output(Model *m, int index, double theta, const ModelValues *next, const ModelValues *now) {
    switch (index) {
    case DS_R_STRING_KINETIC_ENERGY:
    case DS_R_STRING_STRAIN_ENERGY:
    case DS_R_DAMPING_DISSIPATION:
    case DS_R_SIDE_FRICTION_DISSIPATION:
    case DS_R_BIT_DISSIPATION:
        update_energies(m, theta, next);
        if (index == DS_R_STRING_KINETIC_ENERGY) return m->kinetic_energy;
        if (index == DS_R_STRING_STRAIN_ENERGY) return m->strain_energy;
        if (index == DS_R_DAMPING_DISSIPATION) return m->dissipated[DISSIPATED_DAMPING];
        if (index == DS_R_SIDE_FRICTION_DISSIPATION) return m->dissipated[DISSIPATED_FRICTION];
        return m->dissipated[DISSIPATED_BIT];
    default: break;
    }
    update_outputs(m, theta, next, now);
    switch (index) {
    case DS_R_TOP_VELOCITY: return m->outputs.top_velocity;
    case DS_R_TOP_FORCE_APPLIED: return m->outputs.top_force_applied;
    case DS_R_HOOK_FORCE: return m->outputs.hook_force;
    case DS_R_BIT_FORCE: return m->outputs.bit_force;
    case DS_R_BIT_VELOCITY: return m->outputs.bit_velocity;
    case DS_R_WEIGHT_ON_BIT: return m->outputs.weight_on_bit;
    case DS_R_DEPTH_OF_CUT: return m->outputs.depth_of_cut;
    case DS_R_TOP_TORQUE: return m->outputs.top_torque;
    case DS_R_TOP_ANGULAR_VELOCITY: return m->outputs.top_angular_velocity;
    case DS_R_BIT_TORQUE: return m->outputs.bit_torque;
    case DS_R_BIT_ANGULAR_VELOCITY: return m->outputs.bit_angular_velocity;
    case DS_R_TORQUE_ON_BIT: return m->outputs.torque_on_bit;
    case DS_R_BIT_ON_BOTTOM: return m->outputs.bit_on_bottom;
    default: return 0; /* unreachable: every output of the table is listed above */
    }
}

void model_state(Model *m, double *arrays[MODEL_STATE_ARRAYS], size_t lengths[MODEL_STATE_ARRAYS]) {
    int k;
    for (k = 0; k < MODEL_STATE_ARRAYS; k++) {
        arrays[k] = m->arrays[k];
        lengths[k] = m->lengths[k];
    }
}
