/* Coulomb side friction of the interior nodes (part of model.c's translation unit; paper
 * section 7.1, eqs. 44-45; docs/model.md, "Side friction").
 *
 * After the transport, damping and end conditions of a step, every node gets the Coulomb
 * impulse of its wall contact, implicit in the new velocity (coulomb): it sticks (exactly
 * at rest) when the force that stops it lies in the static disk, and slides otherwise. The
 * normal force follows the node's axial force of the step (which the impulse leaves alone),
 * the coefficient its sliding speed before the impulse; a motion the wall holds keeps its
 * force (hold_still). With torsion the rotation's impulse is applied on the torsional grid
 * and the axial one on the axial grid, each with the other motion (and the axial force)
 * interpolated linearly from the other grid, second order in the spacings. The lumped bodies
 * at the ends and junctions are in bodies.c. */

/* 1 for x >= 0, 0 for x < 0 (and NaN): a select the compiler vectorizes (signbit, an integer
 * test of the bits, stops the vectorization of the contact loops; no argument here is -0). */
static inline double step_up(double x) { return x >= 0 ? 1.0 : 0.0; }

/* |x|, the sign bit cleared: one vector AND in the contact loops (fmu_fabs is a conditional
 * expression, which the compiler does not if-convert there). */
static inline double magnitude(double x) {
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    bits &= 0x7FFFFFFFFFFFFFFFULL;
    memcpy(&x, &bits, sizeof x);
    return x;
}

/* max(x, y) and min(x, y) (y for NaN; of the Coulomb step's constants). */
static inline double larger(double x, double y) { return x > y ? x : y; }
static inline double smaller(double x, double y) { return x < y ? x : y; }

/* The turn coefficients k1 and k2 of the Coulomb step (coulomb_turning) of mobilities a1, a2. */
static double turn_axial(double a1, double a2) { return larger(0.5 * (a2 - a1) / a1, -0.5 * smaller(1, a2 / a1)); }
static double turn_rotary(double a1, double a2) { return smaller(0.5 * (a2 - a1) / a2, 0.5 * smaller(1, a1 / a2)); }

/* max(x, 0) (0 for x <= 0 and NaN): one vector maximum in the contact loops. */
static inline double positive_part(double x) { return x > 0 ? x : 0; }

/* 1/fmu_sqrt(x) for x >= 0 to 3.2e-11 relative (three Newton steps from the bit-level first
 * guess, whose error is at most 3.4 %); 1e150 for x = 0. It is sqrt and a division without
 * either: the C library's sqrt may set errno, and a loop that calls it does not vectorize
 * unless the compiler is told it need not (-fno-math-errno). The wall force it scales is
 * then right to 3e-11, and the energy the contact removes is booked from the velocities it
 * leaves, so the balance is exact whatever that error. */
static inline double inverse_sqrt(double x) {
    const double half = 0.5 * (x + 1e-300); /* the floor keeps 0 finite: 1/fmu_sqrt(1e-300) = 1e150 */
    uint64_t bits;
    double y, floored = x + 1e-300;
    memcpy(&bits, &floored, sizeof bits);
    bits = 0x5FE6EB50C7B537A9ULL - (bits >> 1);
    memcpy(&y, &bits, sizeof y);
    y *= 1.5 - half * y * y;
    y *= 1.5 - half * y * y;
    return y * (1.5 - half * y * y);
}

/* The implicit Coulomb step of a wall contact (eqs. 44-45): its velocity u = (u1, u2) =
 * (v, r_o Omega) after the step's other terms, mobilities a1, a2 > 0 (the change of u1, u2 per
 * unit of wall force: dt over mass, r_o^2 dt over inertia) and the static disk's radius
 * cap = mu F_N. The contact sticks (both factors 0) when the force that stops it,
 * (-u1/a1, -u2/a2), lies in the disk, exactly as the backward Euler inclusion; otherwise it
 * slides under the wall force cap opposite its velocity, du/dt = -cap A u/|u| over the step
 * (A = diag(a1, a2)/dt), by the second-order Taylor step of that flow: with t_i = cap a_i/|u| and
 * c_i = u_i^2/|u|^2, the factors of u1 and u2 are 1 - t1 (1 + k1 t1 c2) and 1 - t2 (1 - k2 t2 c1),
 * k1 = (a2 - a1)/(2 a1), k2 = (a2 - a1)/(2 a2). With a1 = a2 the direction does not turn and this
 * is the trial direction's step, exact; with a1 != a2 (a2/a1 = r_o^2 A/J: 1.16 for the paper's pipe,
 * 1.85 for its collars, between 1 and 2 for any tube) the direction turns within the step, and the
 * trial direction's step (1 - t_i) was first order. It is the explicit midpoint rule's to O(dt^2)
 * without its second square root; the force's magnitude is cap to O((t2 - t1)^2). A sliding contact
 * has t1 < max(1, a1/a2) and t2 < max(1, a2/a1), so the brackets stay above 1/2 with k1 at least
 * -min(1, a2/a1)/2 and k2 at most min(1, a1/a2)/2 (bounds that hold k1, k2 as they are for a2/a1
 * between 1/2 and 2): a component that half the step would stop (t_i >= 2) stops, one that the step
 * would reverse stops instead (near the stop of an anisotropic contact), no component's speed grows
 * and the work is negative. Branch free, so that the loops that call it vectorize (k1, k2 are the
 * loops' constants: turn_axial and turn_rotary of a1, a2, computed with the section's other constants
 * when the grid is built, Mobility). Writes the factors of u1 and u2. */
