/* The outputs and the energies (part of model.c's translation unit; docs/model.md, "How the
 * FMU solves it"): the outputs of the two ends of the string (O(1)), and the string's kinetic
 * and strain energy with the energy dissipated by the damping, the side friction and the bit
 * (O(n), on demand); between internal steps both are linear between the committed state and
 * a provisional next step. */

static void ends_of(const DsGrid *g, const DsState *st, DsEnds *ends) {
    const int b = g->n_nodes - 1, bt = g->t_n_nodes - 1;
    ends->P_top = st->P[0];
    ends->M_top = st->M[0];
    ends->P_bit = st->P[b];
    ends->M_bit = st->M[b];
    ends->Pt_top = g->torsion ? st->Pt[0] : 0;
    ends->Mt_top = g->torsion ? st->Mt[0] : 0;
    ends->Pt_bit = g->torsion ? st->Pt[bt] : 0;
    ends->Mt_bit = g->torsion ? st->Mt[bt] : 0;
    ends->top_wall_torque = ends->top_wall_force = 0;
    if (g->friction) view_ends(g, &st->S[S_TOP_WALL_CHANGE], st->S[S_TOP_WALL_FORCE], ends);
    ends->wall_force = st->S[S_BIT_WALL_FORCE];
    ends->wall_torque = st->S[S_BIT_WALL_TORQUE];
    ends->weight_on_bit = st->S[S_WEIGHT_ON_BIT];
    ends->torque_on_bit = st->S[S_TORQUE_ON_BIT];
    ends->depth_of_cut = st->S[S_DEPTH_OF_CUT];
    ends->on_bottom = st->S[S_ON_BOTTOM];
}

/* The outputs of the two ends. bit_force and bit_torque are the string's at x = L: the bit node's
 * force and torque less the wall force and torque of its half cell, which the node carries as
 * the end of the trapezoidal rule (the BHA's balance holds at x = L); top_torque is the string's at
 * x = 0, the top node's torque plus its half cell's wall torque (top_half_cell_torque), and with the
 * velocity top hook_force is the string's at x = 0 too, the node's force plus the share of its half cell's
 * wall force the hook takes (hook_wall_force: the whole with the rigid top, the block's on the drawworks line). */
static void outputs_at(const DsGrid *g, const DsInputs *in, const DsEnds *ends, DsOutputs *out) {
    const int b = g->n_nodes - 1, last = g->n_sections - 1;
    out->top_velocity = 0.5 * (ends->P_top + ends->M_top);
    out->hook_force = 0.5 * g->impedance[0] * (ends->P_top - ends->M_top) + ends->top_wall_force;
    out->top_force_applied = g->velocity_top ? out->hook_force : in->top_force;
    out->bit_velocity = 0.5 * (ends->P_bit + ends->M_bit);
    out->bit_force = 0.5 * g->impedance[last] * (ends->P_bit - ends->M_bit) + g->gravity_load[b] - ends->wall_force;
    if (!g->torsion) {
        out->depth_of_cut = out->bit_velocity / in->bit_omega;
        out->weight_on_bit = g->friction_weight + cutting_coefficient(g, in) * out->bit_velocity;
        out->torque_on_bit = g->torque_factor * in->intrinsic_energy * out->depth_of_cut + g->friction_torque;
        out->top_torque = out->top_angular_velocity = out->bit_torque = 0;
        out->bit_angular_velocity = in->bit_omega;
        out->bit_on_bottom = 1;
        return;
    }
    out->depth_of_cut = ends->depth_of_cut;
    out->weight_on_bit = ends->weight_on_bit;
    out->torque_on_bit = ends->torque_on_bit;
    out->top_torque = 0.5 * g->t_impedance[0] * (ends->Pt_top - ends->Mt_top) + ends->top_wall_torque;
    out->top_angular_velocity = 0.5 * (ends->Pt_top + ends->Mt_top);
    out->bit_torque = 0.5 * g->t_impedance[last] * (ends->Pt_bit - ends->Mt_bit) - ends->wall_torque;
    out->bit_angular_velocity = 0.5 * (ends->Pt_bit + ends->Mt_bit);
    out->bit_on_bottom = ends->on_bottom;
}

/* Kinetic and strain energy of the string (trapezoidal rule over each section's nodes), and the
 * dissipated energies: damping, side friction, bit. */
