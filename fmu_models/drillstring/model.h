/* The drill-string model: multi-section string, survey, BHA and bit law; with torsion the
 * string's twist, the top drive, the torque on bit, sticking and lift-off; side friction.
 *
 * Physics: Auriol, Kazemi, Niculescu, MSSP 2021, section 3 (equations 3-9) and section 7
 * (docs/model.md), with the project's conventions: x is measured depth (0 at the top, L at
 * the bit), the axial force w is positive in compression, the velocity v is positive
 * downward, the angular velocity Omega and the torque tau positive in the drilling direction.
 *
 * State: the Riemann invariants P = v + w~/Z (travelling down at +c) and
 * M = v - w~/Z (travelling up) at the nodes of a characteristic grid (with torsion also
 * Omega +- tau/Zt), where
 * w~(x) = w(x) - W_g(x) is the force minus the buoyed weight of the string above x.
 * Because W_g' = A rho h(x) (h of eq. 4), w~ obeys eqs. 3-4 with no gravity source:
 * gravity is integrated exactly (the integral of cos(theta) is piecewise analytic)
 * and returns only through the bit balance (7), where w(L) = w~(L) + W_g(L).
 *
 * This header names the model's state arrays and includes the interface every model
 * implements (model_interface.h, the FMI layer's: the functions below it). Adding a variable
 * touches this model and the variable table only.
 */
#ifndef MODEL_H
#define MODEL_H

/* The state arrays, in the order FMU states copy them and the serialized state ends with
 * them: the scalar state; the regenerative bit law's history of the bit's depth against its
 * angle (empty with the linear law); the energy dissipated (J) at each axial node by the axial
 * damping, at each torsional node by the torsional damping (empty without torsion), at each
 * axial node by the side friction of the axial motion and at each torsional node by that of the
 * rotation (empty without side friction, and the latter without torsion); the wall's change of
 * the angular velocity (rad/s) at each torsional node in the last step (zeros without side
 * friction, empty without torsion: the quadratic feet of the torsional transport read it); the torsional
 * invariants Pt and Mt at the torsional nodes (empty without torsion); last the axial
 * invariants P and M at the axial nodes. MODEL_STATE_ARRAYS is their number. */
enum {
    MODEL_STATE_SCALARS,
    MODEL_STATE_HISTORY,
    MODEL_STATE_DAMPING,
    MODEL_STATE_TORSIONAL_DAMPING,
    MODEL_STATE_FRICTION,
    MODEL_STATE_TORSIONAL_FRICTION,
    MODEL_STATE_TORSIONAL_WALL_CHANGE,
    MODEL_STATE_PT,
    MODEL_STATE_MT,
    MODEL_STATE_P,
    MODEL_STATE_M,
    MODEL_STATE_ARRAYS
};

#include "model_interface.h"

#endif