static inline void coulomb_turning(double cap, double a1, double a2, double k1, double k2, double u1, double u2,
                                   double *f1, double *f2, double *held1, double *held2) {
    const double b1 = cap * a1, b2 = cap * a2, q1 = u1 * u1, q2 = u2 * u2, inverse = inverse_sqrt(q1 + q2);
    const double t1 = b1 * inverse, t2 = b2 * inverse, square = inverse * inverse; /* 1/|u|^2, at most 1e300 */
    const double g1 = 1 - t1 * (1 + k1 * t1 * (q2 * square)), g2 = 1 - t2 * (1 - k2 * t2 * (q1 * square));
    const double excess = (q1 - b1 * b1) * (a2 * a2) + q2 * (a1 * a1); /* > 0: it slides */
    const double slides = step_up(excess);
    *f1 = slides * positive_part(g1);
    *f2 = slides * positive_part(g2);
    *held1 = 1 - slides * step_up(g1);
    *held2 = 1 - slides * step_up(g2);
}

/* The same of one contact whose turn coefficients are not the grid's (the bodies', bodies.c). */
static inline void coulomb(double cap, double a1, double a2, double u1, double u2, double *f1, double *f2,
                           double *held1, double *held2) {
    coulomb_turning(cap, a1, a2, turn_axial(a1, a2), turn_rotary(a1, a2), u1, u2, f1, f2, held1, held2);
}

/* The friction coefficient of a contact sliding at (v, r_o Omega): static at and below v_c
 * (eq. 44); a select of the two (a vector blend in the contact loops), not their weighted sum. */
static inline double sliding_coefficient(double mu_static, double mu_kinetic, double static_speed2, double v,
                                         double rim) {
    return static_speed2 - (v * v + rim * rim) >= 0 ? mu_static : mu_kinetic;
}

/* The same with the grid's law (the bodies' contacts, bodies.c). */
static inline double coefficient(const DsGrid *g, double v, double rim) {
    return sliding_coefficient(g->mu_static, g->mu_kinetic, g->static_speed2, v, rim);
}

/* F_N (N/m) over the pieces of a cut node's cell (cell_pieces) when the shifted force there is wt; 0 at
 * a node whose cell is one piece. */
static double cut_normal(const CutCells *cut, int j, double wt) {
    const int s = cut->of_node[j] - 1;
    double sum = 0;
    int p;
    for (p = s < 0 ? 0 : cut->first[s]; s >= 0 && p < cut->first[s + 1]; p++)
        sum += cut->weight[p] * fmu_fabs(cut->base[p] + wt * cut->curvature[p]);
    return sum;
}

/* The change of w~ (N) over piece p of a cut cell `cell` long (m), by w~' = -(damping + per_normal F_N) with
 * the piece's F_N at w~ = wt (own_place_normal). */
static double piece_change(const CutCells *cut, int p, double wt, double cell, double damping, double per_normal) {
    return -(damping + per_normal * fmu_fabs(cut->base[p] + wt * cut->curvature[p])) * cut->weight[p] * cell;
}

/* mu v/|u| of a contact of section constants k sliding at (v, rim): what a unit of F_N (N/m) gives of w~' (N/m
 * per m), less the damping's (own_place_normal); 0 at rest (v = 0 there, and inverse_sqrt finite). 1/|u| to
 * 3.2e-11 relative, as the Coulomb step's (a correctly rounded square root and a division took some 330 cycles
 * of a step in the paper's well: docs/model.md, "How the FMU solves it"). */
static double friction_per_normal(const Mobility *k, double v, double rim) {
    return sliding_coefficient(k->mu_static, k->mu_kinetic, k->static_speed2, v, rim) * v *
           inverse_sqrt(v * v + rim * rim);
}

/* The axial damping's force per length on the string of section i moving at v (m/s), k A rho v (N/m; kappa =
 * k dt / 2). */
static double axial_damping_load(const DsGrid *g, int i, double v) {
    return 2 * g->kappa[i] / g->dt * g->mass_per_length[i] * v;
}

/* F_N (N/m) over the pieces of cut node j's cell (`cell` long, m; section i) as cut_normal, each piece's at its
 * own w~: wt (the node's) plus the change of w~ from the cell's middle to the piece's, by w~' = -(k A rho v + mu
 * F_N v/|u|) (the axial balance of the sliding string, the inertia left out) at the node's sliding velocity (v,
 * rim), with each piece's F_N at wt (piece_change). The node's w~ is the cell's mean of its ends' (the wall's
 * impulse lumped at the node: the force jumps there by the cell's friction). At wt alone a piece off the cell's
 * middle took w~ there O(dx) off: nothing where the curvature is smooth (the pieces' offsets cancel), but a short
 * strong kink, its change of theta over a piece shorter than the cell, put an O(dx) error into the cell's normal
 * force, with the kink's place in the cell (docs/decisions.md, "A short strong kink inside a cell"). For a cell
 * that survey points cut (cell_is_cut); one of one piece (a node of mixed_contacts) is cut_normal's. */
static double own_place_normal(const DsGrid *g, const CutCells *cut, int j, int i, double wt, double cell, double v,
                               double rim) {
    const int s = cut->of_node[j] - 1, first = cut->first[s], end = cut->first[s + 1];
    const double damping = axial_damping_load(g, i, v), per_normal = friction_per_normal(&g->mobility[i], v, rim);
    double total = 0, below = 0, sum = 0;
    int p;
    for (p = first; p < end; p++) total += piece_change(cut, p, wt, cell, damping, per_normal);
    for (p = first; p < end; p++) {
        const double change = piece_change(cut, p, wt, cell, damping, per_normal);
        const double at = wt + (below + 0.5 * change - 0.5 * total);
        sum += cut->weight[p] * fmu_fabs(cut->base[p] + at * cut->curvature[p]);
        below += change;
    }
    return sum;
}

/* F_N at axial node j (N/m), the mean over its cell, when the shifted force there is wt. */
static inline double contact_force(const DsGrid *g, int j, double wt) {
    return fmu_fabs(g->contact_base[j] + wt * g->curvature[j]) + cut_normal(&g->cut, j, wt);
}

/* F_N at torsional node k (N/m), the mean over its cell, when the shifted force there is wt. */
static inline double t_contact_force(const DsGrid *g, int k, double wt) {
    return fmu_fabs(g->t_contact_base[k] + wt * g->t_curvature[k]) + cut_normal(&g->t_cut, k, wt);
}

