/* The top's boundary conditions (part of model.c's translation unit): the imposed top force
 * (eq. 6; docs/model.md, "The top") and, with torsion, the top drive, a rotary inertia
 * turned by a PI speed controller (paper section 7.2; docs/model.md, "Torsion"). */

/* Top (6): w~(0) = w0, so P = M + 2 w0 / Z and v = M + w0 / Z. Returns the damping loss of M. */
static double step_top(const DsGrid *g, const DsInputs *in, const double *P, const double *M, double *Pn0,
                       double *Mn0) {
    const double lam = g->cfl[0], kap = g->kappa[0], Z = g->impedance[0];
    double Mb = foot(lam, M[0], M[1]);
    double vb = 0.5 * (foot(lam, P[0], P[1]) + Mb);
    *Mn0 = (Mb - kap * vb - kap * in->top_force / Z) / (1 + kap);
    *Pn0 = *Mn0 + 2 * in->top_force / Z;
    return damping_loss(Mb, *Mn0);
}

/* Torsional top: the top drive, a rotary inertia I_td driven by a PI speed controller,
 * I_td dOmega/dt = T_m - tau(t,0), T_m = kp (setpoint - Omega) + ki e, de/dt = setpoint - Omega,
 * all by the trapezoidal rule (the setpoint at the step's new time at both ends); Omega(t,0)
 * is the top drive's. The arriving Mt = gamma - kap Omega closes it: tau = Zt ((1 + kap) Omega -
 * gamma). Returns the damping loss of Mt; *e_new the controller's integral. */
static double step_top_drive(const DsGrid *g, const DsInputs *in, const double *Pt, const double *Mt, double e_old,
                             double *Ptn0, double *Mtn0, double *e_new) {
    const double lam = g->t_cfl[0], kap = g->t_kappa[0], Z = g->t_impedance[0], dt = g->dt;
    const double set = in->top_drive_speed, idt = g->top_drive_inertia / dt;
    double Mb = foot(lam, Mt[0], Mt[1]);
    double vb = 0.5 * (foot(lam, Pt[0], Pt[1]) + Mb);
    double gamma = Mb - kap * vb;
    double om_old = 0.5 * (Pt[0] + Mt[0]), tau_old = 0.5 * Z * (Pt[0] - Mt[0]);
    double motor_old = g->kp * (set - om_old) + g->ki * e_old;
    double om = (idt * om_old + 0.5 * (motor_old - tau_old) +
                 0.5 * (g->kp * set + g->ki * (e_old + dt * set - 0.5 * dt * om_old) + Z * gamma)) /
                (idt + 0.5 * g->kp + 0.25 * g->ki * dt + 0.5 * Z * (1 + kap));
    *Mtn0 = gamma - kap * om;
    *Ptn0 = 2 * om - *Mtn0;
    *e_new = e_old + dt * (set - 0.5 * (om_old + om));
    return damping_loss(Mb, *Mtn0);
}
