/* The initial state (part of model.c's translation unit; docs/model.md, "Steady state and
 * start" and "The bit (7.2)"): the steady state of the inputs at initialization (uniform
 * velocity, and with torsion uniform angular velocity at the top drive's setpoint; the force
 * and torque profiles marched along the survey with the side friction, the steady velocity
 * the root of the BHA's balance), or rest (start_at_rest). */

/* The axial model's steady state without friction: v = v_s, w~(x) = w0 - v_s D(x), with the bit
 * balance (7): 0 = -w_f - (a zeta eps/omega) v_s + w0 - v_s D(L) + W_g(L) + W_bha, solved for v_s
 * (the force top: w0 = top_force) or for w0 (the velocity top: v_s = top_velocity_setpoint). At
 * rest the velocity top's string hangs with the weight on bit w_f. */
static void initial_state(const DsGrid *g, const DsInputs *in, int at_rest, double *P, double *M) {
    double vs = 0, damping_above = 0, w0 = g->velocity_top ? g->friction_weight - g->gravity_at_bit : in->top_force;
    int i, j;
    if (!at_rest && g->velocity_top) {
        vs = in->top_velocity;
        w0 = g->friction_weight + (cutting_coefficient(g, in) + g->damping_load) * vs - g->gravity_at_bit;
    } else if (!at_rest) {
        vs = (in->top_force + g->gravity_at_bit - g->friction_weight) / (cutting_coefficient(g, in) + g->damping_load);
    }
    for (i = 0; i < g->n_sections; i++) {
        int a = g->first[i], e = g->first[i + 1] - 1;
        double drag = g->mass_per_length[i] * 2 * g->kappa[i] / g->dt; /* A rho k, N s/m^2 */
        double Z = g->impedance[i];
        for (j = a; j <= e; j++) {
            double x_in = (j == e) ? (e - a) * g->dx[i] : (j - a) * g->dx[i];
            double w = w0 - vs * (damping_above + drag * x_in);
            P[j] = vs + w / Z;
            M[j] = vs - w / Z;
        }
        damping_above += drag * (e - a) * g->dx[i];
    }
}

/* Steady sliding at axial velocity v and angular velocity omega (uniform): the wall force
 * of a contact with normal force `normal` and radius r, axial (N or N/m, downward positive)
 * and torque (N m, resisting positive). */
static double sliding_force(const DsGrid *g, double normal, double r, double v, double omega, double *torque) {
    double rim = r * omega, speed = fmu_sqrt(v * v + rim * rim), mu = coefficient(g, v, rim);
    if (!(speed > 0) || !g->friction) {
        if (torque) *torque = 0;
        return 0;
    }
    if (torque) *torque = mu * normal * r * rim / speed;
    return -mu * normal * v / speed;
}

/* The per-length axial wall force that node j carries as an end of section i's trapezoid in
 * steady sliding at (v, omega), with w~ = wt at the node: a junction's lumped force (its two half
 * cells, each at its section's radius) shared by mass between them; the bit node's goes to the BHA. */
static double steady_node_force(const DsGrid *g, int i, int j, double wt, double v, double omega) {
    int junction = (j == g->first[i + 1] - 1 && i + 1 < g->n_sections) || (j == g->first[i] && i > 0);
    if (!g->friction || j == g->n_nodes - 1) return 0;
    if (!junction) return sliding_force(g, contact_force(g, j, wt), g->torsion ? g->radius[i] : 1, v, omega, NULL);
    {
        int s = j == g->first[i] ? i - 1 : i, e = g->first[s + 1] - 1;
        double hs = 0.5 * g->dx[s], ht = 0.5 * g->dx[s + 1];
        double mass = g->mass_per_length[s] * hs + g->mass_per_length[s + 1] * ht;
        double ra = g->torsion ? g->radius[s] : 1, rb = g->torsion ? g->radius[s + 1] : 1;
        double force = sliding_force(g, contact_force(g, e, wt) * hs, ra, v, omega, NULL) +
                       sliding_force(g, contact_force(g, e + 1, wt) * ht, rb, v, omega, NULL);
        return force * g->mass_per_length[i] / mass;
    }
}