/* Section i's Mobility (model.c), once when the grid is built (mobilities_build). */
static Mobility section_mobility(const DsGrid *g, int i) {
    const int torsion = g->torsion;
    Mobility k;
    k.a1 = g->dt / g->mass_per_length[i];
    k.r = torsion ? g->radius[i] : 0;
    k.a2 = torsion ? k.r * k.r * g->dt / g->inertia_per_length[i] : k.a1;
    k.k1 = turn_axial(k.a1, k.a2);
    k.k2 = turn_rotary(k.a1, k.a2);
    k.half_z = 0.5 * g->impedance[i];
    k.half_m = 0.5 * g->mass_per_length[i] * g->dx[i];
    k.half_i = torsion ? 0.5 * g->inertia_per_length[i] * g->t_dx[i] : 0;
    k.mu_static = g->mu_static;
    k.mu_kinetic = g->mu_kinetic;
    k.static_speed2 = g->static_speed2;
    return k;
}

static void mobilities_build(DsGrid *g) {
    int i;
    for (i = 0; i < g->n_sections; i++) g->mobility[i] = section_mobility(g, i);
}

/* The wall impulse on one node's motion: the change of its velocity (m/s or rad/s; its invariants
 * change by as much), the kinetic energy it removes (J, over the node's cell) and the mark of a motion
 * the wall holds still (1, else 0). Returned, not written through pointers, so that the loops that
 * call it keep their arrays' restrict and vectorize. */
typedef struct {
    double change, removed, held;
} Impulse;

/* The factor of a torsional node's last wall change that its P + M is off the model's 2 Omega beyond
 * CFL = 1 in section i (courant_excess, transport.c, of a unit change), which the interpolations and the
 * torsional nodes' own Coulomb steps take off. */
static double wall_change_excess(const DsGrid *g, int i) { return courant_excess(1, 1 / g->t_cfl[i]); }

/* Omega of a torsional node (rad/s) from its trial invariants P, M and its last wall change W, `excess` its
 * section's wall_change_excess: the model's to second order ("The model's velocity where the Courant number is
 * off 1" in docs/decisions.md), the rotation of its Coulomb step's direction and of the axial nodes' (omega_at). */
static inline double model_omega(double P, double M, double W, double excess) { return 0.5 * (P + M - excess * W); }

/* The Coulomb step (coulomb_turning) of a contact of section constants k with normal force `normal` (N/m) sliding at
 * (v, rim), its coefficient by the grid's law (sliding_coefficient): the factors and marks of coulomb_turning. */
static inline void section_coulomb(const Mobility *k, double normal, double v, double rim, double *f1, double *f2,
                                   double *held1, double *held2) {
    coulomb_turning(sliding_coefficient(k->mu_static, k->mu_kinetic, k->static_speed2, v, rim) * normal, k->a1, k->a2,
                    k->k1, k->k2, v, rim, f1, f2, held1, held2);
}

/* The impulse on the axial motion of one node with normal force `normal` (N/m) sliding at (v, rim). */
static inline Impulse axial_impulse(Mobility k, double normal, double v, double rim) {
    double f1, f2, h1, h2, v_new;
    Impulse r;
    section_coulomb(&k, normal, v, rim, &f1, &f2, &h1, &h2);
    v_new = f1 * v;
    r.change = v_new - v;
    r.removed = k.half_m * (v * v - v_new * v_new);
    r.held = h1;
    return r;
}

/* The impulse on the rotation om (rad/s) of one torsional node with normal force `normal` (N/m) sliding at
 * (v, r_o turning): turning is om less the courant_excess of the node's last wall change (model_omega), the
 * model's to second order, from which the Coulomb step's factor takes the change; a held rotation is at rest. */
static inline Impulse rotary_impulse(Mobility k, double normal, double v, double om, double turning) {
    double f1, f2, h1, h2, om_new;
    Impulse r;
    section_coulomb(&k, normal, v, k.r * turning, &f1, &f2, &h1, &h2);
    om_new = f2 * turning + (1 - h2) * (om - turning); /* f2 om where turning = om, to the last bit */
    r.change = om_new - om;
    r.removed = k.half_i * (om * om - om_new * om_new);
    r.held = h2;
    return r;
}

/* The wall impulse on the axial motion of the interior nodes of section i that can touch the
 * wall (paper 7.1; with torsion the coupled law of 7.2 at the sliding velocity (v, r_o Omega),
 * Omega interpolated from the torsional grid into g->omega_at; without it u = v). The
 * coefficient and the normal force come from the node's trial state, after the step's
 * transport and damping (the impulse does not change the force). The kinetic energy removed
 * goes into Fn; `held` marks the axial motions the wall holds still (1), for hold_still; returns
 * a number that is 0 only if it holds none. Inlined with a constant `torsion`: one vectorized
 * loop per case. The nodes of cut cells (contact_base and curvature 0 there) are cut_contacts'. */
static inline int axial_contacts(const DsGrid *g, int i, const int torsion, const double *restrict F,
                                 double *restrict P, double *restrict M, double *restrict Fn, double *restrict held) {
    const double *restrict base = g->contact_base, *restrict curvature = g->curvature;
    const double *restrict omega = g->omega_at;
    const Mobility k = g->mobility[i];
    int holds = 0; /* an OR of the marks: a sum of doubles would be added in order, one lane at a time */
    int j;
    for (j = g->contact_first[i]; j < g->contact_end[i]; j++) {
        const double normal = magnitude(base[j] + k.half_z * (P[j] - M[j]) * curvature[j]);
        const Impulse r = axial_impulse(k, normal, 0.5 * (P[j] + M[j]), torsion ? k.r * omega[j] : 0);
        P[j] += r.change;
        M[j] += r.change;
        Fn[j] = F[j] + r.removed;
        held[j] = r.held;
        holds |= (int)r.held;
    }
    return holds;
}