static void energies(const DsGrid *g, const DsState *st, double *kinetic, double *strain,
                     double dissipated[DISSIPATED_COUNT]) {
    const double *P = st->P, *M = st->M;
    int i, j;
    *kinetic = *strain = 0;
    for (i = 0; i < g->n_sections; i++) {
        const int a = g->first[i], e = g->first[i + 1] - 1;
        const double Z = g->impedance[i];
        double ke = 0, se = 0;
        for (j = a; j <= e; j++) {
            double v = 0.5 * (P[j] + M[j]), w = 0.5 * Z * (P[j] - M[j]) + g->gravity_load[j];
            double weight = (j == a || j == e) ? 0.5 : 1.0;
            ke += weight * v * v;
            se += weight * w * w;
        }
        *kinetic += 0.5 * g->mass_per_length[i] * g->dx[i] * ke;
        *strain += 0.5 / g->axial_stiffness[i] * g->dx[i] * se;
    }
    for (i = 0; g->torsion && i < g->n_sections; i++) {
        const int a = g->t_first[i], e = g->t_first[i + 1] - 1;
        const double Z = g->t_impedance[i];
        double ke = 0, se = 0;
        for (j = a; j <= e; j++) {
            double om = 0.5 * (st->Pt[j] + st->Mt[j]), tau = 0.5 * Z * (st->Pt[j] - st->Mt[j]);
            double weight = (j == a || j == e) ? 0.5 : 1.0;
            ke += weight * om * om;
            se += weight * tau * tau;
        }
        *kinetic += 0.5 * g->inertia_per_length[i] * g->t_dx[i] * ke;
        *strain += 0.5 / g->torsional_stiffness[i] * g->t_dx[i] * se;
    }
    dissipated[DISSIPATED_DAMPING] = 0;
    dissipated[DISSIPATED_FRICTION] = st->S[S_FRICTION_ENERGY];
    for (j = 0; j < g->n_nodes; j++) {
        dissipated[DISSIPATED_DAMPING] += st->D[j];
        if (st->F) dissipated[DISSIPATED_FRICTION] += st->F[j];
    }
    for (j = 0; g->torsion && j < g->t_n_nodes; j++) {
        dissipated[DISSIPATED_DAMPING] += st->Dt[j];
        if (st->Ft) dissipated[DISSIPATED_FRICTION] += st->Ft[j];
    }
    dissipated[DISSIPATED_BIT] = st->S[S_BIT_ENERGY];
}

/* Outputs at theta: linear between the committed state and the provisional next step, of
 * which only the two ends are computed (O(1)); bit_on_bottom is the committed state's. */
static void update_outputs(Model *m, double theta, const ModelValues *next, const ModelValues *now) {
    DsInputs in = inputs_of(now);
    DsState st = state_of(m->arrays);
    DsEnds ends;
    if (m->outputs_valid) return;
    ends_of(&m->grid, &st, &ends);
    if (theta > 1e-9) {
        DsInputs step_inputs = inputs_of(next);
        DsEnds after;
        step_ends(&m->grid, &step_inputs, &st, &after);
        ends.P_top += theta * (after.P_top - ends.P_top);
        ends.M_top += theta * (after.M_top - ends.M_top);
        ends.P_bit += theta * (after.P_bit - ends.P_bit);
        ends.M_bit += theta * (after.M_bit - ends.M_bit);
        ends.Pt_top += theta * (after.Pt_top - ends.Pt_top);
        ends.Mt_top += theta * (after.Mt_top - ends.Mt_top);
        ends.Pt_bit += theta * (after.Pt_bit - ends.Pt_bit);
        ends.Mt_bit += theta * (after.Mt_bit - ends.Mt_bit);
        ends.weight_on_bit += theta * (after.weight_on_bit - ends.weight_on_bit);
        ends.torque_on_bit += theta * (after.torque_on_bit - ends.torque_on_bit);
        ends.depth_of_cut += theta * (after.depth_of_cut - ends.depth_of_cut);
        ends.wall_force += theta * (after.wall_force - ends.wall_force);
        ends.wall_torque += theta * (after.wall_torque - ends.wall_torque);
        ends.top_wall_torque += theta * (after.top_wall_torque - ends.top_wall_torque);
        ends.top_wall_force += theta * (after.top_wall_force - ends.top_wall_force);
    }
    outputs_at(&m->grid, &in, &ends, &m->outputs);
    m->outputs_valid = 1;
}

/* String energies and dissipated energies at theta, from a full provisional step (O(n), on demand). */
static void update_energies(Model *m, double theta, const ModelValues *next) {
    DsState st = state_of(m->arrays);
    int k;
    if (m->energies_valid) return;
    energies(&m->grid, &st, &m->kinetic_energy, &m->strain_energy, m->dissipated);
    if (theta > 1e-9) {
        DsInputs step_inputs = inputs_of(next);
        DsState after = state_of(m->scratch);
        double kinetic, strain, dissipated[DISSIPATED_COUNT];
        step(&m->grid, &step_inputs, &st, &after);
        energies(&m->grid, &after, &kinetic, &strain, dissipated);
        m->kinetic_energy += theta * (kinetic - m->kinetic_energy);
        m->strain_energy += theta * (strain - m->strain_energy);
        for (k = 0; k < DISSIPATED_COUNT; k++) m->dissipated[k] += theta * (dissipated[k] - m->dissipated[k]);
    }
    m->energies_valid = 1;
}