/* w~ at every node (into wt) in steady sliding at (v, omega), from w~(0) = w0 down by the
 * trapezoidal rule over each cell (the friction at the far node by fixed-point iteration:
 * it depends on w there through F_N); returns w~ at the bit. */
static double march_force(const DsGrid *g, const DsInputs *in, double v, double omega, double *wt) {
    int i, j;
    wt[0] = in->top_force;
    for (i = 0; i < g->n_sections; i++) {
        const int a = g->first[i], e = g->first[i + 1] - 1;
        const double dx = g->dx[i], drag = g->mass_per_length[i] * 2 * g->kappa[i] / g->dt * v * dx;
        if (i > 0) wt[a] = wt[a - 1]; /* continuous at the junction */
        for (j = a; j < e; j++) {
            double f0 = steady_node_force(g, i, j, wt[j], v, omega), next = wt[j] - drag + dx * f0, prev;
            int k;
            for (k = 0; k < 50; k++) {
                prev = next;
                next = wt[j] - drag + 0.5 * dx * (f0 + steady_node_force(g, i, j + 1, prev, v, omega));
                if (fmu_fabs(next - prev) <= 1e-13 * (fmu_fabs(next) + 1)) break;
            }
            wt[j + 1] = next;
        }
    }
    return wt[g->n_nodes - 1];
}

/* The axial wall force of the bit node's half cell in steady sliding (downward positive). */
static double half_cell_wall_force(const DsGrid *g, double wt_bit, double v, double omega) {
    const int s = g->n_sections - 1, j = g->n_nodes - 1;
    double fn = g->friction ? contact_force(g, j, wt_bit) * 0.5 * g->dx[s] : 0;
    return sliding_force(g, fn, g->torsion ? g->radius[s] : 1, v, omega, NULL);
}

/* The BHA's own wall contact in steady sliding (bha_wall_contact): its axial force (returned,
 * downward positive, N) and its torque (*torque, N m; NULL: not wanted). */
static double bha_wall_force(const DsGrid *g, double v, double omega, double *torque) {
    const int s = g->n_sections - 1;
    return sliding_force(g, g->bha_normal, g->torsion ? g->radius[s] : 1, v, omega, torque);
}

/* The axial wall force which the BHA carries in steady sliding: its half cell's and its own
 * contact's (downward positive). */
static double bit_wall_force(const DsGrid *g, double wt_bit, double v, double omega) {
    return half_cell_wall_force(g, wt_bit, v, omega) + bha_wall_force(g, v, omega, NULL);
}

/* The weight on bit of the bit law at velocity v (> 0) and bit speed omega (torsion) or bit_omega. */
static double law_weight(const DsGrid *g, const DsInputs *in, double v, double omega) {
    double speed = g->torsion ? omega : in->bit_omega;
    return g->friction_weight + g->cutting_factor * in->intrinsic_energy * v / speed;
}

/* The BHA's balance (7) in steady sliding at v: string force + weight + wall - weight on bit. */
static double bit_residual(const DsGrid *g, const DsInputs *in, double v, double omega, double *wt) {
    double wtb = march_force(g, in, v, omega, wt);
    return wtb + g->gravity_at_bit + bit_wall_force(g, wtb, v, omega) - law_weight(g, in, v, omega);
}

/* The steady velocity with friction or torsion: the root of bit_residual, between 0 and the
 * velocity without friction (the wall only opposes the motion), by bisection (the residual
 * decreases with v but for the drop of the coefficient at v_c, which bisection crosses). With
 * no root above 0 the bit does not drill: 0 (torsion: it rests on bottom, or hangs off it). */
static double steady_velocity(const DsGrid *g, const DsInputs *in, double omega, double *wt) {
    double speed = g->torsion ? omega : in->bit_omega, lo = 0, hi;
    int k;
    if (g->torsion && !(omega > 0)) return 0; /* a bit that does not turn does not cut */
    hi = (in->top_force + g->gravity_at_bit - g->friction_weight) /
         (g->cutting_factor * in->intrinsic_energy / speed + g->damping_load);
    if (!g->friction) return hi > 0 ? hi : (g->torsion ? 0 : hi);
    if (!(hi > 0) || !(bit_residual(g, in, hi * 1e-12, omega, wt) > 0)) return 0;
    for (k = 0; k < 200 && hi - lo > 1e-15 * hi; k++) {
        double mid = 0.5 * (lo + hi);
        if (bit_residual(g, in, mid, omega, wt) > 0) lo = mid;
        else hi = mid;
    }
    return 0.5 * (lo + hi);
}