/* The wall impulse on the rotation of the interior torsional nodes of section i that can touch the
 * wall: the coupled law of 7.2 as in axial_contacts, with v and w~ (the normal force) interpolated
 * linearly from the axial grid's trial state into g->velocity_at and g->force_at
 * (interpolate_between_grids). The kinetic energy removed goes into Ftn, the change of the angular
 * velocity of a sliding node into Wtn (the next step's kinks, transport.c; 0 where the wall holds the
 * rotation), `held` marks the rotations the wall holds still (2); returns a number that is 0 only if it
 * holds none. The nodes that cannot touch the wall are left alone: their impulse is 0, and their Ftn,
 * Wtn and marks, never written, stay 0 in both buffers of the state (Wtn the start's zero, of either
 * sign), so that the torsional feet need not read their kinks (transport.c). */
static inline int rotary_contacts(const DsGrid *g, int i, const double *restrict Ft, const double *restrict Wt,
                                  double *restrict Pt, double *restrict Mt, double *restrict Ftn,
                                  double *restrict Wtn, double *restrict held) {
    const double *restrict base = g->t_contact_base, *restrict curvature = g->t_curvature;
    const double *restrict velocity = g->velocity_at, *restrict force = g->force_at;
    const Mobility k = g->mobility[i];
    const double excess = wall_change_excess(g, i);
    int holds = 0;
    int j;
    for (j = g->t_contact_first[i]; j < g->t_contact_end[i]; j++) {
        const double normal = magnitude(base[j] + force[j] * curvature[j]);
        const Impulse r = rotary_impulse(k, normal, velocity[j], 0.5 * (Pt[j] + Mt[j]),
                                         model_omega(Pt[j], Mt[j], Wt[j], excess));
        Pt[j] += r.change;
        Mt[j] += r.change;
        Ftn[j] = Ft[j] + r.removed;
        Wtn[j] = r.change * (1 - r.held); /* a held rotation is at rest, no half cell off it: no kink */
        held[j] = 2 * r.held;
        holds |= (int)r.held;
    }
    return holds;
}

/* cut_contacts' fields of a lane (CutCells' lane block: CUT_FIELDS arrays of `lanes` doubles, one lane per interior
 * entry, the pad lanes past them zeros). Constants of the grid (cut_lanes_build): the entry's section's mobilities
 * a1, a2, turn coefficients k1, k2, contact radius r_o and half mass (axial: A rho dx/2, torsional: rho J dx_t/2;
 * Mobility), on the torsional grid its wall_change_excess and 1 where own_velocity keeps velocity_at (a node beside
 * an axial end node). Of a step (gathered by cut_contacts): the normal force F_N (N/m), the velocity v (m/s), the
 * axial nodes' Omega of omega_at and half the torsional nodes' wall changes there (rad/s, own_omega), or the
 * torsional nodes' trial invariants Pt, Mt, the rotation their Coulomb step turns from (model_omega, rad/s) and
 * the axial nodes' wall change of v there (m/s, own_velocity); their impulse (Impulse: change, removed, held). */
enum {
    CUT_A1,
    CUT_A2,
    CUT_K1,
    CUT_K2,
    CUT_RADIUS,
    CUT_HALF_MASS,
    CUT_EXCESS,
    CUT_KEEPS_VELOCITY,
    CUT_NORMAL,
    CUT_VELOCITY,
    CUT_OMEGA,
    CUT_OTHER_CHANGE,
    CUT_PT,
    CUT_MT,
    CUT_TURNING,
    CUT_CHANGE,
    CUT_REMOVED,
    CUT_HELD,
    CUT_FIELDS
};

/* The lanes of cut_contacts' vector loops: blocks of this many (the widest vector's doubles, AVX-512). */
#define CUT_LANES 8

/* The Mobility of lane e of a cut list's lane block L (`lanes` lanes a field), with the grid's friction law. */
static inline Mobility lane_mobility(const DsGrid *g, const double *L, int lanes, int e) {
    Mobility k;
    k.a1 = L[CUT_A1 * lanes + e];
    k.a2 = L[CUT_A2 * lanes + e];
    k.k1 = L[CUT_K1 * lanes + e];
    k.k2 = L[CUT_K2 * lanes + e];
    k.r = L[CUT_RADIUS * lanes + e];
    k.half_m = k.half_i = L[CUT_HALF_MASS * lanes + e];
    k.half_z = 0;
    k.mu_static = g->mu_static;
    k.mu_kinetic = g->mu_kinetic;
    k.static_speed2 = g->static_speed2;
    return k;
}

/* The lane blocks of a grid's cut list (CutCells) for cut_contacts: its interior entries (an end's contact is a
 * body's, bodies.c; `first` the grid's first node of each section) and their constants, the entry's section's
 * Mobility (and on the torsional grid, `torsional`, its wall_change_excess and whether own_velocity keeps
 * velocity_at). 1 if out of memory. */
static int cut_lanes_build(const DsGrid *g, const int *first, int torsional, CutCells *cut) {
    int s, e;
    cut->interior = 0;
    cut->interior_entry = (int *)calloc((size_t)cut->count + 1, sizeof(int));
    if (!cut->interior_entry) return 1;
    for (s = 0; s < cut->count; s++) {
        const int j = cut->node[s], i = cut->section[s];
        if (j != first[i] && j != first[i + 1] - 1) cut->interior_entry[cut->interior++] = s;
    }
    cut->lanes = (cut->interior + CUT_LANES - 1) / CUT_LANES * CUT_LANES;
    cut->lane = (double *)calloc((size_t)(CUT_FIELDS * cut->lanes) + 1, sizeof(double));
    if (!cut->lane) return 1;
    for (e = 0; e < cut->interior; e++) {
        const int s_e = cut->interior_entry[e], i = cut->section[s_e], node = cut->node[s_e];
        const Mobility *k = &g->mobility[i];
        double *L = cut->lane;
        L[CUT_A1 * cut->lanes + e] = k->a1;
        L[CUT_A2 * cut->lanes + e] = k->a2;
        L[CUT_K1 * cut->lanes + e] = k->k1;
        L[CUT_K2 * cut->lanes + e] = k->k2;
        L[CUT_RADIUS * cut->lanes + e] = k->r;
        L[CUT_HALF_MASS * cut->lanes + e] = torsional ? k->half_i : k->half_m;
        if (!torsional) continue;
        L[CUT_EXCESS * cut->lanes + e] = wall_change_excess(g, i);
        L[CUT_KEEPS_VELOCITY * cut->lanes + e] =
            g->from_axial[node] == g->first[i] || g->from_axial[node] + 1 == g->first[i + 1] - 1;
    }
    return 0;
}

