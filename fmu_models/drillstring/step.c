/* One internal step (part of model.c's translation unit; docs/model.md, "How the FMU solves
 * it"): the waves (transport.c), the top (top.c), the bit (bit.c), then the side friction of
 * the interior nodes (friction.c) and of the bodies (bodies.c); and the same step of the two
 * end nodes only, which the outputs between internal steps need. */

/* One internal step from `old` to `new`, with the step's inputs (at its new time). */
static void step(const DsGrid *g, const DsInputs *in, const DsState *old, DsState *new) {
    const int b = g->n_nodes - 1, bt = g->t_n_nodes - 1, s = g->n_sections - 1;
    /* An end node's arriving invariant carries its damping over the node's half cell and, through
     * the end condition, into the flux across the end: it counts as a whole cell's (docs/model.md). */
    const double top = 0.25 * g->dx[0], bit = 0.25 * g->dx[s];
    double loss, loss_t, work;
    int holds[DS_MAX_SECTIONS];
    int held = 0;
    memcpy(new->S, old->S, S_COUNT * sizeof(double));
    if (old->H) memcpy(new->H, old->H, HISTORY_RING * sizeof(double));
    step_axial_waves(g, old, new);
    loss = step_top(g, in, old->P, old->M, old->S, new->S, &new->P[0], &new->M[0]);
    new->D[0] = old->D[0] + top * g->mass_per_length[0] * loss;
    if (g->torsion) {
        step_torsional_waves(g, old, new);
        loss = step_top_drive(g, in, old->Pt, old->Mt, old->S[S_PI_INTEGRAL], &new->Pt[0], &new->Mt[0],
                              &new->S[S_PI_INTEGRAL]);
        new->Dt[0] = old->Dt[0] + 0.25 * g->t_dx[0] * g->inertia_per_length[0] * loss;
        step_bit_torsion(g, in, old, &new->P[b], &new->M[b], &new->Pt[bt], &new->Mt[bt], new->S, new->H, &loss,
                         &loss_t);
        new->D[b] = old->D[b] + bit * g->mass_per_length[s] * loss;
        new->Dt[bt] = old->Dt[bt] + 0.25 * g->t_dx[s] * g->inertia_per_length[s] * loss_t;
        held = (int)new->S[S_BIT_HELD];
    } else {
        loss = step_bit(g, in, old->P, old->M, &new->P[b], &new->M[b], &work);
        new->D[b] = old->D[b] + bit * g->mass_per_length[s] * loss;
        new->S[S_BIT_ENERGY] = old->S[S_BIT_ENERGY] + work;
    }
    if (!g->friction) return;
    interior_friction(g, old, new, holds);
    hold_still(g, old, new, holds);
    new->S[S_FRICTION_ENERGY] += body_friction(g, new, held);
}

/* The two end nodes of a step (O(1): what the outputs between internal steps need). */
static void step_ends(const DsGrid *g, const DsInputs *in, const DsState *old, DsEnds *next) {
    const int s = g->n_sections - 1;
    double S_new[S_COUNT], work, change[4], wall[2], top_force, bit_force;
    int held = 0;
    memcpy(S_new, old->S, sizeof S_new);
    step_top(g, in, old->P, old->M, old->S, S_new, &next->P_top, &next->M_top);
    next->Pt_top = next->Mt_top = next->Pt_bit = next->Mt_bit = next->wall_force = next->wall_torque = 0;
    next->top_wall_torque = next->top_wall_force = 0;
    if (g->torsion) {
        double loss, loss_t, e;
        step_top_drive(g, in, old->Pt, old->Mt, old->S[S_PI_INTEGRAL], &next->Pt_top, &next->Mt_top, &e);
        step_bit_torsion(g, in, old, &next->P_bit, &next->M_bit, &next->Pt_bit, &next->Mt_bit, S_new, NULL, &loss,
                         &loss_t);
        held = (int)S_new[S_BIT_HELD];
    } else {
        step_bit(g, in, old->P, old->M, &next->P_bit, &next->M_bit, &work);
    }
    if (g->friction) {
        Body top = top_body(g, 0.5 * g->impedance[0] * (next->P_top - next->M_top));
        Body bit = bit_body(g, 0.5 * g->impedance[s] * (next->P_bit - next->M_bit), old->S[S_BIT_WALL_FORCE], held);
        body_impulse(g, &top, &next->P_top, &next->M_top, &next->Pt_top, &next->Mt_top, &change[0], &change[1],
                     &top_force);
        body_impulse(g, &bit, &next->P_bit, &next->M_bit, &next->Pt_bit, &next->Mt_bit, &change[2], &change[3],
                     &bit_force);
        half_cell_wall(g, &bit, change[2], change[3], wall);
        view_ends(g, change, top_force, next);
        next->wall_force = wall[0];
        next->wall_torque = wall[1];
    }
    next->weight_on_bit = S_new[S_WEIGHT_ON_BIT];
    next->torque_on_bit = S_new[S_TORQUE_ON_BIT];
    next->depth_of_cut = S_new[S_DEPTH_OF_CUT];
    next->on_bottom = S_new[S_ON_BOTTOM];
}