/* F_N at torsional node k (N/m) when the shifted force at the axial nodes is wt (interpolated). */
static double torsional_contact_force(const DsGrid *g, int k, const double *wt) {
    return t_contact_force(g, k, at_torsional(g, wt, k));
}

/* The per-length wall torque that torsional node k of section i carries as an end of its cell's
 * trapezoid in steady sliding at (v, omega), with w~ = wt at the axial nodes: a junction's lumped
 * torque shared by inertia between its two half cells (as junction_half lumps it); the top
 * node's goes to the top drive and the bit node's to the BHA. */
static double steady_node_torque(const DsGrid *g, int i, int k, const double *wt, double v, double omega) {
    int junction = (k == g->t_first[i + 1] - 1 && i + 1 < g->n_sections) || (k == g->t_first[i] && i > 0);
    double moment;
    if (!g->friction || k == 0 || k == g->t_n_nodes - 1) return 0;
    if (!junction) {
        sliding_force(g, torsional_contact_force(g, k, wt), g->radius[i], v, omega, &moment);
        return moment;
    }
    {
        int s = k == g->t_first[i] ? i - 1 : i, e = g->t_first[s + 1] - 1;
        double hs = 0.5 * g->t_dx[s], ht = 0.5 * g->t_dx[s + 1], above, below;
        double inertia = g->inertia_per_length[s] * hs + g->inertia_per_length[s + 1] * ht;
        sliding_force(g, torsional_contact_force(g, e, wt) * hs, g->radius[s], v, omega, &above);
        sliding_force(g, torsional_contact_force(g, e + 1, wt) * ht, g->radius[s + 1], v, omega, &below);
        return (above + below) * g->inertia_per_length[i] / inertia;
    }
}

/* The wall torque of the half cell of the torsional end node k (0 or the bit) of section i in
 * steady sliding, N m. */
static double end_wall_torque(const DsGrid *g, int i, int k, const double *wt, double v, double omega) {
    double torque, fn = g->friction ? torsional_contact_force(g, k, wt) * 0.5 * g->t_dx[i] : 0;
    sliding_force(g, fn, g->radius[i], v, omega, &torque);
    return torque;
}

/* tau at every torsional node (into tau) in steady sliding at (v, omega), from the bit up by the
 * trapezoidal rule, starting from the torque the BHA passes on: torque on bit plus the wall
 * torque of its half cell and of its own contact; wt the axial nodes' w~. Returns the top
 * drive's own wall torque (its half cell). */
static double march_torque(const DsGrid *g, const double *wt, double v, double omega, double torque_on_bit,
                           double *tau) {
    const int last = g->t_n_nodes - 1;
    int i, j;
    double bha;
    bha_wall_force(g, v, omega, &bha);
    tau[last] = torque_on_bit + end_wall_torque(g, g->n_sections - 1, last, wt, v, omega) + bha;
    for (i = g->n_sections - 1; i >= 0; i--) {
        const int a = g->t_first[i], e = g->t_first[i + 1] - 1;
        const double dx = g->t_dx[i], drag = g->inertia_per_length[i] * 2 * g->t_kappa[i] / g->dt * omega * dx;
        if (i + 1 < g->n_sections) tau[e] = tau[e + 1];
        for (j = e; j > a; j--)
            tau[j - 1] = tau[j] + drag + 0.5 * dx * (steady_node_torque(g, i, j, wt, v, omega) +
                                                     steady_node_torque(g, i, j - 1, wt, v, omega));
    }
    return end_wall_torque(g, 0, 0, wt, v, omega);
}

/* The weight on bit of a steady motion at v: the bit law's while it drills (v > 0, turning with
 * torsion), none while it rises (v < 0, off bottom with torsion), w_f at rest. */
static double steady_weight(const DsGrid *g, const DsInputs *in, double v, double omega) {
    if (!g->torsion || (v > 0 && omega > 0)) return law_weight(g, in, v, omega);
    return v < 0 ? 0 : g->friction_weight;
}