/* Omega of the sliding direction of an axial node of cut_contacts (rad/s), sliding at v (m/s) with normal force
 * `normal` (N/m), k its section's constants: the model's Omega less half the node's own wall change of Omega in
 * the step. om is omega_at, the model's less half the torsional nodes' wall changes Wt of the last step,
 * interpolated (omega_at_nodes), and `back` half those changes interpolated at the node; the Coulomb step turns
 * the direction from there by the node's own half change, to the model's at the step's middle, only where the
 * two agree. Where a survey point cuts the cells, the axial and the torsional nodes' cells hold the curvature jump
 * in different proportions and their normal forces, so their changes, differ by O(1): the node's own change is
 * taken from its Coulomb step at omega_at (once: the change depends on Omega only through the direction, a
 * relative O(dt) term) and the torsional nodes' is put back. Without this the settled weight on bit converged at
 * about order 1.6, as the survey points fell at other places in their cells (docs/decisions.md, "The sliding
 * direction where the grids' cells differ"). */
static inline double own_omega(const Mobility *k, double normal, double v, double om, double back) {
    double f1, f2, h1, h2;
    section_coulomb(k, normal, v, k->r * om, &f1, &f2, &h1, &h2);
    return om + back - 0.5 * (f2 - 1) * om;
}

/* v of the sliding direction of a torsional node of cut_contacts (m/s), turning at om (rad/s) with normal force
 * `normal` (N/m), k its section's constants: the model's v less half the node's own wall change of v in the
 * step, as own_omega's Omega. v is velocity_at, the axial trial state interpolated, the model's less half the
 * axial nodes' wall changes; where a survey point cuts the cells, the axial nodes' changes differ from the
 * torsional node's own by O(1) (their cells hold the curvature jump in other proportions). `axial` is the axial
 * nodes' changes of this step interpolated (P, M after their impulses less the trial state: cut_contacts takes
 * the axial impulses first; in the settled state the last step's), put back; the node's own is taken from its
 * Coulomb step at velocity_at (once, as own_omega) and taken off. A node beside an axial end node (`keeps`)
 * keeps velocity_at: an end's impulse is the bodies' (bodies.c), after this one. Without this, where the string
 * slides axially about as fast as its rim turns, the settled top_torque fell by 2.5-6.1 per doubling as the
 * survey points fell at other places in their cells (docs/decisions.md, "The sliding direction where the grids'
 * cells differ"). */
static inline double own_velocity(const Mobility *k, double normal, double v, double om, double axial, double keeps) {
    double f1, f2, h1, h2;
    section_coulomb(k, normal, v, k->r * om, &f1, &f2, &h1, &h2);
    return keeps != 0 ? v : v + 0.5 * axial - 0.5 * (f1 - 1) * v;
}

/* The impulses of the lanes of an axial cut list's block L (`lanes` a field; cut_contacts), one lane a node
 * (independent: one vector loop): axial_impulse in the direction of own_omega with torsion (computed without it
 * too, from zeros, and not taken: a select the loop vectorizes), u = v without. */
WIDE_VECTORS static void axial_cut_lanes(const DsGrid *g, double *restrict L, int lanes) {
    const int torsion = g->torsion;
    int e;
    NO_ALIASING
    for (e = 0; e < lanes; e++) {
        const Mobility k = lane_mobility(g, L, lanes, e);
        const double normal = L[CUT_NORMAL * lanes + e], v = L[CUT_VELOCITY * lanes + e];
        const double own = own_omega(&k, normal, v, L[CUT_OMEGA * lanes + e], L[CUT_OTHER_CHANGE * lanes + e]);
        const Impulse r = axial_impulse(k, normal, v, torsion ? k.r * own : 0);
        L[CUT_CHANGE * lanes + e] = r.change;
        L[CUT_REMOVED * lanes + e] = r.removed;
        L[CUT_HELD * lanes + e] = r.held;
    }
}

/* The impulses of the lanes of a torsional cut list's block L (`lanes` a field; cut_contacts), one lane a node
 * (independent: one vector loop): rotary_impulse turning from the model's rotation (model_omega) in the direction
 * of own_velocity. */
WIDE_VECTORS static void rotary_cut_lanes(const DsGrid *g, double *restrict L, int lanes) {
    int e;
    NO_ALIASING
    for (e = 0; e < lanes; e++) {
        const Mobility k = lane_mobility(g, L, lanes, e);
        const double normal = L[CUT_NORMAL * lanes + e], P = L[CUT_PT * lanes + e], M = L[CUT_MT * lanes + e];
        const double turning = L[CUT_TURNING * lanes + e];
        const double v = own_velocity(&k, normal, L[CUT_VELOCITY * lanes + e], turning,
                                      L[CUT_OTHER_CHANGE * lanes + e], L[CUT_KEEPS_VELOCITY * lanes + e]);
        const Impulse r = rotary_impulse(k, normal, v, 0.5 * (P + M), turning);
        L[CUT_CHANGE * lanes + e] = r.change;
        L[CUT_REMOVED * lanes + e] = r.removed;
        L[CUT_HELD * lanes + e] = r.held;
    }
}

/* The wall impulse of the interior nodes whose cells the survey points cut, and of the nodes beside a cut
 * cell of the other grid, which axial_contacts and rotary_contacts left alone: the same law with the normal
 * force over the pieces of the cell (own_place_normal), and the direction of the node's own wall change
 * (own_omega on the axial nodes, own_velocity on the torsional ones, after the axial impulses). Each grid's nodes are
 * gathered into the lanes of its cut list (cut_lanes_build), their impulses taken lane by lane in vectors
 * (axial_cut_lanes, rotary_cut_lanes: each node's the same operations as alone) and written back. Adds to
 * holds[i] where it holds a node of section i. */
static void cut_contacts(const DsGrid *g, const DsState *old, DsState *new, int holds[DS_MAX_SECTIONS]) {
    const CutCells *cut = &g->cut, *t_cut = &g->t_cut;
    const int n = cut->lanes, nt = t_cut->lanes;
    double *L = cut->lane, *T = t_cut->lane;
    int e;
    for (e = 0; e < cut->interior; e++) {
        const int s = cut->interior_entry[e], j = cut->node[s], i = cut->section[s];
        const double v = 0.5 * (new->P[j] + new->M[j]), wt = g->mobility[i].half_z * (new->P[j] - new->M[j]);
        L[CUT_NORMAL * n + e] = cell_is_cut(cut, j) ? own_place_normal(g, cut, j, i, wt, g->dx[i], v,
                                                                       g->torsion ? g->radius[i] * g->omega_at[j] : 0)
                                                    : cut_normal(cut, j, wt);
        L[CUT_VELOCITY * n + e] = v;
        if (!g->torsion) continue;
        const int t = g->from_torsional[j];
        const double w = g->from_torsional_weight[j];
        L[CUT_OMEGA * n + e] = g->omega_at[j];
        L[CUT_OTHER_CHANGE * n + e] = 0.5 * ((1 - w) * old->Wt[t] + w * old->Wt[t + 1]);
    }
    if (cut->interior) axial_cut_lanes(g, L, n);
    for (e = 0; e < cut->interior; e++) {
        const int s = cut->interior_entry[e], j = cut->node[s];
        new->P[j] += L[CUT_CHANGE * n + e];
        new->M[j] += L[CUT_CHANGE * n + e];
        new->F[j] = old->F[j] + L[CUT_REMOVED * n + e];
        g->held[j] = L[CUT_HELD * n + e];
        holds[cut->section[s]] += g->held[j] != 0;
    }
    if (!g->torsion || !t_cut->interior) return;
    for (e = 0; e < t_cut->interior; e++) {
        const int s = t_cut->interior_entry[e], j = t_cut->node[s], i = t_cut->section[s];
        const double v = g->velocity_at[j], wt = g->force_at[j];
        const double turning = model_omega(new->Pt[j], new->Mt[j], old->Wt[j], T[CUT_EXCESS * nt + e]);
        T[CUT_NORMAL * nt + e] = cell_is_cut(t_cut, j)
                                     ? own_place_normal(g, t_cut, j, i, wt, g->t_dx[i], v, g->radius[i] * turning)
                                     : cut_normal(t_cut, j, wt);
        T[CUT_VELOCITY * nt + e] = v;
        T[CUT_OTHER_CHANGE * nt + e] = 0.5 * (at_torsional(g, new->P, j) + at_torsional(g, new->M, j)) - v;
        T[CUT_PT * nt + e] = new->Pt[j];
        T[CUT_MT * nt + e] = new->Mt[j];
        T[CUT_TURNING * nt + e] = turning;
    }
    rotary_cut_lanes(g, T, nt);
    for (e = 0; e < t_cut->interior; e++) {
        const int s = t_cut->interior_entry[e], j = t_cut->node[s];
        const double change = T[CUT_CHANGE * nt + e], held = T[CUT_HELD * nt + e];
        new->Pt[j] += change;
        new->Mt[j] += change;
        new->Ft[j] = old->Ft[j] + T[CUT_REMOVED * nt + e];
        new->Wt[j] += change * (1 - held); /* rotary_contacts' there: none (no normal force of its own) */
        g->t_held[j] = 2 * held;
        holds[t_cut->section[s]] += g->t_held[j] != 0;
    }
}

/* The linear interpolation between the nodes around a value, a to b at weight w in [0, 1] (see
 * DsGrid); the same expression on numbers and on vectors of lanes (WINDOWS). */
#define LINEAR(w, a, b) ((1 - (w)) * (a) + (w) * (b))

/* v and w~ of the axial trial state P, M interpolated linearly at the torsional nodes k0 <= k < k1 of
 * section i, node by node, into g->velocity_at and g->force_at. */
WIDE_VECTORS static void axial_at_nodes(const DsGrid *g, int i, int k0, int k1, const double *restrict P,
                                        const double *restrict M) {
    const int *restrict from = g->from_axial;
    const double *restrict weight = g->from_axial_weight;
    double *restrict velocity = g->velocity_at, *restrict force = g->force_at;
    const double half_z = 0.5 * g->impedance[i];
    int k;
    for (k = k0; k < k1; k++) {
        const int j = from[k];
        const double w = weight[k], Pk = LINEAR(w, P[j], P[j + 1]), Mk = LINEAR(w, M[j], M[j + 1]);
        velocity[k] = 0.5 * (Pk + Mk);
        force[k] = half_z * (Pk - Mk);
    }
}

/* Omega of the torsional trial state Pt, Mt interpolated linearly at the axial nodes j0 <= j < j1 of
 * section i, node by node, into g->omega_at: the model's, less the courant_excess (transport.c) of the last
 * step's wall changes Wt at the section's torsional Courant number. */
WIDE_VECTORS static void omega_at_nodes(const DsGrid *g, int i, int j0, int j1, const double *restrict Pt,
                                        const double *restrict Mt, const double *restrict Wt) {
    const int *restrict from = g->from_torsional;
    const double *restrict weight = g->from_torsional_weight;
    const double excess = wall_change_excess(g, i);
    double *restrict omega = g->omega_at;
    int j;
    for (j = j0; j < j1; j++) {
        const int k = from[j];
        omega[j] = LINEAR(weight[j], model_omega(Pt[k], Mt[k], Wt[k], excess),
                          model_omega(Pt[k + 1], Mt[k + 1], Wt[k + 1], excess));
    }
}