/* The BHA's balance in steady sliding at (v, omega) with w~(0) = in->top_force: w~(L) + W_g(L) +
 * W_bha + wall - W (the force profile into wt). */
static double top_residual(const DsGrid *g, const DsInputs *in, double v, double omega, double weight, double *wt) {
    double wtb = march_force(g, in, v, omega, wt);
    return wtb + g->gravity_at_bit + bit_wall_force(g, wtb, v, omega) - weight;
}

/* The velocity top's steady hook force: w0 = w~(0) for which the BHA balances at the imposed v
 * (and omega) with the weight on bit W of steady_weight, by the secant method from the value
 * without friction, w0 = W - W_g(L) - W_bha + v D(L) (w~(L) grows with w0 at a slope near 1).
 * Leaves it in in->top_force. */
static void velocity_top_force(const DsGrid *g, DsInputs *in, double v, double omega, double *wt) {
    const double weight = steady_weight(g, in, v, omega);
    double w0 = weight - g->gravity_at_bit + v * g->damping_load, w1, r0, r1, next;
    int k;
    in->top_force = w0;
    if (!g->friction) return;
    r0 = top_residual(g, in, v, omega, weight, wt);
    w1 = w0 - r0;
    for (k = 0; k < 100; k++) {
        in->top_force = w1;
        r1 = top_residual(g, in, v, omega, weight, wt);
        if (fmu_fabs(r1) <= 1e-13 * (fmu_fabs(w1) + fmu_fabs(weight)) || r1 == r0) break;
        next = w1 - r1 * (w1 - w0) / (r1 - r0);
        w0 = w1;
        r0 = r1;
        w1 = next;
    }
    in->top_force = w1;
}

/* The regenerative law's history in the steady state: the bit's depth z = (v/omega) phi at the
 * forward angles phi <= 0 (its position 0 at angle 0) while it drills, a flat bottom otherwise. */
static void initial_history(const DsGrid *g, double v, double omega, double *S, double *H) {
    double slope = (v > 0 && omega > 0) ? v / omega : 0;
    int k;
    for (k = 0; k < HISTORY_RING; k++) H[history_slot(-k)] = -k * g->sample_angle * slope;
    S[S_BIT_ANGLE] = S[S_HISTORY_LAST] = 0;
}

/* The start's shift of the velocity at node j of section i, on the grid whose sections start at
 * first[] (waves: its constants), when a step's wall impulse changes it by `change` (m/s or rad/s):
 * half a cell's (half_cell_change; at a junction half the arriving invariants' share, junction_share).
 * The steady state plus these shifts is the grid's own steady state, to second order, which the
 * outputs' view (view_ends) reads as the steady state itself. */
static double start_shift(const Waves *waves, const int *first, int n_sections, int i, int j, double change) {
    if (j == first[i + 1] - 1 && i + 1 < n_sections) return 0.5 * junction_share(waves, i, change);
    if (j == first[i] && i > 0) return 0.5 * junction_share(waves, i - 1, change);
    return half_cell_change(change, waves->cfl[i]);
}

/* The top node's force at the start less `force` (N), the share of its half cell's wall force that the
 * string at x = 0 passes on to the hook (view_ends adds it back: hook_wall_force). */
static void start_hook_share(const DsGrid *g, const DsState *st, double force) {
    st->P[0] -= force / g->impedance[0];
    st->M[0] += force / g->impedance[0];
}

/* The top node's start in steady sliding, `change` (m/s) the wall's change of its half cell's velocity in a
 * step were it alone. The rigid velocity top keeps the imposed speed, and the wall force on the half cell,
 * resisting, -change (rho A dx/2)/dt, is the hook's (body_impulse's held force, into st->S). On the drawworks
 * line the hook block (m_d) moves with the half cell: their body's change is change m_h / (m_h + m_d)
 * (m_h = rho A dx/2), half of a cell's of it in the node's velocity (start_shift) and the block's share of
 * the wall force, -m_d change / dt, in the hook's (hook_wall_force); the force top's node has no share. */