#if WINDOWS
typedef double Lanes __attribute__((vector_size(WINDOW_LANES * sizeof(double))));
typedef long long LaneIndex __attribute__((vector_size(WINDOW_LANES * sizeof(long long))));

/* The lanes of f from index `at` on, and stored there. */
#define LOAD_LANES(lanes, f, at) memcpy(&(lanes), (f) + (at), sizeof(lanes))
#define STORE_LANES(f, at, lanes) memcpy((f) + (at), &(lanes), sizeof(lanes))

/* The first node of the first block of a section (its first node `first`) that holds a node of
 * k0 <= k < k1; k1 if none. */
static int first_window(int first, int k0, int k1) {
    return k0 < k1 ? first + (k0 - first) / WINDOW_LANES * WINDOW_LANES : k1;
}

/* axial_at_nodes at k0 <= k < k1 by windows over the blocks of section i that hold them (see DsGrid);
 * returns the first node it left for axial_at_nodes. */
WINDOW_CODE static int axial_at_windows(const DsGrid *g, int i, int k0, int k1, const double *restrict P,
                                        const double *restrict M) {
    const double half_z = 0.5 * g->impedance[i];
    int k;
    for (k = first_window(g->t_first[i], k0, k1); k < k1 && k + WINDOW_LANES <= g->t_first[i + 1];
         k += WINDOW_LANES) {
        const int at = g->from_axial_window[k];
        Lanes P0, P1, M0, M1, w, Pk, Mk, velocity, force;
        LaneIndex left;
        LOAD_LANES(P0, P, at);
        LOAD_LANES(P1, P, at + WINDOW_LANES);
        LOAD_LANES(M0, M, at);
        LOAD_LANES(M1, M, at + WINDOW_LANES);
        LOAD_LANES(left, g->from_axial_lane, k);
        LOAD_LANES(w, g->from_axial_weight, k);
        Pk = LINEAR(w, __builtin_shuffle(P0, P1, left), __builtin_shuffle(P0, P1, left + 1));
        Mk = LINEAR(w, __builtin_shuffle(M0, M1, left), __builtin_shuffle(M0, M1, left + 1));
        velocity = 0.5 * (Pk + Mk);
        force = half_z * (Pk - Mk);
        STORE_LANES(g->velocity_at, k, velocity);
        STORE_LANES(g->force_at, k, force);
    }
    return k < k1 ? k : k1;
}

/* omega_at_nodes at j0 <= j < j1 by windows over the blocks of section i that hold them (see DsGrid);
 * returns the first node it left. */
WINDOW_CODE static int omega_at_windows(const DsGrid *g, int i, int j0, int j1, const double *restrict Pt,
                                        const double *restrict Mt, const double *restrict Wt) {
    const double excess = wall_change_excess(g, i);
    int j;
    for (j = first_window(g->first[i], j0, j1); j < j1 && j + WINDOW_LANES <= g->first[i + 1]; j += WINDOW_LANES) {
        const int at = g->from_torsional_window[j];
        Lanes P0, P1, M0, M1, W0, W1, S0, S1, w, omega;
        LaneIndex left;
        LOAD_LANES(P0, Pt, at);
        LOAD_LANES(P1, Pt, at + WINDOW_LANES);
        LOAD_LANES(M0, Mt, at);
        LOAD_LANES(M1, Mt, at + WINDOW_LANES);
        LOAD_LANES(W0, Wt, at);
        LOAD_LANES(W1, Wt, at + WINDOW_LANES);
        LOAD_LANES(left, g->from_torsional_lane, j);
        LOAD_LANES(w, g->from_torsional_weight, j);
        S0 = P0 + M0 - excess * W0;
        S1 = P1 + M1 - excess * W1;
        omega = 0.5 * LINEAR(w, __builtin_shuffle(S0, S1, left), __builtin_shuffle(S0, S1, left + 1));
        STORE_LANES(g->omega_at, j, omega);
    }
    return j < j1 ? j : j1;
}
#endif

/* w~ of the string at x = L (N) from the bit node's w~ `wt` and the wall force on its half cell `wall` (N;
 * S_BIT_WALL_FORCE, bit_force's): the bit node lumps its axial half cell's wall force, so its w~ is the string's
 * above that half cell, at L - dx/2, and the string's at L that less the half cell's (docs/decisions.md, "The bit's
 * outputs at x = L"). */
static inline double string_force_at_bit(double wt, double wall) { return wt - wall; }

/* force_at at the torsional nodes that read w~ from the bit's axial cell (between the last section's last two
 * axial nodes), the interpolation's end at the bit moved from the bit node's w~ to the string's at x = L
 * (string_force_at_bit, `wall` the last step's wall force on the half cell): w~ is linear along the cell between
 * the string's at the two nodes, and the bit node's is half a cell's wall force off it. That left the normal force
 * of a short strong kink there O(dx) off, a first-order term of the settled top_torque (docs/decisions.md, "A
 * short strong kink inside a cell"). */
static void force_at_bits_cell(const DsGrid *g, double wall) {
    const int s = g->n_sections - 1, cell = g->n_nodes - 2;
    const double end_change = string_force_at_bit(0, wall); /* the string's at L less the bit node's */
    int k;
    for (k = g->t_contact_end[s] - 1; k >= g->t_contact_first[s] && g->from_axial[k] == cell; k--)
        g->force_at[k] += g->from_axial_weight[k] * end_change;
}

/* v and w~ of the axial trial state at the torsional nodes that can touch the wall, Omega of the
 * torsional trial state at the axial nodes that can (the sliding velocities and normal forces of their
 * contacts; Wt the torsional nodes' wall changes in the last step, omega_at_nodes; force_at_bits_cell with
 * the bit's half cell's wall force of the last step `wall`, N): by windows where g->windowed, node by node
 * elsewhere. */