static void start_top_node(const DsGrid *g, const DsState *st, double change) {
    const double half_mass = g->mass_per_length[0] * 0.5 * g->dx[0];
    if (rigid_velocity_top(g)) {
        st->S[S_TOP_WALL_FORCE] = -change * half_mass / g->dt;
        start_hook_share(g, st, st->S[S_TOP_WALL_FORCE]);
        return;
    }
    if (hook_block_mass(g) > 0) {
        change *= half_mass / (half_mass + hook_block_mass(g));
        start_hook_share(g, st, hook_wall_force(g, change, 0));
    }
    shift_velocity(half_cell_change(change, g->cfl[0]), &st->P[0], &st->M[0]);
    st->S[S_TOP_WALL_CHANGE] = change;
}

/* The start in the steady sliding at (v, omega) of st's P, M (view_ends): each axial node's velocity
 * shifted by start_shift of its wall impulse in a step, dt times its wall force over its mass (a
 * body's: at the bit with the BHA and its contact, at the top start_top_node); the end nodes' impulses
 * into st->S. */
static void start_axial_shifts(const DsGrid *g, const DsState *st, double v, double omega) {
    const int s = g->n_sections - 1, last = g->n_nodes - 1;
    const double bit_mass = g->bha_mass + g->mass_per_length[s] * 0.5 * g->dx[s];
    const Waves waves = axial_waves(g);
    int i, j;
    for (i = 0; i <= s; i++)
        for (j = g->first[i]; j < g->first[i + 1]; j++) {
            const double wt = shifted_force(g, i, st, j);
            const double change = g->dt * (j == last ? bit_wall_force(g, wt, v, omega) / bit_mass
                                                     : steady_node_force(g, i, j, wt, v, omega) / g->mass_per_length[i]);
            if (j == 0) {
                start_top_node(g, st, change);
                continue;
            }
            shift_velocity(start_shift(&waves, g->first, g->n_sections, i, j, change), &st->P[j], &st->M[j]);
            if (j == last) st->S[S_BIT_WALL_CHANGE] = change;
        }
}

/* The same for the rotation at the torsional nodes of st's Pt, Mt (the top node's inertia with the top
 * drive's, the bit's with the BHA's), wt the axial nodes' w~; the interior nodes' changes into st->Wt (the
 * first step's kinks, transport.c). */
static void start_rotary_shifts(const DsGrid *g, const DsState *st, const double *wt, double v, double omega) {
    const int s = g->n_sections - 1, last = g->t_n_nodes - 1;
    const double top_inertia = g->top_drive_inertia + g->inertia_per_length[0] * 0.5 * g->t_dx[0];
    const double bit_inertia = g->bha_inertia + g->inertia_per_length[s] * 0.5 * g->t_dx[s];
    const Waves waves = torsional_waves(g);
    double bha, moment, change;
    int i, k;
    bha_wall_force(g, v, omega, &bha);
    for (i = 0; i <= s; i++)
        for (k = g->t_first[i]; k < g->t_first[i + 1]; k++) {
            if (k == 0) moment = end_wall_torque(g, 0, 0, wt, v, omega) / top_inertia;
            else if (k == last) moment = (end_wall_torque(g, s, last, wt, v, omega) + bha) / bit_inertia;
            else moment = steady_node_torque(g, i, k, wt, v, omega) / g->inertia_per_length[i];
            change = -g->dt * moment;
            shift_velocity(start_shift(&waves, g->t_first, g->n_sections, i, k, change), &st->Pt[k], &st->Mt[k]);
            if (k > g->t_first[i] && k < g->t_first[i + 1] - 1) st->Wt[k] = change; /* rotary_contacts' nodes */
            if (k == 0) st->S[S_TOP_WALL_CHANGE_T] = change;
            if (k == last) st->S[S_BIT_WALL_CHANGE_T] = change;
        }
}

/* The initial state with friction or torsion: the steady state of the inputs (uniform v and
 * Omega = the top drive's setpoint, the force and torque profiles marched along the survey),
 * or rest; with the velocity top the steady state at the imposed speed (the hook force
 * solved for; rising with torsion: off bottom, turning), rest when the bit does not turn.
 * Returns 0, or 1 when the top force leaves no steady state on bottom (the bit then starts off
 * bottom, at rest). */
static int initial_state_general(const DsGrid *g, const DsInputs *inputs, int at_rest, const DsState *st) {
    const int last = g->n_nodes - 1, s = g->n_sections - 1;
    double omega = (g->torsion && !at_rest) ? inputs->top_drive_speed : 0, v = 0, tob = 0, top = 0, weight, wall = 0;
    double *wt = st->M, *tau = st->Mt; /* scratch until the invariants are written */
    DsInputs local = *inputs, *in = &local;
    BitMode mode = BIT_STUCK;
    int i, j, off = 0, held = 3;
    if (g->velocity_top) {
        v = at_rest || (g->torsion && !(omega > 0) && in->top_velocity > 0) ? 0 : in->top_velocity;
        velocity_top_force(g, in, v, omega, wt);
    } else if (!at_rest) {
        v = steady_velocity(g, in, omega, wt);
    }
    march_force(g, in, v, omega, wt);
    if (at_rest)
        for (j = 0; j <= last; j++) wt[j] = in->top_force;
    wall = -half_cell_wall_force(g, wt[last], v, omega);
    weight = wt[last] + g->gravity_at_bit + bit_wall_force(g, wt[last], v, omega);
    if (v > 0) {
        weight = law_weight(g, in, v, omega);
        mode = BIT_CUTTING;
        held = 0;
        if (g->torsion) tob = g->torque_factor * in->intrinsic_energy * v / omega + g->friction_torque;
    } else if (g->torsion && v < 0) { /* the velocity top lifts the turning bit */
        off = 1;
        mode = BIT_OFF_BOTTOM;
        held = 0;
        weight = 0;
    } else if (g->torsion && weight < 0) {
        off = 1;
        mode = BIT_OFF_BOTTOM;
        held = 0;
        weight = 0;
        omega = 0;
    } else if (g->torsion && omega > 0) {
        mode = BIT_ROTATING;
        held = 1;
        tob = g->contact_torque_per_weight * (weight < g->friction_weight ? weight : g->friction_weight);
    }
    memset(st->S, 0, S_COUNT * sizeof(double));
    memset(st->D, 0, (size_t)g->n_nodes * sizeof(double));
    if (st->F) memset(st->F, 0, (size_t)g->n_nodes * sizeof(double));
    if (st->Dt) memset(st->Dt, 0, (size_t)g->t_n_nodes * sizeof(double));
    if (st->Ft) memset(st->Ft, 0, (size_t)g->t_n_nodes * sizeof(double));
    if (st->Wt) memset(st->Wt, 0, (size_t)g->t_n_nodes * sizeof(double));
    st->S[S_BIT_WALL_FORCE] = wall;
    if (g->torsion) { /* the torque first: it needs the axial force for the wall's normal force */
        top = omega > 0 ? march_torque(g, wt, v, omega, tob, tau) : 0;
        if (!(omega > 0))
            for (j = 0; j < g->t_n_nodes; j++) tau[j] = 0;
        else
            st->S[S_BIT_WALL_TORQUE] = end_wall_torque(g, s, g->t_n_nodes - 1, wt, v, omega);
        st->S[S_PI_INTEGRAL] = g->ki > 0 ? (tau[0] + top) / g->ki : 0;
        for (i = 0; i <= s; i++)
            for (j = g->t_first[i]; j < g->t_first[i + 1]; j++) {
                double Z = g->t_impedance[i], t = tau[j];
                st->Pt[j] = omega + t / Z;
                st->Mt[j] = omega - t / Z;
            }
        if (g->friction) start_rotary_shifts(g, st, wt, v, omega);
    }
    for (i = 0; i <= s; i++)
        for (j = g->first[i]; j < g->first[i + 1]; j++) {
            double Z = g->impedance[i], w = wt[j];
            st->P[j] = v + w / Z;
            st->M[j] = v - w / Z;
        }
    if (g->friction) start_axial_shifts(g, st, v, omega);
    st->S[S_ON_BOTTOM] = !off;
    st->S[S_WEIGHT_ON_BIT] = weight;
    st->S[S_TORQUE_ON_BIT] = tob;
    st->S[S_DEPTH_OF_CUT] = (g->torsion && v > 0) ? v / omega : 0;
    st->S[S_BIT_MODE] = mode;
    st->S[S_BIT_HELD] = held;
    if (g->regenerative) initial_history(g, v, omega, st->S, st->H);
    return off && !g->velocity_top;
}