static void interpolate_between_grids(const DsGrid *g, const DsState *trial, const double *Wt, double wall) {
    int i;
    for (i = 0; i < g->n_sections; i++) {
        const int k1 = g->t_contact_end[i], j1 = g->contact_end[i];
        int k = g->t_contact_first[i], j = g->contact_first[i];
#if WINDOWS
        if (g->windowed) {
            k = axial_at_windows(g, i, k, k1, trial->P, trial->M);
            j = omega_at_windows(g, i, j, j1, trial->Pt, trial->Mt, Wt);
        }
#endif
        axial_at_nodes(g, i, k, k1, trial->P, trial->M);
        omega_at_nodes(g, i, j, j1, trial->Pt, trial->Mt, Wt);
    }
    force_at_bits_cell(g, wall);
}

/* The constants of one section's held nodes of one kind of wave: its cfl, kap, Z, stiffness (A E or G J),
 * cell dx and the damping's energy factor kap m dx / 4 (interior_node's `energy`). */
typedef struct {
    double lam, kap, Z, stiffness, dx, energy;
} HoldConstants;

/* What the trapezoidal damping takes from a node's two characteristics in a step when the node is at rest:
 * trapezoid_damping (transport.c) with v = 0, from the feet's invariants Pa, Mb and velocities va, vb (J). */
static inline double damping_at_rest(HoldConstants c, double Pa, double va, double Mb, double vb) {
    return trapezoid_damping(c.energy, va, Pa, Pa - c.kap * va, vb, Mb, Mb - c.kap * vb);
}

/* A motion the wall holds still keeps its force: w_t = -A E v_x with v = 0 at the node,
 * w_new = w_old + Z (1 - kap) (v_a - v_b) / 2 from the velocities at the feet of its
 * characteristics (the same for tau). The transport alone averages the forces of the
 * neighbours instead, a diffusion that would let a held load creep through a stuck zone.
 * For the nodes first <= j < end of one kind of wave, those marked held (held[j] != 0): their
 * invariants P, M (old Po, Mo) set to the kept force, the strain energy this removes added to F.
 * The damping of a held node is the one of its velocity, 0 (damping_at_rest), not of the trial velocity
 * the transport gave it (which the wall's impulse then took back): D keeps the old D plus that, and the
 * rest of what the transport booked in D goes to F with the hold's own booking (so D + F, and the
 * energy balance, are the same; a string at rest dissipates nothing by its damping). Every node is
 * computed and the held ones selected, so that the loop vectorizes. */
WIDE_VECTORS static void hold_force(int first, int end, const double *restrict held, const double *restrict Po,
                                    const double *restrict Mo, const double *restrict Do, HoldConstants c,
                                    double *restrict P, double *restrict M, double *restrict D,
                                    double *restrict F) {
    int j;
    NO_ALIASING
    for (j = first; j < end; j++) {
        const double Pa = foot(c.lam, Po[j], Po[j - 1]), Mb = foot(c.lam, Mo[j], Mo[j + 1]);
        const double va = 0.5 * (Pa + foot(c.lam, Mo[j], Mo[j - 1]));
        const double vb = 0.5 * (foot(c.lam, Po[j], Po[j + 1]) + Mb);
        const double p = P[j], m = M[j], d = D[j], f = F[j]; /* loaded whatever the select: no branch */
        const double w = 0.5 * c.Z * (p - m), kept = 0.5 * c.Z * (Po[j] - Mo[j]) + 0.5 * c.Z * (1 - c.kap) * (va - vb);
        const double removed = 0.5 * c.dx / c.stiffness * (w * w - kept * kept);
        const double at_rest = Do[j] + damping_at_rest(c, Pa, va, Mb, vb);
        const int holds = held[j] != 0;
        P[j] = holds ? kept / c.Z : p;
        M[j] = holds ? -kept / c.Z : m;
        D[j] = holds ? at_rest : d;
        F[j] = holds ? f + removed + (d - at_rest) : f;
    }
}

/* The held motions of the interior nodes (marked by axial_contacts on the axial grid and by
 * rotary_contacts on the torsional grid, at the nodes that can touch the wall only) keep their forces and
 * torques; holds[i] is 0 where section i holds none. */
static void hold_still(const DsGrid *g, const DsState *old, DsState *new, const int holds[DS_MAX_SECTIONS]) {
    int i;
    for (i = 0; i < g->n_sections; i++) {
        if (!holds[i]) continue;
        const HoldConstants axial = {g->cfl[i], g->kappa[i], g->impedance[i], g->axial_stiffness[i], g->dx[i],
                                     axial_damping_energy(g, i)};
        hold_force(g->contact_first[i], g->contact_end[i], g->held, old->P, old->M, old->D, axial, new->P, new->M,
                   new->D, new->F);
        if (g->torsion) {
            const HoldConstants rotary = {g->t_cfl[i], g->t_kappa[i], g->t_impedance[i],
                                          g->torsional_stiffness[i], g->t_dx[i], torsional_damping_energy(g, i)};
            hold_force(g->t_contact_first[i], g->t_contact_end[i], g->t_held, old->Pt, old->Mt, old->Dt, rotary,
                       new->Pt, new->Mt, new->Dt, new->Ft);
        }
    }
}

/* The wall impulse on the interior nodes of every section, from the trial state of both grids
 * (each interpolated at the other's nodes first); writes which sections hold a node. */
WIDE_VECTORS static void interior_friction(const DsGrid *g, const DsState *old, DsState *new,
                                           int holds[DS_MAX_SECTIONS]) {
    int i;
    if (g->torsion) interpolate_between_grids(g, new, old->Wt, old->S[S_BIT_WALL_FORCE]);
    for (i = 0; i < g->n_sections; i++) {
        if (g->torsion) {
            holds[i] = rotary_contacts(g, i, old->Ft, old->Wt, new->Pt, new->Mt, new->Ft, new->Wt, g->t_held);
            holds[i] += axial_contacts(g, i, 1, old->F, new->P, new->M, new->F, g->held);
        } else {
            holds[i] = axial_contacts(g, i, 0, old->F, new->P, new->M, new->F, g->held);
        }
    }
    cut_contacts(g, old, new, holds);
}
